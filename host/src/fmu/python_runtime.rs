//! The Python interpreter that a PythonFMU (pythonfmu, pythonfmu3) FMU needs in the host
//! process.
//!
//! A PythonFMU binary on Linux does not link libpython: it expects the process that loads it
//! to have loaded one (a Python host such as fmpy has). It starts the interpreter at
//! instantiation and imports its slave module from `resources/` and the `pythonfmu` package
//! from the interpreter's module path. Rule, for an FMU whose `resources/` holds
//! `slavemodule.txt` (PythonFMU's marker): before its binary is opened, the host asks a Python
//! interpreter (`$MARTHS_PYTHON`, else `$VIRTUAL_ENV/bin/python`, else `python3` on the
//! `PATH`) for its shared library, its `sys.path` and its `base_prefix`, checks that it can
//! import the FMU's runtime package, loads the library with `RTLD_GLOBAL` (once per process:
//! its symbols then resolve the FMU's), and sets `PYTHONPATH` to that `sys.path` and
//! `PYTHONHOME` to that `base_prefix` unless they are set. The note of the FMU says which
//! interpreter it used and how to choose another.

use std::path::Path;
use std::sync::{Mutex, OnceLock};

use crate::error::Error;

/// The marker file of a PythonFMU FMU's resources.
const MARKER: &str = "slavemodule.txt";

/// Whether the unpacked FMU at `root` is a PythonFMU FMU.
pub fn is_python_fmu(root: &Path) -> bool {
    root.join("resources").join(MARKER).is_file()
}

/// What the chosen interpreter said about itself.
#[derive(Clone, Debug)]
struct Interpreter {
    exe: String,
    library: String,
    version: String,
    path: String,
    base_prefix: String,
    packages: Vec<String>,
}

/// The interpreter loaded into this process, once loaded (its library stays loaded).
static LOADED: OnceLock<Mutex<Option<(Interpreter, Library)>>> = OnceLock::new();

#[cfg(unix)]
type Library = libloading::os::unix::Library;
#[cfg(not(unix))]
type Library = ();

/// The interpreter to ask, and where the choice came from.
fn choose() -> (String, &'static str) {
    if let Some(p) = std::env::var_os("MARTHS_PYTHON") {
        return (p.to_string_lossy().into_owned(), "MARTHS_PYTHON");
    }
    if let Some(v) = std::env::var_os("VIRTUAL_ENV") {
        let p = Path::new(&v).join("bin").join("python");
        if p.is_file() {
            return (p.to_string_lossy().into_owned(), "VIRTUAL_ENV");
        }
    }
    ("python3".into(), "PATH")
}

const PROBE: &str = r#"import sys, sysconfig, os, importlib.util as u
lib = os.path.join(sysconfig.get_config_var("LIBDIR") or "", sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY") or "")
print(lib)
print(sys.version.split()[0])
print(os.pathsep.join(p for p in sys.path if p))
print(sys.base_prefix)
print(" ".join(m for m in ("pythonfmu", "pythonfmu3") if u.find_spec(m)))
"#;

/// Ask `exe` about itself.
fn probe(exe: &str, from: &str) -> Result<Interpreter, Error> {
    let remedy = "set MARTHS_PYTHON to a Python 3 interpreter with pythonfmu installed (e.g. the project's .venv/bin/python)";
    let out = std::process::Command::new(exe)
        .args(["-c", PROBE])
        .output()
        .map_err(|e| {
            Error::fmu(
                exe,
                format!(
                    "cannot run the Python interpreter {exe} (chosen by {from}): {e}; {remedy}"
                ),
            )
        })?;
    if !out.status.success() {
        return Err(Error::fmu(
            exe,
            format!(
                "the Python interpreter {exe} (chosen by {from}) failed: {}; {remedy}",
                String::from_utf8_lossy(&out.stderr).trim()
            ),
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    let [library, version, path, base_prefix, packages] = lines[..] else {
        return Err(Error::fmu(
            exe,
            format!(
                "the Python interpreter {exe} (chosen by {from}) did not describe itself; {remedy}"
            ),
        ));
    };
    if !Path::new(library).is_file() {
        return Err(Error::fmu(exe, format!(
            "the Python interpreter {exe} (chosen by {from}, Python {version}) has no shared library ({library:?} does not exist): it was built without --enable-shared; {remedy}"
        )));
    }
    Ok(Interpreter {
        exe: exe.into(),
        library: library.into(),
        version: version.into(),
        path: path.into(),
        base_prefix: base_prefix.into(),
        packages: packages.split_whitespace().map(String::from).collect(),
    })
}

/// The package the FMU's binary imports: pythonfmu3 for an FMI 3.0 FMU, else pythonfmu.
fn package(fmi3: bool) -> &'static str {
    if fmi3 {
        "pythonfmu3"
    } else {
        "pythonfmu"
    }
}

/// Make the process ready for the PythonFMU FMU `what` (module doc); returns the note that
/// says which interpreter it runs on.
pub fn ensure(what: &str, fmi3: bool) -> Result<String, Error> {
    let cell = LOADED.get_or_init(|| Mutex::new(None));
    let mut loaded = cell.lock().unwrap_or_else(|p| p.into_inner());
    if loaded.is_none() {
        let (exe, from) = choose();
        let interp = probe(&exe, from)
            .map_err(|e| Error::fmu(what, format!("FMU {what} is a Python FMU: {e}")))?;
        let library = open_global(&interp.library).map_err(|e| {
            Error::fmu(what, format!(
                "FMU {what} is a Python FMU: cannot load {} ({e}); set MARTHS_PYTHON to another interpreter",
                interp.library
            ))
        })?;
        if std::env::var_os("PYTHONPATH").is_none() {
            std::env::set_var("PYTHONPATH", &interp.path);
        }
        if std::env::var_os("PYTHONHOME").is_none() {
            std::env::set_var("PYTHONHOME", &interp.base_prefix);
        }
        *loaded = Some((interp, library));
    }
    let (interp, _) = loaded.as_ref().expect("loaded above");
    let need = package(fmi3);
    if !interp.packages.iter().any(|p| p == need) {
        return Err(Error::fmu(what, format!(
            "FMU {what} is a Python FMU and needs the package {need} in the interpreter it runs on; {} (Python {}) cannot import it: `{} -m pip install {need}`, or set MARTHS_PYTHON to an interpreter that has it (this process already runs Python from {})",
            interp.exe, interp.version, interp.exe, interp.library
        )));
    }
    Ok(format!(
        "Python FMU: runs on Python {} ({}, library {}); set MARTHS_PYTHON to choose another interpreter",
        interp.version, interp.exe, interp.library
    ))
}

#[cfg(unix)]
fn open_global(path: &str) -> Result<Library, libloading::Error> {
    use libloading::os::unix::{RTLD_GLOBAL, RTLD_NOW};
    // SAFETY: loading libpython runs its initialisers, which only set up its own globals; the
    // interpreter itself is started by the FMU at instantiation.
    unsafe { Library::open(Some(path), RTLD_NOW | RTLD_GLOBAL) }
}

#[cfg(not(unix))]
fn open_global(_path: &str) -> Result<Library, libloading::Error> {
    // A PythonFMU binary on Windows links python3x.dll itself.
    Ok(())
}
