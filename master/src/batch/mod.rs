//! `marths batch SWEEP.toml`: many `marths run`s in parallel on this machine, one result
//! directory each, and a summary CSV with one row per run.
//!
//! Sweep file (TOML; every key is a `marths run` option or an `INSTANCE.VARIABLE`):
//! ```toml
//! out = "sweep_out"        # result root (default: <file stem>_out)
//! workers = 2              # parallel runs (default: the number of cores)
//! [base]                   # applied to every run
//! duration = 10.0
//! trials = 1
//! "controller.mode" = "improved"
//! [grid]                   # cartesian product of the lists, last key varying fastest
//! record = ["elcentro", "kobe"]
//! "controller.kp1" = [1.5, 1.95]
//! [[runs]]                 # and/or an explicit list, each over [base]
//! record = "morgan"
//! scale = 0.4
//! ```
//! Run options: system, controller (an FMU for the controller slot), step_timeout, plant,
//! feedback, record, scale, trials, seed, duration, and the
//! booleans jacobi, no_plots, save_trials; they deserialize into crate::run_options::RunOptions
//! (a key of a run replaces the same key of [base]). An `INSTANCE.VARIABLE` key is a `--set`.
//! Runs are named run_000, run_001, ... in grid order, then list order; each writes
//! OUT/run_NNN/ like `marths run --out`. summary.csv: run, the swept keys, status
//! (ok | failed), the mean indices J1_act1 .. J10_theta3 (crate::index_columns, entry order as in indices.json), wall_s,
//! realtime_factor, error (summary.rs); summary.html (crate::summary_page) shows the same
//! table and plots. `--plan` prints the runs as JSON, each with the arguments of the same
//! `marths run` (scripts/dask_sweep.py runs them), and `--summarize` writes both summaries
//! from existing run directories.

pub mod command;
mod summary;

use std::path::{Path, PathBuf};

use serde::Serialize;

pub use summary::summarize;

use crate::benchmark;
use crate::run_options::RunOptions;

/// One planned run.
#[derive(Clone, Debug, Serialize)]
pub struct PlannedRun {
    pub name: String,
    /// Arguments of the same `marths run` (without `--out`), for tools that start it.
    pub args: Vec<String>,
    /// The swept values of this run (key, value as text).
    pub params: Vec<(String, String)>,
    /// The options of the run (without `out`).
    #[serde(skip)]
    pub options: RunOptions,
}

/// A parsed sweep.
#[derive(Clone, Debug, Serialize)]
pub struct Plan {
    pub out: PathBuf,
    pub workers: usize,
    /// Swept keys in summary-column order.
    pub keys: Vec<String>,
    pub runs: Vec<PlannedRun>,
}

const FLAGS: [&str; 3] = ["jacobi", "no_plots", "save_trials"];

const OPTIONS: [&str; 13] = [
    "system",
    "controller",
    "step_timeout",
    "plant",
    "feedback",
    "record",
    "scale",
    "trials",
    "seed",
    "duration",
    "jacobi",
    "no_plots",
    "save_trials",
];

/// A sweep value as text (the value of `params` and of `--set`).
fn text(v: &toml::Value) -> Result<String, String> {
    Ok(match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(f) => f.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        other => return Err(format!("value {other} is not a string, number or boolean")),
    })
}

/// The `marths run` arguments of a run's keys.
fn args_of(pairs: &[(String, String)]) -> Result<Vec<String>, String> {
    let mut args = Vec::new();
    for (k, v) in pairs {
        if FLAGS.contains(&k.as_str()) {
            match v.as_str() {
                "true" => args.push(format!("--{}", k.replace('_', "-"))),
                "false" => {}
                _ => return Err(format!("sweep key {k:?} must be true or false, not {v:?}")),
            }
        } else if OPTIONS.contains(&k.as_str()) {
            args.push(format!("--{}", k.replace('_', "-")));
            args.push(v.clone());
        } else if k.contains('.') {
            args.push("--set".to_string());
            args.push(format!("{k}={v}"));
        } else {
            return Err(format!(
                "sweep key {k:?} is neither a run option ({}) nor INSTANCE.VARIABLE",
                OPTIONS.join(", ")
            ));
        }
    }
    Ok(args)
}

