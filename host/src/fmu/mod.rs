//! Loading an FMI 2.0 or FMI 3.0 co-simulation FMU (FMI 2.0 sections 2.3 and 4, FMI 3.0
//! sections 2.5 and 4): unpack the archive safely ([`archive`]), read the `fmiVersion` of
//! `modelDescription.xml` and the file with the `model-description` crate's types of that
//! version, open `binaries/<platform>/<modelIdentifier>.<ext>` for this machine
//! ([`library_for_host`]: the FMI 2.0 folders such as `linux64` for 2.0, the FMI 3.0 tuples
//! such as `x86_64-linux` for 3.0) and resolve every function of that version ([`ffi`],
//! [`fmi3_ffi`]). The rest of the host sees both versions through one view of the variables
//! ([`variable`]) and one instance type ([`AnyInstance`] over [`Instance`] and
//! [`Instance3`]).
//!
//! Drop order frees everything on every path: instances hold an `Arc<Fmu>`, so the library is
//! unloaded only after the last instance is freed, and the unpacked directory is removed
//! after the library is closed.

pub mod any_instance;
pub mod archive;
mod c_strings;
pub mod description;
pub mod ffi;
pub mod fmi3_ffi;
pub mod instance;
pub mod instance3;
pub mod logger;
pub mod misuse;
pub mod python_runtime;
pub mod variable;

use std::collections::HashMap;
use std::ffi::CStr;
use std::path::{Path, PathBuf};

use libloading::Library;

use crate::error::Error;
use model_description::{fmi3, platform, ModelDescription};

pub use any_instance::AnyInstance;
pub use description::{describe, Description};
pub use instance::Instance;
pub use instance3::Instance3;
pub use model_description::{Causality, Value, VarType, Variability};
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
    Fmi3 {
        description: Box<fmi3::ModelDescription>,
        functions: fmi3_ffi::Functions,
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
    /// What the FMU runs on besides its binary (a PythonFMU FMU: the interpreter), for
    /// messages and reports.
    pub runtime: Option<String>,
    by_name: HashMap<String, usize>,
    // Field order is drop order: close the library before removing its directory.
    _library: Library,
    unpacked: Unpacked,
}

