//! Pacing of the stepping loop to a clock with absolute deadlines (a run with
//! [`crate::SimulateOptions::realtime`] or [`crate::cosim::Config::pace`]).
//!
//! The wall period is P = h / rtf (h the communication step, rtf the real-time factor target:
//! 1 = wall clock, 0.5 = half speed). With r0 the clock when the loop starts, step k (0-based)
//! is released at r_k = r0 + k P and its deadline is r_(k+1): every instant is computed from
//! r0 and k, never accumulated, so a late step does not shift the later ones. After step k:
//! - it *missed* its deadline when the clock reads past r_(k+1) as it ends; the next step is
//!   then released at once (no step is skipped: the simulated time stays t0 + n h), and with
//!   [`OnOverrun::Stop`] the run ends there instead;
//! - otherwise the loop sleeps until r_(k+1) ([`Clock::sleep_until`]).
//!
//! Per step it keeps the compute time (release to end of the step's work) and the release
//! lateness of the next step (the clock when it starts minus r_(k+1)); crate::deadline_report
//! summarises them. The clock is a trait so that the rules are tested against a fake one.

use crate::error::Error;

/// Nanoseconds on a monotonic clock from an arbitrary origin.
pub type Nanos = u64;

/// A monotonic clock the pacer reads and sleeps on.
pub trait Clock {
    /// The current instant.
    fn now(&mut self) -> Nanos;
    /// Return at `deadline` or soon after (at once when it has passed).
    fn sleep_until(&mut self, deadline: Nanos);
}

/// What a paced run does when a step misses its deadline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OnOverrun {
    /// Count it and release the next step at once.
    #[default]
    Continue,
    /// End the run at the first miss (the rows so far are kept, as after an interlock).
    Stop,
}

/// One missed deadline.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Miss {
    /// The step (0-based) that ended late.
    pub step: u64,
    /// The simulated time at the end of that step \[s\].
    pub time_s: f64,
    /// How long after its deadline it ended \[us\].
    pub late_us: f64,
}

/// How many misses [`Pacer`] keeps in detail (the first ones).
pub const FIRST_MISSES: usize = 10;

/// What the loop does after a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Next {
    /// Go on with the next step.
    Go,
    /// Stop the run: this step missed its deadline under [`OnOverrun::Stop`].
    Stop(Miss),
}

/// The pacer of one run (module doc).
pub struct Pacer<C: Clock> {
    clock: C,
    /// The wall period P \[ns\] (fractional: the deadlines are rounded, not the period).
    period: f64,
    /// The simulated start time and communication step (for the times of the misses).
    t0: f64,
    h: f64,
    policy: OnOverrun,
    r0: Nanos,
    /// When the current step started (its release, or later when released late).
    started: Nanos,
    /// Per finished step: compute time and the release lateness of the step after it \[ns\].
    pub compute: Vec<Nanos>,
    pub lateness: Vec<Nanos>,
    /// Missed deadlines: count, the first [`FIRST_MISSES`], the longest run in a row.
    pub missed: u64,
    pub first_misses: Vec<Miss>,
    pub longest_run: u64,
    /// The largest release lateness so far \[ns\].
    pub worst_lateness: Nanos,
    run: u64,
    /// Clock at the last step's end or release (the wall time of the loop is this - r0).
    last: Nanos,
}

impl<C: Clock> Pacer<C> {
    /// A pacer of wall period `period_ns` (h / rtf, [`period_ns`]), for `steps` steps of size
    /// `h` from `t0`; the loop starts now (r0 = the clock).
    pub fn start(
        mut clock: C,
        period_ns: f64,
        t0: f64,
        h: f64,
        steps: u64,
        policy: OnOverrun,
    ) -> Pacer<C> {
        let r0 = clock.now();
        let n = steps.min(1 << 24) as usize;
        Pacer {
            clock,
            period: period_ns,
            t0,
            h,
            policy,
            r0,
            started: r0,
            compute: Vec::with_capacity(n),
            lateness: Vec::with_capacity(n),
            missed: 0,
            first_misses: Vec::new(),
            longest_run: 0,
            worst_lateness: 0,
            run: 0,
            last: r0,
        }
    }

    /// The deadline of step `k`: r_(k+1) = r0 + (k + 1) P, rounded to the ns.
    pub fn deadline(&self, k: u64) -> Nanos {
        let offset = ((k as f64 + 1.0) * self.period).round();
        self.r0.saturating_add(offset.min(u64::MAX as f64) as Nanos)
    }

