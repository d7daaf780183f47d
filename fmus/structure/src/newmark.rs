//! Newmark average-acceleration integration (gamma = 1/2, beta = 1/4) of
//! `M u'' + C u' + K u = f(t)` (docs/MODEL.md "Structure and substructuring"),
//! equivalent to the trapezoidal (bilinear) rule on the state-space form.
//!
//! One step from `(u, v, a)` at `t` to `t + h`, with `a0 = 1/(beta h^2)`, `a1 = gamma/(beta h)`:
//!
//! ```text
//! K_eff u'    = f(t+h) + M (a0 u + v/(beta h) + (1/(2 beta) - 1) a)
//!                      + C (a1 u + (gamma/beta - 1) v + h (gamma/(2 beta) - 1) a)
//! a'          = a0 (u' - u) - v/(beta h) - (1/(2 beta) - 1) a
//! v'          = v + h ((1 - gamma) a + gamma a')
//! K_eff       = K + a1 C + a0 M   (Cholesky-factorised and inverted once per step size)
//! ```
//!
//! DOFs without mass (rows of M all zero) are allowed: their equilibrium is enforced at every
//! step; the initial acceleration is solved on the DOFs with mass only. A step allocates
//! nothing; a new step size refactorises `K_eff`. A step is two dense matrix-vector products
//! (C, then `K_eff^-1` from the Cholesky factor) blocked over contiguous columns, and fused
//! vector loops; a diagonal M is applied as a diagonal. (For the 29-DOF frame this is about
//! 4x faster than two triangular solves per step and agrees with the oracles to 3e-11.)

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Newmark parameters of the average-acceleration (trapezoidal) rule.
pub const GAMMA: f64 = 0.5;
pub const BETA: f64 = 0.25;

/// Displacement, velocity and acceleration at the current time, in the integrator's
/// coordinates: DOFs ([`Newmark`]) or modes ([`crate::modal_newmark::ModalNewmark`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NewmarkState {
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    /// True for modal coordinates.
    pub modal: bool,
}

impl NewmarkState {
    /// Check that the state fits an integrator of `n` coordinates of the kind `modal`.
    pub fn check(&self, n: usize, modal: bool) -> Result<(), String> {
        if self.u.len() != n || self.v.len() != n || self.a.len() != n {
            return Err(format!(
                "Newmark state has {}/{}/{} entries, expected {n} (state of another model?)",
                self.u.len(),
                self.v.len(),
                self.a.len()
            ));
        }
        if self.modal != modal {
            let kind = |m: bool| if m { "modal" } else { "DOF" };
            return Err(format!(
                "Newmark state is in {} coordinates, the integrator works in {} coordinates \
                 (state of another model?)",
                kind(self.modal),
                kind(modal)
            ));
        }
        Ok(())
    }
}

/// The initial acceleration at rest under load `f0`: `M_mm a_m = f0_m` on the DOFs with mass,
/// `a = 0` on the massless ones.
pub fn initial_acceleration(m: &DMatrix<f64>, f0: &DVector<f64>) -> Result<DVector<f64>, String> {
    let n = m.nrows();
    let mut a = DVector::zeros(n);
    let massive: Vec<usize> = (0..n)
        .filter(|&i| (0..n).any(|j| m[(i, j)] != 0.0))
        .collect();
    if massive.iter().all(|&i| f0[i] == 0.0) {
        return Ok(a);
    }
    let mm = DMatrix::from_fn(massive.len(), massive.len(), |i, j| {
        m[(massive[i], massive[j])]
    });
    let fm = DVector::from_fn(massive.len(), |i, _| f0[massive[i]]);
    let am = mm
        .lu()
        .solve(&fm)
        .ok_or_else(|| "Newmark: the mass matrix of the DOFs with mass is singular".to_string())?;
    for (i, &g) in massive.iter().enumerate() {
        a[g] = am[i];
    }
    Ok(a)
}

/// The integrator for one linear system with preallocated work vectors.
#[derive(Clone, Debug)]
pub struct Newmark {
    m: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    /// diag(M) when M is diagonal (applied as such in the step).
    m_diag: Option<Vec<f64>>,
    h: f64,
    keff: Factor,
    u: DVector<f64>,
    v: DVector<f64>,
    a: DVector<f64>,
    rhs: DVector<f64>,
    w: DVector<f64>,
}