/// The options of a run's keys: the run options deserialized from their TOML values, the
/// `INSTANCE.VARIABLE` keys as `sets` (keys checked by [`args_of`] first).
fn options_of(keys: &toml::Table) -> Result<RunOptions, String> {
    let (sets, options): (toml::Table, toml::Table) =
        keys.clone().into_iter().partition(|(k, _)| k.contains('.'));
    let decode = |t: toml::Table| -> Result<RunOptions, String> {
        toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| e.message().trim().to_string())
    };
    let mut o = decode(options.clone()).map_err(|e| {
        // name the key: the first one that does not decode alone
        options
            .iter()
            .find_map(|(k, v)| {
                let alone = toml::Table::from_iter([(k.clone(), v.clone())]);
                decode(alone).err().map(|e| format!("sweep key {k:?}: {e}"))
            })
            .unwrap_or(e)
    })?;
    o.sets = sets
        .iter()
        .map(|(k, v)| Ok(format!("{k}={}", text(v)?)))
        .collect::<Result<_, String>>()?;
    Ok(o)
}

/// The keys of a table (base, a grid point, a run) as text, checked.
fn table_pairs(t: &toml::Table, what: &str) -> Result<Vec<(String, String)>, String> {
    t.iter()
        .map(|(k, v)| {
            Ok((
                k.clone(),
                text(v).map_err(|e| format!("{what} key {k:?}: {e}"))?,
            ))
        })
        .collect()
}

/// Parse a sweep file.
pub fn plan(path: &Path) -> Result<Plan, String> {
    let what = path.display();
    let src =
        std::fs::read_to_string(path).map_err(|e| format!("cannot read sweep file {what}: {e}"))?;
    let doc: toml::Table = src
        .parse()
        .map_err(|e| format!("sweep file {what} is not valid TOML: {e}"))?;
    for k in doc.keys() {
        if !["out", "workers", "base", "grid", "runs"].contains(&k.as_str()) {
            return Err(format!(
                "sweep file {what}: unknown top-level key {k:?} (out, workers, base, grid, runs)"
            ));
        }
    }
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sweep".into());
    let out = match doc.get("out") {
        Some(toml::Value::String(s)) => PathBuf::from(s),
        Some(_) => return Err(format!("sweep file {what}: out must be a string")),
        None => PathBuf::from(format!("{stem}_out")),
    };
    let workers = match doc.get("workers") {
        Some(toml::Value::Integer(n)) if *n > 0 => *n as usize,
        Some(_) => {
            return Err(format!(
                "sweep file {what}: workers must be a positive integer"
            ))
        }
        None => std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
    };
    let empty = toml::Table::new();
    let sub = |k: &str| -> Result<&toml::Table, String> {
        match doc.get(k) {
            None => Ok(&empty),
            Some(toml::Value::Table(t)) => Ok(t),
            Some(_) => Err(format!("sweep file {what}: [{k}] must be a table")),
        }
    };
    let base = sub("base")?;
    table_pairs(base, "[base]")?;
    let (mut keys, mut combos) =
        grid(sub("grid")?).map_err(|e| format!("sweep file {what}: {e}"))?;
    match doc.get("runs") {
        None => {}
        Some(toml::Value::Array(list)) => {
            for (i, r) in list.iter().enumerate() {
                let toml::Value::Table(t) = r else {
                    return Err(format!(
                        "sweep file {what}: runs[{i}] must be a table ([[runs]])"
                    ));
                };
                table_pairs(t, &format!("runs[{i}]"))?;
                for k in t.keys() {
                    if !keys.contains(k) {
                        keys.push(k.clone());
                    }
                }
                combos.push(t.clone());
            }
        }
        Some(_) => {
            return Err(format!(
                "sweep file {what}: runs must be a list of tables ([[runs]])"
            ))
        }
    }
    if combos.is_empty() {
        combos.push(toml::Table::new());
    }
    let mut runs = Vec::new();
    for (i, c) in combos.into_iter().enumerate() {
        let mut all = base.clone();
        all.extend(c.iter().map(|(k, v)| (k.clone(), v.clone())));
        let name = format!("run_{i:03}");
        let args =
            args_of(&table_pairs(&all, &name)?).map_err(|e| format!("sweep file {what}: {e}"))?;
        // check the options now, not in the middle of the batch
        let options = options_of(&all).map_err(|e| format!("sweep file {what}: {name}: {e}"))?;
        runs.push(PlannedRun {
            name,
            args,
            params: table_pairs(&c, "")?,
            options,
        });
    }
    Ok(Plan {
        out,
        workers,
        keys,
        runs,
    })
}

