//! The event stream of a run with `plant.tracker = events` (the event camera, issue 30): which
//! file holds the nominal trial's events, and what indices.json says of them (`events`).
//!
//! Rule: with plant.tracker = events and no plant.events_file given, the nominal trial
//! (trial 0) writes its events to [`FILE`] (Prophesee EVT 3.0) in the run's output folder and
//! the other trials write none; after the trials the master reads the file back
//! (marths_camera::events::read_evt3) for the event figures of report.html
//! (plots/event_rate.rs, plots/event_image.rs) and for indices.json `events`. A plant.events_file
//! of your own is left as given (every trial writes it, the last one last): it is read back when
//! it is an EVT 3.0 file (`*.raw`) of a run's only trial; otherwise the report says why it has
//! no event figures. Any other tracker: no event stream, and the run is as before.

use std::path::{Path, PathBuf};

use marths_camera::events::{read_evt3, Evt3Stream};
use marths_host::System;
use serde::{Deserialize, Serialize};

use crate::vmarths::{instance, parameter, tracker};

/// The file the nominal trial's events go to, in the output folder.
pub const FILE: &str = "events.raw";

/// Where the nominal trial's events are, for a run with plant.tracker = events.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The EVT 3.0 file to read back, or why there is none to read.
    pub file: Result<PathBuf, String>,
    /// Whether the master names the file for trial 0 ([`Plan::name_file`]).
    set_by_master: bool,
}

impl Plan {
    /// The plan of a run of `sys` with `trials` trials into `out`; None when plant.tracker is
    /// not `events` (module doc).
    pub fn of(sys: &System, out: &Path, trials: u32) -> Option<Plan> {
        if sys.text_of(instance::PLANT, parameter::TRACKER).as_deref() != Some(tracker::EVENTS) {
            return None;
        }
        let given = sys
            .text_of(instance::PLANT, parameter::EVENTS_FILE)
            .unwrap_or_default();
        if given.is_empty() {
            return Some(Plan {
                file: Ok(out.join(FILE)),
                set_by_master: true,
            });
        }
        let file = if !given.ends_with(".raw") {
            Err(format!("plant.events_file = {given} is not an EVT 3.0 file (*.raw), which the report reads; leave plant.events_file out and the run writes {FILE}"))
        } else if trials > 1 {
            Err(format!("plant.events_file = {given} holds the last of the {trials} trials' events, not the nominal trial's; leave plant.events_file out (the run writes the nominal trial's to {FILE}) or run --trials 1"))
        } else {
            Ok(PathBuf::from(given))
        };
        Some(Plan {
            file,
            set_by_master: false,
        })
    }

    /// Before trial 0: name the events file in the plant's parameters when the master chose
    /// it (the caller puts the parameters back after the trial, crate::plant_parameters, so
    /// that the other trials write no events).
    pub fn name_file(&self, sys: &mut System) -> Result<(), String> {
        let (true, Ok(path)) = (self.set_by_master, &self.file) else {
            return Ok(());
        };
        let p = sys.component(instance::PLANT).map_err(|e| e.to_string())?;
        sys.components[p]
            .set_text(parameter::EVENTS_FILE, &path.display().to_string())
            .map_err(crate::host_errors::cli)
    }

    /// The events of the nominal trial (after the trials: the plant flushes the file when it
    /// is freed), or why there are none.
    pub fn read(&self) -> Result<Evt3Stream, String> {
        let path = self.file.as_ref().map_err(Clone::clone)?;
        let bytes = std::fs::read(path).map_err(|e| {
            format!(
                "cannot read the event file {}: {e} (did the plant write it? its events_file parameter names it)",
                path.display()
            )
        })?;
        read_evt3(&bytes).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// indices.json `events`: the nominal trial's event counts and rates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The EVT 3.0 file they were read from.
    pub file: String,
    /// The sensor [px].
    pub width: u32,
    pub height: u32,
    /// ON and OFF events of the trial.
    pub on: u64,
    pub off: u64,
    /// Events per simulated second over the trial: ON, OFF, both.
    pub on_per_s: f64,
    pub off_per_s: f64,
    pub per_s: f64,
}

impl Summary {
    /// The counts of `stream` (read from `file`) over a trial of `duration_s` seconds.
    pub fn of(stream: &Evt3Stream, file: &Path, duration_s: f64) -> Summary {
        let on = stream.events.iter().filter(|e| e.on).count() as u64;
        let off = stream.events.len() as u64 - on;
        Summary {
            file: file.display().to_string(),
            width: stream.width,
            height: stream.height,
            on,
            off,
            on_per_s: on as f64 / duration_s,
            off_per_s: off as f64 / duration_s,
            per_s: (on + off) as f64 / duration_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use marths_camera::events::Event;

    #[test]
    fn the_summary_counts_on_and_off_per_second() {
        let ev = |t_us, on| Event {
            t_us,
            x: 1,
            y: 1,
            on,
        };
        let s = Evt3Stream {
            width: 8,
            height: 4,
            events: vec![ev(0, true), ev(10, false), ev(20, true), ev(30, true)],
        };
        let m = Summary::of(&s, Path::new("e.raw"), 2.0);
        assert_eq!((m.on, m.off, m.width, m.height), (3, 1, 8, 4));
        assert_eq!((m.on_per_s, m.off_per_s, m.per_s), (1.5, 0.5, 2.0));
    }

    #[test]
    fn a_missing_or_foreign_file_says_why() {
        let plan = Plan {
            file: Ok(PathBuf::from("/nonexistent/events.raw")),
            set_by_master: true,
        };
        assert!(plan.read().unwrap_err().contains("did the plant write it"));
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("e.raw");
        std::fs::write(&p, b"% evt 2.0\n% end\n").unwrap();
        let plan = Plan {
            file: Ok(p),
            set_by_master: false,
        };
        assert!(plan.read().unwrap_err().contains("not an EVT 3.0 stream"));
    }
}
