//! indices.json of a run: J1..J10 and the frequency-domain indicator of every trial, their
//! mean over the uncertain trials (trial > 0; over all trials when there is none), the
//! nominal trial's tracker accuracy, the speed of the run and, when paced, the deadline report
//! of every trial (marths_host::deadline_report).

use std::path::Path;

use marths_host::deadline_report::DeadlineReport;
use serde::Serialize;

use crate::components::Component;
use crate::event_stream;
use crate::frequency_response::Indicator;
use crate::indices::{Indices, Tracker};
use crate::run_settings::Settings;
use crate::tracker_comparison::ComparedTracker;

/// One trial's indices as indices.json lists them.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct TrialIndices {
    pub trial: u32,
    #[serde(flatten)]
    pub indices: Indices,
    /// The frequency-domain tracking indicator, [actuator 1, actuator 2] (absent in the
    /// indices.json of scripts/fmpy_master.py).
    #[serde(default)]
    pub frequency: Vec<Indicator>,
}

/// indices.json.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Report {
    /// The run's resolved settings (crate::run_settings), first so that the file says how it
    /// was made before what came out.
    #[serde(default)]
    pub settings: Settings,
    pub trials: Vec<TrialIndices>,
    pub mean: Indices,
    pub tracker: Option<Tracker>,
    /// Wall time of the whole run (loading, stepping, writing, indices) [s].
    pub wall_s: f64,
    /// Simulated time / wall time of the stepping loops (the co-simulation's speed).
    pub realtime_factor: f64,
    /// The deadline report of each trial of a --realtime run (marths_host::deadline_report).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub deadlines: Vec<DeadlineReport>,
    /// The FMU of every instance: model, FMI version, GUID or token, file and its SHA-256.
    #[serde(default)]
    pub components: Vec<Component>,
    /// Which signal each index read (crate::index_sources).
    #[serde(default)]
    pub index_sources: Vec<String>,
    /// The indices whose values mean little, with the reason (crate::index_validity): index
    /// name (`J2`) or entry (`J7_x27`) -> reason.
    #[serde(default)]
    pub flags: std::collections::BTreeMap<String, String>,
    /// The nominal trial's event counts and rates, with plant.tracker = events
    /// (crate::event_stream).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub events: Option<event_stream::Summary>,
    /// The other tracker's accuracy on the rerun nominal trial, with --compare-tracker
    /// (crate::tracker_comparison).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compared_tracker: Option<ComparedTracker>,
}

impl Report {
    /// The mean of `trials` (module doc) with the rest of the report.
    pub fn of(
        trials: Vec<TrialIndices>,
        tracker: Option<Tracker>,
        wall_s: f64,
        realtime_factor: f64,
        deadlines: Vec<DeadlineReport>,
    ) -> Report {
        let uncertain: Vec<&Indices> = trials
            .iter()
            .filter(|t| t.trial > 0)
            .map(|t| &t.indices)
            .collect();
        let mean = if uncertain.is_empty() {
            Indices::mean(&trials.iter().map(|t| &t.indices).collect::<Vec<_>>())
        } else {
            Indices::mean(&uncertain)
        };
        Report {
            settings: Settings::default(),
            trials,
            mean,
            tracker,
            wall_s,
            realtime_factor,
            deadlines,
            components: Vec::new(),
            index_sources: Vec::new(),
            flags: Default::default(),
            events: None,
            compared_tracker: None,
        }
    }

    /// Write indices.json into `out`.
    pub fn write(&self, out: &Path) -> Result<(), String> {
        let json = serde_json::to_string_pretty(self)
            .map_err(|e| format!("cannot encode indices.json: {e}"))?;
        std::fs::write(out.join("indices.json"), json + "\n")
            .map_err(|e| format!("cannot write {}: {e}", out.join("indices.json").display()))
    }
}
