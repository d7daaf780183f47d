//! `fmu-package --lib target/release/libNAME.so [--out target/fmu/NAME.fmu]
//! [--out3 target/fmu3/NAME.fmu] [--resources FILE] [--binary FOLDER=LIBRARY]...`
//!
//! Builds the FMI 2.0 (`--out`) and/or the FMI 3.0 (`--out3`) co-simulation archive of a marths
//! cdylib, from the same binaries and resources (one binary serves both versions):
//! - `modelDescription.xml`: read from the library itself (`marthsModelDescription()` and
//!   `marthsModelDescription3()`, generated from the FMU's variable table); the FMI 2.0 one is
//!   checked with `model_description::validate` first, the FMI 3.0 one is read back;
//! - `binaries/<this machine's folder>/<modelIdentifier>.<ext>`: the library (FMI 3.0 names
//!   the folder by its `<arch>-<os>` tuple: `x86_64-linux` for `linux64`, `x86_64-windows` for
//!   `win64`);
//! - `binaries/<FOLDER>/<modelIdentifier>.<ext>`: each `--binary`, the same crate built for
//!   another platform (`win64`, `aarch64-linux`, ...); its header must name the machine the
//!   folder stands for. It cannot be loaded here, so it must come from the same source as
//!   `--lib`: the GUID its `fmi2Instantiate` checks is derived from its own variable table, so
//!   a stale binary refuses to instantiate instead of running with another description;
//! - `resources/<logical path>`: each benchmark file named in the `--resources` list (one
//!   logical path per line, `#` comments), copied from the benchmark data directory
//!   (`MARTHS_BENCHMARK_DIR`; README "Benchmark data"), so the FMU is self-contained.

use std::ffi::{c_char, CStr};
use std::io::Write;
use std::path::{Path, PathBuf};

use marths_core::data::BenchmarkDir;
use model_description::platform::{self, Platform};
use model_description::ModelDescription;

struct Args {
    lib: PathBuf,
    out: Option<PathBuf>,
    out3: Option<PathBuf>,
    resources: Option<PathBuf>,
    /// (platform folder, library) for the other platforms
    binaries: Vec<(Platform, PathBuf)>,
}

fn parse_args() -> Result<Args, String> {
    let mut it = std::env::args().skip(1);
    let (mut lib, mut out, mut out3, mut resources, mut binaries) =
        (None, None, None, None, Vec::new());
    while let Some(a) = it.next() {
        let mut val = || it.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--lib" => lib = Some(PathBuf::from(val()?)),
            "--out" => out = Some(PathBuf::from(val()?)),
            "--out3" => out3 = Some(PathBuf::from(val()?)),
            "--resources" => resources = Some(PathBuf::from(val()?)),
            "--binary" => binaries.push(parse_binary(&val()?)?),
            _ => return Err(format!("unknown argument {a:?}")),
        }
    }
    if out.is_none() && out3.is_none() {
        return Err("give --out NAME.fmu (FMI 2.0), --out3 NAME.fmu (FMI 3.0) or both".into());
    }
    Ok(Args {
        lib: lib.ok_or("--lib LIBRARY.so is required")?,
        out,
        out3,
        resources,
        binaries,
    })
}

/// `FOLDER=LIBRARY`, the folder one of [`platform::KNOWN`].
fn parse_binary(arg: &str) -> Result<(Platform, PathBuf), String> {
    let (folder, lib) = arg
        .split_once('=')
        .ok_or(format!("--binary {arg:?}: give FOLDER=LIBRARY, e.g. win64=target/x86_64-pc-windows-gnu/release/plant.dll"))?;
    let p = platform::by_folder(folder).ok_or_else(|| {
        let known: Vec<_> = platform::KNOWN.iter().map(|p| p.folder).collect();
        format!(
            "--binary {arg:?}: unknown platform folder {folder:?}; known: {}",
            known.join(", ")
        )
    })?;
    Ok((p, PathBuf::from(lib)))
}

/// The library's bytes after checking that its header is built for `p`.
fn platform_binary(p: &Platform, lib: &Path) -> Result<Vec<u8>, String> {
    let bytes = std::fs::read(lib).map_err(|e| format!("{}: {e}", lib.display()))?;
    match platform::binary_kind(&bytes) {
        Some(k) if k == p.kind => Ok(bytes),
        Some(k) => Err(format!("{} is built for {k}, but binaries/{} holds {}; pass the library built for that platform", lib.display(), p.folder, p.kind)),
        None => Err(format!("{} is not a shared library (no ELF, PE or Mach-O header)", lib.display())),
    }
}

