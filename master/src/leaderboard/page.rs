//! OUT/leaderboard.html: one self-contained page (crate::html: inline style, the figure as a
//! base64 PNG data URI, no link to anything else) with the ranking, every index entry's mean,
//! worst and rank per entry, the failed runs with their reasons, and J2 per record per entry
//! (plot.rs, written to OUT/leaderboard_plots/j2_per_record.png).

use std::path::PathBuf;

use super::plot::{self, Bars};
use super::Leaderboard;
use crate::html::{self, escape, number};

/// The ranking table: rank, entry, source, runs, the overall key and J1, J2 of each actuator.
fn ranking(lb: &Leaderboard) -> String {
    let mut header: Vec<String> = [
        "rank",
        "entry",
        "source",
        "runs ok",
        "runs failed",
        "J2 mean [%]",
    ]
    .map(String::from)
    .into();
    let shown = [
        "J2_act1", "J2_act2", "J1_act1", "J1_act2", "J3_act1", "J3_act2",
    ];
    let cols: Vec<usize> = shown
        .iter()
        .filter_map(|n| lb.columns.iter().position(|c| c.name == *n))
        .collect();
    header.extend(
        cols.iter()
            .map(|&k| format!("{} mean [{}]", lb.columns[k].name, lb.columns[k].unit)),
    );
    let rows: Vec<Vec<String>> = lb
        .standings
        .iter()
        .map(|s| {
            let e = &lb.board.entries[s.entry];
            let mut row = vec![
                s.rank.text(),
                e.name.clone(),
                e.source(),
                s.runs_ok.to_string(),
                s.runs_failed.to_string(),
                number(s.overall, 3),
            ];
            row.extend(cols.iter().map(|&k| number(s.stats[k].mean, 3)));
            row
        })
        .collect();
    html::table(&header, &rows, true)
}

/// Every index entry: a row each, per entry (in rank order) its mean, worst and rank.
fn every_index(lb: &Leaderboard) -> String {
    let mut header = vec!["index".to_string()];
    for s in &lb.standings {
        let name = &lb.board.entries[s.entry].name;
        header.extend([
            format!("{name} mean"),
            format!("{name} worst"),
            format!("{name} rank"),
        ]);
    }
    let rows: Vec<Vec<String>> = lb
        .columns
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let mut row = vec![format!("{} [{}]", c.name, c.unit)];
            for s in &lb.standings {
                row.extend([
                    number(s.stats[k].mean, 3),
                    number(s.stats[k].worst, 3),
                    s.ranks[k].text(),
                ]);
            }
            row
        })
        .collect();
    html::table(&header, &rows, false)
}

/// The failed runs with their reasons and error.txt.
fn failures(lb: &Leaderboard) -> String {
    let failed = lb.failures();
    if failed.is_empty() {
        return "<p id=\"no-failures\">Every run finished.</p>\n".into();
    }
    let b = &lb.board;
    let rows: Vec<Vec<String>> = failed
        .iter()
        .map(|(e, r, f)| {
            vec![
                b.entries[*e].name.clone(),
                b.records[*r].name.clone(),
                f.reason.clone(),
            ]
        })
        .collect();
    let mut s =
        format!(
        "<p>{} of {} runs failed; their entries rank after the complete ones (marked *).</p>\n{}",
        failed.len(),
        lb.run_count(),
        html::table(&["entry", "record", "reason"].map(String::from), &rows, false)
    );
    for (e, r, f) in &failed {
        if let Some(t) = &f.error_txt {
            s += &format!(
                "<details><summary>{} / {}: error.txt</summary><pre>{}</pre></details>\n",
                escape(&b.entries[*e].name),
                escape(&b.records[*r].name),
                escape(t)
            );
        }
    }
    s
}

