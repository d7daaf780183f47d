//! OUT/leaderboard.csv and OUT/leaderboard.json of a leaderboard (layout in the module doc of
//! crate::leaderboard). Numbers in the CSV are the shortest text that reads back to the same
//! double (ryu), empty where not defined; in the JSON such a value is `null`.

use serde_json::{json, Map, Value};

use super::ranking::{Rank, Stat};
use super::Leaderboard;

/// A number as the CSV has it.
fn number(x: f64) -> String {
    if x.is_finite() {
        ryu::Buffer::new().format(x).to_string()
    } else {
        String::new()
    }
}

/// The CSV: a header and one row per entry, best first.
pub fn csv(lb: &Leaderboard) -> String {
    let mut header: Vec<String> = [
        "rank",
        "name",
        "source",
        "runs_ok",
        "runs_failed",
        "J2_mean",
    ]
    .map(String::from)
    .into();
    for c in &lb.columns {
        for what in ["mean", "worst", "rank"] {
            header.push(format!("{}_{what}", c.name));
        }
    }
    let mut text = header.join(",") + "\n";
    for s in &lb.standings {
        let e = &lb.board.entries[s.entry];
        let mut row = vec![
            s.rank.rank.to_string(),
            e.name.clone(),
            e.source(),
            s.runs_ok.to_string(),
            s.runs_failed.to_string(),
            number(s.overall),
        ];
        for (st, r) in s.stats.iter().zip(&s.ranks) {
            row.extend([number(st.mean), number(st.worst), r.rank.to_string()]);
        }
        text += &(row
            .iter()
            .map(|c| crate::csv_field::field(c))
            .collect::<Vec<_>>()
            .join(",")
            + "\n");
    }
    text
}

/// One column's numbers: mean, worst, key, values, and the rank when there is one.
fn stat(s: &Stat, rank: Option<&Rank>) -> Value {
    let mut v = json!({"mean": s.mean, "worst": s.worst, "key": s.key, "values": s.values});
    if let Some(r) = rank {
        v["rank"] = json!(r.rank);
        v["marked"] = json!(r.marked);
    }
    v
}

/// The JSON document.
pub fn json(lb: &Leaderboard, wall_s: f64) -> Value {
    let b = &lb.board;
    let by_column = |stats: &[Stat], ranks: Option<&[Rank]>| -> Map<String, Value> {
        lb.columns
            .iter()
            .enumerate()
            .map(|(k, c)| (c.name.clone(), stat(&stats[k], ranks.map(|r| &r[k]))))
            .collect()
    };
    let failure = |e: usize, r: usize, f: &super::Failure| {
        json!({
            "entry": b.entries[e].name, "record": b.records[r].name, "dir": b.run_dir(e, r),
            "reason": f.reason, "error_txt": f.error_txt,
        })
    };
    let entries: Vec<Value> = lb
        .standings
        .iter()
        .map(|s| {
            let e = &b.entries[s.entry];
            let records: Vec<Value> = lb.runs[s.entry]
                .iter()
                .enumerate()
                .map(|(r, run)| match &run.outcome {
                    Ok(trials) => json!({
                        "record": b.records[r].name, "status": "ok", "dir": b.run_dir(s.entry, r),
                        "wall_s": run.wall_s, "trials": trials.len(),
                        "indices": by_column(&lb.record_stats(s.entry, r).unwrap_or_default(), None),
                    }),
                    Err(f) => {
                        let mut v = failure(s.entry, r, f);
                        v["status"] = json!("failed");
                        v["wall_s"] = json!(run.wall_s);
                        v
                    }
                })
                .collect();
            json!({
                "rank": s.rank.rank, "marked": s.rank.marked, "name": e.name, "source": e.source(),
                "controller": e.controller, "map": e.map, "set": e.set,
                "runs_ok": s.runs_ok, "runs_failed": s.runs_failed, "J2_mean": s.overall,
                "indices": by_column(&s.stats, Some(&s.ranks)), "records": records,
            })
        })
        .collect();
    let failures: Vec<Value> = lb
        .failures()
        .into_iter()
        .map(|(e, r, f)| failure(e, r, f))
        .collect();
    json!({
        "board": b,
        "columns": lb.columns,
        "runs": lb.run_count(),
        "failed": failures.len(),
        "wall_s": wall_s,
        "entries": entries,
        "failures": failures,
    })
}

/// Write OUT/leaderboard.csv and OUT/leaderboard.json.
pub fn write(lb: &Leaderboard, wall_s: f64) -> Result<(), String> {
    let out = &lb.board.out;
    let json = serde_json::to_string_pretty(&json(lb, wall_s))
        .map_err(|e| format!("cannot encode leaderboard.json: {e}"))?;
    for (name, text) in [
        ("leaderboard.csv", csv(lb)),
        ("leaderboard.json", json + "\n"),
    ] {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::tests::small;
    use super::*;

    #[test]
    fn the_csv_has_a_row_per_entry_best_first_and_the_json_the_failures() {
        let lb = small();
        let text = csv(&lb);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        let header: Vec<&str> = lines[0].split(',').collect();
        assert_eq!(header.len(), 6 + 3 * 24);
        assert!(lines[0].starts_with(
            "rank,name,source,runs_ok,runs_failed,J2_mean,J1_act1_mean,J1_act1_worst,J1_act1_rank,"
        ));
        assert!(
            lines[1].starts_with("1,good,built-in,2,0,2.5,"),
            "{}",
            lines[1]
        );
        assert!(
            lines[2].starts_with("2,bad,\"/x/a,b.fmu\",1,1,"),
            "{}",
            lines[2]
        );
        let j = json(&lb, 1.5);
        assert_eq!(
            (j["runs"].as_u64(), j["failed"].as_u64()),
            (Some(4), Some(1))
        );
        assert_eq!(j["failures"][0]["reason"], "killed by SIGSEGV");
        assert_eq!(j["failures"][0]["record"], "kobe");
        let bad = &j["entries"][1];
        assert_eq!(
            (bad["name"].as_str(), bad["marked"].as_bool()),
            (Some("bad"), Some(true))
        );
        assert_eq!(bad["records"][1]["status"], "failed");
        assert_eq!(bad["records"][0]["indices"]["J2_act1"]["mean"], 1.0);
        assert_eq!(j["entries"][0]["indices"]["J2_act2"]["rank"], 1);
        // a value not defined is null
        assert!(j["entries"][0]["indices"]["J4_act1"]["mean"].is_null());
    }
}
