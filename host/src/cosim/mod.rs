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
//!
//! The parts: config.rs (a run's settings and its outcome), coupled.rs (the instances:
//! instantiation, initialization and one step), step_loop.rs (the steps and how the stepping
//! ends), checks.rs (the output checks after each read), wiring.rs (the values between the
//! instances and the rows), paced.rs and watchdog.rs; this file wires them into [`run`].

mod checks;
mod config;
mod coupled;
mod paced;
mod step_loop;
pub mod watchdog;
mod wiring;

use std::sync::Mutex;
use std::time::Instant;

use crate::error::Error;
use crate::interlock::Ranges;
pub use crate::recording::Recording;
use crate::system::System;
use checks::site;
use config::check_times;
pub use config::{Config, Naming, OnStep, Outcome, Pace, Pacing, StepDone};
use coupled::{instantiate, Coupled};
use paced::Paced;
use step_loop::{step_loop, Ended};
use watchdog::Shared;
pub use watchdog::{Hang, EXIT_HUNG};
use wiring::{record, wire, Scratch};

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

/// The recording, whether or not a watchdog thread panicked while holding it.
fn lock(rec: &Mutex<Recording>) -> std::sync::MutexGuard<'_, Recording> {
    rec.lock().unwrap_or_else(|p| p.into_inner())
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
