//! `marths check FMU`: the FMI 2.0 misuse sweep of marths_host::fmu::misuse with its report,
//! one line per case as it runs (an FMU that crashes the process leaves the case it crashed in
//! on the screen), then the failures, the states not reached and the count.

use std::path::Path;
use std::sync::Arc;

use marths_host::fmu::misuse::{self, Progress};
use marths_host::fmu::Fmu;

use crate::stdout::say;

/// The `--fault VARIABLE=VALUE` setting, parsed.
fn fault(text: Option<&str>) -> Result<Option<(&str, f64)>, String> {
    let Some(s) = text else {
        return Ok(None);
    };
    let (name, v) = s
        .split_once('=')
        .ok_or_else(|| format!("--fault {s:?}: expected VARIABLE=VALUE"))?;
    let v: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("--fault {s:?}: the value must be a number"))?;
    Ok(Some((name.trim(), v)))
}

/// Sweep the FMU at `path` and print the report; an error when a case was not handled as
/// FMI 2.0 says.
pub fn check(path: &Path, fault_setting: Option<&str>) -> Result<(), String> {
    let fault = fault(fault_setting)?;
    let fmu = Arc::new(Fmu::load(path)?);
    if fmu.is_fmi3() {
        return Err(format!(
            "{} is an FMI {} FMU; marths check sweeps the FMI 2.0 co-simulation state machine only: check the FMU's FMI 2.0 build instead (scripts/build-fmus packages it in target/fmu/; tests/python/test_fmi3_misuse.py sweeps the FMI 3.0 state machine)",
            path.display(),
            fmu.info.fmi_version
        ));
    }
    let mut out = std::io::stdout();
    let report = misuse::check(fmu, fault, &mut |p| {
        use std::io::Write;
        let _ = match p {
            Progress::Starting(what) => write!(out, "{what}: "),
            Progress::Done(c) => match &c.failure {
                None => writeln!(out, "ok"),
                Some(why) => writeln!(out, "FAILED: {why}"),
            },
            Progress::Skipped => writeln!(out, "not applicable (no variable of that type)"),
        }
        .and_then(|_| out.flush());
    })?;
    let failed: Vec<_> = report.failures().collect();
    let mut text = String::new();
    for c in &failed {
        text += &format!(
            "FAILED {}: {}\n",
            c.what,
            c.failure.as_deref().unwrap_or_default()
        );
    }
    for s in &report.not_reached {
        text += &format!("not reached: {s}\n");
    }
    if fault.is_none() && report.not_reached.iter().any(|s| s.starts_with("error")) {
        text += "(the error state: give the fault as --fault VARIABLE=VALUE)\n";
    }
    text += &format!(
        "{}: {} cases, {} handled as FMI 2.0 says, {} not\n",
        path.display(),
        report.cases.len(),
        report.cases.len() - failed.len(),
        failed.len()
    );
    say(&text);
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} misuse cases not handled as FMI 2.0 says (listed above)",
            failed.len()
        ))
    }
}
