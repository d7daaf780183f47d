//! Fixed-step co-simulation of a [`System`] (FMI 2.0 section 4.2.2, the master's loop).
//!
//! One engine for FMI 2.0 and FMI 3.0 instances (crate::fmu::AnyInstance), mixed in one
//! system. Communication points t_n = t0 + n h (computed, never accumulated), n = 0..N with
//! N = floor((t_stop - t0) / h + 1e-9). Initialization: the experiment's t0 and t_stop
//! (fmi2SetupExperiment, or fmi3EnterInitializationMode's arguments), parameters and input
//! start values set, initialization mode entered on every instance in execution order;
//! with FMI 3.0 instances in the system, then in execution order each FMI 3.0 instance's
//! inputs set from the outputs of the instances before it and every instance's outputs read
//! (so a downstream FMI 3.0 FMU sees its upstream's initial outputs, a camera frame included,
//! before it leaves initialization mode; FMI 2.0 inputs keep their start values until the
//! first step, as before); initialization mode left in execution order, outputs read at t0.
//! Each step:
//! - Gauss-Seidel (default): for each instance in execution order, set its connected inputs
//!   from the latest outputs, fmi2DoStep(t_n, h), read its outputs; an upstream instance's new
//!   outputs reach a downstream one in the same step, a feedback connection one step later.
//! - Jacobi: set every instance's inputs from the outputs at t_n, step all, read all.
//!
//! One row is recorded at t0 and after every step (wiring.rs: time, then every
//! Real/Integer/Boolean output of every component in .ssd order and variable order). After
//! each read of an instance's outputs, a diverged output (crate::divergence) or one past its
//! interlock range (crate::interlock) stops the run, as does a failing call; the rows recorded
//! so far are kept and the error says which instance, which call or output, at what time.
//!
//! A paced run ([`Config::pace`]) waits for each step's wall-clock release (crate::pacing)
//! with the rights of crate::realtime_rights held from instantiation to the end of the loop,
//! and reports its deadlines (crate::deadline_report, paced.rs); the values it computes are
//! those of an unpaced run.

mod paced;
pub mod watchdog;
mod wiring;

use std::ops::ControlFlow;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::deadline_report::DeadlineReport;
use crate::divergence;
use crate::error::Error;
use crate::fmu::instance::CallError;
use crate::fmu::logger::CallLogger;
use crate::fmu::{AnyInstance, VarType};
use crate::interlock::{self, Limit, Ranges};
use crate::pacing::OnOverrun;
use crate::realtime_rights;
pub use crate::recording::Recording;
use crate::system::System;
use paced::Paced;
use watchdog::{Call, Shared};
pub use watchdog::{Hang, EXIT_HUNG};
use wiring::{read_outputs, record, set_inputs, wire, InputValues, Io, Scratch};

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

/// The names of the columns a run of `sys` records (`time` first).
pub fn columns(sys: &System, naming: Naming) -> Vec<String> {
    wire(sys, naming).1
}

/// Number of steps of a run from `start` to `stop` with step `h`.
pub fn step_count(start: f64, stop: f64, h: f64) -> u64 {
    (((stop - start) / h) + 1e-9).floor().max(0.0) as u64
}

/// Run `sys` with `cfg`. An error before the first step (instantiation, parameters,
/// initialization) is `Err`; an error while stepping ends the run with `Outcome::error`.
pub fn run(sys: &System, cfg: &Config) -> Result<Outcome, Error> {
    run_recycling(sys, cfg, Vec::new())
}

