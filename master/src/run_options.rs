//! The options of a v-maRTHS run (`marths run`, each run of `marths batch`): serde, so that a
//! sweep file's table deserializes straight into them, and the checks of the step and the
//! pacing options, whose errors name the option and the remedy.

use std::path::PathBuf;

use marths_host::pacing::{self, OnOverrun};
use marths_host::realtime_rights::{self, Request};
use marths_host::{Limit, Realtime};
use serde::{Deserialize, Serialize};

use crate::vmarths::{feedback, mode};

/// Communication step of the benchmark: 1/1024 s (the default of `--step`).
pub const STEP: f64 = 1.0 / 1024.0;

/// Longest communication step `--step` takes [s]: the indices need a few samples per period
/// of the structure's first modes (about 1-3 Hz).
pub const MAX_STEP: f64 = 0.01;

/// The plant model (plant.mode).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlantMode {
    /// The identified state-space plant (docs/MODEL.md#control-plant-state-space).
    StateSpace,
    /// The physics-engine frame watched by the virtual camera (docs/MODEL.md#virtual-plant).
    Virtual,
}

impl PlantMode {
    /// The value of plant.mode.
    pub fn name(self) -> &'static str {
        match self {
            PlantMode::StateSpace => mode::STATE_SPACE,
            PlantMode::Virtual => mode::VIRTUAL,
        }
    }
}

/// The controller's node-motion feedback (controller.feedback).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Feedback {
    /// Node motion from the measured actuator strokes (coordinate transform).
    Actuators,
    /// Node motion from the camera tracker.
    Camera,
}

impl Feedback {
    /// The value of controller.feedback.
    pub fn name(self) -> &'static str {
        match self {
            Feedback::Actuators => feedback::ACTUATORS,
            Feedback::Camera => feedback::CAMERA,
        }
    }
}

/// Options of a run (the options of `marths run`, under the same names with `_` for `-`;
/// master/README.md "Commands"). Every field may be left out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunOptions {
    /// SSP system (.ssd or .ssp); None: the shipped system for `plant`.
    pub system: Option<PathBuf>,
    /// A controller FMU in the system's `controller` slot (the same as `uses`
    /// `controller=FILE`), checked against docs/CONTROLLER_INTERFACE.md.
    pub controller: Option<PathBuf>,
    /// Components swapped for other FMUs: `INSTANCE=FILE` (crate::component_swap).
    pub uses: Vec<String>,
    /// Aliases: `INSTANCE.NAME=VARIABLE` or the path of a TOML mapping file.
    pub maps: Vec<String>,
    /// Longest wall time one FMU call may take [s]; None: no limit.
    pub step_timeout: Option<f64>,
    pub plant: Option<PlantMode>,
    pub feedback: Option<Feedback>,
    /// Ground motion: elcentro, kobe, morgan or a file path.
    pub record: Option<String>,
    /// Ground-motion scale factor.
    pub scale: Option<f64>,
    /// Number of trials (None: 4, or 1 for a system without a plant.trial parameter).
    pub trials: Option<u32>,
    /// Seed of the plant's random draws.
    pub seed: Option<i32>,
    /// Interlocks on Real outputs, on top of the ranges the FMUs declare.
    pub limits: Vec<Limit>,
    /// Simulated time [s] (None: the whole record).
    pub duration: Option<f64>,
    /// Communication step [s] (None: [`STEP`]).
    pub step: Option<f64>,
    /// Pace the steps to the wall clock.
    pub realtime: bool,
    pub rtf: Option<f64>,
    pub on_overrun: Option<OnOverrun>,
    pub rt_priority: Option<i32>,
    pub cpu: Option<usize>,
    pub spin_us: Option<f64>,
    /// Parameters: `INSTANCE.VARIABLE=VALUE`, applied last, in order.
    pub sets: Vec<String>,
    /// Output directory.
    pub out: PathBuf,
    pub jacobi: bool,
    pub save_trials: bool,
    pub no_plots: bool,
    /// No progress bar and no table.
    pub quiet: bool,
    /// Run the nominal trial again with plant.tracker = this tracker and show both trackers
    /// in the report (crate::tracker_comparison); None: no comparison.
    pub compare_tracker: Option<String>,
    /// The command line report.html shows (empty: this process's own).
    pub invocation: Vec<String>,
}

