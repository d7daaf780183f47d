//! Newmark average-acceleration integration (gamma = 1/2, beta = 1/4) of
//! `M u'' + C u' + K u = f(t)` (BENCHMARK.md "Reference structure", "Integration"),
//! equivalent to the trapezoidal (bilinear) rule on the state-space form.
//!
//! One step from `(u, v, a)` at `t` to `t + h`, with `a0 = 1/(beta h^2)`, `a1 = gamma/(beta h)`:
//!
//! ```text
//! K_eff u'    = f(t+h) + M (a0 u + v/(beta h) + (1/(2 beta) - 1) a)
//!                      + C (a1 u + (gamma/beta - 1) v + h (gamma/(2 beta) - 1) a)
//! a'          = a0 (u' - u) - v/(beta h) - (1/(2 beta) - 1) a
//! v'          = v + h ((1 - gamma) a + gamma a')
//! K_eff       = K + a1 C + a0 M   (Cholesky, factorised once per step size)
//! ```
//!
//! DOFs without mass (rows of M all zero) are allowed: their equilibrium is enforced at every
//! step; the initial acceleration is solved on the DOFs with mass only. A step allocates
//! nothing; a new step size refactorises `K_eff`.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};
use serde::{Deserialize, Serialize};

/// Newmark parameters of the average-acceleration (trapezoidal) rule.
pub const GAMMA: f64 = 0.5;
pub const BETA: f64 = 0.25;

/// Displacement, velocity and acceleration at the current time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NewmarkState {
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
}

/// The integrator for one linear system with preallocated work vectors.
#[derive(Clone, Debug)]
pub struct Newmark {
    m: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    h: f64,
    keff: Cholesky<f64, Dyn>,
    u: DVector<f64>,
    v: DVector<f64>,
    a: DVector<f64>,
    rhs: DVector<f64>,
    w: DVector<f64>,
}

fn factorise(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    h: f64,
) -> Result<Cholesky<f64, Dyn>, String> {
    if !(h.is_finite() && h > 0.0) {
        return Err(format!("Newmark step size {h} s is not a positive number"));
    }
    let a0 = 1.0 / (BETA * h * h);
    let a1 = GAMMA / (BETA * h);
    (k + c * a1 + m * a0).cholesky().ok_or_else(|| {
        format!(
            "Newmark: the effective stiffness K + {a1:.4e} C + {a0:.4e} M is not positive \
             definite (check that K, C and M describe a stable structure)"
        )
    })
}

impl Newmark {
    /// An integrator for step `h` [s], at rest (`u = v = a = 0`). M, C, K must be square,
    /// of one size, and give a positive definite effective stiffness.
    pub fn new(
        m: DMatrix<f64>,
        c: DMatrix<f64>,
        k: DMatrix<f64>,
        h: f64,
    ) -> Result<Newmark, String> {
        let n = k.nrows();
        for (name, x) in [("M", &m), ("C", &c), ("K", &k)] {
            if x.shape() != (n, n) {
                return Err(format!(
                    "Newmark: {name} is {}x{}, expected {n}x{n} like K",
                    x.nrows(),
                    x.ncols()
                ));
            }
            if x.iter().any(|v| !v.is_finite()) {
                return Err(format!("Newmark: {name} has a non-finite entry"));
            }
        }
        let keff = factorise(&m, &c, &k, h)?;
        let z = DVector::zeros(n);
        Ok(Newmark {
            m,
            c,
            k,
            h,
            keff,
            u: z.clone(),
            v: z.clone(),
            a: z.clone(),
            rhs: z.clone(),
            w: z,
        })
    }

    /// Number of DOFs.
    pub fn len(&self) -> usize {
        self.u.len()
    }

    /// True for a system without DOFs.
    pub fn is_empty(&self) -> bool {
        self.u.is_empty()
    }

    /// Current step size [s].
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// Use step `h` from now on; refactorises `K_eff` only if `h` differs from the current one.
    pub fn set_step_size(&mut self, h: f64) -> Result<(), String> {
        if h != self.h {
            self.keff = factorise(&self.m, &self.c, &self.k, h)?;
            self.h = h;
        }
        Ok(())
    }

