//! The J table `marths run` prints: per index entry (the entry order of crate::indices) the
//! value of every trial and the mean, then the tracker, the frequency response of the nominal
//! trial's actuators and the speed of the run.

use crate::run_report::Report;

/// The J table's rows: index, unit, entry names (the entry order of crate::indices).
pub const ROWS: [(&str, &str, &[&str]); 10] = [
    ("J1", "ms", &["act1", "act2"]),
    ("J2", "%", &["act1", "act2"]),
    ("J3", "%", &["act1", "act2"]),
    ("J4", "ms", &["act1", "act2"]),
    ("J5", "%", &["x27", "th21"]),
    ("J6", "%", &["x27", "th21"]),
    ("J7", "%", &["x27", "th21"]),
    ("J8", "%", &["x26", "th22", "x13", "th3"]),
    ("J9", "%", &["x27", "th21"]),
    ("J10", "%", &["x26", "th22", "x13", "th3"]),
];

/// The J table as printed by `marths run`.
pub fn table(report: &Report) -> String {
    if report.trials.is_empty() {
        return format!(
            "no J1..J10: the system lacks the benchmark's instances/columns (structure, controller, plant, reference)\nwall {:.2} s, {:.1}x real time\n",
            report.wall_s, report.realtime_factor
        );
    }
    let mut s = format!("{:<14}", "index");
    for t in &report.trials {
        s += &format!("{:>11}", format!("trial {}", t.trial));
    }
    s += &format!("{:>11}\n", "mean");
    for (k, (name, unit, entries)) in ROWS.iter().enumerate() {
        for (j, e) in entries.iter().enumerate() {
            s += &format!("{:<14}", format!("{name} {e} [{unit}]"));
            for t in &report.trials {
                s += &format!(
                    "{:>11.3}",
                    t.indices.lists()[k].get(j).copied().unwrap_or(f64::NAN)
                );
            }
            s += &format!(
                "{:>11.3}\n",
                report.mean.lists()[k].get(j).copied().unwrap_or(f64::NAN)
            );
        }
    }
    if let Some(t) = &report.tracker {
        s += &format!(
            "tracker: disp RMSE {:.3} mm, disp NRMSE {:.3} %, rot NRMSE {:.3} %, delay {} samples\n",
            t.disp_rmse_mm,
            t.disp_nrmse_pct,
            t.rot_nrmse_pct,
            t.delay_samples.map_or("-".to_string(), |d| d.to_string())
        );
        if let Some(source) = &t.source {
            s += &format!(
                "tracker FMU: {source}, calibration: {}\n",
                t.calibration.as_deref().unwrap_or("not given")
            );
        }
    }
    if let Some(t) = report.trials.first() {
        for (a, i) in t.frequency.iter().enumerate() {
            s += &format!(
                "frequency response act{} (trial {}): at {:.2} Hz amplitude ratio {:.4}, phase {:.2} deg, delay {:.2} ms (J1 {:.2} ms)\n",
                a + 1,
                t.trial,
                i.dominant_hz,
                i.amplitude,
                i.phase_deg,
                i.delay_ms,
                t.indices.J1.get(a).copied().unwrap_or(f64::NAN)
            );
        }
    }
    s += &format!(
        "wall {:.2} s, {:.1}x real time\n",
        report.wall_s, report.realtime_factor
    );
    // one line per reason, naming every index it applies to
    let mut reasons: Vec<(&str, Vec<&str>)> = Vec::new();
    let mut flags: Vec<(&String, &String)> = report.flags.iter().collect();
    // J1 .. J10 in index order, not text order
    flags.sort_by_key(|(what, _)| {
        let digits: String = what[1..].chars().take_while(char::is_ascii_digit).collect();
        (digits.parse::<u32>().unwrap_or(u32::MAX), what.to_string())
    });
    for (what, why) in flags {
        match reasons.iter_mut().find(|(r, _)| r == why) {
            Some((_, names)) => names.push(what),
            None => reasons.push((why, vec![what])),
        }
    }
    for (why, names) in reasons {
        s += &format!("warning: {}: {why}\n", names.join(", "));
    }
    s
}