    /// Step `k` has done its work: count it, then wait for the next release (module doc).
    pub fn end_step(&mut self, k: u64) -> Next {
        let now = self.clock.now();
        let deadline = self.deadline(k);
        self.compute.push(now.saturating_sub(self.started));
        if now > deadline {
            let miss = Miss {
                step: k,
                time_s: self.t0 + (k + 1) as f64 * self.h,
                late_us: (now - deadline) as f64 * 1e-3,
            };
            self.missed += 1;
            self.run += 1;
            self.longest_run = self.longest_run.max(self.run);
            if self.first_misses.len() < FIRST_MISSES {
                self.first_misses.push(miss);
            }
            self.lateness.push(now - deadline);
            self.worst_lateness = self.worst_lateness.max(now - deadline);
            self.started = now;
            self.last = now;
            if self.policy == OnOverrun::Stop {
                return Next::Stop(miss);
            }
            return Next::Go;
        }
        self.run = 0;
        self.clock.sleep_until(deadline);
        let woke = self.clock.now();
        self.lateness.push(woke.saturating_sub(deadline));
        self.worst_lateness = self.worst_lateness.max(woke.saturating_sub(deadline));
        self.started = woke;
        self.last = woke;
        Next::Go
    }

    /// Wall time from the loop's start to the last step's end or release \[s\].
    pub fn wall_s(&self) -> f64 {
        (self.last - self.r0) as f64 * 1e-9
    }

    /// The wall period P \[ns\].
    pub fn period(&self) -> f64 {
        self.period
    }
}

/// The wall period h / rtf \[ns\], checked: `rtf` must be a positive finite number and the
/// period between 1 ns and 1e6 s; the error ([`Error::Options`] of `rtf`) says the remedy.
pub fn period_ns(h: f64, rtf: f64) -> Result<f64, Error> {
    if !(rtf.is_finite() && rtf > 0.0) {
        return Err(Error::options(
            "rtf",
            rtf,
            "the real-time factor target must be a positive number (1 = wall clock, 0.5 = \
             half speed, 2 = twice as fast)",
        ));
    }
    let p = h / rtf;
    if !(p.is_finite() && (1e-9..=1e6).contains(&p)) {
        return Err(Error::options(
            "rtf",
            rtf,
            format!(
                "a step of {h} s would last {p} s of wall time; choose a target that gives a \
                 period between 1 ns and 1e6 s"
            ),
        ));
    }
    Ok(p * 1e9)
}

#[cfg(test)]
mod tests {
    use super::*;

    use std::cell::Cell;
    use std::rc::Rc;

    /// A fake clock: `now` reads the shared time, which the test advances by each step's
    /// work; sleeping sets it to the deadline plus `wake` (the OS's wake-up latency).
    struct Fake {
        t: Rc<Cell<Nanos>>,
        wake: Nanos,
    }

    impl Clock for Fake {
        fn now(&mut self) -> Nanos {
            self.t.get()
        }
        fn sleep_until(&mut self, deadline: Nanos) {
            if deadline > self.t.get() {
                self.t.set(deadline + self.wake);
            }
        }
    }

    /// The period of 1/1024 s \[ns\] and the release r_k of step k from the fake's start.
    const P: f64 = 976_562.5;
    fn r(k: u64) -> Nanos {
        5_000 + (k as f64 * P).round() as Nanos
    }

    /// Pace steps whose work takes `work` \[ns\] each, the clock starting at 5 us.
    fn run(work: &[Nanos], wake: Nanos, policy: OnOverrun) -> (Pacer<Fake>, Next) {
        let t = Rc::new(Cell::new(5_000));
        let clock = Fake { t: t.clone(), wake };
        let mut p = Pacer::start(clock, P, 0.0, 1.0 / 1024.0, work.len() as u64, policy);
        let mut next = Next::Go;
        for (k, w) in work.iter().enumerate() {
            t.set(t.get() + w);
            next = p.end_step(k as u64);
            if next != Next::Go {
                break;
            }
        }
        (p, next)
    }

    #[test]
    fn deadlines_are_absolute_from_the_start() {
        let (p, _) = run(&[100_000; 4], 0, OnOverrun::Continue);
        assert_eq!(p.period(), P);
        assert_eq!(p.deadline(0), 5_000 + 976_563);
        assert_eq!(p.deadline(41_167), 5_000 + 41_168 * 976_562 + 41_168 / 2);
        // a late step does not shift the later deadlines
        let (p, _) = run(
            &[100_000, 2_500_000, 100_000, 100_000],
            0,
            OnOverrun::Continue,
        );
        assert_eq!(p.deadline(3), r(4));
    }