/// [`run`], recording into `buffer` (the `data` of an earlier recording no longer needed):
/// its memory is already mapped, so a run of trials does not pay the page faults of a fresh
/// allocation each time.
pub fn run_recycling(sys: &System, cfg: &Config, buffer: Vec<f64>) -> Result<Outcome, Error> {
    check_times(cfg)?;
    let (io, columns) = wire(sys, cfg.naming);
    let outputs: Vec<&[u32]> = io.iter().map(|x| x.out_real.as_slice()).collect();
    let ranges = Ranges::of(sys, &outputs, cfg.limits)?;
    // memory and priority before the FMUs start their threads (which inherit the priority),
    // the pinning when the loop starts (paced.rs); all held until the run returns
    let mut paced = cfg
        .pace
        .as_ref()
        .map(|p| Paced::acquire(p, cfg.step))
        .transpose()?;
    let shared = Shared::new();
    let rec = Mutex::new(Recording::reusing(
        buffer,
        columns,
        step_count(cfg.start, cfg.stop, cfg.step) as usize + 1,
    ));
    let site_of = |i: usize, t: f64| site(sys, i, &format!("t = {t} s"));
    let (begin, ended, coupled_error) = std::thread::scope(|scope| {
        let watcher = cfg.step_timeout.map(|timeout| {
            let (shared, rec, site_of) = (&shared, &rec, &site_of);
            scope.spawn(move || watchdog::watch(shared, timeout, rec, site_of, cfg.on_hang))
        });
        let result = (|| {
            let mut coupled = Coupled {
                sys,
                inst: instantiate(sys, cfg)?,
                io,
                ranges,
                scratch: Scratch::default(),
                watch: cfg.step_timeout.map(|_| &shared),
            };
            coupled.initialize(cfg.start)?;
            let steps = step_count(cfg.start, cfg.stop, cfg.step);
            record(&mut lock(&rec), cfg.start, &coupled.io);
            if let Some(p) = paced.as_mut() {
                p.start(cfg.start, cfg.step, steps);
            }
            let begin = Instant::now();
            let ended = step_loop(&mut coupled, cfg, &rec, steps, &mut paced, begin);
            Ok::<_, Error>((begin, ended))
        })();
        shared.finish();
        if let Some(w) = watcher {
            w.thread().unpark();
        }
        match result {
            Ok((b, ended)) => (b, ended, None),
            Err(e) => (Instant::now(), Ended::default(), Some(e)),
        }
    });
    if let Some(e) = coupled_error {
        return Err(e);
    }
    let rec = rec.into_inner().unwrap_or_else(|p| p.into_inner());
    let wall_s = begin.elapsed().as_secs_f64();
    let pacing = paced.and_then(|p| p.report(cfg.step));
    let Ended {
        steps: done,
        mut error,
        stopped_early,
    } = ended;
    if let Some(e) = error.as_mut() {
        e.append(format_args!(
            "\nthe run stopped; {} rows up to t = {} s are kept",
            rec.rows(),
            cfg.start + done as f64 * cfg.step
        ));
    }
    Ok(Outcome {
        system: sys.name.clone(),
        step: cfg.step,
        recording: rec,
        error,
        stopped_early,
        wall_s,
        steps: done,
        pacing,
    })
}

/// The step is a positive finite number and the stop time not before the start time.
fn check_times(cfg: &Config) -> Result<(), Error> {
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

/// Instantiate every component in .ssd order, set up the experiment and set its parameters.
fn instantiate(sys: &System, cfg: &Config) -> Result<Vec<AnyInstance>, Error> {
    let mut inst: Vec<AnyInstance> = Vec::with_capacity(sys.components.len());
    for c in &sys.components {
        let mut i = AnyInstance::new(c.fmu.clone(), &c.name, cfg.echo_log, false)?;
        i.set_call_logger(cfg.fmi_call_logger.clone());
        let at = "setup";
        let failed = |e: CallError, message: String| Error::Call {
            instance: c.name.clone(),
            call: e.call.to_string(),
            time: Some(cfg.start),
            message,
        };
        i.setup_experiment(cfg.start, Some(cfg.stop)).map_err(|e| {
            let m = format!("instance {:?}: {e} ({at})", c.name);
            failed(e, m)
        })?;
        for (vr, name, value) in &c.parameters {
            i.set_value(*vr, value).map_err(|e| {
                let m = format!("instance {:?}: setting {name} = {value}: {e}", c.name);
                failed(e, m)
            })?;
        }
        inst.push(i);
    }
    Ok(inst)
}

/// The instances of a run and the values moving between them (wiring.rs).
struct Coupled<'a> {
    sys: &'a System,
    inst: Vec<AnyInstance>,
    io: Vec<Io>,
    ranges: Ranges,
    scratch: Scratch,
    /// The watchdog's beats, when the run has a step timeout.
    watch: Option<&'a Shared>,
}

/// The recording, whether or not a watchdog thread panicked while holding it.
fn lock(rec: &Mutex<Recording>) -> std::sync::MutexGuard<'_, Recording> {
    rec.lock().unwrap_or_else(|p| p.into_inner())
}

