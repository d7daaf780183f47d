//! Mode `improved`: model-following feedforward from the identified plant plus LQI feedback on
//! the Kalman estimate (a two-degree-of-freedom design; docs/MODEL.md "Control plant (state space)" gives the
//! model, "The seed study's controller" the estimator it shares).
//!
//! Feedforward (the plant's inverse, computed on line by its own model): a noise-free copy of the
//! nominal discrete plant `xm[k+1] = A xm[k] + B uff[k]` runs under the cheap-control LQ servo
//! `uff[k] = Nr r_hat[k] - Km xm[k]`, `Km` from the DARE with output weight `C'C` and input
//! weight `rho_ff I` (`rho_ff` small: as `rho_ff -> 0` the model loop's poles go to the plant's
//! stable transmission zeros and cancel them, so `uff` is the plant's stable inverse), and
//! `Nr = [C (I - A + B Km)^-1 B]^-1` (unit DC gain). What remains of the model loop
//! `T(z) = C (zI - A + B Km)^-1 B Nr` at low frequency is a delay of `tau` samples
//! (`tau_i = -d arg T_ii / d(w h)` at `w -> 0`, computed at design time), compensated by
//! predicting each target `tau_i - 1` samples ahead ([`crate::predict`]; the target received in
//! step `k` is already the one for the end of the step, which is one sample of `tau`).
//!
//! Feedback (what the model does not know: the uncertain plant, the noise): LQI on the deviation
//! of the estimated state from the model's, `e = x_hat[k|k] - xm[k]`, with the integrated
//! output deviation `z[k+1] = z[k] + C e[k]`: `ufb = -Kfb [e; z]`, `Kfb` from the DARE of
//! `([[A, 0], [C, I]], [B; 0])` with weights `diag(C'C, q_int I)` and `rho_fb I`.
//!
//! Command `u = uff + ufb`, clamped to the stroke limit; the integrator holds while clamped
//! (anti-windup), and `uff` is clamped before it drives the model, so model and plant see the
//! same feedforward.
//!
//! Design rules behind the defaults (no record-specific tuning):
//! - `rho_ff = 1e-6` (mm^2 of command per mm^2 of output error) puts the model loop's bandwidth
//!   near the Nyquist frequency, where only the sampling zeros limit it: the feedforward is the
//!   plant's inverse over the whole band of the structure's response.
//! - The feedback must fix the model error of the uncertain plant (a 6 % shift of the 2.65 Hz
//!   pole changes the plant by ~4 % in the 2-3 Hz band of the first structural mode) without
//!   passing the sensor noise, and it must survive what the identified model leaves out: the
//!   rule is to keep the loop stable with at least 5 samples (~5 ms) of unmodelled delay and
//!   plant gains from 0.3x to 3x the nominal, and within that to take the highest gain.
//!   `rho_fb = 1e-2`, `q_int = 0.01` do that (stable up to 6 samples of added delay and from
//!   0.3x to 3x gain, in closed loop with the Kalman filter; `rho_fb = 1e-3` or `q_int = 0.1`
//!   lose the delay margin, tests/python/test_controller.py checks the margins).

use marths_core::lti::DiscreteStateSpace;
use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::dare::solve_dare;
use crate::predict::Predictor;

/// Weights of the improved design (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImprovedWeights {
    /// Input weight of the feedforward model loop (output weight 1).
    pub rho_ff: f64,
    /// Input weight of the LQI feedback.
    pub rho_fb: f64,
    /// Weight of the integrated output deviation in the LQI feedback.
    pub q_int: f64,
}

impl ImprovedWeights {
    /// The weights must be finite, `rho_ff`, `rho_fb` > 0 and `q_int` >= 0.
    pub fn check(&self) -> Result<(), String> {
        let d = ImprovedWeights::default();
        for (name, v, def) in [
            ("rho_ff", self.rho_ff, d.rho_ff),
            ("rho_fb", self.rho_fb, d.rho_fb),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "improved controller: {name} = {v} must be finite and > 0 (default {def})"
                ));
            }
        }
        if !(self.q_int.is_finite() && self.q_int >= 0.0) {
            return Err(format!(
                "improved controller: q_int = {} must be finite and >= 0 (default {})",
                self.q_int, d.q_int
            ));
        }
        Ok(())
    }
}

