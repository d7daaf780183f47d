//! `marths run --compare-tracker TRACKER`: the nominal trial (trial 0) run once more with
//! plant.tracker = TRACKER, so that report.html shows this run's camera tracker beside another
//! on the same record, plant and controller (the tracker table and
//! plots/tracker_*_error.png; indices.json `compared_tracker`).
//!
//! Rule: the rerun changes plant.tracker alone (and empties plant.events_file, which only
//! `tracker = events` may have); it writes no results file and its stepping time is not in the
//! run's real-time factor. With camera feedback each run's loop closes over its own tracker's
//! reading, so the two trials' node motions differ by what the trackers' errors feed back; the
//! true node motion of each is the reference of its own tracker's error. The option needs a
//! run whose plant films the node (virtual plant, camera on) with the plant's built-in tracker
//! (no separate `tracker` instance), and a TRACKER other than the run's own.

use marths_host::cosim::Outcome;
use marths_host::{Recording, System};
use serde::{Deserialize, Serialize};

use crate::indices::{self, Tracker};
use crate::run_options::RunOptions;
use crate::vmarths::{col, instance, parameter};

/// indices.json `compared_tracker`: the other tracker and its accuracy on the rerun trial 0.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ComparedTracker {
    /// Its plant.tracker value.
    pub tracker: String,
    #[serde(flatten)]
    pub indices: Tracker,
}

/// The rerun trial 0 of the other tracker.
pub struct Compared {
    pub summary: ComparedTracker,
    pub recording: Recording,
}

/// The plant parameters of the rerun: plant.tracker = `other`, plant.events_file empty.
fn set_other(sys: &mut System, other: &str) -> Result<(), String> {
    let p = sys.component(instance::PLANT).map_err(|e| e.to_string())?;
    let c = &mut sys.components[p];
    c.set_text(parameter::TRACKER, other)
        .and_then(|_| c.set_text(parameter::EVENTS_FILE, ""))
        .map_err(|e| format!("--compare-tracker {other}: {e}"))?;
    crate::numbered::follow(sys, instance::PLANT, parameter::TRACKER)
        .map_err(|e| format!("--compare-tracker {other}: {e}"))
}

/// The tracker to compare with, checked against the run before its trials (module doc); None
/// without --compare-tracker.
pub fn check(sys: &System, options: &RunOptions, camera: bool) -> Result<Option<String>, String> {
    let Some(other) = options.compare_tracker.clone() else {
        return Ok(None);
    };
    if !camera || !sys.has(instance::PLANT, parameter::TRACKER) {
        return Err(format!("--compare-tracker {other} compares the plant's camera trackers: it needs --plant virtual with the camera on"));
    }
    if sys.component(instance::TRACKER).is_ok() {
        return Err(format!("--compare-tracker {other}: this system tracks with the separate `tracker` instance, not the plant's built-in tracker; run the FMI 2.0 camera system (--plant virtual without --system)"));
    }
    let own = sys
        .text_of(instance::PLANT, parameter::TRACKER)
        .unwrap_or_default();
    if own == other {
        return Err(format!("--compare-tracker {other}: the run's own plant.tracker is {own} already; name another (improved, seed-lk, events)"));
    }
    // the names the plant's number of plant.tracker lists (crate::numbered)
    let p = sys.component(instance::PLANT).map_err(|e| e.to_string())?;
    let names = sys.components[p]
        .fmu
        .variable(&format!(
            "{}{}",
            parameter::TRACKER,
            crate::numbered::SUFFIX
        ))
        .ok()
        .and_then(|v| v.description.as_deref().and_then(crate::numbered::names_in));
    if let Some(names) = names {
        if !names.contains(&other) {
            return Err(format!(
                "--compare-tracker {other}: the plant's trackers are {}",
                names.join(", ")
            ));
        }
    }
    Ok(Some(other))
}

/// Run trial 0 again with `other` (module doc): `trial` runs the nominal trial of the system
/// it is given (crate::benchmark's), sampled at `fs` [Hz].
pub fn run(
    sys: &mut System,
    other: &str,
    fs: f64,
    trial: impl FnOnce(&mut System) -> Result<Outcome, String>,
) -> Result<Compared, String> {
    let p = sys.component(instance::PLANT).map_err(|e| e.to_string())?;
    let result = crate::plant_parameters::kept(sys, Some(p), |sys| {
        set_other(sys, other).and_then(|_| trial(sys))
    });
    let outcome = result.map_err(|e| format!("--compare-tracker {other}: {e}"))?;
    if let Some(e) = outcome.error {
        return Err(format!(
            "--compare-tracker {other}: trial 0: {}",
            crate::host_errors::cli(e)
        ));
    }
    let rec = outcome.recording;
    let indices = indices::tracker(&rec, fs, &col::CAMERA)?;
    Ok(Compared {
        summary: ComparedTracker {
            tracker: other.to_string(),
            indices,
        },
        recording: rec,
    })
}
