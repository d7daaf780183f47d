//! `marths leaderboard BOARD.toml`: rank controllers on the benchmark. Every entry (a
//! built-in controller with its settings, or a user's controller FMU, docs/CONTROLLER_INTERFACE.md)
//! runs on every record, each pair one `marths run` in a child process; the indices of all
//! their trials are aggregated per entry and ranked.
//!
//! Board file (TOML; paths relative to the board file; board.rs):
//! ```toml
//! out = "leaderboard_out"     # result root (default: <file stem>_out beside the file)
//! workers = 2                 # parallel child runs (default: the number of cores)
//! records = ["elcentro", "kobe", "morgan"]   # benchmark names or record files (.csv, ...)
//! scale = 0.8                 # optional --scale
//! trials = 4                  # optional --trials (trial 0 nominal + uncertain ones)
//! duration = 20.0             # optional --duration [s]
//! timeout = 900               # wall seconds per run, then it is killed (default 3600)
//! step_timeout = 10           # optional --step-timeout SECONDS
//! [[entry]]
//! name = "seed-pi"            # letters, digits, - _ . (its result folder)
//! set = ["controller.mode=seed-pi"]          # each a --set
//! [[entry]]
//! name = "my-pi"
//! controller = "my_pi.fmu"    # --controller (made absolute; must exist)
//! map = ["controller.u1=u[1]"]               # each a --map (a map file is made absolute)
//! set = ["controller.kp1=2.0"]
//! ```
//! Unknown keys, duplicate entry names or records, no records or entries, trials 0, a
//! missing controller or record file are refused, naming the key and the remedy.
//!
//! Each (entry, record) is `marths run --quiet --no-plots --record R [--trials N] --out
//! OUT/ENTRY/RECORD [--scale S] [--duration S] [--controller FMU] [--map M ..] [--set S ..]
//! [--step-timeout S]` of the running executable, `workers` at a time (runner.rs). A run that
//! exits non-zero (reason: the first `error:` line of its stderr), dies of a signal (its name,
//! SIGSEGV), outlives `timeout` (killed), or leaves no readable indices.json is a failed run;
//! its error.txt is kept with the reason and its stderr in OUT/ENTRY/RECORD/stderr.txt. The
//! others go on.
//!
//! Aggregation and ranks (ranking.rs): per entry over all trials of all its records, the mean
//! and worst of each index entry J1_act1 .. J10_theta3, the rank per index entry and the
//! overall rank by the mean J2 over both actuators; an entry with a failed run ranks after the
//! complete ones, marked `*`. Written: OUT/leaderboard.csv (one row per entry in rank order:
//! rank, name, source, runs_ok, runs_failed, J2_mean, then `<index>_mean`, `_worst`, `_rank`
//! per index entry), OUT/leaderboard.json (the same, the board, per-record results and the
//! failures with their reasons; files.rs), OUT/leaderboard.html (one self-contained page: the
//! ranking, every index, the failed runs, J2 per record per entry from
//! OUT/leaderboard_plots/j2_per_record.png; page.rs, plot.rs). The terminal gets the ranking
//! and "N of M runs failed" with the first reasons (terminal.rs). A board with failed runs is
//! still a leaderboard: [`run`] fails only when the board is invalid or every run failed.

mod board;
mod files;
mod page;
mod plot;
mod ranking;
mod runner;
mod terminal;

use std::path::{Path, PathBuf};
use std::time::Duration;

pub use board::{Board, Entry, Record};
pub use ranking::{Column, Rank, Standing, Stat};
pub use runner::{Failure, Finished};

use crate::indices::Indices;

/// What the command line may change of a board.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Replaces the board's `workers`.
    pub workers: Option<usize>,
    /// Replaces the board's `out` (relative to the working folder).
    pub out: Option<PathBuf>,
    /// The `marths` that runs the entries (default: this executable).
    pub program: Option<PathBuf>,
    /// No progress bar.
    pub quiet: bool,
}

/// A finished leaderboard.
pub struct Leaderboard {
    pub board: Board,
    pub columns: Vec<Column>,
    /// `runs[entry][record]`.
    pub runs: Vec<Vec<Finished>>,
    /// Best first.
    pub standings: Vec<Standing>,
}

impl Leaderboard {
    /// Every failed run: entry, record, why; entries in board order, then records.
    pub fn failures(&self) -> Vec<(usize, usize, &Failure)> {
        let mut f = Vec::new();
        for (e, runs) in self.runs.iter().enumerate() {
            for (r, run) in runs.iter().enumerate() {
                if let Err(why) = &run.outcome {
                    f.push((e, r, why));
                }
            }
        }
        f
    }

    /// How many runs there were.
    pub fn run_count(&self) -> usize {
        self.runs.iter().map(Vec::len).sum()
    }

    /// The stats of entry `e` on record `r` alone (None for a failed run).
    pub fn record_stats(&self, e: usize, r: usize) -> Option<Vec<Stat>> {
        let trials: Vec<&Indices> = self.runs[e][r].outcome.as_ref().ok()?.iter().collect();
        Some(ranking::stats(&self.columns, &trials))
    }