impl Coupled<'_> {
    /// Tell the watchdog that `call` of instance `i` starts at `t`.
    fn beat(&self, i: usize, call: Call, t: f64) {
        if let Some(w) = self.watch {
            w.beat(i, call, t);
        }
    }

    /// Enter initialization mode on every instance in execution order; in a system with FMI
    /// 3.0 instances then, in that order, set each FMI 3.0 instance's inputs from the
    /// instances before it and read every instance's outputs, so an upstream output reaches a
    /// downstream FMI 3.0 input before fmi3ExitInitializationMode (a feedback input, and every
    /// FMI 2.0 input, keeps its start value until the first step, as the FMI 2.0 engine has
    /// always done); exit initialization mode in execution order, then read and check the
    /// outputs at `t0`.
    fn initialize(&mut self, t0: f64) -> Result<(), Error> {
        let at = format!("initialization (t = {t0} s)");
        for &i in &self.sys.order {
            self.beat(i, Call::Initialize, t0);
            self.inst[i]
                .enter_initialization_mode()
                .map_err(|e| self.call_error(i, e, &at, t0))?;
        }
        if self.inst.iter().any(AnyInstance::is_fmi3) {
            self.settle_initial_values(&at, t0)?;
        }
        for &i in &self.sys.order {
            self.beat(i, Call::Initialize, t0);
            self.inst[i]
                .exit_initialization_mode()
                .map_err(|e| self.call_error(i, e, &at, t0))?;
        }
        for &i in &self.sys.order {
            self.read(i, t0, &|| at.clone())?;
        }
        Ok(())
    }

    /// In initialization mode, pass connected values to the FMI 3.0 instances until they
    /// settle: in execution order each FMI 3.0 instance gets the values of its inputs whose
    /// source was read in this or an earlier pass (only when they differ from what it was last
    /// given), then its outputs are read; passes repeat until one gives no instance new
    /// values. A loop of initial values (the tracker's first readout window feeds the plant,
    /// whose reference frame feeds the tracker) thus reaches every instance, with at most one
    /// pass more than the instances in it. FMI 2.0 instances keep their inputs' start values
    /// until the first step, as before.
    fn settle_initial_values(&mut self, at: &str, t0: f64) -> Result<(), Error> {
        let n = self.inst.len();
        let mut ready = vec![false; n];
        let mut given: Vec<Option<InputValues>> = vec![None; n];
        for _pass in 0..=n {
            let mut changed = false;
            for &i in &self.sys.order {
                if self.inst[i].is_fmi3() {
                    let now = InputValues::of(&self.io, i, &ready);
                    if given[i].as_ref() != Some(&now) {
                        set_inputs(
                            &mut self.inst[i],
                            &self.io,
                            i,
                            &mut self.scratch,
                            Some(&ready),
                        )
                        .map_err(|e| self.call_error(i, e, at, t0))?;
                        given[i] = Some(now);
                        changed = true;
                    }
                }
                read_outputs(&mut self.inst[i], &mut self.io[i])
                    .map_err(|e| self.call_error(i, e, at, t0))?;
                ready[i] = true;
            }
            if !changed {
                return Ok(());
            }
        }
        Err(Error::system(
            &self.sys.file,
            format!(
                "{at}: the values connected between the FMI 3.0 instances did not settle after \
                 {} passes (an output's initial value depends on an input fed back from it); \
                 break the loop of initial values in the .ssd",
                n + 1
            ),
        ))
    }

    /// One Gauss-Seidel step: per instance in execution order, set its inputs from the latest
    /// outputs, step it, read and check its outputs.
    fn gauss_seidel(&mut self, t: f64, h: f64, at: &dyn Fn() -> String) -> Result<(), Error> {
        for &i in &self.sys.order {
            self.beat(i, Call::SetInputs, t);
            set_inputs(&mut self.inst[i], &self.io, i, &mut self.scratch, None)
                .and_then(|_| {
                    self.beat(i, Call::DoStep, t);
                    self.inst[i].do_step(t, h)
                })
                .map_err(|e| self.call_error(i, e, &at(), t))?;
            self.beat(i, Call::GetOutputs, t);
            self.read(i, t + h, at)?;
        }
        Ok(())
    }

    /// One Jacobi step: set every instance's inputs from the outputs at t, step all, then read
    /// and check all.
    fn jacobi(&mut self, t: f64, h: f64, at: &dyn Fn() -> String) -> Result<(), Error> {
        for &i in &self.sys.order {
            self.beat(i, Call::SetInputs, t);
            set_inputs(&mut self.inst[i], &self.io, i, &mut self.scratch, None)
                .map_err(|e| self.call_error(i, e, &at(), t))?;
        }
        for &i in &self.sys.order {
            self.beat(i, Call::DoStep, t);
            self.inst[i]
                .do_step(t, h)
                .map_err(|e| self.call_error(i, e, &at(), t))?;
        }
        for &i in &self.sys.order {
            self.beat(i, Call::GetOutputs, t);
            self.read(i, t + h, at)?;
        }
        Ok(())
    }

    /// Read instance `i`'s outputs (those of simulated time `t`) and check them.
    fn read(&mut self, i: usize, t: f64, at: &dyn Fn() -> String) -> Result<(), Error> {
        read_outputs(&mut self.inst[i], &mut self.io[i])
            .map_err(|e| self.call_error(i, e, &at(), t))?;
        match check_outputs(self.sys, i, &self.io[i], self.ranges.of_instance(i), t, at) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// The error of a failed call of instance `i` at simulated time `t`.
    fn call_error(&self, i: usize, e: CallError, at: &str, t: f64) -> Error {
        Error::Call {
            instance: self.sys.components[i].name.clone(),
            call: e.call.to_string(),
            time: Some(t),
            message: format!("{}: {e}", site(self.sys, i, at)),
        }
    }
}

