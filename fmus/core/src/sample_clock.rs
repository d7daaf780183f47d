//! Sampled-data time: when the discrete-time parts of an FMU (a controller, a sensor, a camera)
//! execute, whatever communication step the host chose.
//!
//! A part sampled at `fs` executes at the instants `t_k = t0 + k / fs` (k = 1, 2, ...; the
//! instant `t0` itself is the state at initialization). A communication step from `t` to
//! `t + h` executes every instant in `(t, t + h]` in order and holds the outputs between
//! instants (zero-order hold, as a DAC does). The rule in numbers:
//!
//! - Times are seconds after `t0`; instant `k` is at `k / fs`.
//! - Instant `k` belongs to the step ending at `e` when `k / fs <= e + tol(e)`, with
//!   `tol(e) = 1 ns + 1 ppm of e`, at most an eighth of the sample period. The 1 ns absorbs
//!   floating-point times (`t += h`); the 1 ppm absorbs a host clock that runs slow, as one
//!   that keeps time in whole nanoseconds does: it truncates 1/1024 s to 976562 ns, 0.5 ppm
//!   short, and without the allowance every instant would fall just after the step meant to
//!   end on it and execute one step late. The cap keeps the allowance below a sample.
//! - An instant within the tolerance after the step's end executes at the step's end: the
//!   host's time is the time.
//!
//! [`SampleClock`] is one such clock; [`Segments`] splits a step at the instants of several
//! clocks, for a model with continuous dynamics between them (the plant advances its continuous
//! state over each segment and samples its sensors and camera at the segment ends).

use serde::{Deserialize, Serialize};

/// The absolute part of the tolerance [s].
const TOL_ABS: f64 = 1e-9;
/// The relative part of the tolerance (a host clock this much slow still meets every instant).
const TOL_REL: f64 = 1e-6;
/// The tolerance is at most this fraction of the sample period.
const TOL_MAX_PERIOD_FRACTION: f64 = 0.125;

/// One sample clock: rate, start and the next instant to execute.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleClock {
    rate_hz: f64,
    /// Instants executed so far (the next one is `done + 1`).
    done: u64,
}

impl SampleClock {
    /// A clock at `rate_hz` (finite, > 0) whose instant 0 is the start; nothing executed yet
    /// after it.
    pub fn new(rate_hz: f64) -> Result<SampleClock, String> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(format!(
                "sample rate {rate_hz} Hz must be a positive finite number"
            ));
        }
        Ok(SampleClock { rate_hz, done: 0 })
    }

    /// The rate [Hz].
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Instants executed since the start.
    pub fn executed(&self) -> u64 {
        self.done
    }

    /// The time of instant `k` [s after the start].
    pub fn instant(&self, k: u64) -> f64 {
        k as f64 / self.rate_hz
    }

    /// The next instant to execute [s after the start].
    pub fn next(&self) -> f64 {
        self.instant(self.done + 1)
    }

    /// The tolerance at `end` [s after the start] (module doc).
    pub fn tolerance(&self, end: f64) -> f64 {
        let cap = TOL_MAX_PERIOD_FRACTION / self.rate_hz;
        (TOL_ABS + TOL_REL * end.max(0.0)).min(cap.max(TOL_ABS))
    }

    /// Whether the next instant belongs to a step ending at `end` [s after the start].
    pub fn next_is_due(&self, end: f64) -> bool {
        self.next() <= end + self.tolerance(end)
    }

    /// Execute every instant up to `end` [s after the start] (module doc): the number of
    /// instants to run now.
    pub fn take_until(&mut self, end: f64) -> u64 {
        let mut n = 0;
        while self.next_is_due(end) {
            self.done += 1;
            n += 1;
        }
        n
    }

    /// Mark the next instant executed (for [`Segments`]).
    fn tick(&mut self) {
        self.done += 1;
    }
}

/// One piece of a communication step: advance the continuous state by `duration` [s], then
/// execute the instants of the clocks flagged in `fired` (bit i = clock i).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub duration: f64,
    pub fired: u32,
}

