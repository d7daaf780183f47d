//! summary.html of a sweep (`marths batch`, scripts/dask_sweep.py through `marths batch
//! --summarize`): one self-contained page (html.rs) with the table of runs, sortable by any
//! column, and for each swept key one figure of every mean index against the key's value
//! (plots/sweep.rs, written to OUT/summary_plots/ and embedded).

use std::path::{Path, PathBuf};

use crate::html::{self, escape};

/// What the page shows.
pub struct Sweep<'a> {
    /// The result root; the page is OUT/summary.html.
    pub out: &'a Path,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
    /// Each swept key with its value in every run (empty where a run does not set it).
    pub keys: Vec<(String, Vec<String>)>,
    /// Each mean index column (J1_act1 ..) with its value in every run (NaN for a failed run).
    pub indices: Vec<(String, Vec<f64>)>,
}

/// A key as a file name: letters, digits, `.`, `-`, `_` kept, anything else `_`.
fn file_name(key: &str) -> String {
    key.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || ".-_".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn plots(s: &Sweep) -> Result<String, String> {
    if s.keys.is_empty() || s.indices.is_empty() {
        return Ok("<p>No plots: the sweep varies no key, or no run finished.</p>\n".into());
    }
    if let Err(e) = crate::plots::font() {
        eprintln!("warning: summary plots not drawn: {e}");
        return Ok(format!("<p>No plots: {}</p>\n", escape(&e)));
    }
    let dir = s.out.join("summary_plots");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut body = String::new();
    for (key, values) in &s.keys {
        let path = dir.join(format!("{}.png", file_name(key)));
        crate::plots::sweep::draw(&path, key, values, &s.indices)?;
        body += &html::png_figure(&path, &format!("mean indices against {key}"))?;
    }
    Ok(body)
}

/// Write OUT/summary.html; returns its path.
pub fn write(s: &Sweep) -> Result<PathBuf, String> {
    let ok = s
        .rows
        .iter()
        .filter(|r| r.iter().any(|c| c == "ok"))
        .count();
    let body = format!(
        "<p>{} runs, {} ok. Indices are the mean over each run's uncertain trials (entry order of indices.json); click a column to sort.</p>\n{}<h2>Indices against the swept keys</h2>\n{}",
        s.rows.len(),
        ok,
        html::table(&s.header, &s.rows, true),
        plots(s)?
    );
    let path = s.out.join("summary.html");
    std::fs::write(&path, html::page("marths sweep summary", &body))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_become_safe_file_names() {
        assert_eq!(file_name("controller.kp1"), "controller.kp1");
        assert_eq!(file_name("a/b c"), "a_b_c");
    }

    #[test]
    fn the_page_has_a_sortable_row_per_run() {
        let d = tempfile::tempdir().unwrap();
        let s = Sweep {
            out: d.path(),
            header: vec!["run".into(), "status".into()],
            rows: vec![
                vec!["run_000".into(), "ok".into()],
                vec!["run_001".into(), "failed".into()],
            ],
            keys: vec![],
            indices: vec![],
        };
        let p = std::fs::read_to_string(write(&s).unwrap()).unwrap();
        assert!(p.contains("<table class=\"sortable\">") && p.contains("<td>run_001</td>"));
        assert!(p.contains("2 runs, 1 ok") && p.contains("No plots"));
    }
}
