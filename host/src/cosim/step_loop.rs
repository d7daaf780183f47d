//! The step loop of a run: the steps from the start time to the stop time, a row recorded
//! after each, and the ways the stepping ends before its last step.
//!
//! Rule: step k goes from t0 + k h to t0 + (k + 1) h; after it the row of its end is recorded
//! and the step callback is told; the stepping ends early at a failed step (the rows before
//! it kept), or, once the step's row is recorded, when the callback breaks, at a missed
//! deadline under the overrun policy Stop, or past the run's timeout.

use std::sync::Mutex;
use std::time::Instant;

use super::config::{Config, StepDone};
use super::coupled::Coupled;
use super::lock;
use super::paced::Paced;
use super::wiring::record;
use crate::error::Error;
use crate::recording::Recording;

/// How the stepping ended: the steps done, the error that stopped it early, whether the step
/// callback did.
#[derive(Default)]
pub(super) struct Ended {
    pub steps: u64,
    pub error: Option<Error>,
    pub stopped_early: bool,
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
pub(super) fn step_loop(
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