/// The points of `[grid]`: its keys and the cartesian product of their lists (a single value
/// is a list of one), the last key varying fastest.
fn grid(grid: &toml::Table) -> Result<(Vec<String>, Vec<toml::Table>), String> {
    let mut keys: Vec<String> = Vec::new();
    let mut combos: Vec<toml::Table> = Vec::new();
    if grid.is_empty() {
        return Ok((keys, combos));
    }
    combos.push(toml::Table::new());
    for (k, v) in grid {
        let values = match v {
            toml::Value::Array(a) => a.clone(),
            other => vec![other.clone()],
        };
        for x in &values {
            text(x).map_err(|e| format!("[grid] {k:?}: {e}"))?;
        }
        if values.is_empty() {
            return Err(format!("[grid] {k:?} is an empty list"));
        }
        keys.push(k.clone());
        combos = combos
            .into_iter()
            .flat_map(|c| {
                values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.insert(k.clone(), v.clone());
                    c
                })
            })
            .collect();
    }
    Ok((keys, combos))
}

/// The options of a planned run writing into `out/name`, quiet, with the command line of
/// the same `marths run` for its report.
pub fn run_options(plan: &Plan, run: &PlannedRun) -> RunOptions {
    let out = plan.out.join(&run.name);
    let mut invocation = vec!["marths".to_string(), "run".to_string()];
    invocation.extend(run.args.iter().cloned());
    invocation.extend([
        "--out".to_string(),
        out.display().to_string(),
        "--quiet".into(),
    ]);
    RunOptions {
        out,
        quiet: true,
        invocation,
        ..run.options.clone()
    }
}

/// What a batch left: its summary and the runs that failed (name, reason).
pub struct Executed {
    pub summary: PathBuf,
    pub failed: Vec<(String, String)>,
}

impl Executed {
    /// The line that says how many runs failed, with the first reasons; None when none did.
    pub fn failures(&self, total: usize) -> Option<String> {
        if self.failed.is_empty() {
            return None;
        }
        let mut failed = self.failed.clone();
        failed.sort();
        let first: Vec<String> = failed
            .iter()
            .take(3)
            .map(|(n, e)| format!("  {n}: {}", e.lines().next().unwrap_or_default()))
            .collect();
        Some(format!(
            "{} of {total} runs failed (each run's error.txt and summary.csv have the reasons); first:\n{}",
            failed.len(),
            first.join("\n")
        ))
    }
}

