//! Loading an FMI 2.0 co-simulation FMU (FMI 2.0 sections 2.3 and 4): unpack the archive
//! safely ([`archive`]), read `modelDescription.xml` with the `model-description` crate, open
//! `binaries/<platform>/<modelIdentifier>.<ext>` for this machine ([`library_for_host`]) and
//! resolve every fmi2 function ([`ffi`]).
//! Instances are created from a loaded [`Fmu`] ([`instance::Instance`]).
//!
//! Drop order frees everything on every path: instances hold an `Arc<Fmu>`, so the library is
//! unloaded only after the last instance is freed, and the unpacked directory is removed
//! after the library is closed.

pub mod archive;
pub mod ffi;
pub mod instance;
pub mod logger;
pub mod misuse;
pub mod variable;

use std::collections::HashMap;
use std::ffi::CStr;
use std::path::{Path, PathBuf};

use libloading::Library;
use model_description::{platform, Causality, ModelDescription};

pub use instance::Instance;
pub use model_description::{Value, VarType};
pub use variable::{Info, Variable};

/// Where an FMU's files are: a temporary directory it was unpacked into (removed on drop) or
/// an already unpacked directory given by the user (left alone).
enum Unpacked {
    Temp(tempfile::TempDir),
    Dir(PathBuf),
}

impl Unpacked {
    fn path(&self) -> &Path {
        match self {
            Unpacked::Temp(t) => t.path(),
            Unpacked::Dir(d) => d,
        }
    }
}

/// The description and the function table of one FMI version.
pub enum Api {
    Fmi2 {
        description: Box<ModelDescription>,
        functions: ffi::Functions,
    },
}

/// A loaded FMU: its description, its binary and its unpacked files.
pub struct Fmu {
    /// The `.fmu` file (or directory) it came from, for messages.
    pub source: PathBuf,
    /// CoSimulation modelIdentifier.
    pub model_identifier: String,
    /// The description attributes the host acts on, whatever the FMI version.
    pub info: Info,
    /// The variables in ModelVariables order, whatever the FMI version.
    pub variables: Vec<Variable>,
    pub api: Api,
    by_name: HashMap<String, usize>,
    // Field order is drop order: close the library before removing its directory.
    _library: Library,
    unpacked: Unpacked,
}

impl Fmu {
    /// Load an FMU from a `.fmu` archive, or from a directory that holds an unpacked one.
    pub fn load(path: &Path) -> Result<Fmu, String> {
        let what = path.display().to_string();
        if !path.exists() {
            return Err(format!("FMU {what} does not exist; check the path (build the suite's FMUs with scripts/build-fmus)"));
        }
        let unpacked = if path.is_dir() {
            Unpacked::Dir(path.to_path_buf())
        } else {
            Unpacked::Temp(archive::extract(path, archive::Limits::default())?)
        };
        let root = unpacked.path();
        let md_path = root.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&md_path).map_err(|e| {
            format!("FMU {what} has no readable modelDescription.xml ({e}); it is not an FMU or it is corrupt")
        })?;
        let description =
            ModelDescription::from_xml(&xml).map_err(|e| format!("FMU {what}: {e}"))?;
        let cs = description.co_simulation.as_ref().ok_or_else(|| {
            format!("FMU {what} is not a co-simulation FMU (no <CoSimulation> element); the master runs FMI 2.0 CS FMUs only")
        })?;
        let model_identifier = cs.model_identifier.clone();
        let lib_path = library_for_host(root, &model_identifier, &what)?;
        // SAFETY: loading a shared library runs its initialisers; that is what an FMU is for.
        let library = unsafe { Library::new(&lib_path) }
            .map_err(|e| format!("FMU {what}: cannot load {} ({e}); the binary is corrupt or built for another system", lib_path.display()))?;
        let functions = ffi::Functions::resolve(&library).map_err(|sym| {
            format!("FMU {what}: its binary does not export {sym}, which every FMI 2.0 co-simulation FMU must; it is not an FMI 2.0 CS binary")
        })?;
        // SAFETY: fmi2GetVersion takes no arguments and returns a static string.
        let version = unsafe { CStr::from_ptr((functions.get_version)()) }
            .to_string_lossy()
            .into_owned();
        if version != "2.0" {
            return Err(format!("FMU {what}: fmi2GetVersion returns {version:?}, not \"2.0\"; the binary does not match FMI 2.0"));
        }
        let (info, variables) = variable::fmi2_view(&description);
        let by_name = variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        Ok(Fmu {
            source: path.to_path_buf(),
            model_identifier,
            info,
            variables,
            api: Api::Fmi2 {
                description: Box::new(description),
                functions,
            },
            by_name,
            _library: library,
            unpacked,
        })
    }

    /// The unpacked FMU's root directory.
    pub fn root(&self) -> &Path {
        self.unpacked.path()
    }

    /// `resources/` of the unpacked FMU as a file URI (fmuResourceLocation).
    pub fn resource_uri(&self) -> String {
        file_uri(&self.root().join("resources"))
    }

    /// The FMI 2.0 description and functions, None for an FMU of another version.
    pub fn fmi2(&self) -> Option<(&ModelDescription, &ffi::Functions)> {
        match &self.api {
            Api::Fmi2 {
                description,
                functions,
            } => Some((description, functions)),
        }
    }

    /// The variable with this name; the error lists a few names that do exist.
    pub fn variable(&self, name: &str) -> Result<&Variable, String> {
        match self.by_name.get(name) {
            Some(&i) => Ok(&self.variables[i]),
            None => {
                let mut near: Vec<&str> = self
                    .variables
                    .iter()
                    .map(|v| v.name.as_str())
                    .filter(|n| {
                        n.to_lowercase().contains(&name.to_lowercase())
                            || name.to_lowercase().contains(&n.to_lowercase())
                    })
                    .take(5)
                    .collect();
                if near.is_empty() {
                    near = self
                        .variables
                        .iter()
                        .map(|v| v.name.as_str())
                        .take(12)
                        .collect();
                }
                Err(format!(
                    "FMU {} ({}) has no variable {name:?}; it has e.g. {}",
                    self.source.display(),
                    self.info.model_name,
                    near.join(", ")
                ))
            }
        }
    }

    /// Index (0-based, in ModelVariables order) of a variable.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// Variables with this causality, in file order.
    pub fn variables_with(&self, c: Causality) -> Vec<&Variable> {
        self.variables.iter().filter(|v| v.causality == c).collect()
    }

    /// The variable with value reference `vr` and type `ty`.
    pub fn by_reference(&self, vr: u32, ty: VarType) -> Option<&Variable> {
        self.variables
            .iter()
            .find(|v| v.value_reference == vr && v.ty == ty)
    }
}