/// `K_eff^-1`, column-major, computed once per step size from the Cholesky factorisation
/// `K_eff = L L^T` (`L^-T L^-1`). Applying it is one dense matrix-vector product, which for
/// these small systems is several times faster than two triangular solves and as accurate for
/// the well-conditioned `K_eff` of a time step (the oracle tests bound the difference).
#[derive(Clone, Debug)]
struct Factor {
    inv: Vec<f64>,
}

/// Columns handled per pass over the output vector.
const BLOCK: usize = 4;

impl Factor {
    /// `x = K_eff^-1 b`.
    fn solve(&self, b: &[f64], x: &mut [f64]) {
        x.fill(0.0);
        gemv_cols(&self.inv, b.len(), 0, 0, b, 1.0, x);
    }
}

/// The error of an effective stiffness `K + a1 C + a0 M` that is not positive definite.
pub(crate) fn not_positive_definite(a0: f64, a1: f64) -> String {
    format!(
        "Newmark: the effective stiffness K + {a1:.4e} C + {a0:.4e} M is not positive \
         definite (check that K, C and M describe a stable structure)"
    )
}

/// `y += alpha A[row0.., col0..col0 + x.len()] x` for a column-major A with leading dimension
/// `lda` and `y.len()` rows, [`BLOCK`] columns per pass over `y` (the last 1 to 3 in one pass).
pub(crate) fn gemv_cols(
    a: &[f64],
    lda: usize,
    row0: usize,
    col0: usize,
    x: &[f64],
    alpha: f64,
    y: &mut [f64],
) {
    let m = y.len();
    let col = |c: usize| &a[(col0 + c) * lda + row0..(col0 + c) * lda + row0 + m];
    let mut c = 0;
    while c + BLOCK <= x.len() {
        let (a0, a1, a2, a3) = (col(c), col(c + 1), col(c + 2), col(c + 3));
        let (x0, x1, x2, x3) = (
            alpha * x[c],
            alpha * x[c + 1],
            alpha * x[c + 2],
            alpha * x[c + 3],
        );
        for i in 0..m {
            y[i] += a0[i] * x0 + a1[i] * x1 + a2[i] * x2 + a3[i] * x3;
        }
        c += BLOCK;
    }
    match x.len() - c {
        0 => {}
        1 => {
            let (a0, x0) = (col(c), alpha * x[c]);
            for i in 0..m {
                y[i] += a0[i] * x0;
            }
        }
        2 => {
            let (a0, a1) = (col(c), col(c + 1));
            let (x0, x1) = (alpha * x[c], alpha * x[c + 1]);
            for i in 0..m {
                y[i] += a0[i] * x0 + a1[i] * x1;
            }
        }
        _ => {
            let (a0, a1, a2) = (col(c), col(c + 1), col(c + 2));
            let (x0, x1, x2) = (alpha * x[c], alpha * x[c + 1], alpha * x[c + 2]);
            for i in 0..m {
                y[i] += a0[i] * x0 + a1[i] * x1 + a2[i] * x2;
            }
        }
    }
}

/// `y += A x` for a column-major square A.
fn gemv_add(a: &[f64], x: &[f64], y: &mut [f64]) {
    gemv_cols(a, y.len(), 0, 0, x, 1.0, y);
}

