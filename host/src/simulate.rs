//! One entry point for a whole run, in the spirit of FMPy's `simulate_fmu(filename,
//! **options)`: [`simulate`] loads an FMU alone (columns named `VARIABLE`) or an SSP system
//! (`.ssd`/`.ssp`, columns `INSTANCE.VARIABLE`), applies the start values, and runs it with
//! the [`SimulateOptions`] (serde: a TOML or JSON table of the same names; the two callbacks
//! are set in code, [`SimulateOptions::with_step_finished`] and
//! [`SimulateOptions::with_fmi_call_logger`]).
//!
//! Defaults, as FMPy takes them: start time = the DefaultExperiment's startTime (of the FMU,
//! or of the .ssd), else 0; stop time = its stopTime, else start + 1 s; step = the FMU's
//! DefaultExperiment stepSize (a system: the smallest stepSize of its FMUs), else
//! (stop - start) / 500; every output recorded at every step.

use std::ops::ControlFlow;
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::cosim::{self, Naming, Outcome, Pace, StepDone};
use crate::error::Error;
use crate::fmu::logger::{CallLogger, FmiCall};
use crate::interlock::Limit;
use crate::pacing::OnOverrun;
use crate::realtime_rights::Request;
use crate::ssp;
use crate::system::System;

/// How many steps a run takes when neither the options nor an FMU give a step (FMPy's
/// default output interval, (stop - start) / 500).
pub const DEFAULT_STEPS: u32 = 500;

/// Options of [`simulate`]; every field may be left out.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimulateOptions {
    /// Start time \[s\].
    pub start_time: Option<f64>,
    /// Stop time \[s\].
    pub stop_time: Option<f64>,
    /// Communication step \[s\].
    pub step_size: Option<f64>,
    /// Parameter or input start values, applied in order: (`VARIABLE`, value as text) for an
    /// FMU, (`INSTANCE.VARIABLE`, value) for a system.
    pub start_values: Vec<(String, String)>,
    /// Jacobi coupling instead of Gauss-Seidel.
    pub jacobi: bool,
    /// Pace the steps to the wall clock (None: as fast as they go).
    pub realtime: Option<Realtime>,
    /// Interlocks on Real outputs, on top of the ranges the FMUs declare.
    pub limits: Vec<Limit>,
    /// Print the FMUs' warnings and errors to stderr as they come.
    pub echo_log: bool,
    /// The outputs to record, named as their columns are (`VARIABLE` for an FMU alone,
    /// `INSTANCE.VARIABLE` for a system); `time` comes first in any case. None: every Real,
    /// Integer and Boolean output. A name that is not such an output is an error before the
    /// run starts.
    pub output: Option<Vec<String>>,
    /// Keep a row every `output_interval` seconds of simulated time, from the start time; a
    /// whole multiple of the step. None: a row at every communication point.
    pub output_interval: Option<f64>,
    /// The wall time the stepping may take \[s\]; past it the run ends after the step in
    /// progress with [`Error::Timeout`] in [`Outcome::error`], the rows so far kept.
    pub timeout: Option<f64>,
    /// The longest wall time one FMU call may take \[s\]. A call that does not return cannot be
    /// abandoned: past it the watchdog prints the error and ends the process with exit status
    /// [`cosim::EXIT_HUNG`] (crate::cosim::watchdog). For a command-line tool's runs.
    pub call_timeout: Option<f64>,
    /// Called after every step ([`SimulateOptions::with_step_finished`]).
    #[serde(skip)]
    pub step_finished: Option<StepFinished>,
    /// Called after every FMI call ([`SimulateOptions::with_fmi_call_logger`]).
    #[serde(skip)]
    pub fmi_call_logger: Option<FmiCallLogger>,
}

/// A step callback: told the progress and the rows so far after each step, it continues the
/// run or ends it ([`ControlFlow::Break`]: the rows so far are the result,
/// [`Outcome::stopped_early`]).
#[derive(Clone)]
pub struct StepFinished(pub Arc<StepFn>);

/// The closure of a [`StepFinished`].
pub type StepFn = dyn Fn(&StepDone) -> ControlFlow<()> + Send + Sync;

/// An FMI call logger: told every FMI call of every instance ([`FmiCall`]: instance,
/// function, status).
#[derive(Clone)]
pub struct FmiCallLogger(pub CallLogger);

/// Callbacks compare equal when they are the same closure.
macro_rules! callback_traits {
    ($t:ident) => {
        impl std::fmt::Debug for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(concat!(stringify!($t), "(..)"))
            }
        }
        impl PartialEq for $t {
            fn eq(&self, other: &$t) -> bool {
                Arc::ptr_eq(&self.0, &other.0)
            }
        }
    };
}
callback_traits!(StepFinished);
callback_traits!(FmiCallLogger);

impl SimulateOptions {
    /// These options with `f` called after every step (progress, early stop).
    pub fn with_step_finished(
        mut self,
        f: impl Fn(&StepDone) -> ControlFlow<()> + Send + Sync + 'static,
    ) -> SimulateOptions {
        self.step_finished = Some(StepFinished(Arc::new(f)));
        self
    }

    /// These options with `f` called after every FMI call of every instance.
    pub fn with_fmi_call_logger(
        mut self,
        f: impl Fn(&FmiCall) + Send + Sync + 'static,
    ) -> SimulateOptions {
        self.fmi_call_logger = Some(FmiCallLogger(Arc::new(f)));
        self
    }
}