impl Default for ImprovedWeights {
    fn default() -> Self {
        ImprovedWeights {
            rho_ff: 1e-6,
            rho_fb: 1e-2,
            q_int: 0.01,
        }
    }
}

/// Degree and window of the target predictor.
const PREDICTOR_DEGREE: usize = 2;
const PREDICTOR_SAMPLES: usize = 5;

/// Gains of the improved design.
#[derive(Clone, Debug)]
pub struct ImprovedDesign {
    pub km: DMatrix<f64>,
    pub nr: DMatrix<f64>,
    pub kfb: DMatrix<f64>,
    /// Low-frequency delay of the model loop per channel [samples].
    pub tau: [f64; 2],
}

impl ImprovedDesign {
    /// Design the gains for the (balanced) nominal model `sys`.
    pub fn new(sys: &DiscreteStateSpace, w: ImprovedWeights) -> Result<ImprovedDesign, String> {
        let (n, m, p) = sys.dims();
        if m != 2 || p != 2 {
            return Err(format!(
                "improved controller: the plant must be 2x2, it is {p}x{m}"
            ));
        }
        w.check()?;
        let (a, b, c) = (&sys.a, &sys.b, &sys.c);
        let ctc = c.transpose() * c;
        let ff = solve_dare(a, b, &ctc, &(DMatrix::identity(m, m) * w.rho_ff))
            .map_err(|e| format!("improved controller, feedforward loop: {e}"))?;
        let km = ff.k;
        let acl = a - b * &km;
        let eye = DMatrix::<f64>::identity(n, n);
        let dc = c
            * (&eye - &acl)
                .lu()
                .solve(b)
                .ok_or("improved controller: I - A + B Km is singular")?;
        let nr = dc
            .try_inverse()
            .ok_or("improved controller: the model loop has a singular DC gain (the plant has a zero at z = 1)")?;
        // low-frequency delay of T(z) = C (zI - Acl)^-1 B Nr
        // (phase at 0.01 Hz over w h: the DC group delay to well below 1e-6 samples)
        let wh = 2.0 * std::f64::consts::PI * 0.01 * sys.ts;
        let z = Complex::from_polar(1.0, wh);
        let zc = DMatrix::<Complex<f64>>::identity(n, n) * z - acl.map(|v| Complex::new(v, 0.0));
        let t = c.map(|v| Complex::new(v, 0.0))
            * zc.lu()
                .solve(&(b * &nr).map(|v| Complex::new(v, 0.0)))
                .ok_or("improved controller: model loop singular")?;
        let tau = [0, 1].map(|i| -t[(i, i)].arg() / wh);
        // LQI feedback on the augmented error system
        let mut aa = DMatrix::<f64>::zeros(n + p, n + p);
        aa.view_mut((0, 0), (n, n)).copy_from(a);
        aa.view_mut((n, 0), (p, n)).copy_from(c);
        aa.view_mut((n, n), (p, p)).fill_with_identity();
        let mut ba = DMatrix::<f64>::zeros(n + p, m);
        ba.view_mut((0, 0), (n, m)).copy_from(b);
        let mut qa = DMatrix::<f64>::zeros(n + p, n + p);
        qa.view_mut((0, 0), (n, n)).copy_from(&ctc);
        qa.view_mut((n, n), (p, p))
            .copy_from(&(DMatrix::identity(p, p) * w.q_int));
        let kfb = if w.q_int > 0.0 {
            solve_dare(&aa, &ba, &qa, &(DMatrix::identity(m, m) * w.rho_fb))
                .map_err(|e| format!("improved controller, LQI feedback: {e}"))?
                .k
        } else {
            // no integral action: LQ on the error state only
            let k = solve_dare(a, b, &ctc, &(DMatrix::identity(m, m) * w.rho_fb))
                .map_err(|e| format!("improved controller, LQ feedback: {e}"))?
                .k;
            let mut full = DMatrix::zeros(m, n + p);
            full.view_mut((0, 0), (m, n)).copy_from(&k);
            full
        };
        Ok(ImprovedDesign { km, nr, kfb, tau })
    }
}

