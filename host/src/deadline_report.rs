//! The deadline report of a paced run (serde, for an application to keep with its results),
//! from a crate::pacing::Pacer:
//! - `compute_us`: per step, the time from its release (or its late start) to the end of its
//!   work; `lateness_us`: per step, how long after its scheduled release r_(k+1) the next step
//!   started (the OS's wake-up latency when on time, the overrun when missed); each as p50,
//!   p99, p99.9 and max (nearest rank: the smallest value with at least p % of the steps at or
//!   below it);
//! - `missed`: steps that ended after their deadline, with `miss_fraction` = missed / steps,
//!   `first_misses` (step, simulated time at its end, how late) and `longest_miss_run`
//!   (consecutive misses);
//! - `realtime_factor`: simulated time / wall time of the paced loop, against
//!   `realtime_factor_target`;
//! - `rights`: what the OS granted (crate::realtime_rights).

use serde::{Deserialize, Serialize};

use crate::pacing::{Clock, Miss, OnOverrun, Pacer};
use crate::realtime_rights::Rights;

/// p50, p99, p99.9 and max of per-step durations \[us\].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Percentiles {
    pub p50: f64,
    pub p99: f64,
    pub p99_9: f64,
    pub max: f64,
}

impl Percentiles {
    /// Of `ns` \[ns\], in us; all zeros when empty.
    pub fn of(ns: &[u64]) -> Percentiles {
        if ns.is_empty() {
            return Percentiles::default();
        }
        let mut v = ns.to_vec();
        v.sort_unstable();
        // `permille` / 1000 of the steps at or below (integer arithmetic: no rounding)
        let rank = |permille: usize| {
            let i = (permille * v.len()).div_ceil(1000);
            v[i.clamp(1, v.len()) - 1] as f64 * 1e-3
        };
        Percentiles {
            p50: rank(500),
            p99: rank(990),
            p99_9: rank(999),
            max: v[v.len() - 1] as f64 * 1e-3,
        }
    }
}

/// One trial's deadline report (module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DeadlineReport {
    pub trial: u32,
    /// The wall period h / rtf \[us\].
    pub period_us: f64,
    pub realtime_factor_target: f64,
    pub on_overrun: OnOverrun,
    /// The spin before each deadline \[us\]: at most the period, equal to it when the loop
    /// never slept.
    pub spin_us: f64,
    pub steps: u64,
    pub compute_us: Percentiles,
    pub lateness_us: Percentiles,
    pub missed: u64,
    pub miss_fraction: f64,
    pub longest_miss_run: u64,
    pub first_misses: Vec<Miss>,
    /// Simulated time / wall time of the paced loop.
    pub realtime_factor: f64,
    pub wall_s: f64,
    pub rights: Rights,
    /// Per-step compute times \[us\] (for the histogram; not written to indices.json).
    #[serde(skip)]
    pub compute_samples_us: Vec<f32>,
}

impl DeadlineReport {
    /// The report of `pacer` after a run of step `h` \[s\] (trial `trial`).
    pub fn of<C: Clock>(
        pacer: &Pacer<C>,
        trial: u32,
        h: f64,
        rtf: f64,
        policy: OnOverrun,
        spin_us: f64,
        rights: Rights,
    ) -> DeadlineReport {
        let steps = pacer.compute.len() as u64;
        let wall_s = pacer.wall_s();
        DeadlineReport {
            trial,
            period_us: pacer.period() * 1e-3,
            realtime_factor_target: rtf,
            on_overrun: policy,
            spin_us,
            steps,
            compute_us: Percentiles::of(&pacer.compute),
            lateness_us: Percentiles::of(&pacer.lateness),
            missed: pacer.missed,
            miss_fraction: if steps == 0 {
                0.0
            } else {
                pacer.missed as f64 / steps as f64
            },
            longest_miss_run: pacer.longest_run,
            first_misses: pacer.first_misses.clone(),
            realtime_factor: if wall_s > 0.0 {
                steps as f64 * h / wall_s
            } else {
                0.0
            },
            wall_s,
            rights,
            compute_samples_us: pacer.compute.iter().map(|&n| n as f32 * 1e-3).collect(),
        }
    }

    /// One line: steps, misses, worst compute and lateness.
    pub fn line(&self) -> String {
        format!(
            "trial {}: {} steps paced at {:.4} us (rtf target {}), {} missed ({:.3} %, longest \
             run {}), compute p99 {:.1} us max {:.1} us, release lateness p99 {:.1} us max \
             {:.1} us, {:.3}x real time",
            self.trial,
            self.steps,
            self.period_us,
            self.realtime_factor_target,
            self.missed,
            100.0 * self.miss_fraction,
            self.longest_miss_run,
            self.compute_us.p99,
            self.compute_us.max,
            self.lateness_us.p99,
            self.lateness_us.max,
            self.realtime_factor
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_are_nearest_rank() {
        let ns: Vec<u64> = (1..=1000).rev().map(|i| i * 1000).collect();
        let p = Percentiles::of(&ns);
        assert_eq!(p.p50, 500.0);
        assert_eq!(p.p99, 990.0);
        assert_eq!(p.p99_9, 999.0);
        assert_eq!(p.max, 1000.0);
        let one = Percentiles::of(&[7_000]);
        assert_eq!((one.p50, one.p99, one.p99_9, one.max), (7.0, 7.0, 7.0, 7.0));
        assert_eq!(Percentiles::of(&[]), Percentiles::default());
    }
}
