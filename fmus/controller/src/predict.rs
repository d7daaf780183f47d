//! Target prediction by polynomial extrapolation, for the feedforward's delay compensation
//! ([`crate::improved`]).
//!
//! The least-squares polynomial of degree `p` through the last `N` samples (at `t = -(N-1) ..
//! 0`, in samples) evaluated at `t = horizon` is a fixed linear combination of those samples:
//! `r_hat = w' r`, `w' = v(horizon)' (V' V)^-1 V'` with the Vandermonde matrix
//! `V[i][j] = t_i^j` and `v(t)_j = t^j`. It reproduces polynomials of degree <= p exactly; for
//! a sinusoid of angular frequency `w` the error is of order `(w h)^(p+1)`.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Extrapolates one signal `horizon` samples ahead from its last `N` samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Predictor {
    weights: Vec<f64>,
    /// The last N samples, oldest first (filled with the first sample at start).
    history: Vec<f64>,
    started: bool,
}

impl Predictor {
    /// Degree `degree` fit through `samples` points, evaluated `horizon` samples ahead.
    pub fn new(degree: usize, samples: usize, horizon: f64) -> Result<Predictor, String> {
        if samples < degree + 1 {
            return Err(format!(
                "predictor: {samples} samples cannot fit a degree-{degree} polynomial; give at least {}",
                degree + 1
            ));
        }
        if !(horizon.is_finite() && horizon.abs() <= samples as f64) {
            return Err(format!(
                "predictor horizon {horizon} samples must be finite and within the {samples}-sample window"
            ));
        }
        let v = DMatrix::from_fn(samples, degree + 1, |i, j| {
            (i as f64 - (samples - 1) as f64).powi(j as i32)
        });
        let at = DVector::from_fn(degree + 1, |j, _| horizon.powi(j as i32));
        let normal = (v.transpose() * &v)
            .cholesky()
            .ok_or("predictor: singular fit")?;
        let w = v * normal.solve(&at);
        Ok(Predictor {
            weights: w.iter().cloned().collect(),
            history: vec![0.0; samples],
            started: false,
        })
    }

    /// Push the newest sample and return the extrapolated value.
    pub fn step(&mut self, r: f64) -> f64 {
        if !self.started {
            self.history.fill(r);
            self.started = true;
        }
        self.history.rotate_left(1);
        *self.history.last_mut().expect("samples >= 1") = r;
        self.weights
            .iter()
            .zip(&self.history)
            .map(|(w, x)| w * x)
            .sum()
    }

    /// Sum of squared weights: the gain of white noise on the samples.
    pub fn noise_gain(&self) -> f64 {
        self.weights.iter().map(|w| w * w).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_on_polynomials_and_accurate_on_a_slow_sine() {
        let mut p = Predictor::new(2, 5, 1.5).unwrap();
        let f = |k: f64| 0.3 + 0.1 * k - 0.02 * k * k;
        let mut out = 0.0;
        for k in 0..10 {
            out = p.step(f(k as f64));
        }
        assert!((out - f(9.0 + 1.5)).abs() < 1e-12);
        let mut p = Predictor::new(2, 5, 1.0).unwrap();
        let w = 2.0 * std::f64::consts::PI * 3.0 / 1024.0; // 3 Hz at 1024 Hz
        let mut worst = 0.0f64;
        for k in 0..2000 {
            let y = p.step((w * k as f64).sin());
            if k > 10 {
                worst = worst.max((y - (w * (k as f64 + 1.0)).sin()).abs());
            }
        }
        assert!(worst < 1e-4, "{worst}");
        assert!(Predictor::new(3, 3, 1.0).is_err() && Predictor::new(1, 3, f64::NAN).is_err());
    }
}
