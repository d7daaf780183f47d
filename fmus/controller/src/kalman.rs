//! Steady-state Kalman estimator of the actuator strokes (docs/MODEL.md
//! "Controllers": a Kalman filter on the augmented plant, process noise input `G = I`, `E = 0`,
//! `R` from the sensor noise, `Q` tuned).
//!
//! Plant model (balanced, see [`crate::balance`]): `x[k+1] = A x[k] + B u[k] + G w[k]`,
//! `y[k] = C x[k] + E w[k] + v[k]` with `G = I`, `E = 0`, `cov w = Q = q I`,
//! `cov v = R = sigma^2 I` (sigma = 0.0124 mm, [`marths_core::noise`]).
//!
//! Prior covariance `P` from the dual DARE (`A -> A'`, `B -> C'`, [`crate::dare`]):
//! `P = A P A' - A P C' (C P C' + R)^-1 C P A' + G Q G'`; current-estimator gain
//! `L = P C' (C P C' + R)^-1`. Each sample:
//! measurement update `x[k|k] = x[k|k-1] + L (y[k] - C x[k|k-1])`, then time update
//! `x[k+1|k] = A x[k|k] + B u[k]`.

use marths_core::lti::DiscreteStateSpace;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::dare::{solve_dare, DareError};

/// Sensor noise std on each measured stroke [mm]: `sqrt(1.5e-7 * 1024)` (docs/MODEL.md
/// "Control plant (state space)").
pub fn benchmark_sensor_std() -> f64 {
    (marths_core::noise::BENCHMARK_POWER * 1024.0).sqrt()
}

/// The steady-state design: gain and covariances.
#[derive(Clone, Debug)]
pub struct KalmanDesign {
    /// Current-estimator gain `L` (states x outputs).
    pub l: DMatrix<f64>,
    /// Prior (one-step prediction) error covariance `P`.
    pub p: DMatrix<f64>,
    /// Process noise covariance `Q = q I` and measurement noise covariance `R`.
    pub q: DMatrix<f64>,
    pub r: DMatrix<f64>,
    /// Relative residual of the Riccati equation at `P`.
    pub residual: f64,
}

/// Design the estimator for `sys` with `Q = q I` and `R = diag(sensor_std^2)`.
pub fn design(
    sys: &DiscreteStateSpace,
    q: f64,
    sensor_std: &[f64],
) -> Result<KalmanDesign, String> {
    let (n, _, p) = sys.dims();
    if !(q.is_finite() && q >= 0.0) {
        return Err(format!(
            "Kalman process noise q = {q} is not a valid covariance; give a finite q >= 0"
        ));
    }
    if sensor_std.len() != p || !sensor_std.iter().all(|s| s.is_finite() && *s > 0.0) {
        return Err(format!(
            "Kalman sensor noise std {sensor_std:?} mm: give one finite, positive std per \
             measured stroke ({p})"
        ));
    }
    if sys.d.iter().any(|v| *v != 0.0) {
        return Err(
            "Kalman estimator: the plant model has feedthrough (D != 0); the \
                    benchmark's plant is strictly proper"
                .into(),
        );
    }
    let qm = DMatrix::<f64>::identity(n, n) * q;
    let rm = DMatrix::from_diagonal(&DVector::from_iterator(p, sensor_std.iter().map(|s| s * s)));
    let sol =
        solve_dare(&sys.a.transpose(), &sys.c.transpose(), &qm, &rm).map_err(|e| match e {
            DareError::NotStabilisable(l) => format!(
                "Kalman estimator: (A, C) is not detectable: the plant mode at {l} is not seen by \
             the measured strokes"
            ),
            DareError::NotDetectable(l) => format!(
            "Kalman estimator: the unstable plant mode at {l} gets no process noise; give q > 0"
        ),
            other => format!("Kalman estimator: {other}"),
        })?;
    let pmat = sol.x;
    let s = (&sys.c * &pmat * sys.c.transpose() + &rm)
        .cholesky()
        .ok_or("Kalman estimator: C P C' + R is not positive definite")?;
    let l = s.solve(&(&sys.c * &pmat)).transpose();
    Ok(KalmanDesign {
        l,
        p: pmat,
        q: qm,
        r: rm,
        residual: sol.residual,
    })
}

/// The running estimator: the one-step prediction `x[k|k-1]` and the last filtered `x[k|k]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KalmanEstimator {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    l: DMatrix<f64>,
    x_pred: DVector<f64>,
    x_filt: DVector<f64>,
}