impl Fmu {
    /// Load an FMU from a `.fmu` archive, or from a directory that holds an unpacked one.
    pub fn load(path: &Path) -> Result<Fmu, Error> {
        let what = path.display().to_string();
        let (unpacked, xml, version) = open(path)?;
        let root = unpacked.path();
        let runtime = python_runtime::is_python_fmu(root)
            .then(|| python_runtime::ensure(&what, version.starts_with("3.")))
            .transpose()?;
        let loaded = if version.starts_with("3.") {
            load3(root, &xml, &what)?
        } else {
            load2(root, &xml, &what)?
        };
        let by_name = loaded
            .variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        Ok(Fmu {
            source: path.to_path_buf(),
            model_identifier: loaded.model_identifier,
            info: loaded.info,
            variables: loaded.variables,
            api: loaded.api,
            by_name,
            runtime,
            _library: loaded.library,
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

    /// `resources/` of the unpacked FMU as an absolute directory path ending in a separator
    /// (FMI 3.0 resourcePath).
    pub fn resource_path(&self) -> String {
        let dir = self.root().join("resources");
        let mut s = std::path::absolute(&dir)
            .unwrap_or(dir)
            .to_string_lossy()
            .into_owned();
        s.push(std::path::MAIN_SEPARATOR);
        s
    }

    /// The FMI 2.0 description and functions, None for an FMU of another version.
    pub fn fmi2(&self) -> Option<(&ModelDescription, &ffi::Functions)> {
        match &self.api {
            Api::Fmi2 {
                description,
                functions,
            } => Some((description, functions)),
            Api::Fmi3 { .. } => None,
        }
    }

    /// The FMI 3.0 description, None for an FMU of another version.
    pub fn fmi3(&self) -> Option<&fmi3::ModelDescription> {
        match &self.api {
            Api::Fmi3 { description, .. } => Some(description),
            Api::Fmi2 { .. } => None,
        }
    }

    /// The FMI 3.0 function table (copied: valid while this FMU is loaded).
    pub(crate) fn fmi3_functions(&self) -> Option<fmi3_ffi::Functions> {
        match &self.api {
            Api::Fmi3 { functions, .. } => Some(*functions),
            Api::Fmi2 { .. } => None,
        }
    }

    /// Whether this is an FMI 3.0 FMU.
    pub fn is_fmi3(&self) -> bool {
        matches!(self.api, Api::Fmi3 { .. })
    }

    /// The variable with this name; the error lists a few names that do exist.
    pub fn variable(&self, name: &str) -> Result<&Variable, Error> {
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
                Err(Error::variable(
                    &self.model_identifier,
                    name,
                    format!(
                        "FMU {} ({}) has no variable {name:?}; it has e.g. {}",
                        self.source.display(),
                        self.info.model_name,
                        near.join(", ")
                    ),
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

/// Unpack `path` (or take the directory it names) and read its `modelDescription.xml` and
/// `fmiVersion`; the errors say why the file is not a readable FMU.
fn open(path: &Path) -> Result<(Unpacked, String, String), Error> {
    let what = path.display().to_string();
    if !path.exists() {
        return Err(Error::fmu(&what, format!("FMU {what} does not exist; check the path (build the suite's FMUs with scripts/build-fmus)")));
    }
    let unpacked = if path.is_dir() {
        Unpacked::Dir(path.to_path_buf())
    } else {
        Unpacked::Temp(archive::extract(path, archive::Limits::default())?)
    };
    let md_path = unpacked.path().join("modelDescription.xml");
    let xml = std::fs::read_to_string(&md_path).map_err(|e| {
        Error::fmu(&what, format!("FMU {what} has no readable modelDescription.xml ({e}); it is not an FMU or it is corrupt"))
    })?;
    let version = model_description::fmi_version(&xml)
        .map_err(|e| Error::fmu(&what, format!("FMU {what}: {e}")))?;
    Ok((unpacked, xml, version))
}

/// What [`Fmu::load`] reads from an unpacked FMU of one version.
struct Loaded {
    model_identifier: String,
    info: Info,
    variables: Vec<Variable>,
    api: Api,
    library: Library,
}

/// Open `lib_path` and resolve a function table with `resolve`; the errors name the FMI
/// version whose functions are missing.
fn open_library<F>(
    lib_path: &Path,
    what: &str,
    version: &str,
    resolve: fn(&Library) -> Result<F, &'static str>,
) -> Result<(Library, F), Error> {
    // SAFETY: loading a shared library runs its initialisers; that is what an FMU is for.
    let library = unsafe { Library::new(lib_path) }.map_err(|e| {
        Error::fmu(
            what,
            format!(
            "FMU {what}: cannot load {} ({e}); the binary is corrupt or built for another system",
            lib_path.display()
        ),
        )
    })?;
    let functions = resolve(&library).map_err(|sym| {
        Error::fmu(what, format!("FMU {what}: its binary does not export {sym}, which every FMI {version} co-simulation FMU must; it is not an FMI {version} CS binary"))
    })?;
    Ok((library, functions))
}

/// The string a `GetVersion` function returns.
fn version_string(get_version: unsafe extern "C" fn() -> *const std::ffi::c_char) -> String {
    // SAFETY: fmi2GetVersion / fmi3GetVersion take no arguments and return a static string.
    let p = unsafe { get_version() };
    if p.is_null() {
        return String::new();
    }
    // SAFETY: as above, NUL-terminated.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// An FMI 2.0 CS FMU: its description, `binaries/<FMI 2.0 platform>/`, the fmi2 functions.
fn load2(root: &Path, xml: &str, what: &str) -> Result<Loaded, Error> {
    let description = ModelDescription::from_xml(xml)
        .map_err(|e| Error::fmu(what, format!("FMU {what}: {e}")))?;
    let cs = description.co_simulation.as_ref().ok_or_else(|| {
        Error::fmu(what, format!("FMU {what} is not a co-simulation FMU (no <CoSimulation> element); the master runs FMI 2.0 and 3.0 CS FMUs only"))
    })?;
    let model_identifier = cs.model_identifier.clone();
    let lib_path = library_for_host(root, &model_identifier, what, platform::host())?;
    let (library, functions) = open_library(&lib_path, what, "2.0", ffi::Functions::resolve)?;
    let version = version_string(functions.get_version);
    if version != "2.0" {
        return Err(Error::fmu(what, format!("FMU {what}: fmi2GetVersion returns {version:?}, not \"2.0\"; the binary does not match FMI 2.0")));
    }
    let (info, variables) = variable::fmi2_view(&description);
    Ok(Loaded {
        model_identifier,
        info,
        variables,
        api: Api::Fmi2 {
            description: Box::new(description),
            functions,
        },
        library,
    })
}

/// An FMI 3.0 CS FMU: its description, `binaries/<FMI 3.0 platform tuple>/`, the fmi3
/// functions (fmi3GetVersion must say 3.x).
fn load3(root: &Path, xml: &str, what: &str) -> Result<Loaded, Error> {
    let description = fmi3::ModelDescription::from_xml(xml)
        .map_err(|e| Error::fmu(what, format!("FMU {what}: {e}")))?;
    let cs = description.co_simulation.as_ref().ok_or_else(|| {
        Error::fmu(what, format!("FMU {what} is an FMI 3.0 FMU without co-simulation (no <CoSimulation> element); the master runs FMI 2.0 and 3.0 CS FMUs only"))
    })?;
    let model_identifier = cs.model_identifier.clone();
    let lib_path = library_for_host(root, &model_identifier, what, platform::host3())?;
    let (library, functions) = open_library(&lib_path, what, "3.0", fmi3_ffi::Functions::resolve)?;
    let version = version_string(functions.get_version);
    if !version.starts_with("3.") {
        return Err(Error::fmu(what, format!("FMU {what}: fmi3GetVersion returns {version:?}, not 3.x; the binary does not match its FMI 3.0 description")));
    }
    let (info, variables) = variable::fmi3_view(&description);
    Ok(Loaded {
        model_identifier,
        info,
        variables,
        api: Api::Fmi3 {
            description: Box::new(description),
            functions,
        },
        library,
    })
}

/// The folders of an unpacked FMU's `binaries/` (its platforms), sorted.
pub(crate) fn binary_folders(root: &Path) -> Vec<String> {
    let mut have: Vec<String> = std::fs::read_dir(root.join("binaries"))
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter(|e| e.path().is_dir())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    have.sort();
    have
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

/// The library of `binaries/` that this machine can load: the first folder of `candidates`
/// ([`platform::host`] for FMI 2.0, [`platform::host3`] for FMI 3.0) that holds `<model_identifier>.<ext>` built for this machine. A library
/// in this machine's own folder built for another machine is an error (a mislabelled archive);
/// in a fallback folder (aarch64 in `linux64`) it is passed over. The error when none fits
/// lists the platforms the FMU has.
pub fn library_for_host(
    root: &Path,
    model_identifier: &str,
    what: &str,
    candidates: &[platform::Platform],
) -> Result<PathBuf, Error> {
    let Some(own) = candidates.first() else {
        return Err(Error::fmu(what, format!("FMU {what}: the master was built for a platform without an FMI binaries folder; build it for linux64, win64, darwin64, aarch64-linux or aarch64-darwin")));
    };
    for (i, p) in candidates.iter().enumerate() {
        let lib = root
            .join("binaries")
            .join(p.folder)
            .join(format!("{model_identifier}.{}", p.ext));
        if !lib.is_file() {
            continue;
        }
        let kind = platform::file_kind(&lib).map_err(|e| {
            Error::fmu(
                what,
                format!("FMU {what}: cannot read {} ({e})", lib.display()),
            )
        })?;
        match kind {
            Some(k) if k == p.kind => return Ok(lib),
            // a header we cannot read: the system loader has the last word
            None if i == 0 => return Ok(lib),
            Some(k) if i == 0 => {
                return Err(Error::fmu(what, format!(
                    "FMU {what}: binaries/{}/{model_identifier}.{} is built for {k}, not {} as the folder name says; the archive is mislabelled: rebuild the FMU for {}",
                    p.folder, p.ext, p.kind, p.folder
                )))
            }
            _ => {}
        }
    }
    let have = binary_folders(root);
    let folder = own.folder;
    Err(Error::fmu(
        what,
        if have.iter().any(|f| f == folder) {
            format!("FMU {what} has no binaries/{folder}/{model_identifier}.{}; the archive is incomplete: rebuild it", own.ext)
        } else {
            format!(
            "FMU {what} has no binary for this platform ({folder}, {}); it has: {}; get or build the FMU for {folder} (scripts/build-fmus builds linux64, win64 and aarch64-linux)",
            own.kind,
            if have.is_empty() { "none (a source-only FMU)".to_string() } else { have.join(", ") }
        )
        },
    ))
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
        let e = Fmu::load(Path::new("/nonexistent/x.fmu"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("does not exist"), "{e}");
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("bad.fmu");
        std::fs::write(&p, b"PK\x03\x04garbage").unwrap();
        let e = Fmu::load(&p).err().unwrap().to_string();
        assert!(e.contains("not a valid zip"), "{e}");
    }
}