impl Segment {
    /// Whether clock `i` executes an instant at the end of this segment.
    pub fn fires(&self, i: usize) -> bool {
        self.fired & (1 << i) != 0
    }
}

/// The segments of a step from `start` to `end` over several clocks (at most 32): each
/// ends at an instant of one or more clocks (instants of two clocks within the tolerance of
/// each other are one segment end) or at the step's end. Iterating advances the clocks.
pub struct Segments<'s, 'c> {
    clocks: &'s mut [&'c mut SampleClock],
    at: f64,
    end: f64,
}

impl<'s, 'c> Segments<'s, 'c> {
    /// The segments of the step `(start, end]` [s after the start] for `clocks`.
    pub fn new(clocks: &'s mut [&'c mut SampleClock], start: f64, end: f64) -> Self {
        assert!(clocks.len() <= 32, "at most 32 clocks");
        Segments {
            clocks,
            at: start,
            end,
        }
    }
}

impl Iterator for Segments<'_, '_> {
    type Item = Segment;

    fn next(&mut self) -> Option<Segment> {
        let end = self.end;
        // the earliest instant due in this step; instants within its tolerance join it
        let first = self
            .clocks
            .iter()
            .filter(|c| c.next_is_due(end))
            .map(|c| c.next())
            .reduce(f64::min);
        let Some(first) = first else {
            if self.at < end {
                let d = end - self.at;
                self.at = end;
                return Some(Segment {
                    duration: d,
                    fired: 0,
                });
            }
            return None;
        };
        let at = first.min(end).max(self.at);
        let mut fired = 0;
        for (i, c) in self.clocks.iter_mut().enumerate() {
            if c.next_is_due(end) && c.next() <= at + c.tolerance(at) {
                c.tick();
                fired |= 1 << i;
            }
        }
        let d = at - self.at;
        self.at = at;
        Some(Segment { duration: d, fired })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FS: f64 = 1024.0;

    /// Instants each step of `h_ns` executes, over `n` steps of a host that keeps time in
    /// whole nanoseconds (`t_n = n h_ns`).
    fn per_step_ns(h_ns: i64, n: usize) -> Vec<u64> {
        let mut c = SampleClock::new(FS).unwrap();
        (1..=n as i64)
            .map(|k| c.take_until((k * h_ns) as f64 * 1e-9))
            .collect()
    }

    /// Instants each step executes for a floating-point host (`t += h`).
    fn per_step_float(h: f64, n: usize) -> Vec<u64> {
        let mut c = SampleClock::new(FS).unwrap();
        let mut t = 0.0;
        (0..n)
            .map(|_| {
                t += h;
                c.take_until(t)
            })
            .collect()
    }

    #[test]
    fn exact_multiples_execute_that_many_instants() {
        for m in [1u64, 2, 10] {
            let steps = per_step_float(m as f64 / FS, 50_000);
            assert!(steps.iter().all(|&n| n == m), "h = {m}/1024");
        }
        // a whole record at 1/1024 s: 42168 steps, one instant each, none lost at the end
        let mut c = SampleClock::new(FS).unwrap();
        let mut t = 0.0;
        for _ in 0..42168 {
            t += 1.0 / FS;
            assert_eq!(c.take_until(t), 1, "t = {t}");
        }
        assert_eq!(c.executed(), 42168);
    }

    #[test]
    fn truncated_nanosecond_steps_do_not_drift_late_over_a_record() {
        // 1/1024 s = 976562.5 ns; a libcosim host steps 976562 ns and lags 0.5 ns a step,
        // 21 us after 41.18 s of record: every step still executes exactly its own instant
        let steps = per_step_ns(976_562, 42_168);
        assert!(steps.iter().all(|&n| n == 1));
        // rounded up the host leads: the same
        assert!(per_step_ns(976_563, 42_168).iter().all(|&n| n == 1));
    }

    #[test]
    fn a_slow_host_beyond_the_cap_misses_a_step_then_catches_up() {
        // 1 % slow: the lag reaches an eighth of a sample after 12.5 steps; from then on an
        // instant falls outside its step, and a later step executes two (none is lost)
        let h = 966_797; // 1/1024 s less 1 %
        let steps = per_step_ns(h, 200);
        assert!(steps.contains(&0), "{steps:?}");
        let mut c = SampleClock::new(FS).unwrap();
        let n: u64 = (1..=200).map(|k| c.take_until((k * h) as f64 * 1e-9)).sum();
        let end = (200 * h) as f64 * 1e-9;
        let tol = 1e-9 + 1e-6 * end; // below the cap here
        assert_eq!(n, ((end + tol) * FS).floor() as u64);
    }

    #[test]
    fn steps_shorter_than_a_sample_hold_between_instants() {
        // h = 0.3/1024 s: 0.3, 0.6, 0.9 -> none; 1.2 -> one; the pattern 0 0 0 1 0 0 1 ...
        let steps = per_step_float(0.3 / FS, 40);
        let mut t = 0.0f64;
        let mut expected = Vec::new();
        let mut done = 0u64;
        for _ in 0..40 {
            t += 0.3;
            let k = (t + 1e-9).floor() as u64;
            expected.push(k - done);
            done = k;
        }
        assert_eq!(steps, expected);
        assert_eq!(steps.iter().sum::<u64>(), 12);
        assert_eq!(&steps[..4], &[0, 0, 0, 1]);
    }

    #[test]
    fn one_millisecond_steps_execute_1024_instants_per_second() {
        let steps = per_step_float(1e-3, 10_000);
        assert_eq!(steps.iter().sum::<u64>(), 10_240);
        assert!(steps.iter().all(|&n| n == 1 || n == 2));
        assert_eq!(steps.iter().filter(|&&n| n == 2).count(), 240);
    }

    #[test]
    fn irregular_steps_execute_every_instant_once_in_order() {
        let mut c = SampleClock::new(FS).unwrap();
        let mut t = 0.0;
        let mut total = 0;
        let mut x = 12345u64;
        for _ in 0..5000 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            t += (x >> 40) as f64 / (1u64 << 24) as f64 * 5.0 / FS; // 0..5 samples
            total += c.take_until(t);
        }
        assert_eq!(total, (t * FS + 1e-9).floor() as u64);
    }

