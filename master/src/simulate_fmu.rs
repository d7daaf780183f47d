//! `marths simulate FMU`: one FMU (or a system) through marths_host::simulate, its rows
//! written as CSV (default `<modelIdentifier>_out.csv`) and, when asked, plotted; the
//! library's errors in the command line's words (crate::host_errors).

use std::path::{Path, PathBuf};

use marths_host::SimulateOptions;

use crate::host_errors;

/// Run `fmu` with `options`, write the CSV to `out` (or the default) and the plots into
/// `plots`; a mid-run error after the rows so far are written.
pub fn run(
    fmu: &Path,
    options: &SimulateOptions,
    out: Option<&Path>,
    plots: Option<&Path>,
) -> Result<(), String> {
    let outcome = marths_host::simulate(fmu, options).map_err(host_errors::cli)?;
    let path = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from(format!("{}_out.csv", outcome.system)));
    outcome.recording.write_csv(&path)?;
    if let Some(d) = plots {
        let figures = crate::plots::write_columns(&outcome.recording, d)?;
        eprintln!("{} plots written to {}", figures.len(), d.display());
    }
    match outcome.error {
        Some(e) => Err(format!(
            "{}\nresults so far in {}",
            host_errors::cli(e),
            path.display()
        )),
        None => {
            eprintln!(
                "{} steps, {} rows written to {}",
                outcome.steps,
                outcome.recording.rows(),
                path.display()
            );
            Ok(())
        }
    }
}
