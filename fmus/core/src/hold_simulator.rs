//! A continuous LTI system `x' = A x + B u`, `y = C x + D u` advanced exactly over hold
//! intervals of any length, the input held through each (what a plant between two
//! communication points of a host does).
//!
//! Over an interval of `d` seconds: `x <- Ad(d) x + Bd(d) u`, `y = C x + D u` with
//! `[[Ad, Bd], [0, I]] = exp([[A, B], [0, 0]] d)` (the exact zero-order hold of
//! [`StateSpace::zoh`]). The sample period `ts` is discretised once; an interval within 1 ns of
//! it uses those matrices (so a host stepping at `ts` gets exactly the discrete plant at `ts`),
//! and other lengths are discretised on first use and kept in a cache keyed by the length in
//! whole picoseconds, shared by clones (a run uses few lengths: a 1 ms host step on a 1024 Hz sensor clock, 250;
//! the cache is emptied when it holds [`CACHE_CAPACITY`]).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::lti::{DiscreteSimulator, DiscreteStateSpace, StateSpace};

/// Most interval lengths kept at once.
pub const CACHE_CAPACITY: usize = 4096;

/// The length of one hold interval: the sample period, or a number of seconds (within 1 ns of
/// the period is the period: a host that keeps time in whole nanoseconds steps 976562 ns for
/// 1/1024 s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Hold {
    Period,
    Seconds(f64),
}

impl Hold {
    /// Whether this is the sample period `ts` [s].
    pub fn is_period(self, ts: f64) -> bool {
        match self {
            Hold::Period => true,
            Hold::Seconds(d) => (d - ts).abs() <= 1e-9,
        }
    }
    /// The length in seconds: exactly `ts` for the period.
    pub fn seconds(self, ts: f64) -> f64 {
        match self {
            Hold::Seconds(d) if !self.is_period(ts) => d,
            _ => ts,
        }
    }
}

/// `(Ad, Bd)` per interval length [ps]; a memo, shared by clones, not part of the state.
#[derive(Clone, Debug, Default)]
struct ZohCache(Arc<Mutex<HashMap<i64, HeldMatrices>>>);

/// `(Ad, Bd)` of one interval length, shared.
type HeldMatrices = Arc<(DMatrix<f64>, DMatrix<f64>)>;

impl PartialEq for ZohCache {
    fn eq(&self, _: &ZohCache) -> bool {
        true
    }
}

/// The simulator: the continuous system, its discrete simulator at the sample period (which
/// holds the state), the cache.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HoldSimulator {
    continuous: StateSpace,
    sim: DiscreteSimulator,
    #[serde(skip)]
    cache: ZohCache,
}

impl HoldSimulator {
    /// A simulator of `sys` at rest whose sample period is `ts` [s].
    pub fn new(sys: StateSpace, ts: f64) -> Result<HoldSimulator, String> {
        let sim = DiscreteSimulator::new(sys.zoh(ts)?);
        Ok(HoldSimulator {
            continuous: sys,
            sim,
            cache: ZohCache::default(),
        })
    }

    /// The discretisation at the sample period.
    pub fn sampled(&self) -> &DiscreteStateSpace {
        self.sim.system()
    }

    /// Number of states.
    pub fn states(&self) -> usize {
        self.sim.state().len()
    }

    /// Current state.
    pub fn state(&self) -> &DVector<f64> {
        self.sim.state()
    }

    /// Replace the state (length must be the number of states).
    pub fn set_state(&mut self, x: &[f64]) -> Result<(), String> {
        self.sim.set_state(x)
    }

    /// Output of the last advance (zeros at rest).
    pub fn output(&self) -> &DVector<f64> {
        self.sim.output()
    }

    /// Advance over `hold` with `u` held, output at the end (returned); an interval of zero
    /// changes nothing. Panics if `u` does not have one entry per input (a programming error).
    pub fn advance(&mut self, u: &[f64], hold: Hold) -> Result<&DVector<f64>, String> {
        match hold {
            _ if hold.is_period(self.sim.system().ts) => Ok(self.sim.advance(u)),
            Hold::Seconds(d) if d > 0.0 => {
                let ab = self.hold(d)?;
                Ok(self.sim.advance_with(&ab.0, &ab.1, u))
            }
            Hold::Seconds(0.0) => Ok(self.sim.output()),
            _ => Err(format!(
                "hold interval {hold:?} is negative or not a number (internal error)"
            )),
        }
    }

    /// `(Ad, Bd)` for an interval of `d` seconds, from the cache (lengths within half a
    /// picosecond share an entry) or discretised now.
    fn hold(&self, d: f64) -> Result<HeldMatrices, String> {
        let key = (d * 1e12).round() as i64;
        let mut cache = self.cache.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(ab) = cache.get(&key) {
            return Ok(ab.clone());
        }
        let z = self.continuous.zoh(d)?;
        if cache.len() >= CACHE_CAPACITY {
            cache.clear();
        }
        let ab = Arc::new((z.a, z.b));
        cache.insert(key, ab.clone());
        Ok(ab)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x' = -2 x + u, y = x: over d with u held, x <- e^{-2d} x + (1 - e^{-2d}) u / 2.
    fn first_order() -> HoldSimulator {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let sys = StateSpace::new(m(-2.0), m(1.0), m(1.0), m(0.0)).unwrap();
        HoldSimulator::new(sys, 1.0 / 1024.0).unwrap()
    }

    #[test]
    fn any_interval_is_the_exact_hold() {
        let mut s = first_order();
        let mut x = 0.0f64;
        for (d_ns, u) in [
            (1_000_000i64, 1.0),
            (333_333, -2.0),
            (976_000, 0.5),
            (5, 3.0),
        ] {
            let d = d_ns as f64 * 1e-9;
            let e = (-2.0 * d).exp();
            x = e * x + (1.0 - e) * u / 2.0;
            let y = s.advance(&[u], Hold::Seconds(d)).unwrap()[0];
            assert!((y - x).abs() <= 1e-12 * x.abs(), "{d_ns}: {y} vs {x}");
        }
    }

    #[test]
    fn the_sample_period_uses_the_sampled_matrices_bit_for_bit() {
        let mut a = first_order();
        let mut b = crate::lti::DiscreteSimulator::new(a.sampled().clone());
        for k in 0..100 {
            let u = [(k as f64 * 0.3).sin()];
            // 976562 and 976563 ns both are the period to the nanosecond
            let ya = a
                .advance(&u, Hold::Seconds(976_562e-9 + (k % 2) as f64 * 1e-9))
                .unwrap()[0];
            let yb = b.advance(&u)[0];
            assert_eq!(ya.to_bits(), yb.to_bits());
        }
    }

    #[test]
    fn a_zero_interval_changes_nothing_and_clones_share_the_cache() {
        let mut s = first_order();
        s.advance(&[1.0], Hold::Seconds(700e-6)).unwrap();
        let x = s.state()[0];
        s.advance(&[5.0], Hold::Seconds(0.0)).unwrap();
        assert_eq!(s.state()[0], x);
        let t = s.clone();
        assert_eq!(t.cache.0.lock().unwrap().len(), 1);
        assert!(s
            .advance(&[0.0], Hold::Seconds(-1e-9))
            .unwrap_err()
            .contains("negative"));
    }
}
