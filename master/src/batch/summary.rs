//! summary.csv and summary.html of a sweep, from its run directories: one row per run with
//! the swept keys, the status (ok | failed), the mean indices J1_act1 .. J10_theta3 (crate::index_columns; entry order as in
//! indices.json), wall_s, realtime_factor and the error (module doc of crate::batch).

use std::path::PathBuf;

use super::{Plan, PlannedRun};
use crate::run_report::Report;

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
                let named = crate::index_columns::columns();
                for (k, l) in rep.mean.lists().iter().enumerate() {
                    for j in 0..l.len() {
                        jcols.push(
                            named
                                .iter()
                                .find(|c| c.index == k && c.entry == j)
                                .map_or_else(
                                    || format!("J{}_{}", k + 1, j + 1),
                                    |c| c.name.clone(),
                                ),
                        );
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
        text += &(r
            .iter()
            .map(|c| crate::csv_field::field(c))
            .collect::<Vec<_>>()
            .join(",")
            + "\n");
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
