//! `marths batch SWEEP`: the sweep's plan with the command line's overrides, then the plan
//! printed (`--plan`), the summary of existing runs (`--summarize`) or the runs executed, and
//! the line that says where the summary is; an error when runs failed.

use std::path::PathBuf;

use crate::stdout::say;

/// What the command line asks of a batch.
pub struct Request {
    /// The sweep file.
    pub sweep: PathBuf,
    /// Parallel runs (overrides `workers` of the file).
    pub workers: Option<usize>,
    /// Result root (overrides `out` of the file).
    pub out: Option<PathBuf>,
    /// Print the planned runs as JSON instead of running them.
    pub plan_only: bool,
    /// Only write summary.csv from existing run directories.
    pub summarize: bool,
}

/// Carry out `r` (module doc).
pub fn run(r: &Request) -> Result<(), String> {
    let mut p = super::plan(&r.sweep)?;
    if let Some(w) = r.workers {
        p.workers = w.max(1);
    }
    if let Some(o) = &r.out {
        p.out = o.clone();
    }
    if r.plan_only {
        say(&(serde_json::to_string_pretty(&p).map_err(|e| e.to_string())? + "\n"));
        return Ok(());
    }
    let begin = std::time::Instant::now();
    let done = if r.summarize {
        super::Executed {
            summary: super::summarize(&p)?,
            failed: Vec::new(),
        }
    } else {
        super::execute(&p, true)?
    };
    say(&format!(
        "{} runs on {} workers in {:.2} s; summary in {} and summary.html beside it\n",
        p.runs.len(),
        p.workers,
        begin.elapsed().as_secs_f64(),
        done.summary.display()
    ));
    done.failures(p.runs.len()).map_or(Ok(()), Err)
}