/// The figure of J2 per record per entry, or a line saying why there is none.
fn figure(lb: &Leaderboard) -> Result<String, String> {
    if let Err(e) = crate::plots::font() {
        eprintln!("warning: leaderboard plot not drawn: {e}");
        return Ok(format!("<p>No plot: {}</p>\n", escape(&e)));
    }
    let col = |name: &str| lb.columns.iter().position(|c| c.name == name);
    let (Some(a1), Some(a2)) = (col("J2_act1"), col("J2_act2")) else {
        return Ok("<p>No plot: no J2 column.</p>\n".into());
    };
    let bars: Vec<Bars> = lb
        .standings
        .iter()
        .map(|s| {
            let per_record: Vec<Option<Vec<super::Stat>>> = (0..lb.board.records.len())
                .map(|r| lb.record_stats(s.entry, r))
                .collect();
            let j2 = |k: usize| {
                per_record
                    .iter()
                    .map(|st| st.as_ref().map_or(f64::NAN, |st| st[k].mean))
                    .collect()
            };
            Bars {
                name: lb.board.entries[s.entry].name.clone(),
                j2: [j2(a1), j2(a2)],
            }
        })
        .collect();
    let dir = lb.board.out.join("leaderboard_plots");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let path = dir.join("j2_per_record.png");
    let records: Vec<String> = lb.board.records.iter().map(|r| r.name.clone()).collect();
    plot::draw(&path, &records, &bars)?;
    html::png_figure(
        &path,
        "J2 per record per entry: the mean over the record's trials (no bar: the run failed)",
    )
}

/// The page's body.
fn body(lb: &Leaderboard) -> Result<String, String> {
    let b = &lb.board;
    let opt = |x: Option<f64>| x.map_or("default".to_string(), |v| v.to_string());
    let records: Vec<&str> = b.records.iter().map(|r| r.name.as_str()).collect();
    Ok(format!(
        "<p>{} entries on {} records ({}); scale {}, trials {}, duration {}, timeout {} s per run. \
         Indices are over every trial of every record of an entry; ranks: 1 = best (delays J1, J4 by \
         mean |value|, errors by their mean); the overall rank is by the mean J2 over both actuators. \
         * marks an entry with a failed run or no value: it ranks after the complete ones. Click a \
         column to sort.</p>\n<h2>Ranking</h2>\n{}<h2>Failed runs</h2>\n{}<h2>J2 per record</h2>\n{}\
         <h2>Every index</h2>\n{}<p class=\"note\">Board file: <code>{}</code>; results in <code>{}</code>.</p>\n",
        b.entries.len(),
        b.records.len(),
        escape(&records.join(", ")),
        opt(b.scale),
        b.trials.map_or("default".to_string(), |t| t.to_string()),
        b.duration
            .map_or("the whole record".to_string(), |d| format!("{d} s")),
        b.timeout,
        ranking(lb),
        failures(lb),
        figure(lb)?,
        every_index(lb),
        escape(&b.file.display().to_string()),
        escape(&b.out.display().to_string()),
    ))
}

/// Write OUT/leaderboard.html; returns its path.
pub fn write(lb: &Leaderboard) -> Result<PathBuf, String> {
    let path = lb.board.out.join("leaderboard.html");
    std::fs::write(&path, html::page("marths leaderboard", &body(lb)?))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::super::tests::small;
    use super::*;

    #[test]
    fn the_page_ranks_the_entries_lists_the_failures_and_embeds_the_figure() {
        let d = tempfile::tempdir().unwrap();
        let mut lb = small();
        lb.board.out = d.path().to_path_buf();
        let p = std::fs::read_to_string(write(&lb).unwrap()).unwrap();
        assert!(
            p.contains("<table class=\"sortable\">")
                && p.contains("<td>1</td><td>good</td><td>built-in</td>"),
            "{p}"
        );
        assert!(p.contains("<td>2*</td><td>bad</td>"));
        assert!(
            p.contains("1 of 4 runs failed")
                && p.contains("<td>bad</td><td>kobe</td><td>killed by SIGSEGV</td>")
        );
        assert!(p.contains("<td>J8_theta22 [%]</td>"));
        if crate::plots::font().is_ok() {
            assert!(p.contains("src=\"data:image/png;base64,"));
            assert!(d
                .path()
                .join("leaderboard_plots/j2_per_record.png")
                .is_file());
        }
        assert!(!p.contains("href=") && !p.contains("src=\"http"));
    }
}