impl KalmanEstimator {
    /// An estimator at rest (zero state) for `sys` with gain `l`.
    pub fn new(sys: &DiscreteStateSpace, design: &KalmanDesign) -> KalmanEstimator {
        let n = sys.a.nrows();
        KalmanEstimator {
            a: sys.a.clone(),
            b: sys.b.clone(),
            c: sys.c.clone(),
            l: design.l.clone(),
            x_pred: DVector::zeros(n),
            x_filt: DVector::zeros(n),
        }
    }

    /// Measurement update with `y[k]`: `x[k|k] = x[k|k-1] + L (y[k] - C x[k|k-1])`; returns
    /// `x[k|k]`. In place: a step allocates nothing.
    pub fn update(&mut self, y: &[f64]) -> &DVector<f64> {
        // x_filt = x_pred + L y - L C x_pred, accumulated as L (y - C x_pred) row by row of C
        self.x_filt.copy_from(&self.x_pred);
        for (i, &yi) in y.iter().enumerate() {
            let innovation = yi - self.c.row(i).tr_dot(&self.x_pred);
            self.x_filt.axpy(innovation, &self.l.column(i), 1.0);
        }
        &self.x_filt
    }

    /// Time update with the input `u[k]` applied over the step: `x[k+1|k] = A x[k|k] + B u[k]`.
    pub fn predict(&mut self, u: &[f64]) {
        let u = nalgebra::DVectorView::from_slice(u, u.len());
        self.x_pred.gemv(1.0, &self.a, &self.x_filt, 0.0);
        self.x_pred.gemv(1.0, &self.b, &u, 1.0);
    }

    /// Output `i` of `C x`.
    fn output(&self, x: &DVector<f64>, i: usize) -> f64 {
        self.c.row(i).tr_dot(x)
    }

    /// The first two filtered outputs `(C x[k|k])[0..2]` (the two strokes).
    pub fn filtered_strokes(&self) -> [f64; 2] {
        [self.output(&self.x_filt, 0), self.output(&self.x_filt, 1)]
    }

    /// The first two predicted outputs `(C x[k+1|k])[0..2]` (after [`predict`](Self::predict)).
    pub fn predicted_strokes(&self) -> [f64; 2] {
        [self.output(&self.x_pred, 0), self.output(&self.x_pred, 1)]
    }

    /// Predicted output `C x[k+1|k]` (after [`predict`](Self::predict)).
    pub fn predicted_output(&self) -> DVector<f64> {
        &self.c * &self.x_pred
    }

    /// Filtered state `x[k|k]`.
    pub fn filtered_state(&self) -> &DVector<f64> {
        &self.x_filt
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_filter_matches_the_closed_form() {
        // x+ = a x + w, y = x + v: P = a^2 P - a^2 P^2/(P + r) + q
        let (a, q, sd) = (0.9f64, 0.5f64, 0.7f64);
        let r = sd * sd;
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let sys = DiscreteStateSpace::new(m(a), m(1.0), m(1.0), m(0.0), 1.0).unwrap();
        let d = design(&sys, q, &[sd]).unwrap();
        let p = d.p[(0, 0)];
        let rhs = a * a * p - a * a * p * p / (p + r) + q;
        assert!((p - rhs).abs() < 1e-12);
        assert!((d.l[(0, 0)] - p / (p + r)).abs() < 1e-14);
    }

    #[test]
    fn estimator_converges_to_a_noise_free_trajectory() {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let sys = DiscreteStateSpace::new(m(0.95), m(1.0), m(2.0), m(0.0), 1.0).unwrap();
        let d = design(&sys, 1e-2, &[0.1]).unwrap();
        let mut est = KalmanEstimator::new(&sys, &d);
        let mut x = 3.0; // the estimator starts at 0
        for k in 0..200 {
            let u = (k as f64 * 0.1).sin();
            est.update(&[2.0 * x]);
            est.predict(&[u]);
            x = 0.95 * x + u;
        }
        assert!((est.predicted_output()[0] - 2.0 * x).abs() < 1e-6);
    }

    #[test]
    fn bad_parameters() {
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let sys = DiscreteStateSpace::new(m(0.5), m(1.0), m(1.0), m(0.0), 1.0).unwrap();
        assert!(design(&sys, -1.0, &[0.1]).unwrap_err().contains("q = -1"));
        assert!(design(&sys, f64::NAN, &[0.1])
            .unwrap_err()
            .contains("finite q"));
        assert!(design(&sys, 1.0, &[0.0])
            .unwrap_err()
            .contains("positive std"));
        assert!(design(&sys, 1.0, &[0.1, 0.1])
            .unwrap_err()
            .contains("one finite"));
        let unstable = DiscreteStateSpace::new(m(1.5), m(1.0), m(1.0), m(0.0), 1.0).unwrap();
        assert!(design(&unstable, 0.0, &[0.1])
            .unwrap_err()
            .contains("give q > 0"));
    }
}