    #[test]
    fn segments_split_at_the_instants_of_every_clock() {
        // plant sensors at 1024 Hz and a camera at 240 Hz, one 1 ms host step at a time
        let mut sensors = SampleClock::new(FS).unwrap();
        let mut camera = SampleClock::new(240.0).unwrap();
        let mut at = 0.0;
        let (mut s, mut f) = (0u64, 0u64);
        for k in 1..=1000 {
            let end = k as f64 * 1e-3;
            let mut clocks = [&mut sensors, &mut camera];
            let mut t = at;
            for seg in Segments::new(&mut clocks, at, end) {
                assert!(seg.duration >= 0.0);
                t += seg.duration;
                if seg.fires(1) {
                    f += 1;
                    // the camera instant k/240 s
                    assert!((t - f as f64 / 240.0).abs() < 1e-15, "{t}");
                }
                if seg.fires(0) {
                    s += 1;
                }
            }
            assert!((t - end).abs() < 1e-15, "the segments cover the step");
            at = end;
        }
        assert_eq!((s, f), (1024, 240));
    }

    #[test]
    fn segments_of_an_on_grid_step_are_whole_samples() {
        let mut sensors = SampleClock::new(FS).unwrap();
        let mut clocks = [&mut sensors];
        let segs: Vec<Segment> = Segments::new(&mut clocks, 0.0, 3.0 / FS).collect();
        assert_eq!(segs.len(), 3);
        assert!(segs.iter().all(|s| s.fired == 1 && s.duration == 1.0 / FS));
    }

    #[test]
    fn bad_rates_are_refused() {
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(SampleClock::new(r).unwrap_err().contains("positive"));
        }
    }
}