/// How a paced run is paced (crate::pacing, crate::realtime_rights).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Realtime {
    /// Real-time factor target: simulated / wall time.
    pub rtf: f64,
    pub on_overrun: OnOverrun,
    /// Spin this long before each deadline instead of sleeping to it \[us\]; None: the whole
    /// wait (the loop never sleeps; crate::cosim::paced resolves it).
    pub spin_us: Option<f64>,
    /// SCHED_FIFO priority of the loop thread.
    pub priority: Option<i32>,
    /// The CPU to pin the loop thread to.
    pub cpu: Option<usize>,
}

impl Default for Realtime {
    fn default() -> Realtime {
        Realtime {
            rtf: 1.0,
            on_overrun: OnOverrun::Continue,
            spin_us: None,
            priority: None,
            cpu: None,
        }
    }
}

impl Realtime {
    /// The engine's pacing of these options.
    pub fn pace(&self) -> Pace<'static> {
        Pace {
            rtf: self.rtf,
            on_overrun: self.on_overrun,
            spin_ns: self.spin_us.map(|us| (us * 1e3).round() as u64),
            rights: Request {
                priority: self.priority,
                cpu: self.cpu,
            },
            live: None,
        }
    }
}

/// Whether `path` names an SSP system (`.ssd` or `.ssp`) rather than an FMU.
fn is_system(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssd") || e.eq_ignore_ascii_case("ssp"))
}

/// The step of a run of `sys` when the options give none: the DefaultExperiment stepSize of
/// its FMU (a system: the smallest of its FMUs'), else (stop - start) / [`DEFAULT_STEPS`].
pub fn default_step(sys: &System, start: f64, stop: f64) -> f64 {
    sys.components
        .iter()
        .filter_map(|c| c.fmu.info.default_experiment.as_ref()?.step_size)
        .filter(|h| h.is_finite() && *h > 0.0)
        .reduce(f64::min)
        .unwrap_or((stop - start) / f64::from(DEFAULT_STEPS))
}

/// A wall time of the options in seconds, checked.
fn seconds(option: &'static str, s: Option<f64>) -> Result<Option<Duration>, Error> {
    s.map(|x| {
        Duration::try_from_secs_f64(x)
            .ok()
            .filter(|d| !d.is_zero())
            .ok_or_else(|| Error::options(option, x, "must be a positive number of seconds"))
    })
    .transpose()
}

/// Rows per kept row for `output_interval` at step `h`: a whole multiple of the step.
fn rows_per_output(interval: Option<f64>, h: f64) -> Result<usize, Error> {
    let Some(dt) = interval else {
        return Ok(1);
    };
    let k = (dt / h).round();
    if !(dt.is_finite() && k >= 1.0 && ((dt / h) - k).abs() <= 1e-9 * k) {
        return Err(Error::options(
            "output_interval",
            dt,
            format!("must be a whole multiple of the step {h} s (or be left out: every step)"),
        ));
    }
    Ok(k as usize)
}

/// Load `path` (an FMU or an SSP system), apply the start values and run it (module doc).
/// An error before the first step is `Err`; one while stepping is `Outcome::error`, with the
/// rows so far.
pub fn simulate(path: &Path, options: &SimulateOptions) -> Result<Outcome, Error> {
    let system = is_system(path);
    let mut sys = if system {
        System::load(ssp::read(path)?)?
    } else {
        System::single(path)?
    };
    for (name, value) in &options.start_values {
        if system {
            sys.set_text(&format!("{name}={value}"))?;
        } else {
            sys.components[0]
                .set_text(name, value)
                .map_err(|e| Error::StartValue {
                    assignment: format!("{name}={value}"),
                    instance: None,
                    variable: Some(name.clone()),
                    message: e.to_string(),
                })?;
        }
    }
    let start = options.start_time.or(sys.start_time).unwrap_or(0.0);
    let stop = options.stop_time.or(sys.stop_time).unwrap_or(start + 1.0);
    let step = options
        .step_size
        .unwrap_or_else(|| default_step(&sys, start, stop));
    let naming = if system {
        Naming::Prefixed
    } else {
        Naming::Plain
    };
    let keep = rows_per_output(options.output_interval, step)?;
    if let Some(names) = &options.output {
        let recorded = cosim::columns(&sys, naming);
        if let Some(n) = names.iter().find(|n| !recorded.contains(n)) {
            return Err(Error::Recording {
                column: n.clone(),
                message: format!(
                    "output {n:?} is not a recorded output of {}; the recorded ones are {}",
                    path.display(),
                    recorded[1..].join(", ")
                ),
            });
        }
    }
    let cfg = cosim::Config {
        start,
        stop,
        step,
        jacobi: options.jacobi,
        pace: options.realtime.as_ref().map(Realtime::pace),
        naming,
        echo_log: options.echo_log,
        step_finished: options
            .step_finished
            .as_ref()
            .map(|f| &*f.0 as &cosim::OnStep),
        fmi_call_logger: options.fmi_call_logger.as_ref().map(|l| l.0.clone()),
        timeout: seconds("timeout", options.timeout)?,
        limits: &options.limits,
        step_timeout: seconds("call_timeout", options.call_timeout)?,
        on_hang: None,
    };
    let mut outcome = cosim::run(&sys, &cfg)?;
    if keep > 1 {
        outcome.recording = outcome.recording.every(keep);
    }
    if let Some(names) = &options.output {
        outcome.recording = outcome.recording.select(names)?;
    }
    Ok(outcome)
}
