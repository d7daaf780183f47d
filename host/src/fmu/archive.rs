//! Safe extraction of an FMU or SSP archive (a zip file, FMI 2.0 section 2.3 / SSP 1.0 ch. 6)
//! into a private temporary directory.
//!
//! Rules: every entry must stay inside the directory (no absolute paths, no `..`, no drive
//! letters), no symbolic links, at most [`Limits::max_entries`] entries and at most
//! [`Limits::max_bytes`] bytes unpacked in total. The total is checked twice: first the sizes
//! the central directory declares (an honest bomb is refused before a byte is written), then the
//! bytes really written (a header that lies is caught when its entry outgrows the room left).
//! The directory is removed when the returned [`tempfile::TempDir`] is dropped.

use std::fs;
use std::io::{self, Read};
use std::path::{Component, Path, PathBuf};

use tempfile::TempDir;

use crate::error::Error;

/// Bounds on what an archive may unpack to.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    pub max_bytes: u64,
    pub max_entries: usize,
}

impl Default for Limits {
    /// 4 GiB and 100000 entries: far above any sane FMU, far below filling a disk by accident.
    fn default() -> Limits {
        Limits {
            max_bytes: 4 << 30,
            max_entries: 100_000,
        }
    }
}

/// Why an entry name is refused, or None when it is a plain relative path.
fn unsafe_name(name: &str) -> Option<&'static str> {
    if name.starts_with('/') || name.starts_with('\\') {
        return Some("an absolute path");
    }
    if name.len() >= 2 && name.as_bytes()[1] == b':' {
        return Some("a drive-letter path");
    }
    for c in Path::new(&name.replace('\\', "/")).components() {
        match c {
            Component::ParentDir => return Some("a path that leaves the archive (`..`)"),
            Component::RootDir | Component::Prefix(_) => return Some("an absolute path"),
            _ => {}
        }
    }
    None
}

/// The sum of the uncompressed sizes the central directory gives its entries (saturating; an
/// entry whose header cannot be read adds nothing here and fails when it is unpacked).
fn declared_size<R: io::Read + io::Seek>(zip: &mut zip::ZipArchive<R>) -> u64 {
    (0..zip.len())
        .filter_map(|i| zip.by_index_raw(i).ok().map(|e| e.size()))
        .fold(0u64, u64::saturating_add)
}