    #[test]
    fn a_step_on_time_sleeps_to_its_deadline_and_records_the_wake_up() {
        let (p, next) = run(&[100_000, 200_000, 300_000], 7_000, OnOverrun::Continue);
        assert_eq!(next, Next::Go);
        assert_eq!(p.missed, 0);
        assert_eq!(p.longest_run, 0);
        assert!(p.first_misses.is_empty());
        assert_eq!(p.compute, vec![100_000, 200_000, 300_000]);
        assert_eq!(p.lateness, vec![7_000; 3]);
        // the wall time ends at the last release
        assert_eq!(p.wall_s(), (r(3) + 7_000 - 5_000) as f64 * 1e-9);
    }

    #[test]
    fn misses_are_counted_with_their_times_and_the_longest_run() {
        // step 1 takes 2.5 ms: steps 1 and 2 end late (step 2 is released late and its
        // deadline is still r3), step 3 catches up; step 5 misses alone
        let work = [
            100_000, 2_500_000, 100_000, 100_000, 100_000, 1_200_000, 100_000,
        ];
        let (p, next) = run(&work, 0, OnOverrun::Continue);
        assert_eq!(next, Next::Go);
        assert_eq!(p.missed, 3);
        assert_eq!(p.longest_run, 2);
        let steps: Vec<u64> = p.first_misses.iter().map(|m| m.step).collect();
        assert_eq!(steps, vec![1, 2, 5]);
        // step 1 is released at r1 and ends at r1 + 2.5 ms, its deadline r2
        let late1 = r(1) + 2_500_000 - r(2);
        assert_eq!(p.first_misses[0].late_us, late1 as f64 * 1e-3);
        assert_eq!(p.first_misses[0].time_s, 2.0 / 1024.0);
        assert_eq!(p.lateness[1], late1);
        // step 2 starts when step 1 ended and ends at r1 + 2.6 ms; its deadline r3
        let late2 = r(1) + 2_600_000 - r(3);
        assert_eq!(p.first_misses[1].late_us, late2 as f64 * 1e-3);
        // step 5 is released on time at r5
        assert_eq!(
            p.first_misses[2].late_us,
            (r(5) + 1_200_000 - r(6)) as f64 * 1e-3
        );
        // compute time counts from the actual start
        assert_eq!(p.compute, work.to_vec());
        assert_eq!(p.lateness.len(), work.len());
        assert_eq!(p.lateness[3], 0);
    }

    #[test]
    fn only_the_first_misses_are_kept_in_detail() {
        let work = vec![2_000_000; 25];
        let (p, _) = run(&work, 0, OnOverrun::Continue);
        assert_eq!(p.missed, 25);
        assert_eq!(p.longest_run, 25);
        assert_eq!(p.first_misses.len(), FIRST_MISSES);
        assert_eq!(p.first_misses[9].step, 9);
    }

    #[test]
    fn a_run_of_misses_ends_with_a_step_on_time() {
        let work = [
            2_000_000, 2_000_000, 10_000, 10_000, 10_000, 10_000, 2_000_000,
        ];
        let (p, _) = run(&work, 0, OnOverrun::Continue);
        // steps 0 to 3 end late (step 3 ends at 4.02 ms, its deadline r4 = 3.91 ms), step 4
        // ends at 4.03 ms before r5 = 4.88 ms, step 6 is late again: runs of 4 and 1
        assert_eq!(p.missed, 5);
        assert_eq!(p.longest_run, 4);
        let steps: Vec<u64> = p.first_misses.iter().map(|m| m.step).collect();
        assert_eq!(steps, vec![0, 1, 2, 3, 6]);
    }

    #[test]
    fn stop_ends_the_run_at_the_first_miss() {
        let work = [100_000, 100_000, 1_000_000, 100_000];
        let (p, next) = run(&work, 0, OnOverrun::Stop);
        let Next::Stop(m) = next else {
            panic!("expected a stop, got {next:?}")
        };
        assert_eq!(m.step, 2);
        assert_eq!(m.time_s, 3.0 / 1024.0);
        assert_eq!(m.late_us, (r(2) + 1_000_000 - r(3)) as f64 * 1e-3);
        assert_eq!(p.compute.len(), 3);
        assert_eq!(p.missed, 1);
        // continue keeps going past the same miss
        let (p, next) = run(&work, 0, OnOverrun::Continue);
        assert_eq!(next, Next::Go);
        assert_eq!(p.compute.len(), 4);
    }

    #[test]
    fn the_period_is_the_step_over_the_target() {
        assert_eq!(period_ns(1.0 / 1024.0, 1.0).unwrap(), P);
        assert_eq!(period_ns(1.0 / 1024.0, 0.5).unwrap(), 2.0 * P);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = period_ns(0.001, bad).unwrap_err();
            let e = e.to_string();
            assert!(e.starts_with("rtf = ") && e.contains("positive"), "{e}");
        }
        assert!(period_ns(0.001, 1e12)
            .unwrap_err()
            .to_string()
            .contains("period"));
    }
}
