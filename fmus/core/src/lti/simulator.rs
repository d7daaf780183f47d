//! Allocation-free simulation of a [`DiscreteStateSpace`].
//!
//! - Discrete simulation as scipy's `dlsim`: `y[k] = Cd x[k] + Dd u[k]`,
//!   `x[k+1] = Ad x[k] + Bd u[k]`.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::DiscreteStateSpace;

/// `x <- a x + b u`, then `y = c x + d u`, in the buffers given (no allocation).
fn hold_step(
    x: &mut DVector<f64>,
    x_next: &mut DVector<f64>,
    y: &mut DVector<f64>,
    (a, b, c, d): (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>),
    u: &[f64],
) {
    let m = b.ncols();
    assert_eq!(
        u.len(),
        m,
        "hold step: {} inputs given, {m} expected",
        u.len()
    );
    let u = nalgebra::DVectorView::from_slice(u, m);
    x_next.gemv(1.0, a, x, 0.0);
    x_next.gemv(1.0, b, &u, 1.0);
    std::mem::swap(x, x_next);
    y.gemv(1.0, c, x, 0.0);
    y.gemv(1.0, d, &u, 1.0);
}

/// Simulates a [`DiscreteStateSpace`] step by step with preallocated buffers: no allocation
/// per step. The state is serializable (FMU state save/restore).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiscreteSimulator {
    sys: DiscreteStateSpace,
    x: DVector<f64>,
    x_next: DVector<f64>,
    y: DVector<f64>,
}

impl DiscreteSimulator {
    /// A simulator at rest (x = 0, y = 0).
    pub fn new(sys: DiscreteStateSpace) -> DiscreteSimulator {
        let (n, _, p) = sys.dims();
        DiscreteSimulator {
            sys,
            x: DVector::zeros(n),
            x_next: DVector::zeros(n),
            y: DVector::zeros(p),
        }
    }

    /// The simulated system.
    pub fn system(&self) -> &DiscreteStateSpace {
        &self.sys
    }

    /// Current state `x[k]`.
    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }

    /// Replace the state (length must be the number of states).
    pub fn set_state(&mut self, x: &[f64]) -> Result<(), String> {
        if x.len() != self.x.len() {
            return Err(format!(
                "state has {} entries, the system {}",
                x.len(),
                self.x.len()
            ));
        }
        self.x.copy_from_slice(x);
        Ok(())
    }

    /// Output of the last call to [`step`](Self::step) (zeros before the first).
    pub fn output(&self) -> &DVector<f64> {
        &self.y
    }

    /// Back to rest.
    pub fn reset(&mut self) {
        self.x.fill(0.0);
        self.y.fill(0.0);
    }

    /// One hold interval, output at its end: `x <- A x[k] + B u[k]`, then
    /// `y = C x[k+1] + D u[k]` (returned; the input held through the interval). This is what a
    /// co-simulation step from `t` to `t + Ts` reports at `t + Ts`; for a strictly proper system
    /// it equals the next sample of [`step`](Self::step).
    pub fn advance(&mut self, u: &[f64]) -> &DVector<f64> {
        let DiscreteSimulator { sys, x, x_next, y } = self;
        hold_step(x, x_next, y, (&sys.a, &sys.b, &sys.c, &sys.d), u);
        &self.y
    }

    /// One hold interval of another length: [`advance`](Self::advance) with `(a, b)` in place
    /// of `(A, B)` (the same system discretised for that length, `crate::hold_simulator`).
    pub fn advance_with(&mut self, a: &DMatrix<f64>, b: &DMatrix<f64>, u: &[f64]) -> &DVector<f64> {
        assert_eq!(
            a.shape(),
            self.sys.a.shape(),
            "advance_with: A of another size"
        );
        assert_eq!(
            b.shape(),
            self.sys.b.shape(),
            "advance_with: B of another size"
        );
        let DiscreteSimulator { sys, x, x_next, y } = self;
        hold_step(x, x_next, y, (a, b, &sys.c, &sys.d), u);
        &self.y
    }

    /// One sample: `y[k] = C x[k] + D u[k]` (returned), then `x <- A x[k] + B u[k]`.
    /// Panics if `u` does not have one entry per input (a programming error).
    pub fn step(&mut self, u: &[f64]) -> &DVector<f64> {
        let (_, m, _) = self.sys.dims();
        assert_eq!(
            u.len(),
            m,
            "DiscreteSimulator::step: {} inputs given, {m} expected",
            u.len()
        );
        let u = nalgebra::DVectorView::from_slice(u, m);
        self.y.gemv(1.0, &self.sys.c, &self.x, 0.0);
        self.y.gemv(1.0, &self.sys.d, &u, 1.0);
        self.x_next.gemv(1.0, &self.sys.a, &self.x, 0.0);
        self.x_next.gemv(1.0, &self.sys.b, &u, 1.0);
        std::mem::swap(&mut self.x, &mut self.x_next);
        &self.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::{c, Zpk};

    #[test]
    fn simulator_follows_dlsim_convention() {
        let h = Zpk::new(vec![], vec![c(-2.0, 0.0)], 2.0).unwrap();
        let d = h.to_state_space().unwrap().zoh(0.1).unwrap();
        let mut sim = DiscreteSimulator::new(d);
        let y0 = sim.step(&[1.0])[0];
        assert_eq!(y0, 0.0, "strictly proper: y[0] = C x[0] = 0");
        let y1 = sim.step(&[1.0])[0];
        assert!((y1 - (1.0 - (-0.2f64).exp())).abs() < 1e-14);
        for _ in 0..400 {
            sim.step(&[1.0]);
        }
        assert!(
            (sim.output()[0] - 1.0).abs() < 1e-12,
            "settles at the DC gain"
        );
    }
}