impl Default for RunOptions {
    fn default() -> RunOptions {
        RunOptions {
            system: None,
            controller: None,
            uses: Vec::new(),
            maps: Vec::new(),
            step_timeout: None,
            plant: None,
            feedback: None,
            record: None,
            scale: None,
            trials: None,
            seed: None,
            limits: Vec::new(),
            duration: None,
            step: None,
            realtime: false,
            rtf: None,
            on_overrun: None,
            rt_priority: None,
            cpu: None,
            spin_us: None,
            sets: Vec::new(),
            out: PathBuf::from("results"),
            jacobi: false,
            save_trials: false,
            no_plots: false,
            quiet: false,
            compare_tracker: None,
            invocation: Vec::new(),
        }
    }
}

impl RunOptions {
    /// The components to swap: `controller` first, then `uses`, each checked for form.
    pub fn swaps(&self) -> Result<Vec<(String, PathBuf)>, String> {
        let mut all = Vec::new();
        if let Some(c) = &self.controller {
            all.push((crate::vmarths::instance::CONTROLLER.to_string(), c.clone()));
        }
        for (inst, file) in crate::component_swap::parse_uses(&self.uses)? {
            if all.iter().any(|(i, _)| *i == inst) {
                return Err(format!(
                    "{inst} is swapped twice (--controller and --use {inst}=..., or two --use); give one FMU per instance"
                ));
            }
            all.push((inst, file));
        }
        Ok(all)
    }

    /// The per-call timeout of `--step-timeout`, checked.
    pub fn step_timeout(&self) -> Result<Option<std::time::Duration>, String> {
        match self.step_timeout {
            None => Ok(None),
            Some(t) if t.is_finite() && t > 0.0 => Ok(Some(std::time::Duration::from_secs_f64(t))),
            Some(t) => Err(format!(
                "--step-timeout {t}: must be a positive number of seconds (e.g. 10)"
            )),
        }
    }

    /// The communication step of `--step`, checked.
    pub fn step_size(&self) -> Result<f64, String> {
        let h = self.step.unwrap_or(STEP);
        if !(h.is_finite() && h > 0.0 && h <= MAX_STEP) {
            return Err(format!(
                "--step {h} s must be a number in (0, {MAX_STEP}] s (for example 0.001, or the \
                 default 1/1024 = 0.0009765625)"
            ));
        }
        Ok(h)
    }

    /// The pacing options, checked: None without --realtime (then none of --rtf,
    /// --on-overrun, --rt-priority, --cpu, --spin-us may be given); the error names the option
    /// and the remedy. Unset options take the defaults of [`Realtime`].
    pub fn realtime(&self) -> Result<Option<Realtime>, String> {
        let given = [
            ("--rtf", self.rtf.is_some()),
            ("--on-overrun", self.on_overrun.is_some()),
            ("--rt-priority", self.rt_priority.is_some()),
            ("--cpu", self.cpu.is_some()),
            ("--spin-us", self.spin_us.is_some()),
        ];
        if !self.realtime {
            if let Some((name, _)) = given.iter().find(|(_, g)| *g) {
                return Err(format!(
                    "{name} applies to paced runs: add --realtime (or leave {name} out)"
                ));
            }
            return Ok(None);
        }
        let d = Realtime::default();
        let rtf = self.rtf.unwrap_or(d.rtf);
        pacing::period_ns(self.step.unwrap_or(STEP), rtf).map_err(crate::host_errors::cli)?;
        if let Some(spin) = self.spin_us {
            if !(spin.is_finite() && (0.0..=1e6).contains(&spin)) {
                return Err(format!(
                    "--spin-us {spin}: the spin before each deadline must be 0..=1000000 us (0: \
                     sleep to the deadline; leave it out to spin the whole wait)"
                ));
            }
        }
        realtime_rights::check(&Request {
            priority: self.rt_priority,
            cpu: self.cpu,
        })
        .map_err(crate::host_errors::cli)?;
        Ok(Some(Realtime {
            rtf,
            on_overrun: self.on_overrun.unwrap_or(d.on_overrun),
            spin_us: self.spin_us,
            priority: self.rt_priority,
            cpu: self.cpu,
        }))
    }
}