fn factorise(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    h: f64,
) -> Result<Factor, String> {
    if !(h.is_finite() && h > 0.0) {
        return Err(format!("Newmark step size {h} s is not a positive number"));
    }
    let a0 = 1.0 / (BETA * h * h);
    let a1 = GAMMA / (BETA * h);
    let chol = (k + c * a1 + m * a0)
        .cholesky()
        .ok_or_else(|| not_positive_definite(a0, a1))?;
    let inv = chol.inverse();
    let inv = (&inv + inv.transpose()) * 0.5; // exactly symmetric
    Ok(Factor {
        inv: inv.as_slice().to_vec(),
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
        let is_diagonal = (0..n).all(|j| (0..n).all(|i| i == j || m[(i, j)] == 0.0));
        let m_diag = is_diagonal.then(|| m.diagonal().as_slice().to_vec());
        let z = DVector::zeros(n);
        Ok(Newmark {
            m,
            c,
            k,
            m_diag,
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
        self.u.fill(0.0);
        self.v.fill(0.0);
        self.a = initial_acceleration(&self.m, f0)?;
        Ok(())
    }

    /// Advance one step under the load `f_next = f(t + h)` (allocation-free).
    pub fn step(&mut self, f_next: &DVector<f64>) {
        let h = self.h;
        let a0 = 1.0 / (BETA * h * h);
        let a1 = GAMMA / (BETA * h);
        let (mv, ma) = (1.0 / (BETA * h), 1.0 / (2.0 * BETA) - 1.0);
        let (cv, ca) = (GAMMA / BETA - 1.0, h * (GAMMA / (2.0 * BETA) - 1.0));
        let (u, v, acc) = (
            self.u.as_slice(),
            self.v.as_mut_slice(),
            self.a.as_mut_slice(),
        );
        let (rhs, w) = (self.rhs.as_mut_slice(), self.w.as_mut_slice());
        // rhs = f + M (a0 u + mv v + ma a)
        match &self.m_diag {
            Some(d) => {
                for i in 0..u.len() {
                    rhs[i] = f_next[i] + d[i] * (a0 * u[i] + mv * v[i] + ma * acc[i]);
                }
            }
            None => {
                for i in 0..u.len() {
                    w[i] = a0 * u[i] + mv * v[i] + ma * acc[i];
                }
                rhs.copy_from_slice(f_next.as_slice());
                gemv_add(self.m.as_slice(), w, rhs);
            }
        }
        // rhs += C (a1 u + cv v + ca a)
        for i in 0..u.len() {
            w[i] = a1 * u[i] + cv * v[i] + ca * acc[i];
        }
        gemv_add(self.c.as_slice(), w, rhs);
        // u' = K_eff^-1 rhs, into w
        self.keff.solve(rhs, w);
        // a' = a0 (u' - u) - mv v - ma a;  v' = v + h ((1 - gamma) a + gamma a')
        for i in 0..u.len() {
            let a_new = a0 * (w[i] - u[i]) - mv * v[i] - ma * acc[i];
            v[i] += h * ((1.0 - GAMMA) * acc[i] + GAMMA * a_new);
            acc[i] = a_new;
        }
        std::mem::swap(&mut self.u, &mut self.w);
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
            modal: false,
        }
    }

    /// Restore a state of a system of the same size.
    pub fn set_state(&mut self, s: &NewmarkState) -> Result<(), String> {
        s.check(self.len(), false)?;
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
            modal: false,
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

    /// A dense (non-diagonal) M against the trapezoidal rule on the state-space form
    /// `E x' = A x + B f`, `x = [u; v]`, `E = diag(I, M)`, `A = [[0, I], [-K, -C]]`:
    /// `(E - h/2 A) x' = (E + h/2 A) x + h/2 B (f + f')`.
    #[test]
    fn dense_mass_matches_the_trapezoidal_state_space_rule() {
        let m = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let k = DMatrix::from_row_slice(
            3,
            3,
            &[
                900.0, -300.0, 0.0, -300.0, 700.0, -200.0, 0.0, -200.0, 400.0,
            ],
        );
        let c = &m * 0.3 + &k * 0.002;
        let h = 0.01;
        let mut nm = Newmark::new(m.clone(), c.clone(), k.clone(), h).unwrap();
        let load = |t: f64| DVector::from_vec(vec![(7.0 * t).sin(), 0.5 * (3.0 * t).cos(), -0.2]);
        nm.start_at_rest(&load(0.0)).unwrap();
        let mut e = DMatrix::<f64>::identity(6, 6);
        e.view_mut((3, 3), (3, 3)).copy_from(&m);
        let mut a = DMatrix::<f64>::zeros(6, 6);
        a.view_mut((0, 3), (3, 3)).fill_with_identity();
        a.view_mut((3, 0), (3, 3)).copy_from(&(-&k));
        a.view_mut((3, 3), (3, 3)).copy_from(&(-&c));
        let lu = (&e - &a * (h / 2.0)).lu();
        let rhs = &e + &a * (h / 2.0);
        let mut x = DVector::<f64>::zeros(6);
        for n in 1..=500 {
            let (t0, t1) = ((n - 1) as f64 * h, n as f64 * h);
            let mut b = DVector::<f64>::zeros(6);
            b.rows_mut(3, 3)
                .copy_from(&((load(t0) + load(t1)) * (h / 2.0)));
            x = lu.solve(&(&rhs * &x + b)).unwrap();
            nm.step(&load(t1));
            let err = (nm.u() - x.rows(0, 3))
                .amax()
                .max((nm.v() - x.rows(3, 3)).amax());
            assert!(err < 1e-12 * (1.0 + x.amax()), "step {n}: {err:e}");
        }
        assert!(x.amax() > 1e-4, "the load moved the system");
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
            modal: false,
        };
        assert!(nm.set_state(&bad).unwrap_err().contains("expected 2"));
    }
}