/// `file:///...` URI of a path, percent-encoding everything but unreserved characters and `/`.
pub fn file_uri(path: &Path) -> String {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut s = String::from("file://");
    let text = abs.to_string_lossy().replace('\\', "/");
    if !text.starts_with('/') {
        s.push('/');
    }
    for b in text.bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' | b'/' | b':' => {
                s.push(b as char)
            }
            _ => s.push_str(&format!("%{b:02X}")),
        }
    }
    s
}

/// The library of `binaries/` that this machine can load: the first folder of
/// [`platform::host`] that holds `<model_identifier>.<ext>` built for this machine. A library
/// in this machine's own folder built for another machine is an error (a mislabelled archive);
/// in a fallback folder (aarch64 in `linux64`) it is passed over. The error when none fits
/// lists the platforms the FMU has.
pub fn library_for_host(
    root: &Path,
    model_identifier: &str,
    what: &str,
) -> Result<PathBuf, String> {
    let candidates = platform::host();
    let Some(own) = candidates.first() else {
        return Err(format!("FMU {what}: the master was built for a platform without an FMI binaries folder; build it for linux64, win64, darwin64, aarch64-linux or aarch64-darwin"));
    };
    for (i, p) in candidates.iter().enumerate() {
        let lib = root
            .join("binaries")
            .join(p.folder)
            .join(format!("{model_identifier}.{}", p.ext));
        if !lib.is_file() {
            continue;
        }
        let kind = platform::file_kind(&lib)
            .map_err(|e| format!("FMU {what}: cannot read {} ({e})", lib.display()))?;
        match kind {
            Some(k) if k == p.kind => return Ok(lib),
            // a header we cannot read: the system loader has the last word
            None if i == 0 => return Ok(lib),
            Some(k) if i == 0 => {
                return Err(format!(
                    "FMU {what}: binaries/{}/{model_identifier}.{} is built for {k}, not {} as the folder name says; the archive is mislabelled: rebuild the FMU for {}",
                    p.folder, p.ext, p.kind, p.folder
                ))
            }
            _ => {}
        }
    }
    let mut have: Vec<String> = std::fs::read_dir(root.join("binaries"))
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter(|e| e.path().is_dir())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    have.sort();
    let folder = own.folder;
    Err(if have.iter().any(|f| f == folder) {
        format!("FMU {what} has no binaries/{folder}/{model_identifier}.{}; the archive is incomplete: rebuild it", own.ext)
    } else {
        format!(
            "FMU {what} has no binary for this platform ({folder}, {}); it has: {}; get or build the FMU for {folder} (scripts/build-fmus builds linux64, win64 and aarch64-linux)",
            own.kind,
            if have.is_empty() { "none (a source-only FMU)".to_string() } else { have.join(", ") }
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uri_percent_encodes() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/résources")),
            "file:///tmp/a%20b/r%C3%A9sources"
        );
    }

    #[test]
    fn missing_and_corrupt_fmus_are_clear_errors() {
        let e = Fmu::load(Path::new("/nonexistent/x.fmu")).err().unwrap();
        assert!(e.contains("does not exist"), "{e}");
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("bad.fmu");
        std::fs::write(&p, b"PK\x03\x04garbage").unwrap();
        let e = Fmu::load(&p).err().unwrap();
        assert!(e.contains("not a valid zip"), "{e}");
    }
}