/// Model orders whose step runs on the stack (the identified plant has 8 to 12 states).
pub const STACK_ORDER: usize = 32;

/// The running improved controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Improved {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    km: DMatrix<f64>,
    nr: DMatrix<f64>,
    kfb: DMatrix<f64>,
    xm: DVector<f64>,
    z: DVector<f64>,
    predictors: [Predictor; 2],
}

impl Improved {
    /// A controller at rest for the model `sys` (the one the design was made for).
    pub fn new(sys: &DiscreteStateSpace, d: &ImprovedDesign) -> Result<Improved, String> {
        let pred = |i: usize| Predictor::new(PREDICTOR_DEGREE, PREDICTOR_SAMPLES, d.tau[i] - 1.0);
        Ok(Improved {
            a: sys.a.clone(),
            b: sys.b.clone(),
            c: sys.c.clone(),
            km: d.km.clone(),
            nr: d.nr.clone(),
            kfb: d.kfb.clone(),
            xm: DVector::zeros(sys.a.nrows()),
            z: DVector::zeros(2),
            predictors: [pred(0)?, pred(1)?],
        })
    }

    /// One sample: stroke targets `r` [mm] for the end of the step, the filtered estimate
    /// `x_hat[k|k]`; returns the command [mm], clamped to `+/-u_max`:
    ///
    /// ```text
    /// u_ff  = clamp(N_r r_hat - K_m x_m)           (r_hat: the predicted targets)
    /// u     = clamp(u_ff - K_fb,x (x_hat - x_m) - K_fb,z z)
    /// z    += C (x_hat - x_m)                      (only while u is not clamped: anti-windup)
    /// x_m   = A x_m + B u_ff
    /// ```
    ///
    /// A step allocates nothing for model orders up to [`STACK_ORDER`].
    pub fn step(&mut self, r: [f64; 2], x_hat: &DVector<f64>, u_max: f64) -> [f64; 2] {
        let n = self.xm.len();
        let r_hat = [self.predictors[0].step(r[0]), self.predictors[1].step(r[1])];
        let xm = &self.xm;
        let uff: [f64; 2] = std::array::from_fn(|i| {
            let v =
                self.nr[(i, 0)] * r_hat[0] + self.nr[(i, 1)] * r_hat[1] - self.km.row(i).tr_dot(xm);
            v.clamp(-u_max, u_max)
        });
        // row i of m (first n columns) times e = x_hat - x_m, without forming e
        let times_e = |m: &DMatrix<f64>, i: usize| -> f64 {
            (0..n).map(|j| m[(i, j)] * (x_hat[j] - xm[j])).sum()
        };
        let unsat: [f64; 2] = std::array::from_fn(|i| {
            let feedback = times_e(&self.kfb, i)
                + self.kfb[(i, n)] * self.z[0]
                + self.kfb[(i, n + 1)] * self.z[1];
            uff[i] - feedback
        });
        let u = unsat.map(|v| v.clamp(-u_max, u_max));
        if unsat.iter().all(|v| v.abs() <= u_max) {
            let dz = [times_e(&self.c, 0), times_e(&self.c, 1)];
            self.z[0] += dz[0];
            self.z[1] += dz[1];
        }
        let next =
            |i: usize| self.a.row(i).tr_dot(xm) + self.b[(i, 0)] * uff[0] + self.b[(i, 1)] * uff[1];
        if n <= STACK_ORDER {
            let mut buf = [0.0; STACK_ORDER];
            for (i, x) in buf[..n].iter_mut().enumerate() {
                *x = next(i);
            }
            self.xm.copy_from_slice(&buf[..n]);
        } else {
            self.xm = DVector::from_fn(n, |i, _| next(i));
        }
        u
    }
}