    /// Rank the entries of `board` from their runs (`runs[entry][record]`).
    pub fn of(board: Board, runs: Vec<Vec<Finished>>) -> Leaderboard {
        let columns = ranking::columns();
        let per_entry: Vec<ranking::Runs> = runs
            .iter()
            .map(|rs| ranking::Runs {
                trials: rs
                    .iter()
                    .filter_map(|r| r.outcome.as_ref().ok())
                    .flatten()
                    .collect(),
                ok: rs.iter().filter(|r| r.outcome.is_ok()).count(),
                failed: rs.iter().filter(|r| r.outcome.is_err()).count(),
            })
            .collect();
        let standings = ranking::standings(&columns, &per_entry);
        Leaderboard {
            board,
            columns,
            runs,
            standings,
        }
    }
}

/// Run the board file `path`: every run, then the files; returns the terminal's text. An
/// error when the board is invalid or every run failed (the files are written then too).
pub fn run(path: &Path, options: &Options) -> Result<String, String> {
    let mut board = Board::load(path)?;
    if let Some(w) = options.workers {
        board.workers = w.max(1);
    }
    if let Some(o) = &options.out {
        board.out = std::path::absolute(o).unwrap_or_else(|_| o.clone());
    }
    let program = match &options.program {
        Some(p) => p.clone(),
        None => std::env::current_exe()
            .map_err(|e| format!("cannot tell which marths is running, to run the entries: {e}"))?,
    };
    std::fs::create_dir_all(&board.out)
        .map_err(|e| format!("cannot create {}: {e}", board.out.display()))?;
    let (entries, records) = (board.entries.len(), board.records.len());
    let jobs: Vec<runner::Job> = (0..entries)
        .flat_map(|e| (0..records).map(move |r| (e, r)))
        .map(|(e, r)| runner::Job {
            dir: board.run_dir(e, r),
            args: board.run_args(e, r),
        })
        .collect();
    let begin = std::time::Instant::now();
    let mut done = runner::run_all(
        &program,
        &jobs,
        board.workers,
        Duration::from_secs_f64(board.timeout),
        !options.quiet,
    )?
    .into_iter();
    let runs: Vec<Vec<Finished>> = (0..entries)
        .map(|_| done.by_ref().take(records).collect())
        .collect();
    let wall_s = begin.elapsed().as_secs_f64();
    let lb = Leaderboard::of(board, runs);
    files::write(&lb, wall_s)?;
    let page = page::write(&lb)?;
    if lb.failures().len() == lb.run_count() {
        return Err(format!(
            "every one of the {} runs failed, so no entry is ranked:\n{}the leaderboard with the reasons: {}",
            lb.run_count(),
            terminal::failures(&lb, usize::MAX),
            page.display()
        ));
    }
    Ok(terminal::text(&lb, wall_s, &page))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A trial with J1 = [d1, d2], J2 = [e1, e2] and every other index 1.
    pub(crate) fn trial(j1: [f64; 2], j2: [f64; 2]) -> Indices {
        let one = |n: usize| vec![1.0; n];
        Indices {
            J1: j1.to_vec(),
            J2: j2.to_vec(),
            J3: one(2),
            J4: one(2),
            J5: one(2),
            J6: one(2),
            J7: one(2),
            J8: one(4),
            J9: one(2),
            J10: one(4),
        }
    }

    /// Two entries on two records: "good" (built-in; J2 [2, 3] on both, J4 not defined)
    /// and "bad" (an FMU; J2 [1, 1] on elcentro, killed on kobe), written to nowhere.
    pub(crate) fn small() -> Leaderboard {
        let entry = |name: &str, controller: Option<&str>| Entry {
            name: name.into(),
            controller: controller.map(PathBuf::from),
            map: vec![],
            set: vec![],
        };
        let record = |name: &str| Record {
            name: name.into(),
            arg: name.into(),
        };
        let board = Board {
            file: "b.toml".into(),
            out: "/nonexistent/b_out".into(),
            workers: 1,
            records: vec![record("elcentro"), record("kobe")],
            scale: None,
            trials: Some(1),
            duration: Some(12.0),
            timeout: 60.0,
            step_timeout: None,
            entries: vec![entry("bad", Some("/x/a,b.fmu")), entry("good", None)],
        };
        let mut g = trial([1.0, 1.0], [2.0, 3.0]);
        g.J4 = vec![f64::NAN; 2];
        let ok = |t: Indices| Finished {
            wall_s: 1.0,
            outcome: Ok(vec![t]),
        };
        let killed = Finished {
            wall_s: 0.5,
            outcome: Err(Failure {
                reason: "killed by SIGSEGV".into(),
                error_txt: None,
            }),
        };
        let bad = vec![ok(trial([1.0, 1.0], [1.0, 1.0])), killed];
        Leaderboard::of(board, vec![bad, vec![ok(g.clone()), ok(g)]])
    }
}
