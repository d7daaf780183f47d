//! The wall-clock side of a paced run: the period h / rtf checked and the rights of
//! crate::realtime_rights acquired before instantiation (memory and priority; the threads the
//! FMUs start inherit the priority), the spin resolved (crate::spin_policy: it depends on the
//! priority granted), the loop thread pinned when the loop starts, a
//! crate::pacing::Pacer releasing each step, and the deadline report at the end. The rights
//! are given back when this is dropped.

use super::Pace;
use crate::deadline_report::DeadlineReport;
use crate::error::Error;
use crate::monotonic_clock::MonotonicClock;
use crate::pacing::{self, Next, Pacer};
use crate::realtime_rights::{self, Granted, Request};
use crate::spin_policy::{self, RtThrottle};

/// A paced run's pacer and the rights it holds.
pub(super) struct Paced<'a> {
    pace: &'a Pace<'a>,
    period_ns: f64,
    /// The spin before each deadline \[ns\] (crate::spin_policy).
    spin_ns: u64,
    granted: Granted,
    pacer: Option<Pacer<MonotonicClock>>,
}

impl<'a> Paced<'a> {
    /// Check `pace` for steps of `h` \[s\] and acquire memory locking and the priority (not
    /// yet the CPU).
    pub fn acquire(pace: &'a Pace<'a>, h: f64) -> Result<Paced<'a>, Error> {
        let period_ns = pacing::period_ns(h, pace.rtf)?;
        realtime_rights::check(&pace.rights)?;
        let mut granted = realtime_rights::acquire(&Request {
            cpu: None,
            ..pace.rights
        });
        let fifo = granted.rights.fifo_priority.is_some();
        let (spin_ns, note) =
            spin_policy::spin_ns(pace.spin_ns, period_ns, fifo, RtThrottle::current());
        granted.rights.notes.extend(note);
        Ok(Paced {
            pace,
            period_ns,
            spin_ns,
            granted,
            pacer: None,
        })
    }

    /// The loop starts now: pin the calling thread, release step 0.
    pub fn start(&mut self, t0: f64, h: f64, steps: u64) {
        self.granted.pin(self.pace.rights.cpu);
        self.pacer = Some(Pacer::start(
            MonotonicClock::new(self.spin_ns),
            self.period_ns,
            t0,
            h,
            steps,
            self.pace.on_overrun,
        ));
    }

    /// Step `k` has done its work: wait for the next release; the error when the step
    /// missed its deadline under [`OnOverrun::Stop`](crate::pacing::OnOverrun::Stop).
    pub fn end_step(&mut self, k: u64) -> Result<(), Error> {
        let Some(p) = self.pacer.as_mut() else {
            return Ok(());
        };
        if let Next::Stop(m) = p.end_step(k) {
            return Err(Error::DeadlineMissed {
                step: m.step,
                time_s: m.time_s,
                message: format!(
                    "deadline missed at step {} (t = {} s): it ended {:.1} us after its \
                     deadline (period {:.4} us); the run is stopped as the overrun policy \
                     Stop asks (Continue counts the misses and goes on)",
                    m.step,
                    m.time_s,
                    m.late_us,
                    p.period() * 1e-3
                ),
            });
        }
        let done = k + 1;
        if let Some(live) = self.pace.live {
            if done.is_multiple_of(256) {
                live(done, p.missed, p.worst_lateness as f64 * 1e-3);
            }
        }
        Ok(())
    }

    /// The deadline report of the loop with steps of `h` \[s\] (trial 0; its spin is at most the
    /// period: the whole wait); the rights are given back.
    pub fn report(self, h: f64) -> Option<DeadlineReport> {
        let pacer = self.pacer.as_ref()?;
        Some(DeadlineReport::of(
            pacer,
            0,
            h,
            self.pace.rtf,
            self.pace.on_overrun,
            (self.spin_ns as f64).min(self.period_ns) * 1e-3,
            self.granted.rights.clone(),
        ))
    }
}