/// The modelDescription.xml a marths library generates: `symbol` is
/// `marthsModelDescription` (FMI 2.0) or `marthsModelDescription3` (FMI 3.0).
fn read_description(lib: &Path, symbol: &str) -> Result<String, String> {
    // SAFETY: loading our own cdylib; its initialisers are Rust statics without side effects.
    let l = unsafe { libloading::Library::new(lib) }
        .map_err(|e| format!("cannot load {}: {e}", lib.display()))?;
    // SAFETY: the symbol's signature is fixed by marths_fmi::export_fmu!.
    let f: libloading::Symbol<unsafe extern "C" fn() -> *const c_char> =
        unsafe { l.get(symbol.as_bytes()) }
            .map_err(|e| format!("{} is not a marths FMU library: {e}", lib.display()))?;
    // SAFETY: the function returns NULL or a static NUL-terminated string.
    let p = unsafe { f() };
    if p.is_null() {
        return Err(format!(
            "{}: the FMU's variable table is inconsistent (see stderr)",
            lib.display()
        ));
    }
    // SAFETY: non-NULL static C string owned by the library, copied before unloading.
    Ok(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

/// The FMI 2.0 description, checked.
fn description2(lib: &Path) -> Result<(String, String, String), String> {
    let xml = read_description(lib, "marthsModelDescription")?;
    let md = ModelDescription::from_xml(&xml).map_err(|e| e.to_string())?;
    let problems = model_description::validate::validate(&md);
    if !problems.is_empty() {
        return Err(format!(
            "modelDescription.xml has problems:\n  {}",
            problems.join("\n  ")
        ));
    }
    let id = md
        .co_simulation
        .as_ref()
        .ok_or("no CoSimulation element")?
        .model_identifier
        .clone();
    Ok((xml, id, format!("GUID {}", md.guid)))
}

/// The FMI 3.0 description, read back.
fn description3(lib: &Path) -> Result<(String, String, String), String> {
    let xml = read_description(lib, "marthsModelDescription3")?;
    let md =
        model_description::fmi3::ModelDescription::from_xml(&xml).map_err(|e| e.to_string())?;
    let id = md
        .co_simulation
        .as_ref()
        .ok_or("no CoSimulation element in the FMI 3.0 description")?
        .model_identifier
        .clone();
    Ok((
        xml,
        id,
        format!("instantiationToken {}", md.instantiation_token),
    ))
}

/// Write the archive `out` (atomically: a partial file renamed at the end).
fn write_archive(out: &Path, files: &[(String, &[u8])]) -> Result<(), String> {
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let tmp = out.with_extension("fmu.partial");
    let f = std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    let mut z = zip::ZipWriter::new(f);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, bytes) in files {
        z.start_file(name.as_str(), opts)
            .map_err(|e| e.to_string())?;
        z.write_all(bytes).map_err(|e| e.to_string())?;
    }
    z.finish().map_err(|e| e.to_string())?;
    std::fs::rename(&tmp, out).map_err(|e| format!("{}: {e}", out.display()))
}

fn run() -> Result<(), String> {
    let a = parse_args()?;
    let own = platform::host()
        .first()
        .ok_or("this machine has no FMI platform folder")?;
    let mut binaries: Vec<(Platform, Vec<u8>)> = Vec::new();
    for (p, lib) in std::iter::once((own, &a.lib)).chain(a.binaries.iter().map(|(p, l)| (p, l))) {
        if binaries.iter().any(|(q, _)| q.folder == p.folder) {
            return Err(format!(
                "binaries/{} is given twice; pass each platform once",
                p.folder
            ));
        }
        binaries.push((*p, platform_binary(p, lib)?));
    }
    let mut resources: Vec<(String, Vec<u8>)> = Vec::new();
    if let Some(list) = &a.resources {
        let text = std::fs::read_to_string(list).map_err(|e| format!("{}: {e}", list.display()))?;
        let data = BenchmarkDir::locate(None)?;
        for line in text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
        {
            let src = data.file(line)?;
            let bytes = std::fs::read(&src).map_err(|e| format!("{}: {e}", src.display()))?;
            resources.push((format!("resources/{line}"), bytes));
        }
    }
    type Describe = fn(&Path) -> Result<(String, String, String), String>;
    let versions: [(&Option<PathBuf>, Describe, bool); 2] =
        [(&a.out, description2, false), (&a.out3, description3, true)];
    for (out, describe, fmi3) in versions {
        let Some(out) = out else { continue };
        let (xml, id, identity) = describe(&a.lib)?;
        let mut files: Vec<(String, &[u8])> = vec![("modelDescription.xml".into(), xml.as_bytes())];
        for (p, bytes) in &binaries {
            let folder = if fmi3 {
                platform::fmi3_platform(p)
                    .ok_or_else(|| format!("{} has no FMI 3.0 platform tuple", p.folder))?
                    .folder
            } else {
                p.folder
            };
            files.push((format!("binaries/{folder}/{id}.{}", p.ext), bytes));
        }
        files.extend(resources.iter().map(|(n, b)| (n.clone(), b.as_slice())));
        write_archive(out, &files)?;
        println!(
            "packaged {} ({} files, {identity})",
            out.display(),
            files.len()
        );
    }
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("fmu-package: {e}");
        std::process::exit(1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_arguments_name_the_folder_and_the_form() {
        let e = parse_binary("linux32=lib.so").unwrap_err();
        assert!(
            e.contains("unknown platform folder \"linux32\"") && e.contains("win64, darwin64"),
            "{e}"
        );
        let e = parse_binary("lib.so").unwrap_err();
        assert!(e.contains("give FOLDER=LIBRARY"), "{e}");
        let (p, lib) = parse_binary("aarch64-linux=x/libplant.so").unwrap();
        assert_eq!(
            (p, lib),
            (platform::AARCH64_LINUX, PathBuf::from("x/libplant.so"))
        );
    }

    #[test]
    fn a_binary_built_for_another_machine_is_refused() {
        // this test executable is an ELF (or PE, Mach-O) of the host machine, never a
        // Windows-on-ARM DLL
        let me = std::env::current_exe().unwrap();
        let arm_win = Platform {
            folder: "win64",
            ext: "dll",
            kind: platform::BinaryKind {
                format: platform::Format::Pe,
                machine: platform::Machine::Aarch64,
            },
        };
        let e = platform_binary(&arm_win, &me).unwrap_err();
        assert!(
            e.contains("is built for") && e.contains("but binaries/win64 holds PE aarch64"),
            "{e}"
        );
        let own = platform::host()[0];
        assert!(platform_binary(&own, &me).is_ok());
        let text =
            std::env::temp_dir().join(format!("fmu-package-test-{}.txt", std::process::id()));
        std::fs::write(&text, "not a library").unwrap();
        let e = platform_binary(&own, &text).unwrap_err();
        std::fs::remove_file(&text).unwrap();
        assert!(e.contains("is not a shared library"), "{e}");
    }
}
