//! Linear time-invariant systems: zero-pole-gain models, continuous and discrete state space,
//! exact zero-order-hold and bilinear discretisation, and an allocation-free discrete simulator.
//!
//! Used for docs/MODEL.md "Control plant (state space)" (the identified 2x2 plant, discretised at 1/1024 s)
//! and by the controller's estimator.
//!
//! - Continuous system: `x' = A x + B u`, `y = C x + D u`.
//! - [`Zpk`] (`zpk`): a SISO zero-pole-gain transfer function.
//! - [`StateSpace`] (`state_space`): the continuous system, the realisation of zpk models and
//!   its zero-order-hold and bilinear discretisations.
//! - [`DiscreteStateSpace`] (`discrete`): the discrete system.
//! - [`DiscreteSimulator`] (`simulator`): its step-by-step simulation.
//!
//! This module holds the checks and the complex frequency response they share.

mod discrete;
mod simulator;
mod state_space;
mod zpk;

pub use discrete::DiscreteStateSpace;
pub use simulator::DiscreteSimulator;
pub use state_space::StateSpace;
pub use zpk::Zpk;

use nalgebra::{Complex, DMatrix};

/// A complex number (poles and zeros).
pub type C64 = Complex<f64>;

/// Check that (A, B, C, D) have consistent sizes and finite entries.
fn check_abcd(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
) -> Result<(), String> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(format!("A is {}x{}, it must be square", n, a.ncols()));
    }
    if b.nrows() != n || c.ncols() != n {
        return Err(format!(
            "B has {} rows and C {} columns; both must equal the {n} states of A",
            b.nrows(),
            c.ncols()
        ));
    }
    if d.nrows() != c.nrows() || d.ncols() != b.ncols() {
        return Err(format!(
            "D is {}x{}, it must be outputs x inputs = {}x{}",
            d.nrows(),
            d.ncols(),
            c.nrows(),
            b.ncols()
        ));
    }
    for (name, m) in [("A", a), ("B", b), ("C", c), ("D", d)] {
        if m.iter().any(|v| !v.is_finite()) {
            return Err(format!("{name} has a non-finite entry"));
        }
    }
    Ok(())
}

fn check_ts(ts: f64) -> Result<(), String> {
    if ts.is_finite() && ts > 0.0 {
        Ok(())
    } else {
        Err(format!("sample time {ts} s must be finite and positive"))
    }
}

/// `C M^-1 B + D` in complex arithmetic (None if `M` is singular).
fn transfer(
    m: &DMatrix<C64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
) -> Option<DMatrix<C64>> {
    let to_c = |x: &DMatrix<f64>| x.map(|v| C64::new(v, 0.0));
    let x = m.clone().lu().solve(&to_c(b))?;
    Some(to_c(c) * x + to_c(d))
}

/// A complex number `re + j im` (the tests' shorthand).
#[cfg(test)]
fn c(re: f64, im: f64) -> C64 {
    C64::new(re, im)
}
