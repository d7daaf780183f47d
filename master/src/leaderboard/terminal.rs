//! What `marths leaderboard` prints: the ranking (rank, entry, runs, the mean J2 and J1..J4
//! of each actuator), "N of M runs failed" with the first reasons, and where the files are.

use std::path::Path;

use super::Leaderboard;
use crate::html::number;

/// How many failures the terminal lists (all are in leaderboard.json and .html).
const SHOWN: usize = 5;

/// The mean of each shown column.
const SHOWN_COLUMNS: [&str; 8] = [
    "J1_act1", "J1_act2", "J2_act1", "J2_act2", "J3_act1", "J3_act2", "J4_act1", "J4_act2",
];

/// One line per failed run (at most `most`), "  ENTRY / RECORD: REASON".
pub fn failures(lb: &Leaderboard, most: usize) -> String {
    let all = lb.failures();
    let mut s = String::new();
    for (e, r, f) in all.iter().take(most) {
        s += &format!(
            "  {} / {}: {}\n",
            lb.board.entries[*e].name, lb.board.records[*r].name, f.reason
        );
    }
    if all.len() > most {
        s += &format!("  ... and {} more (leaderboard.json)\n", all.len() - most);
    }
    s
}

/// The whole text.
pub fn text(lb: &Leaderboard, wall_s: f64, page: &Path) -> String {
    let cols: Vec<usize> = SHOWN_COLUMNS
        .iter()
        .filter_map(|n| lb.columns.iter().position(|c| c.name == *n))
        .collect();
    let width = lb
        .board
        .entries
        .iter()
        .map(|e| e.name.len())
        .max()
        .unwrap_or(0)
        .max(5);
    let mut s = format!(
        "{:<5} {:<width$} {:>7} {:>10}",
        "rank", "entry", "runs", "J2 [%]"
    );
    for &k in &cols {
        let c = &lb.columns[k];
        s += &format!(" {:>13}", format!("{} [{}]", c.name, c.unit));
    }
    s += "\n";
    for st in &lb.standings {
        s += &format!(
            "{:<5} {:<width$} {:>7} {:>10}",
            st.rank.text(),
            lb.board.entries[st.entry].name,
            format!("{}/{}", st.runs_ok, st.runs_ok + st.runs_failed),
            number(st.overall, 3)
        );
        for &k in &cols {
            s += &format!(" {:>13}", number(st.stats[k].mean, 3));
        }
        s += "\n";
    }
    let failed = lb.failures().len();
    s += &format!(
        "{failed} of {} runs failed{}\n",
        lb.run_count(),
        if failed > 0 {
            " (their entries rank after the complete ones, marked *):"
        } else {
            ""
        }
    );
    s += &failures(lb, SHOWN);
    s += &format!(
        "{} runs on {} workers in {:.1} s; leaderboard in {} (leaderboard.csv, leaderboard.json beside it)\n",
        lb.run_count(),
        lb.board.workers,
        wall_s,
        page.display()
    );
    s
}

#[cfg(test)]
mod tests {
    use super::super::tests::small;
    use super::*;

    #[test]
    fn the_text_ranks_and_names_the_failures() {
        let t = text(&small(), 2.0, Path::new("/o/leaderboard.html"));
        let lines: Vec<&str> = t.lines().collect();
        assert!(
            lines[0].starts_with("rank  entry") && lines[0].contains("J2_act1 [%]"),
            "{t}"
        );
        assert!(
            lines[1].starts_with("1     good      2/2      2.500"),
            "{t}"
        );
        assert!(
            lines[2].starts_with("2*    bad       1/2      1.000"),
            "{t}"
        );
        assert_eq!(
            lines[3],
            "1 of 4 runs failed (their entries rank after the complete ones, marked *):"
        );
        assert_eq!(lines[4], "  bad / kobe: killed by SIGSEGV");
        assert!(lines[5].contains("/o/leaderboard.html"));
    }
}
