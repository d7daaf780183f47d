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
//! Run options: system, plant, feedback, record, scale, trials, seed, duration, and the
//! booleans jacobi, no_plots, save_trials.
//! Runs are named run_000, run_001, ... in grid order, then list order; each writes
//! OUT/run_NNN/ like `marths run --out`. summary.csv: run, the swept keys, status
//! (ok | failed), the mean indices J1_1 .. J10_4 (entry order as in indices.json), wall_s,
//! realtime_factor, error; summary.html (crate::summary_page) shows the same table and plots.
//! `--plan` prints the runs as JSON (scripts/dask_sweep.py uses it) and `--summarize` writes
//! both summaries from existing run directories.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use clap::Parser;
use serde::Serialize;

use crate::benchmark::{self, Report, RunArgs};

/// One planned run.
#[derive(Clone, Debug, Serialize)]
pub struct PlannedRun {
    pub name: String,
    /// Arguments of `marths run` (without `--out`).
    pub args: Vec<String>,
    /// The swept values of this run (key, value as text).
    pub params: Vec<(String, String)>,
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

const OPTIONS: [&str; 11] = [
    "system",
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

fn text(v: &toml::Value) -> Result<String, String> {
    Ok(match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(f) => f.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        other => return Err(format!("value {other} is not a string, number or boolean")),
    })
}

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
            args.push(format!("--{k}"));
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
    let base = table_pairs(sub("base")?, "[base]")?;
    let grid = sub("grid")?;
    let mut keys: Vec<String> = Vec::new();
    let mut combos: Vec<Vec<(String, String)>> = Vec::new();
    if !grid.is_empty() {
        combos.push(Vec::new());
        for (k, v) in grid {
            let values = match v {
                toml::Value::Array(a) => a.iter().map(text).collect::<Result<Vec<_>, _>>(),
                other => text(other).map(|t| vec![t]),
            }
            .map_err(|e| format!("sweep file {what}: [grid] {k:?}: {e}"))?;
            if values.is_empty() {
                return Err(format!("sweep file {what}: [grid] {k:?} is an empty list"));
            }
            keys.push(k.clone());
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    values.iter().map(move |v| {
                        let mut c = c.clone();
                        c.push((k.clone(), v.clone()));
                        c
                    })
                })
                .collect();
        }
    }
    match doc.get("runs") {
        None => {}
        Some(toml::Value::Array(list)) => {
            for (i, r) in list.iter().enumerate() {
                let toml::Value::Table(t) = r else {
                    return Err(format!(
                        "sweep file {what}: runs[{i}] must be a table ([[runs]])"
                    ));
                };
                let pairs = table_pairs(t, &format!("runs[{i}]"))?;
                for (k, _) in &pairs {
                    if !keys.contains(k) {
                        keys.push(k.clone());
                    }
                }
                combos.push(pairs);
            }
        }
        Some(_) => {
            return Err(format!(
                "sweep file {what}: runs must be a list of tables ([[runs]])"
            ))
        }
    }
    if combos.is_empty() {
        combos.push(Vec::new());
    }
    let mut runs = Vec::new();
    for (i, c) in combos.into_iter().enumerate() {
        let mut all = base.clone();
        all.extend(c.iter().cloned());
        let args = args_of(&all).map_err(|e| format!("sweep file {what}: {e}"))?;
        let name = format!("run_{i:03}");
        // check the arguments now, not in the middle of the batch
        RunCli::try_parse_from(std::iter::once("run".to_string()).chain(args.iter().cloned()))
            .map_err(|e| format!("sweep file {what}: {name}: {e}"))?;
        runs.push(PlannedRun {
            name,
            args,
            params: c,
        });
    }
    Ok(Plan {
        out,
        workers,
        keys,
        runs,
    })
}

#[derive(Parser)]
struct RunCli {
    #[command(flatten)]
    args: RunArgs,
}

/// The RunArgs of a planned run writing into `out/name`.
pub fn run_args(plan: &Plan, run: &PlannedRun) -> Result<RunArgs, String> {
    let mut argv = vec!["run".to_string()];
    argv.extend(run.args.iter().cloned());
    argv.extend([
        "--out".to_string(),
        plan.out.join(&run.name).display().to_string(),
        "--quiet".into(),
    ]);
    let mut args = RunCli::try_parse_from(&argv)
        .map(|c| c.args)
        .map_err(|e| format!("{}: {e}", run.name))?;
    args.invocation = std::iter::once("marths".to_string()).chain(argv).collect();
    Ok(args)
}

