//! The event tracker's motion model: a constant-velocity Kalman filter on the rigid motion,
//! whose prediction is the prior of each instant's registration (docs/MODEL.md "Event
//! tracker").
//!
//! State `s = (p, v)`, `p = (tx, ty, r phi)` [px] (`r` the registration region's half
//! diagonal, so that the rotation is in px at the region's corners) and `v = dp/dt` [px/s].
//! Between two instants `dt` apart the motion keeps its velocity, changed by an acceleration
//! that is constant over the interval and random, of spread `sigma_a` per axis (the discrete
//! white-noise acceleration model, Bar-Shalom, Li and Kirubarajan, "Estimation with
//! Applications to Tracking and Navigation", 2001, 6.3.3):
//!
//! ```text
//! s_k = F s_k-1 + G a,   F = [I  dt I; 0  I],   G = [dt^2/2 I; dt I],   Q = G diag(sigma_a^2) G^T
//! ```
//!
//! Its rule for `sigma_a`: of the order of the largest acceleration of the motion,
//! `0.5 a_max <= sigma_a <= a_max`; [`MotionModel`] takes them in the node's units.
//!
//! An instant's registration minimises its events' and dead zones' cost plus the prior
//! `level_var / 2 (p - p_pred)^T P_pp^-1 (p - p_pred)` (the cost is in log intensity^2, the
//! level's variance `level_var` converts): its minimum `p_post` is the posterior mean of the
//! position, and with `Lambda` the data's information about `p` there (its Gauss-Newton
//! Hessian over `level_var`) the posterior of the whole state follows by conditioning on `p`
//! (the data say nothing of `v` but through `p`):
//!
//! ```text
//! Sigma = (P_pp^-1 + Lambda)^-1,   A = P_.p P_pp^-1
//! s += A (p_post - p_pred),        P -= A (P_pp - Sigma) A^T
//! ```

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use serde::{Deserialize, Serialize};

/// How fast the node's motion may change, the motion model's `sigma_a` in the node's units
/// (the plant's and the event tracker FMU's `event_acceleration`, `event_angular_acceleration`).
/// Both 0: no motion model, each instant registered alone (damped towards the last).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionModel {
    /// Spread of the node's acceleration along the face [m/s^2].
    pub acceleration: f64,
    /// Spread of the node's angular acceleration [rad/s^2].
    pub angular_acceleration: f64,
}

impl Default for MotionModel {
    /// The rule's upper end: the largest accelerations of the node in the benchmark's El Centro
    /// x0.8 test (3.6 m/s^2 and 11 rad/s^2, docs/MODEL.md "Event tracker"), rounded up.
    fn default() -> Self {
        MotionModel {
            acceleration: 4.0,
            angular_acceleration: 12.0,
        }
    }
}

impl MotionModel {
    /// No motion model: each instant registered alone.
    pub const OFF: MotionModel = MotionModel {
        acceleration: 0.0,
        angular_acceleration: 0.0,
    };

    /// Whether there is a motion model (both spreads above 0).
    pub fn is_on(&self) -> bool {
        self.acceleration > 0.0
    }

    /// Check the spreads; the message names the parameter and the accepted values.
    pub fn validate(&self) -> Result<(), String> {
        let (a, alpha) = (self.acceleration, self.angular_acceleration);
        for (name, v, unit) in [
            ("event_acceleration", a, "m/s^2"),
            ("event_angular_acceleration", alpha, "rad/s^2"),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "{name} = {v} {unit}: the spread of the node's acceleration is 0 or more \
                     (about its largest acceleration in the test)"
                ));
            }
        }
        if (a > 0.0) != (alpha > 0.0) {
            return Err(format!(
                "event_acceleration = {a} m/s^2 and event_angular_acceleration = {alpha} \
                 rad/s^2: set both above 0 (the motion model) or both to 0 (none); a spread of \
                 0 on one axis would hold it still"
            ));
        }
        Ok(())
    }
}

/// The state of the constant-velocity filter of one tracker's motion (module doc), in px; the
/// acceleration's variances `sigma_a^2` are the tracker's (its [`MotionModel`]), given to each
/// prediction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionFilter {
    /// (p, v) [px, px/s].
    s: Vector6<f64>,
    /// Its covariance.
    p: Matrix6<f64>,
    /// The time of the state [us].
    t_us: i64,
}

impl MotionFilter {
    /// At rest at `p0` [px] at `t_us`, known.
    pub fn new(p0: Vector3<f64>, t_us: i64) -> Self {
        let mut s = Vector6::zeros();
        s.fixed_rows_mut::<3>(0).copy_from(&p0);
        Self {
            s,
            p: Matrix6::zeros(),
            t_us,
        }
    }

    /// Whether every value of the state and its covariance is finite.
    pub fn is_finite(&self) -> bool {
        self.s.iter().chain(self.p.iter()).all(|v| v.is_finite())
    }

    /// The position [px].
    pub fn position(&self) -> Vector3<f64> {
        self.s.fixed_rows::<3>(0).into()
    }

    /// The position's covariance `P_pp` [px^2].
    pub fn position_covariance(&self) -> Matrix3<f64> {
        self.p.fixed_view::<3, 3>(0, 0).into_owned()
    }

