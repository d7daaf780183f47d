//! Whether a run's window can give meaningful indices, and why not (indices.json `flags`, the
//! terminal table, report.html).
//!
//! Rules:
//! - the record's motion starts at its lead-in: the first time |a_g| reaches
//!   [`LEAD_IN_FRACTION`] of its peak (El Centro, Kobe and Morgan Hill are still for their
//!   first 5-7 s); a window that holds less than [`MIN_MOTION_S`] of motion after it (a few
//!   periods of the frame's first modes, 1-3 Hz) flags every index: its ratios then divide by
//!   the sensor noise, not by the structure's response;
//! - an index entry that is not a finite number (its reference signal is zero over the window)
//!   is flagged as undefined.

use std::collections::BTreeMap;

use marths_core::data::BenchmarkDir;
use marths_core::ground_motion::GroundMotion;

use crate::indices::Indices;
use crate::table::ROWS;

/// The fraction of the peak ground acceleration at which a record's motion starts.
pub const LEAD_IN_FRACTION: f64 = 0.05;
/// The least motion [s] a window needs for meaningful indices.
pub const MIN_MOTION_S: f64 = 3.0;

/// The time [s] at which `record`'s motion starts (module doc), None if it cannot be read.
pub fn lead_in(record: &str) -> Option<f64> {
    let dir = BenchmarkDir::locate(None).ok();
    GroundMotion::load(record, dir.as_ref())
        .ok()?
        .first_reaching(LEAD_IN_FRACTION)
}

/// The flags of a run of `stop` seconds of `record` whose indices are `mean` (module doc):
/// index name (`J2`) or entry (`J7_x27`) -> reason.
pub fn flags(mean: &Indices, stop: f64, record: Option<&str>) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    if let Some((r, t0)) = record.and_then(|r| Some((r, lead_in(r)?))) {
        let motion = stop - t0;
        if motion < MIN_MOTION_S {
            let when = if motion > 0.0 {
                format!("{motion:.2} s after")
            } else {
                "before".to_string()
            };
            let why = format!(
                "the run ends at {stop} s, {when} {r}'s motion starts ({t0:.2} s, where |a_g| first reaches {:.0} % of its peak); the indices need {MIN_MOTION_S} s of motion: leave out --duration (the whole record) or give --duration {:.0} or more",
                LEAD_IN_FRACTION * 100.0,
                (t0 + MIN_MOTION_S).ceil()
            );
            for (name, _, _) in ROWS {
                out.insert(name.to_string(), why.clone());
            }
        }
    }
    for (k, (name, _, entries)) in ROWS.iter().enumerate() {
        for (j, e) in entries.iter().enumerate() {
            let v = mean.lists()[k].get(j).copied().unwrap_or(f64::NAN);
            if !v.is_finite() && !out.contains_key(*name) {
                out.insert(
                    format!("{name}_{e}"),
                    format!("{name} {e} is not defined ({v}): its reference signal is zero over the run's window"),
                );
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn el_centro_starts_moving_after_5_s() {
        let t0 = lead_in("elcentro").unwrap();
        assert!((5.0..6.0).contains(&t0), "{t0}");
        assert_eq!(lead_in("nope.mat"), None);
    }

    #[test]
    fn a_short_window_flags_every_index_and_a_nan_its_entry() {
        let mean = Indices {
            J7: vec![1.0, f64::NAN],
            ..Default::default()
        };
        let short = flags(&mean, 4.0, Some("elcentro"));
        assert_eq!(short.len(), 10);
        assert!(
            short["J2"].contains("the run ends at 4 s"),
            "{:?}",
            short["J2"]
        );
        let long = flags(&mean, 20.0, Some("elcentro"));
        assert!(!long.contains_key("J2"));
        assert!(long["J7_th21"].contains("not defined"), "{long:?}");
    }
}