    /// Start at rest under load `f0`: `u = v = 0`, `M_mm a_m = f0_m` on the DOFs with mass,
    /// `a = 0` on the massless ones.
    pub fn start_at_rest(&mut self, f0: &DVector<f64>) -> Result<(), String> {
        let n = self.len();
        self.u.fill(0.0);
        self.v.fill(0.0);
        self.a.fill(0.0);
        let massive: Vec<usize> = (0..n)
            .filter(|&i| (0..n).any(|j| self.m[(i, j)] != 0.0))
            .collect();
        if massive.iter().all(|&i| f0[i] == 0.0) {
            return Ok(());
        }
        let mm = DMatrix::from_fn(massive.len(), massive.len(), |i, j| {
            self.m[(massive[i], massive[j])]
        });
        let fm = DVector::from_fn(massive.len(), |i, _| f0[massive[i]]);
        let am = mm.lu().solve(&fm).ok_or_else(|| {
            "Newmark: the mass matrix of the DOFs with mass is singular".to_string()
        })?;
        for (i, &g) in massive.iter().enumerate() {
            self.a[g] = am[i];
        }
        Ok(())
    }

    /// Advance one step under the load `f_next = f(t + h)` (allocation-free).
    pub fn step(&mut self, f_next: &DVector<f64>) {
        let h = self.h;
        let a0 = 1.0 / (BETA * h * h);
        let a1 = GAMMA / (BETA * h);
        let (mv, ma) = (1.0 / (BETA * h), 1.0 / (2.0 * BETA) - 1.0);
        let (cv, ca) = (GAMMA / BETA - 1.0, h * (GAMMA / (2.0 * BETA) - 1.0));
        // rhs = f + M (a0 u + mv v + ma a)
        self.rhs.copy_from(f_next);
        self.w.copy_from(&self.u);
        self.w.axpy(mv, &self.v, a0);
        self.w.axpy(ma, &self.a, 1.0);
        self.rhs.gemv(1.0, &self.m, &self.w, 1.0);
        // rhs += C (a1 u + cv v + ca a)
        self.w.copy_from(&self.u);
        self.w.axpy(cv, &self.v, a1);
        self.w.axpy(ca, &self.a, 1.0);
        self.rhs.gemv(1.0, &self.c, &self.w, 1.0);
        self.keff.solve_mut(&mut self.rhs);
        // a' = a0 (u' - u) - mv v - ma a, into w
        self.w.copy_from(&self.rhs);
        self.w.axpy(-a0, &self.u, a0);
        self.w.axpy(-mv, &self.v, 1.0);
        self.w.axpy(-ma, &self.a, 1.0);
        // v' = v + h (1 - gamma) a + h gamma a'
        self.v.axpy(h * (1.0 - GAMMA), &self.a, 1.0);
        self.v.axpy(h * GAMMA, &self.w, 1.0);
        std::mem::swap(&mut self.a, &mut self.w);
        std::mem::swap(&mut self.u, &mut self.rhs);
    }

    /// Displacements.
    pub fn u(&self) -> &DVector<f64> {
        &self.u
    }
    /// Velocities.
    pub fn v(&self) -> &DVector<f64> {
        &self.v
    }
    /// Accelerations.
    pub fn a(&self) -> &DVector<f64> {
        &self.a
    }

    /// The state, for saving.
    pub fn state(&self) -> NewmarkState {
        NewmarkState {
            u: self.u.as_slice().to_vec(),
            v: self.v.as_slice().to_vec(),
            a: self.a.as_slice().to_vec(),
        }
    }

