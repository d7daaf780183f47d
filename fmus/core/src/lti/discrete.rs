//! A discrete-time state-space system `x[k+1] = A x[k] + B u[k]`, `y[k] = C x[k] + D u[k]` with
//! sample time `ts` [s], and its frequency response `C (e^{jw Ts} I - A)^-1 B + D`.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::{check_abcd, check_ts, transfer, C64};

/// A discrete-time state-space system `x[k+1] = A x[k] + B u[k]`, `y[k] = C x[k] + D u[k]`
/// with sample time `ts` [s].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiscreteStateSpace {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub ts: f64,
}

impl DiscreteStateSpace {
    /// A discrete system from its matrices; sizes, finiteness and `ts > 0` are checked.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        ts: f64,
    ) -> Result<DiscreteStateSpace, String> {
        check_abcd(&a, &b, &c, &d)?;
        check_ts(ts)?;
        Ok(DiscreteStateSpace { a, b, c, d, ts })
    }

    /// Number of states, inputs, outputs.
    pub fn dims(&self) -> (usize, usize, usize) {
        (self.a.nrows(), self.b.ncols(), self.c.nrows())
    }

    /// Frequency response `C (e^{jw Ts} I - A)^-1 B + D` at `w` [rad/s].
    pub fn freq_response(&self, w: f64) -> Result<DMatrix<C64>, String> {
        let (n, _, _) = self.dims();
        let z = C64::from_polar(1.0, w * self.ts);
        let a = self.a.map(|v| C64::new(v, 0.0));
        let m = DMatrix::<C64>::identity(n, n) * z - a;
        transfer(&m, &self.b, &self.c, &self.d)
            .ok_or_else(|| format!("zI - A is singular at w = {w} rad/s (a pole on the circle)"))
    }
}
