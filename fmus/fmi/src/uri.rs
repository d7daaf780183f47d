//! fmuResourceLocation -> a directory path (FMI 2.0 section 2.1.7: a URI, RFC 3986).
//!
//! Accepted: `file:///abs/path`, `file:/abs/path`, `file://localhost/abs/path`, percent-encoded
//! characters (`%20` for a space, UTF-8 sequences), and as a courtesy to hosts that pass a plain
//! absolute path, the path itself. Other schemes (http:, ...) are refused with a message.

use std::path::PathBuf;

/// Decode `%XX` escapes; an incomplete or non-hex escape, or bytes that are not UTF-8, is an error.
pub fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok());
            let byte = hex
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| {
                    format!("resource location {s:?}: bad percent escape at byte {i}")
                })?;
            out.push(byte);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("resource location {s:?} does not decode to UTF-8"))
}

/// The directory a resource location URI names.
pub fn resource_dir(location: &str) -> Result<PathBuf, String> {
    let rest = if let Some(r) = location.strip_prefix("file://") {
        // authority: empty or localhost
        if let Some(p) = r.strip_prefix("localhost") {
            p
        } else if r.starts_with('/') {
            r
        } else {
            return Err(format!(
                "resource location {location:?} names a remote host; only local file: URIs are supported"
            ));
        }
    } else if let Some(r) = location.strip_prefix("file:") {
        r
    } else if location.starts_with('/') {
        location
    } else {
        return Err(format!(
            "resource location {location:?} is not a file: URI (expected file:///path/to/resources)"
        ));
    };
    let path = percent_decode(rest)?;
    // "file:///C:/x" on Windows-style URIs: drop the slash before a drive letter
    let path = match path.as_bytes() {
        [b'/', d, b':', ..] if d.is_ascii_alphabetic() => path[1..].to_string(),
        _ => path,
    };
    Ok(PathBuf::from(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms() {
        assert_eq!(
            resource_dir("file:///tmp/a%20b/res").unwrap(),
            PathBuf::from("/tmp/a b/res")
        );
        assert_eq!(
            resource_dir("file:/tmp/x").unwrap(),
            PathBuf::from("/tmp/x")
        );
        assert_eq!(
            resource_dir("file://localhost/tmp/x/").unwrap(),
            PathBuf::from("/tmp/x/")
        );
        assert_eq!(
            resource_dir("/plain/path").unwrap(),
            PathBuf::from("/plain/path")
        );
        assert_eq!(
            resource_dir("file:///tmp/%C3%A9").unwrap(),
            PathBuf::from("/tmp/é")
        );
        assert!(resource_dir("http://x/y").is_err());
        assert!(resource_dir("file://server/share").is_err());
        assert!(resource_dir("file:///bad%2").is_err());
        assert!(resource_dir("file:///bad%zz").is_err());
    }
}