/// Unpack `archive` into a new temporary directory. Errors name the archive, the entry and
/// the rule it broke.
pub fn extract(archive: &Path, limits: Limits) -> Result<TempDir, Error> {
    let what = archive.display();
    let file = fs::File::open(archive)
        .map_err(|e| Error::fmu(archive, format!("cannot open {what}: {e}")))?;
    let mut zip = zip::ZipArchive::new(io::BufReader::new(file)).map_err(|e| {
        Error::fmu(archive, format!("{what} is not a valid zip archive ({e}); an FMU/SSP file is a zip: rebuild or re-download it"))
    })?;
    if zip.len() > limits.max_entries {
        return Err(Error::fmu(
            archive,
            format!(
                "{what} has {} entries, more than the limit of {}; refusing to unpack it",
                zip.len(),
                limits.max_entries
            ),
        ));
    }
    let declared = declared_size(&mut zip);
    if declared > limits.max_bytes {
        return Err(Error::fmu(archive, format!(
            "{what} declares {declared} bytes unpacked, more than the limit of {} bytes; refusing to unpack it (a zip bomb or a damaged archive)",
            limits.max_bytes
        )));
    }
    let dir = tempfile::Builder::new()
        .prefix("marths-")
        .tempdir()
        .map_err(|e| {
            Error::fmu(
                archive,
                format!("cannot create a temporary directory for {what}: {e}"),
            )
        })?;
    let mut total: u64 = 0;
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).map_err(|e| {
            Error::fmu(
                archive,
                format!("{what}: entry {i} cannot be read ({e}); the archive is corrupt"),
            )
        })?;
        let name = entry.name().to_string();
        if let Some(why) = unsafe_name(&name) {
            return Err(Error::fmu(
                archive,
                format!("{what}: entry {name:?} is {why}; refusing to unpack it"),
            ));
        }
        if entry.unix_mode().is_some_and(|m| m & 0o170000 == 0o120000) {
            return Err(Error::fmu(
                archive,
                format!("{what}: entry {name:?} is a symbolic link; refusing to unpack it"),
            ));
        }
        let rel: PathBuf = match entry.enclosed_name() {
            Some(p) => p,
            None => {
                return Err(Error::fmu(
                    archive,
                    format!("{what}: entry {name:?} has an unsafe path; refusing to unpack it"),
                ))
            }
        };
        let out = dir.path().join(&rel);
        if entry.is_dir() {
            fs::create_dir_all(&out).map_err(|e| {
                Error::fmu(archive, format!("cannot create {}: {e}", out.display()))
            })?;
            continue;
        }
        if let Some(parent) = out.parent() {
            fs::create_dir_all(parent).map_err(|e| {
                Error::fmu(archive, format!("cannot create {}: {e}", parent.display()))
            })?;
        }
        let mut f = fs::File::create(&out)
            .map_err(|e| Error::fmu(archive, format!("cannot create {}: {e}", out.display())))?;
        let room = limits.max_bytes - total;
        let n = io::copy(&mut (&mut entry).take(room + 1), &mut f).map_err(|e| {
            Error::fmu(
                archive,
                format!("{what}: entry {name:?} cannot be unpacked ({e}); the archive is corrupt"),
            )
        })?;
        total += n;
        if total > limits.max_bytes {
            return Err(Error::fmu(archive, format!(
                "{what} unpacks to more than {} bytes; refusing to unpack it (a zip bomb or a damaged archive)",
                limits.max_bytes
            )));
        }
    }
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;
    use zip::write::SimpleFileOptions;

    fn make_zip(path: &Path, entries: &[(&str, &[u8])]) {
        let mut w = zip::ZipWriter::new(fs::File::create(path).unwrap());
        for (name, data) in entries {
            w.start_file(*name, SimpleFileOptions::default()).unwrap();
            w.write_all(data).unwrap();
        }
        w.finish().unwrap();
    }

    #[test]
    fn extracts_plain_entries() {
        let d = tempfile::tempdir().unwrap();
        let z = d.path().join("a.zip");
        make_zip(
            &z,
            &[
                ("modelDescription.xml", b"<x/>"),
                ("resources/a/b.txt", b"hi"),
            ],
        );
        let out = extract(&z, Limits::default()).unwrap();
        assert_eq!(
            fs::read(out.path().join("resources/a/b.txt")).unwrap(),
            b"hi"
        );
    }

    #[test]
    fn refuses_escaping_absolute_and_oversized_archives() {
        let d = tempfile::tempdir().unwrap();
        let z = d.path().join("evil.zip");
        make_zip(&z, &[("../evil.txt", b"x")]);
        assert!(extract(&z, Limits::default())
            .unwrap_err()
            .to_string()
            .contains("leaves the archive"));
        make_zip(&z, &[("/etc/evil", b"x")]);
        assert!(extract(&z, Limits::default())
            .unwrap_err()
            .to_string()
            .contains("absolute"));
        make_zip(&z, &[("big.bin", &[0u8; 10_000])]);
        let small = Limits {
            max_bytes: 9_999,
            max_entries: 10,
        };
        assert!(extract(&z, small)
            .unwrap_err()
            .to_string()
            .contains("declares 10000 bytes unpacked, more than the limit of 9999 bytes"));
        assert!(extract(
            &z,
            Limits {
                max_bytes: 10_000,
                max_entries: 10
            }
        )
        .is_ok());
    }

    /// Sets the uncompressed size of every entry of the zip at `path` to `size` in its local
    /// and central headers (APPNOTE 4.3.7 and 4.3.12: offsets 22 and 24).
    fn lie_about_sizes(path: &Path, size: u32) {
        let mut b = fs::read(path).unwrap();
        for (sig, at) in [(b"PK\x03\x04", 22), (b"PK\x01\x02", 24)] {
            let starts: Vec<usize> = b
                .windows(4)
                .enumerate()
                .filter(|(_, w)| w == sig)
                .map(|(i, _)| i)
                .collect();
            for i in starts {
                b[i + at..i + at + 4].copy_from_slice(&size.to_le_bytes());
            }
        }
        fs::write(path, b).unwrap();
    }

    #[test]
    fn an_entry_larger_than_its_header_says_is_stopped_at_the_limit() {
        let d = tempfile::tempdir().unwrap();
        let z = d.path().join("liar.zip");
        let mut w = zip::ZipWriter::new(fs::File::create(&z).unwrap());
        let stored =
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
        w.start_file("big.bin", stored).unwrap();
        w.write_all(&[7u8; 10_000]).unwrap();
        w.finish().unwrap();
        lie_about_sizes(&z, 100);
        let limits = Limits {
            max_bytes: 5_000,
            max_entries: 10,
        };
        let e = extract(&z, limits).unwrap_err().to_string();
        assert!(e.contains("unpacks to more than 5000 bytes"), "{e}");
    }

    #[test]
    fn refuses_symlinks_and_non_zips() {
        let d = tempfile::tempdir().unwrap();
        let z = d.path().join("link.zip");
        let mut w = zip::ZipWriter::new(fs::File::create(&z).unwrap());
        w.add_symlink("binaries", "/etc", SimpleFileOptions::default())
            .unwrap();
        w.finish().unwrap();
        assert!(extract(&z, Limits::default())
            .unwrap_err()
            .to_string()
            .contains("symbolic link"));
        let t = d.path().join("text.fmu");
        fs::write(&t, "not a zip").unwrap();
        assert!(extract(&t, Limits::default())
            .unwrap_err()
            .to_string()
            .contains("not a valid zip"));
    }
}