    /// Move on to `t_us` (the module doc's `F`, `Q` over `dt` from the state's time), the
    /// acceleration's variance per axis `sigma_a2` [px^2/s^4].
    pub fn predict_to(&mut self, t_us: i64, sigma_a2: &Vector3<f64>) {
        let dt = (t_us - self.t_us) as f64 * 1e-6;
        self.t_us = t_us;
        let mut f = Matrix6::identity();
        let mut q = Matrix6::zeros();
        let (g0, g1) = (0.5 * dt * dt, dt);
        for a in 0..3 {
            f[(a, a + 3)] = dt;
            q[(a, a)] = sigma_a2[a] * g0 * g0;
            q[(a, a + 3)] = sigma_a2[a] * g0 * g1;
            q[(a + 3, a)] = sigma_a2[a] * g0 * g1;
            q[(a + 3, a + 3)] = sigma_a2[a] * g1 * g1;
        }
        self.s = f * self.s;
        self.p = f * self.p * f.transpose() + q;
    }

    /// Take the registration's posterior position `post` [px], the data's information `info`
    /// [1/px^2] about it (module doc); false, and nothing taken, where `P_pp` or the posterior
    /// is singular.
    pub fn condition(&mut self, post: Vector3<f64>, info: &Matrix3<f64>) -> bool {
        let ppp = self.position_covariance();
        let Some(ppp_inv) = ppp.try_inverse() else {
            return false;
        };
        let Some(sigma) = (ppp_inv + info).try_inverse() else {
            return false;
        };
        let a = self.p.fixed_columns::<3>(0).into_owned() * ppp_inv;
        self.s += a * (post - self.position());
        self.p -= a * (ppp - sigma) * a.transpose();
        self.p = 0.5 * (self.p + self.p.transpose());
        true
    }

    /// The motion has stopped: the velocity is 0, known.
    pub fn stop(&mut self) {
        for a in 3..6 {
            self.s[a] = 0.0;
            for b in 0..6 {
                self.p[(a, b)] = 0.0;
                self.p[(b, a)] = 0.0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A steady velocity measured with noise, each measurement taken as the registration takes
    /// it (the minimum of the prior and the measurement): the filter's error is smaller than
    /// the measurements', and its velocity converges to the true one.
    #[test]
    fn a_steady_motion_is_tracked_with_less_error_than_its_measurements() {
        let dt = 1.0 / 1024.0;
        let v = Vector3::new(30.0, -10.0, 5.0);
        let q = Vector3::repeat(50.0f64.powi(2));
        let mut f = MotionFilter::new(Vector3::zeros(), 0);
        let info = Matrix3::identity() / 0.05f64.powi(2); // measurements within 0.05 px
        let (mut e_meas, mut e_filt) = (0.0, 0.0);
        // a deterministic spread of noise in +-0.087 px (rms 0.05)
        let mut u = 0.5f64;
        for k in 1..=2048 {
            let truth = v * (k as f64 * dt);
            f.predict_to((k as f64 * dt * 1e6).round() as i64, &q);
            let noise = Vector3::from_fn(|_, _| {
                u = (u * 997.0 + 0.1234567).fract();
                (u - 0.5) * 0.05 * 12f64.sqrt()
            });
            // the registration's minimum for a measurement z: the prior's and z's weighted mean
            let z = truth + noise;
            let prior = f.position_covariance().try_inverse().unwrap();
            let post = (prior + info).try_inverse().unwrap() * (prior * f.position() + info * z);
            assert!(f.condition(post, &info));
            if k > 1024 {
                e_meas += noise.norm_squared();
                e_filt += (f.position() - truth).norm_squared();
            }
        }
        assert!(
            e_filt < 0.25 * e_meas,
            "filter {e_filt} against measurements {e_meas}"
        );
        let speed = f.s.fixed_rows::<3>(3).into_owned();
        assert!(
            (speed - v).norm() < 0.05 * v.norm(),
            "velocity {speed} against {v}"
        );
    }

    /// Conditioning on the prediction itself moves nothing and shrinks the covariance.
    #[test]
    fn conditioning_on_the_prediction_leaves_the_state_and_shrinks_the_covariance() {
        let mut f = MotionFilter::new(Vector3::new(1.0, 2.0, 3.0), 0);
        f.predict_to(1000, &Vector3::repeat(100.0f64.powi(2)));
        let (s, p) = (f.s, f.p);
        assert!(f.condition(f.position(), &(Matrix3::identity() * 1e6)));
        assert!((f.s - s).norm() < 1e-12);
        assert!(f.position_covariance().trace() < p.fixed_view::<3, 3>(0, 0).trace());
        // a filter that has not moved on has nothing to condition: P_pp = 0
        let mut g = MotionFilter::new(Vector3::zeros(), 0);
        assert!(!g.condition(Vector3::zeros(), &Matrix3::identity()));
    }

    #[test]
    fn the_spreads_are_checked_by_name() {
        assert!(MotionModel::default().validate().is_ok());
        assert!(MotionModel::OFF.validate().is_ok());
        let bad = |a: f64, alpha: f64| {
            MotionModel {
                acceleration: a,
                angular_acceleration: alpha,
            }
            .validate()
            .unwrap_err()
        };
        assert!(bad(-1.0, 1.0).starts_with("event_acceleration = -1 m/s^2"));
        assert!(bad(1.0, f64::NAN).starts_with("event_angular_acceleration = NaN rad/s^2"));
        assert!(bad(1.0, 0.0).contains("set both above 0"));
    }
}