/// Run every planned run on `plan.workers` threads, then write the summary.
pub fn execute(plan: &Plan, progress: bool) -> Result<PathBuf, String> {
    std::fs::create_dir_all(&plan.out)
        .map_err(|e| format!("cannot create {}: {e}", plan.out.display()))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(plan.workers)
        .build()
        .map_err(|e| format!("cannot start {} worker threads: {e}", plan.workers))?;
    let bar = if progress {
        indicatif::ProgressBar::new(plan.runs.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "runs [{bar:40}] {pos}/{len} {elapsed}/{duration} {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let failed = AtomicUsize::new(0);
    pool.scope(|s| {
        for r in &plan.runs {
            let (bar, failed) = (&bar, &failed);
            s.spawn(move |_| {
                let res = run_args(plan, r).and_then(|a| benchmark::run(&a));
                if let Err(e) = res {
                    failed.fetch_add(1, Ordering::Relaxed);
                    let _ = std::fs::create_dir_all(plan.out.join(&r.name));
                    let _ =
                        std::fs::write(plan.out.join(&r.name).join("error.txt"), format!("{e}\n"));
                    bar.set_message(format!("{} failed", failed.load(Ordering::Relaxed)));
                }
                bar.inc(1);
            });
        }
    });
    bar.finish_and_clear();
    summarize(plan)
}

/// Write OUT/summary.csv from the run directories.
pub fn summarize(plan: &Plan) -> Result<PathBuf, String> {
    let mut header: Vec<String> = vec!["run".into()];
    header.extend(plan.keys.iter().cloned());
    header.push("status".into());
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut jcols: Vec<String> = Vec::new();
    let mut reports: Vec<Result<Report, String>> = Vec::new();
    for r in &plan.runs {
        let dir = plan.out.join(&r.name);
        let rep = std::fs::read_to_string(dir.join("indices.json"))
            .map_err(|_| {
                std::fs::read_to_string(dir.join("error.txt"))
                    .map(|e| e.trim().to_string())
                    .unwrap_or_else(|_| "no indices.json (not run?)".into())
            })
            .and_then(|s| {
                serde_json::from_str::<Report>(&s)
                    .map_err(|e| format!("indices.json unreadable: {e}"))
            });
        if let Ok(rep) = &rep {
            if jcols.is_empty() {
                for (k, l) in rep.mean.lists().iter().enumerate() {
                    for j in 0..l.len() {
                        jcols.push(format!("J{}_{}", k + 1, j + 1));
                    }
                }
            }
        }
        reports.push(rep);
    }
    header.extend(jcols.iter().cloned());
    header.extend(["wall_s".into(), "realtime_factor".into(), "error".into()]);
    // rows of text as the CSV has them (before quoting) and as the page shows them
    let mut page_rows: Vec<Vec<String>> = Vec::new();
    let mut index_values: Vec<Vec<f64>> = vec![Vec::new(); jcols.len()];
    let full = |x: f64| ryu::Buffer::new().format(x).to_string();
    for (r, rep) in plan.runs.iter().zip(&reports) {
        let mut row = vec![r.name.clone()];
        row.extend(plan.keys.iter().map(|k| param(r, k)));
        let mut shown = row.clone();
        match rep {
            Ok(rep) => {
                row.push("ok".into());
                shown.push("ok".into());
                let vals: Vec<f64> = rep
                    .mean
                    .lists()
                    .iter()
                    .flat_map(|l| l.iter().copied())
                    .collect();
                for (j, column) in index_values.iter_mut().enumerate() {
                    let v = vals.get(j).copied();
                    row.push(v.map(full).unwrap_or_default());
                    shown.push(v.map(|x| crate::html::number(x, 3)).unwrap_or_default());
                    column.push(v.unwrap_or(f64::NAN));
                }
                row.extend([full(rep.wall_s), full(rep.realtime_factor), String::new()]);
                shown.extend([
                    crate::html::number(rep.wall_s, 2),
                    crate::html::number(rep.realtime_factor, 1),
                    String::new(),
                ]);
            }
            Err(e) => {
                for cells in [&mut row, &mut shown] {
                    cells.push("failed".into());
                    cells.extend(std::iter::repeat_n(String::new(), jcols.len() + 2));
                    cells.push(e.clone());
                }
                index_values.iter_mut().for_each(|c| c.push(f64::NAN));
            }
        }
        rows.push(row);
        page_rows.push(shown);
    }
    let mut text = header.join(",") + "\n";
    for r in &rows {
        text += &(r.iter().map(|c| csv_field(c)).collect::<Vec<_>>().join(",") + "\n");
    }
    let path = plan.out.join("summary.csv");
    std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    crate::summary_page::write(&crate::summary_page::Sweep {
        out: &plan.out,
        header,
        rows: page_rows,
        keys: plan
            .keys
            .iter()
            .map(|k| (k.clone(), plan.runs.iter().map(|r| param(r, k)).collect()))
            .collect(),
        indices: jcols.into_iter().zip(index_values).collect(),
    })?;
    Ok(path)
}

/// The value run `r` gives swept key `k` (empty when it gives none).
fn param(r: &PlannedRun, k: &str) -> String {
    r.params
        .iter()
        .find(|(x, _)| x == k)
        .map(|(_, v)| v.clone())
        .unwrap_or_default()
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\"").replace('\n', " "))
    } else {
        s.to_string()
    }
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
        assert!(plan(&p).unwrap_err().contains("run_000"));
        std::fs::write(&p, "[gird]\n").unwrap();
        assert!(plan(&p).unwrap_err().contains("unknown top-level key"));
    }
}
