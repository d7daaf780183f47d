//! What a run is asked to do and what it gives back: the settings of one run ([`Config`],
//! its pacing [`Pace`], its column [`Naming`]), what the step callback is told ([`StepDone`])
//! and the run's result ([`Outcome`]).
//!
//! Rule: a run's times are checked before anything is instantiated: the step is a positive
//! finite number of seconds and the stop time is not before the start time.

use std::ops::ControlFlow;
use std::time::Duration;

use super::watchdog::Hang;
use crate::deadline_report::DeadlineReport;
use crate::error::Error;
use crate::fmu::logger::CallLogger;
use crate::interlock::Limit;
use crate::pacing::OnOverrun;
use crate::realtime_rights;
use crate::recording::Recording;

/// How results columns are named.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Naming {
    /// `INSTANCE.VARIABLE` (systems).
    Prefixed,
    /// `VARIABLE` (a single FMU, as `fmpy simulate` writes).
    Plain,
}

/// Settings of one simulation run.
pub struct Config<'a> {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub jacobi: bool,
    /// Pace the steps to the wall clock (None: as fast as they go).
    pub pace: Option<Pace<'a>>,
    pub naming: Naming,
    /// Print the FMUs' warnings and errors to stderr as they come.
    pub echo_log: bool,
    /// Called after each step (the row of its end recorded) with the progress and the rows so
    /// far; [`ControlFlow::Break`] ends the run there (the rows so far are kept,
    /// [`Outcome::stopped_early`]).
    pub step_finished: Option<&'a OnStep<'a>>,
    /// Called after every FMI call that an instance makes (crate::fmu::logger::FmiCall).
    pub fmi_call_logger: Option<CallLogger>,
    /// The wall time the stepping may take; past it the run ends after the step in progress
    /// with [`Error::Timeout`] in [`Outcome::error`], the rows so far kept. None: no limit.
    pub timeout: Option<Duration>,
    /// Interlock limits set by the user, on top of the ranges the FMUs declare.
    pub limits: &'a [Limit],
    /// The longest wall time one FMU call may take; past it the run is hung and the process
    /// ends after [`Config::on_hang`] (watchdog.rs). None: no limit.
    pub step_timeout: Option<Duration>,
    /// Called with the message and the rows so far when a call hangs.
    pub on_hang: Option<&'a (dyn Fn(Hang) + Sync)>,
}

/// The step callback of [`Config::step_finished`].
pub type OnStep<'f> = dyn Fn(&StepDone) -> ControlFlow<()> + Sync + 'f;

/// What [`Config::step_finished`] is told after each step.
pub struct StepDone<'r> {
    /// Steps done.
    pub steps: u64,
    /// Steps of the whole run.
    pub of: u64,
    /// The simulated time at the end of the step \[s\].
    pub time: f64,
    /// The rows recorded so far, this step's last.
    pub recording: &'r Recording,
}

/// How a paced run is paced (crate::pacing).
#[derive(Clone, Copy)]
pub struct Pace<'a> {
    /// Real-time factor target (1 = wall clock).
    pub rtf: f64,
    pub on_overrun: OnOverrun,
    /// Spin before each deadline \[ns\] (crate::monotonic_clock); None: the whole wait
    /// (crate::cosim::paced).
    pub spin_ns: Option<u64>,
    /// SCHED_FIFO priority and CPU asked for the loop thread.
    pub rights: realtime_rights::Request,
    /// Called every 256 steps with (steps done, deadlines missed, worst release lateness \[us\]).
    pub live: Option<&'a (dyn Fn(u64, u64, f64) + Sync)>,
}

/// The deadline report of a paced run.
pub type Pacing = DeadlineReport;

/// What a run produced: the rows up to the end or to the failing step.
pub struct Outcome {
    /// The system's name (an FMU alone: its model identifier).
    pub system: String,
    /// The communication step \[s\].
    pub step: f64,
    pub recording: Recording,
    /// The mid-run error, if one stopped the run early: [`Error::Call`] (an FMU call failed),
    /// [`Error::Output`] (an output diverged or tripped its interlock), [`Error::DeadlineMissed`]
    /// (a missed deadline under the overrun policy Stop), [`Error::Timeout`].
    pub error: Option<Error>,
    /// The step callback ([`Config::step_finished`]) ended the run before its stop time.
    pub stopped_early: bool,
    pub wall_s: f64,
    pub steps: u64,
    pub pacing: Option<Pacing>,
}

/// The step is a positive finite number and the stop time not before the start time.
pub(super) fn check_times(cfg: &Config) -> Result<(), Error> {
    if cfg.step.is_nan() || cfg.step <= 0.0 || !cfg.step.is_finite() {
        return Err(Error::options(
            "step",
            cfg.step,
            "the communication step must be a positive number of seconds",
        ));
    }
    if cfg.stop.is_nan() || cfg.start.is_nan() || cfg.stop < cfg.start {
        return Err(Error::options(
            "stop",
            cfg.stop,
            format!(
                "the stop time is before the start time {}; give a stop time at or after it",
                cfg.start
            ),
        ));
    }
    Ok(())
}