/// How the stepping ended: the steps done, the error that stopped it early, whether the step
/// callback did.
#[derive(Default)]
struct Ended {
    steps: u64,
    error: Option<Error>,
    stopped_early: bool,
}

impl Ended {
    fn failed(steps: u64, e: Error) -> Ended {
        Ended {
            steps,
            error: Some(e),
            stopped_early: false,
        }
    }
}

/// Take the `steps` steps, recording after each (the stepping began at `begin`).
fn step_loop(
    c: &mut Coupled,
    cfg: &Config,
    rec: &Mutex<Recording>,
    steps: u64,
    paced: &mut Option<Paced>,
    begin: Instant,
) -> Ended {
    for k in 0..steps {
        let t = cfg.start + k as f64 * cfg.step;
        let at = || format!("t = {t} s (step {k}, h = {} s)", cfg.step);
        let stepped = if cfg.jacobi {
            c.jacobi(t, cfg.step, &at)
        } else {
            c.gauss_seidel(t, cfg.step, &at)
        };
        if let Err(e) = stepped {
            return Ended::failed(k, e);
        }
        let done = k + 1;
        let end = cfg.start + done as f64 * cfg.step;
        let mut rows = lock(rec);
        record(&mut rows, end, &c.io);
        if let Some(f) = cfg.step_finished {
            let flow = f(&StepDone {
                steps: done,
                of: steps,
                time: end,
                recording: &rows,
            });
            if flow.is_break() {
                return Ended {
                    steps: done,
                    error: None,
                    stopped_early: true,
                };
            }
        }
        drop(rows);
        if let Some(p) = paced.as_mut() {
            if let Err(e) = p.end_step(k) {
                return Ended::failed(done, e);
            }
        }
        if let Some(limit) = cfg.timeout {
            if begin.elapsed() > limit {
                let seconds = limit.as_secs_f64();
                return Ended::failed(
                    done,
                    Error::Timeout {
                        seconds,
                        message: format!(
                            "the run took longer than its timeout of {seconds} s of wall time \
                             (t = {end} s of {} s); give it a longer timeout or none",
                            cfg.stop
                        ),
                    },
                );
            }
        }
    }
    Ended {
        steps,
        error: None,
        stopped_early: false,
    }
}

/// Where a message is about: `FMU NAME (FILE) at WHEN`.
fn site(sys: &System, i: usize, at: &str) -> String {
    format!(
        "FMU {} ({}) at {at}",
        sys.components[i].name,
        sys.components[i].fmu.source.display()
    )
}

/// The first Real output of instance `i` that diverged (crate::divergence) or tripped its
/// interlock (crate::interlock), as the message that stops the run; None when all are fine.
fn check_outputs(
    sys: &System,
    i: usize,
    io: &Io,
    range: &[(f64, f64)],
    t: f64,
    at: &dyn Fn() -> String,
) -> Option<Error> {
    let j = io
        .real
        .iter()
        .zip(range)
        .position(|(&x, &r)| divergence::diverged(x) || interlock::trips(x, r))?;
    let c = &sys.components[i];
    let vr = io.out_real[j];
    let var = c.fmu.by_reference(vr, VarType::Real);
    let name = var.map_or_else(|| format!("with value reference {vr}"), |v| v.name.clone());
    let x = io.real[j];
    let at = site(sys, i, &at());
    let message = if divergence::diverged(x) {
        divergence::message(&at, &name, x)
    } else {
        let unit = var.and_then(|v| v.unit.clone()).unwrap_or_default();
        interlock::message(&at, &name, &unit, x, range[j])
    };
    Some(Error::Output {
        instance: c.name.clone(),
        variable: name,
        time: Some(t),
        value: x,
        message,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_count_uses_t0_plus_n_h() {
        assert_eq!(step_count(0.0, 1.0, 1.0 / 1024.0), 1024);
        assert_eq!(step_count(0.0, 41.18, 1.0 / 1024.0), 42168);
        assert_eq!(step_count(0.0, 0.3, 0.1), 3); // 0.3/0.1 = 2.9999999999999996
        assert_eq!(step_count(1.0, 1.0, 0.1), 0);
    }
}