    /// Restore a state of a system of the same size.
    pub fn set_state(&mut self, s: &NewmarkState) -> Result<(), String> {
        let n = self.len();
        if s.u.len() != n || s.v.len() != n || s.a.len() != n {
            return Err(format!(
                "Newmark state has {}/{}/{} entries, expected {n} (state of another model?)",
                s.u.len(),
                s.v.len(),
                s.a.len()
            ));
        }
        self.u.copy_from_slice(&s.u);
        self.v.copy_from_slice(&s.v);
        self.a.copy_from_slice(&s.a);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Single DOF: the trapezoidal rule's amplification of the free vibration is a pure
    /// rotation by `2 atan(w h / 2)` (no numerical damping), so the discrete solution of
    /// `u'' + w^2 u = 0` from `u = 1` is exactly `cos(n * 2 atan(w h / 2))`.
    #[test]
    fn free_vibration_matches_the_trapezoidal_phase() {
        let w = 2.0 * std::f64::consts::PI * 3.0;
        let h = 1.0 / 1024.0;
        let mut nm = Newmark::new(
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
            DMatrix::from_element(1, 1, w * w),
            h,
        )
        .unwrap();
        nm.set_state(&NewmarkState {
            u: vec![1.0],
            v: vec![0.0],
            a: vec![-w * w],
        })
        .unwrap();
        let f = DVector::zeros(1);
        let phase = 2.0 * (w * h / 2.0).atan();
        for n in 1..=2048 {
            nm.step(&f);
            assert!(
                (nm.u()[0] - (n as f64 * phase).cos()).abs() < 1e-10,
                "step {n}"
            );
        }
    }

    /// A massless DOF with a damper and spring in series with a mass: the step enforces its
    /// equilibrium `c v + k u = f` exactly; a constant load settles to the static solution.
    #[test]
    fn massless_dofs_and_static_limit() {
        let m = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 0.0]);
        let k = DMatrix::from_row_slice(2, 2, &[300.0, -100.0, -100.0, 100.0]);
        let c = &m * 0.5 + &k * 0.01;
        let mut nm = Newmark::new(m, c.clone(), k.clone(), 1e-3).unwrap();
        let f = DVector::from_vec(vec![1.0, 2.0]);
        nm.start_at_rest(&f).unwrap();
        assert_eq!(nm.a()[0], 0.5);
        for _ in 0..20000 {
            nm.step(&f);
            let r = (c.row(1) * nm.v())[0] + (k.row(1) * nm.u())[0] - 2.0;
            assert!(r.abs() < 1e-9, "massless equilibrium residual {r}");
        }
        let stat = k.lu().solve(&f).unwrap();
        assert!((nm.u() - stat).amax() < 1e-9);
    }

    #[test]
    fn changing_the_step_refactorises() {
        let m = DMatrix::from_element(1, 1, 1.0);
        let k = DMatrix::from_element(1, 1, 100.0);
        let mk = |h| Newmark::new(m.clone(), DMatrix::zeros(1, 1), k.clone(), h).unwrap();
        let f = DVector::from_element(1, 1.0);
        let (mut a, mut b) = (mk(1e-2), mk(5e-3));
        a.step(&f);
        b.step(&f);
        a.set_step_size(5e-3).unwrap();
        b.set_state(&a.state()).unwrap();
        a.step(&f);
        b.step(&f);
        assert_eq!(a.state(), b.state());
        assert!(a.set_step_size(-1.0).is_err());
        assert!(a.set_step_size(f64::NAN).unwrap_err().contains("step size"));
    }

    #[test]
    fn rejects_bad_systems() {
        let i = DMatrix::identity(2, 2);
        let e = Newmark::new(i.clone(), i.clone(), DMatrix::zeros(3, 3), 1e-3).unwrap_err();
        assert!(e.contains("expected 3x3"), "{e}");
        let e = Newmark::new(i.clone(), i.clone(), -&i * 1e9, 1e-3).unwrap_err();
        assert!(e.contains("not positive definite"), "{e}");
        let mut nm = Newmark::new(i.clone(), i.clone(), i, 1e-3).unwrap();
        let bad = NewmarkState {
            u: vec![0.0],
            v: vec![0.0],
            a: vec![0.0],
        };
        assert!(nm.set_state(&bad).unwrap_err().contains("expected 2"));
    }
}
