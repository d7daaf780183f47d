//! The resolved settings of a run, as indices.json and report.html show them first: what the
//! options and the system's bindings came to (the record, the scale, the modes, the step, the
//! duration, the trials, the seed, the coupling), so that a result file says how it was made.

use marths_host::fmu::Value;
use marths_host::System;
use serde::{Deserialize, Serialize};

use crate::vmarths::{instance, parameter};

/// The settings of a run (module doc); a value the system does not have is None.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// The SSP system file.
    pub system: String,
    /// structure.record.
    pub record: Option<String>,
    /// structure.scale.
    pub scale: Option<f64>,
    /// plant.mode.
    pub plant_mode: Option<String>,
    /// controller.mode (the built-in controller's command law).
    pub controller_mode: Option<String>,
    /// controller.feedback.
    pub feedback: Option<String>,
    /// plant.seed.
    pub seed: Option<i64>,
    /// The communication step [s].
    pub step_s: f64,
    /// The simulated time of each trial [s].
    pub duration_s: f64,
    pub trials: u32,
    /// gauss-seidel or jacobi.
    pub coupling: String,
    /// Whether the run was paced to the wall clock.
    pub realtime: bool,
    /// The marths that ran it.
    pub marths_version: String,
}

/// What the trials of a run share that the system does not hold.
pub struct Run {
    pub system: String,
    pub step_s: f64,
    pub duration_s: f64,
    pub trials: u32,
    pub jacobi: bool,
    pub realtime: bool,
}

impl Settings {
    /// The settings of `sys` (its bindings and `--set`s applied) run as `run`.
    pub fn of(sys: &System, run: Run) -> Settings {
        let text = |i: &str, v: &str| sys.text_of(i, v);
        Settings {
            system: run.system,
            record: text(instance::STRUCTURE, parameter::RECORD),
            scale: match sys.value_of(instance::STRUCTURE, parameter::SCALE) {
                Some(Value::Real(s)) => Some(s),
                _ => None,
            },
            plant_mode: text(instance::PLANT, parameter::MODE),
            controller_mode: text(instance::CONTROLLER, parameter::MODE),
            feedback: text(instance::CONTROLLER, parameter::FEEDBACK),
            seed: match sys.value_of(instance::PLANT, parameter::SEED) {
                Some(Value::Integer(s)) => Some(s as i64),
                _ => None,
            },
            step_s: run.step_s,
            duration_s: run.duration_s,
            trials: run.trials,
            coupling: if run.jacobi { "jacobi" } else { "gauss-seidel" }.into(),
            realtime: run.realtime,
            marths_version: env!("CARGO_PKG_VERSION").into(),
        }
    }

    /// (name, value) rows for a table, the unset ones left out.
    pub fn rows(&self) -> Vec<(&'static str, String)> {
        let opt = |v: &Option<String>| v.clone();
        [
            ("system", Some(self.system.clone())),
            ("record", opt(&self.record)),
            ("scale", self.scale.map(|s| s.to_string())),
            ("plant mode", opt(&self.plant_mode)),
            ("controller mode", opt(&self.controller_mode)),
            ("feedback", opt(&self.feedback)),
            ("seed", self.seed.map(|s| s.to_string())),
            ("step [s]", Some(self.step_s.to_string())),
            ("duration [s]", Some(self.duration_s.to_string())),
            ("trials", Some(self.trials.to_string())),
            ("coupling", Some(self.coupling.clone())),
            ("paced (--realtime)", Some(self.realtime.to_string())),
            ("marths", Some(self.marths_version.clone())),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect()
    }
}