/// Run every planned run on `plan.workers` threads, then write the summary.
pub fn execute(plan: &Plan, progress: bool) -> Result<Executed, String> {
    std::fs::create_dir_all(&plan.out)
        .map_err(|e| format!("cannot create {}: {e}", plan.out.display()))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(plan.workers)
        .build()
        .map_err(|e| format!("cannot start {} worker threads: {e}", plan.workers))?;
    let bar = crate::progress::bar(
        plan.runs.len() as u64,
        "runs [{bar:40}] {pos}/{len} {elapsed}/{duration} {msg}",
        progress,
    );
    let failed = std::sync::Mutex::new(Vec::new());
    pool.scope(|s| {
        for r in &plan.runs {
            let (bar, failed) = (&bar, &failed);
            s.spawn(move |_| {
                if let Err(e) = benchmark::run(&run_options(plan, r)) {
                    let _ = std::fs::create_dir_all(plan.out.join(&r.name));
                    let _ =
                        std::fs::write(plan.out.join(&r.name).join("error.txt"), format!("{e}\n"));
                    let mut f = failed.lock().unwrap_or_else(|p| p.into_inner());
                    f.push((r.name.clone(), e));
                    bar.set_message(format!("{} failed", f.len()));
                }
                bar.inc(1);
            });
        }
    });
    bar.finish_and_clear();
    Ok(Executed {
        summary: summarize(plan)?,
        failed: failed.into_inner().unwrap_or_else(|p| p.into_inner()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expands_grid_then_list_over_base() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("s.toml");
        std::fs::write(
            &p,
            r#"workers = 3
[base]
duration = 2.0
trials = 1
[grid]
record = ["elcentro", "kobe"]
"controller.kp1" = [1.5, 2]
[[runs]]
record = "morgan"
scale = 0.4
"#,
        )
        .unwrap();
        let plan = plan(&p).unwrap();
        assert_eq!(plan.workers, 3);
        assert_eq!(plan.out, PathBuf::from("s_out"));
        assert_eq!(plan.keys, ["record", "controller.kp1", "scale"]);
        assert_eq!(plan.runs.len(), 5);
        assert_eq!(
            plan.runs[1].args,
            [
                "--duration",
                "2",
                "--trials",
                "1",
                "--record",
                "elcentro",
                "--set",
                "controller.kp1=2"
            ]
        );
        assert_eq!(
            plan.runs[2].params,
            [
                ("record".to_string(), "kobe".to_string()),
                ("controller.kp1".into(), "1.5".into())
            ]
        );
        assert_eq!(plan.runs[4].name, "run_004");
        // the options straight from the TOML values, over [base]
        let o = run_options(&plan, &plan.runs[4]);
        assert_eq!(
            (o.record.as_deref(), o.scale, o.duration, o.trials),
            (Some("morgan"), Some(0.4), Some(2.0), Some(1))
        );
        assert_eq!((o.out, o.quiet), (PathBuf::from("s_out/run_004"), true));
        assert_eq!(plan.runs[1].options.sets, ["controller.kp1=2"]);
        assert_eq!(
            plan.runs[4].args[4..],
            ["--record", "morgan", "--scale", "0.4"]
        );
    }

    #[test]
    fn boolean_flags_become_switches() {
        let pairs = [
            ("no_plots".to_string(), "true".to_string()),
            ("jacobi".into(), "false".into()),
        ];
        assert_eq!(args_of(&pairs).unwrap(), ["--no-plots"]);
        assert!(args_of(&[("jacobi".into(), "yes".into())])
            .unwrap_err()
            .contains("true or false"));
    }

    #[test]
    fn bad_sweeps_are_clear_errors() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("s.toml");
        std::fs::write(&p, "[grid]\ncolour = [1]\n").unwrap();
        assert!(plan(&p).unwrap_err().contains("neither a run option"));
        std::fs::write(&p, "[grid]\ntrials = [\"many\"]\n").unwrap();
        let e = plan(&p).unwrap_err();
        assert!(
            e.contains("run_000") && e.contains("sweep key \"trials\": invalid type"),
            "{e}"
        );
        std::fs::write(&p, "[gird]\n").unwrap();
        assert!(plan(&p).unwrap_err().contains("unknown top-level key"));
    }
}
