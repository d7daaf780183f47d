//! `fmu-package --lib target/release/libNAME.so --out target/fmu/NAME.fmu [--resources FILE]`
//!
//! Builds an FMI 2.0 co-simulation archive from a marths cdylib:
//! - `modelDescription.xml`: read from the library itself (`marthsModelDescription()`, generated
//!   from the FMU's variable table), checked with `model_description::validate` first;
//! - `binaries/linux64/<modelIdentifier>.so`: the library;
//! - `resources/<logical path>`: each benchmark file named in the `--resources` list (one
//!   logical path per line, `#` comments), copied from the benchmark data directory
//!   (`MARTHS_BENCHMARK_DIR` or ../shared/benchmark), so the FMU is self-contained.

use std::ffi::{c_char, CStr};
use std::io::Write;
use std::path::{Path, PathBuf};

use marths_core::data::BenchmarkDir;
use model_description::ModelDescription;

struct Args {
    lib: PathBuf,
    out: PathBuf,
    resources: Option<PathBuf>,
}

fn parse_args() -> Result<Args, String> {
    let mut it = std::env::args().skip(1);
    let (mut lib, mut out, mut resources) = (None, None, None);
    while let Some(a) = it.next() {
        let mut val = || it.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--lib" => lib = Some(PathBuf::from(val()?)),
            "--out" => out = Some(PathBuf::from(val()?)),
            "--resources" => resources = Some(PathBuf::from(val()?)),
            _ => return Err(format!("unknown argument {a:?}")),
        }
    }
    Ok(Args {
        lib: lib.ok_or("--lib LIBRARY.so is required")?,
        out: out.ok_or("--out NAME.fmu is required")?,
        resources,
    })
}

/// The modelDescription.xml a marths library generates.
fn read_description(lib: &Path) -> Result<String, String> {
    // SAFETY: loading our own cdylib; its initialisers are Rust statics without side effects.
    let l = unsafe { libloading::Library::new(lib) }
        .map_err(|e| format!("cannot load {}: {e}", lib.display()))?;
    // SAFETY: the symbol's signature is fixed by marths_fmi2::export_fmu!.
    let f: libloading::Symbol<unsafe extern "C" fn() -> *const c_char> =
        unsafe { l.get(b"marthsModelDescription\0") }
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

fn run() -> Result<(), String> {
    let a = parse_args()?;
    let xml = read_description(&a.lib)?;
    let md = ModelDescription::from_xml(&xml).map_err(|e| e.to_string())?;
    let problems = model_description::validate::validate(&md);
    if !problems.is_empty() {
        return Err(format!(
            "modelDescription.xml has problems:\n  {}",
            problems.join("\n  ")
        ));
    }
    let id = &md
        .co_simulation
        .as_ref()
        .ok_or("no CoSimulation element")?
        .model_identifier;
    let mut files: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), xml.into_bytes()),
        (
            format!("binaries/linux64/{id}.so"),
            std::fs::read(&a.lib).map_err(|e| format!("{}: {e}", a.lib.display()))?,
        ),
    ];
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
            files.push((format!("resources/{line}"), bytes));
        }
    }
    if let Some(dir) = a.out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let tmp = a.out.with_extension("fmu.partial");
    let f = std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    let mut z = zip::ZipWriter::new(f);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, bytes) in &files {
        z.start_file(name.as_str(), opts)
            .map_err(|e| e.to_string())?;
        z.write_all(bytes).map_err(|e| e.to_string())?;
    }
    z.finish().map_err(|e| e.to_string())?;
    std::fs::rename(&tmp, &a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    println!(
        "packaged {} ({} files, GUID {})",
        a.out.display(),
        files.len(),
        md.guid
    );
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("fmu-package: {e}");
        std::process::exit(1);
    }
}
