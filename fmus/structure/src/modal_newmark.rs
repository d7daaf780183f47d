//! The same Newmark average-acceleration step as [`crate::newmark`], taken in the modal
//! coordinates of `(K, M)`, where it costs O(n) per step instead of two dense n x n products.
//!
//! With `K = L L^T` (Cholesky) and the symmetric eigen-decomposition
//! `L^-1 M L^-T = V diag(mu) V^T`, the modes `Phi = L^-T V` give
//!
//! ```text
//! Phi^T K Phi = I,   Phi^T M Phi = diag(mu)   (mu = 0 for the massless directions),
//! Phi^T C Phi = diag(alpha mu + beta) + U Sigma U^T
//! ```
//!
//! for `C = alpha M + beta K + E delta E^T`, a Rayleigh part plus a remainder `delta` on a few
//! DOFs (`E` picks them; `delta = Q Sigma Q^T`, `U = Phi^T E Q`, r = its rank). The reference
//! structure is Rayleigh-damped (`r = 0`); the numerical substructure's `C_N = C_ref - CP`,
//! `K_N`, `M_N` differ from Rayleigh in `(K_N, M_N)` on the three bay DOFs only (`r <= 3`).
//! Newmark's rule is linear and commutes with the change of coordinates `u = Phi q`, so the
//! step on `q` is the step on `u` up to rounding (the tests bound the difference):
//!
//! ```text
//! rhs     = Phi^T f(t+h) + diag(mu) (a0 q + q'/(beta h) + (1/(2 beta) - 1) q'')
//!                        + (diag(c) + U Sigma U^T) w,   w = a1 q + (gamma/beta - 1) q' + h (gamma/(2 beta) - 1) q''
//! K_eff   = D + U (a1 Sigma) U^T,   D = diag(1 + a1 c + a0 mu)
//! q_next  = K_eff^-1 rhs = y - Z G U^T y,   y = D^-1 rhs,  Z = D^-1 U,
//!           G = (I + a1 Sigma U^T Z)^-1 a1 Sigma       (Woodbury, no inverse of Sigma)
//! ```
//!
//! then `q''` and `q'` are updated as in the DOF form. Loads are linear combinations of shapes
//! given at construction (the ground load, the interface forces), projected on the modes once,
//! and the responses at up to [`OUTPUTS`] DOFs are rows of `Phi`, read in one pass: a step of
//! the 29-DOF frame is a few vector passes over the modes, about (25 + 6 r + 2 loads) n
//! operations.
//!
//! A system that does not fit (K not positive definite, M, C or K not symmetric, a damping
//! remainder on more than [`MAX_RANK`] DOFs) is declined: [`ModalNewmark::new`] returns `None`
//! and the caller keeps the DOF form.

use nalgebra::{DMatrix, DVector};

use marths_core::vector::dot;

use crate::newmark::{
    gemv_cols, initial_acceleration, not_positive_definite, NewmarkState, BETA, GAMMA,
};

/// Relative size below which a mode's mass, or a damping coupling between modes, is rounding
/// noise of the decomposition (about 1e4 machine epsilons).
const NOISE: f64 = 1e-12;

/// The most DOFs the non-Rayleigh damping remainder may act on in modal form.
pub const MAX_RANK: usize = 8;

/// The most DOFs read together by [`ModalNewmark::outputs`].
pub const OUTPUTS: usize = 8;

/// The modal integrator with its per-step-size factors and work vectors.
#[derive(Clone, Debug)]
pub struct ModalNewmark {
    n: usize,
    h: f64,
    /// `Phi`, row-major: row `i` gives DOF `i` over the modes.
    phi: Vec<f64>,
    /// `Phi^-1 = Phi^T K`, to take a DOF vector to the modes.
    phi_inv: DMatrix<f64>,
    /// The mass matrix in DOFs, for the initial acceleration.
    m: DMatrix<f64>,
    /// Modal masses `mu` and modal damping diagonal `c`.
    mu: Vec<f64>,
    c: Vec<f64>,
    /// Damping remainder: directions `U` (column-major, n x r) and values `Sigma`.
    u: Vec<f64>,
    sigma: Vec<f64>,
    /// Load shapes on the modes, shape `j` at `loads[j n..(j + 1) n]`.
    loads: Vec<f64>,
    shapes: usize,
    /// Rows of `Phi` of the output DOFs, interleaved: `outputs[i W + k]` is `Phi(dof_k, i)`
    /// ([`OUTPUTS`] = W columns, unused ones zero), so that all outputs are one pass.
    outputs: Vec<f64>,
    /// Per step size: `1/D`, `Z = D^-1 U` (column-major), `G` (r x r, column-major) and
    /// `P = U^T Z Sigma` (r x r, column-major).
    d_inv: Vec<f64>,
    z: Vec<f64>,
    g: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    qv: Vec<f64>,
    qa: Vec<f64>,
    rhs: Vec<f64>,
    w: Vec<f64>,
}

fn symmetric(x: &DMatrix<f64>) -> bool {
    let tol = NOISE * x.amax();
    (0..x.nrows()).all(|i| (0..i).all(|j| (x[(i, j)] - x[(j, i)]).abs() <= tol))
}

fn symmetrize(x: DMatrix<f64>) -> DMatrix<f64> {
    (&x + x.transpose()) * 0.5
}

impl ModalNewmark {
    /// The modal form of `M u'' + C u' + K u = sum_j s_j(t) shapes[j]` for step `h`, at rest,
    /// with `C = rayleigh.0 M + rayleigh.1 K` plus a remainder on at most [`MAX_RANK`] DOFs;
    /// `None` if the system does not fit it (see the module doc).
    pub fn new(
        m: &DMatrix<f64>,
        c: &DMatrix<f64>,
        k: &DMatrix<f64>,
        rayleigh: (f64, f64),
        h: f64,
        shapes: &[DVector<f64>],
    ) -> Result<Option<ModalNewmark>, String> {
        let n = k.nrows();
        if n == 0
            || [m, c, k]
                .iter()
                .any(|x| x.shape() != (n, n) || !symmetric(x))
            || shapes.iter().any(|s| s.len() != n)
        {
            return Ok(None);
        }
        // the damping remainder C - alpha M - beta K and the DOFs it acts on
        let (alpha, beta) = rayleigh;
        let rem = c - m * alpha - k * beta;
        let tiny = NOISE * c.amax();
        let support: Vec<usize> = (0..n).filter(|&i| rem.row(i).amax() > tiny).collect();
        if support.len() > MAX_RANK {
            return Ok(None);
        }
        let Some(chol) = k.clone().cholesky() else {
            return Ok(None);
        };
        let l = chol.l();
        // S = L^-1 M L^-T = L^-1 (L^-1 M)^T for a symmetric M
        let Some(x) = l.solve_lower_triangular(m) else {
            return Ok(None);
        };
        let Some(s) = l.solve_lower_triangular(&x.transpose()) else {
            return Ok(None);
        };
        let eig = symmetrize(s).symmetric_eigen();
        let mu_max = eig.eigenvalues.amax();
        if eig.eigenvalues.iter().any(|&x| x < -1e-9 * mu_max) {
            return Ok(None); // M is not positive semi-definite
        }
        let mu: Vec<f64> = eig
            .eigenvalues
            .iter()
            .map(|&x| if x > NOISE * mu_max { x } else { 0.0 })
            .collect();
        let Some(phi) = l.transpose().solve_upper_triangular(&eig.eigenvectors) else {
            return Ok(None);
        };
        let cd: Vec<f64> = mu.iter().map(|&x| alpha * x + beta).collect();
        // remainder E delta E^T = E Q Lambda Q^T E^T, so U = Phi^T E Q, Sigma = Lambda
        let delta = DMatrix::from_fn(support.len(), support.len(), |i, j| {
            rem[(support[i], support[j])]
        });
        let (lambda, q) = if support.is_empty() {
            (DVector::zeros(0), DMatrix::zeros(0, 0))
        } else {
            let e = symmetrize(delta).symmetric_eigen();
            (e.eigenvalues, e.eigenvectors)
        };
        let keep: Vec<usize> = (0..support.len())
            .filter(|&i| lambda[i].abs() > tiny)
            .collect();
        let mut u = Vec::with_capacity(keep.len() * n);
        for &kk in &keep {
            for mode in 0..n {
                u.push(
                    support
                        .iter()
                        .enumerate()
                        .map(|(s, &dof)| phi[(dof, mode)] * q[(s, kk)])
                        .sum(),
                );
            }
        }
        let sigma: Vec<f64> = keep.iter().map(|&i| lambda[i]).collect();
        let phi_t = phi.transpose();
        let loads = shapes
            .iter()
            .flat_map(|s| (&phi_t * s).iter().copied().collect::<Vec<_>>())
            .collect();
        let mut me = ModalNewmark {
            n,
            h: f64::NAN,
            // row-major Phi is the column-major storage of Phi^T
            phi: phi_t.as_slice().to_vec(),
            phi_inv: &phi_t * k,
            m: m.clone(),
            mu,
            c: cd,
            u,
            sigma,
            loads,
            shapes: shapes.len(),
            outputs: vec![0.0; n * OUTPUTS],
            d_inv: Vec::new(),
            z: Vec::new(),
            g: Vec::new(),
            p: Vec::new(),
            q: vec![0.0; n],
            qv: vec![0.0; n],
            qa: vec![0.0; n],
            rhs: vec![0.0; n],
            w: vec![0.0; n],
        };
        me.set_step_size(h)?;
        Ok(Some(me))
    }

    /// Number of DOFs (= modes).
    pub fn len(&self) -> usize {
        self.n
    }

    /// True for a system without DOFs.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Rank of the damping remainder (0 for classical damping).
    pub fn coupling_rank(&self) -> usize {
        self.sigma.len()
    }

    /// Current step size [s].
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// Use step `h` from now on: `D`, `Z`, `G` and `P` are recomputed if `h` changed. A
    /// refused `h` changes nothing.
    pub fn set_step_size(&mut self, h: f64) -> Result<(), String> {
        if h == self.h {
            return Ok(());
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("Newmark step size {h} s is not a positive number"));
        }
        let (n, r) = (self.n, self.sigma.len());
        let a0 = 1.0 / (BETA * h * h);
        let a1 = GAMMA / (BETA * h);
        let mut d_inv = Vec::with_capacity(n);
        for (c, mu) in self.c.iter().zip(&self.mu) {
            let d = 1.0 + a1 * c + a0 * mu;
            if d.is_nan() || d <= 0.0 {
                return Err(not_positive_definite(a0, a1));
            }
            d_inv.push(1.0 / d);
        }
        let u = DMatrix::from_column_slice(n, r, &self.u);
        let z = DMatrix::from_fn(n, r, |i, k| d_inv[i] * u[(i, k)]);
        let (mut g, mut p) = (Vec::new(), Vec::new());
        if r > 0 {
            // G = (I + S U^T Z)^-1 S with S = a1 Sigma; P = U^T Z Sigma
            let sigma = DMatrix::from_diagonal(&DVector::from_column_slice(&self.sigma));
            let utz = u.transpose() * &z;
            p = (&utz * &sigma).as_slice().to_vec();
            let s = &sigma * a1;
            let inner = DMatrix::identity(r, r) + &s * utz;
            g = inner
                .lu()
                .solve(&s)
                .ok_or_else(|| not_positive_definite(a0, a1))?
                .as_slice()
                .to_vec();
        }
        self.d_inv = d_inv;
        self.z = z.as_slice().to_vec();
        self.g = g;
        self.p = p;
        self.h = h;
        Ok(())
    }

    /// Start at rest under the DOF load `f0` (the acceleration as in the DOF form).
    pub fn start_at_rest(&mut self, f0: &DVector<f64>) -> Result<(), String> {
        let a = initial_acceleration(&self.m, f0)?;
        self.q.fill(0.0);
        self.qv.fill(0.0);
        let qa = &self.phi_inv * a;
        self.qa.copy_from_slice(qa.as_slice());
        Ok(())
    }

    /// Advance one step under the load `sum_j coefficients[j] shapes[j]` at `t + h`
    /// (allocation-free). Panics if the number of coefficients is not the number of shapes.
    ///
    /// With `rhs0` the right-hand side without the remainder and `y0 = D^-1 rhs0`, the
    /// remainder folds into r coefficients: `t = U^T w`, `s = U^T y0 + P t`,
    /// `q_next = y0 + Z (Sigma t - G s)`. Each pass over the modes is a plain loop over
    /// slices of one length, which the compiler vectorises.
    pub fn step(&mut self, coefficients: &[f64]) {
        let (n, r, h) = (self.n, self.sigma.len(), self.h);
        assert_eq!(coefficients.len(), self.shapes, "one coefficient per shape");
        let a0 = 1.0 / (BETA * h * h);
        let a1 = GAMMA / (BETA * h);
        let (mv, ma) = (1.0 / (BETA * h), 1.0 / (2.0 * BETA) - 1.0);
        let (cv, ca) = (GAMMA / BETA - 1.0, h * (GAMMA / (2.0 * BETA) - 1.0));
        // every per-mode slice cut to n, so the loops below run without bounds checks
        let (q, qv, qa) = (&mut self.q[..n], &mut self.qv[..n], &mut self.qa[..n]);
        let (y, w) = (&mut self.rhs[..n], &mut self.w[..n]);
        let (mu, c, d_inv) = (&self.mu[..n], &self.c[..n], &self.d_inv[..n]);
        // y = sum_j coefficients[j] loads_j
        y.fill(0.0);
        gemv_cols(&self.loads, n, 0, 0, coefficients, 1.0, y);
        for i in 0..n {
            w[i] = a1 * q[i] + cv * qv[i] + ca * qa[i];
            let rhs0 = y[i] + mu[i] * (a0 * q[i] + mv * qv[i] + ma * qa[i]) + c[i] * w[i];
            y[i] = rhs0 * d_inv[i];
        }
        if r > 0 {
            let (mut t, mut s) = ([0.0; MAX_RANK], [0.0; MAX_RANK]);
            for k in 0..r {
                let uk = &self.u[k * n..(k + 1) * n];
                t[k] = dot(uk, w);
                s[k] = dot(uk, y);
            }
            // small r x r products: (P t)_k, (G s)_k with column-major P, G
            let times = |m: &[f64], v: &[f64; MAX_RANK], k: usize| -> f64 {
                (0..r).map(|l| m[l * r + k] * v[l]).sum()
            };
            let pt: [f64; MAX_RANK] =
                std::array::from_fn(|k| if k < r { times(&self.p, &t, k) } else { 0.0 });
            for (sk, ptk) in s.iter_mut().zip(pt) {
                *sk += ptk;
            }
            let x: [f64; MAX_RANK] = std::array::from_fn(|k| {
                if k < r {
                    self.sigma[k] * t[k] - times(&self.g, &s, k)
                } else {
                    0.0
                }
            });
            gemv_cols(&self.z, n, 0, 0, &x[..r], 1.0, y);
        }
        for i in 0..n {
            let a_new = a0 * (y[i] - q[i]) - mv * qv[i] - ma * qa[i];
            qv[i] += h * ((1.0 - GAMMA) * qa[i] + GAMMA * a_new);
            qa[i] = a_new;
            q[i] = y[i];
        }
    }

    /// Choose the DOFs [`ModalNewmark::outputs`] gives (at most [`OUTPUTS`]).
    pub fn set_output_dofs(&mut self, dofs: &[usize]) -> Result<(), String> {
        if dofs.len() > OUTPUTS || dofs.iter().any(|&d| d >= self.n) {
            return Err(format!(
                "output DOFs {dofs:?}: at most {OUTPUTS}, each below {}",
                self.n
            ));
        }
        self.outputs.fill(0.0);
        for (k, &dof) in dofs.iter().enumerate() {
            for i in 0..self.n {
                self.outputs[i * OUTPUTS + k] = self.phi[dof * self.n + i];
            }
        }
        Ok(())
    }

    /// Displacements of the output DOFs, in the order given to
    /// [`ModalNewmark::set_output_dofs`] (one pass over the modes for all of them).
    pub fn outputs(&self) -> [f64; OUTPUTS] {
        let mut out = [0.0; OUTPUTS];
        for (row, &x) in self.outputs.chunks_exact(OUTPUTS).zip(&self.q) {
            for k in 0..OUTPUTS {
                out[k] += row[k] * x;
            }
        }
        out
    }

    /// Row `dof` of `Phi` times a modal vector.
    fn at(&self, dof: usize, x: &[f64]) -> f64 {
        dot(&self.phi[dof * self.n..(dof + 1) * self.n], x)
    }

    /// Displacement of DOF `dof`.
    pub fn displacement(&self, dof: usize) -> f64 {
        self.at(dof, &self.q)
    }

    /// Velocity of DOF `dof`.
    pub fn velocity(&self, dof: usize) -> f64 {
        self.at(dof, &self.qv)
    }

    /// All displacements, velocities and accelerations in DOFs (`Phi q`; allocates).
    pub fn dof_vectors(&self) -> [DVector<f64>; 3] {
        let all = |x: &[f64]| DVector::from_fn(self.n, |i, _| self.at(i, x));
        [all(&self.q), all(&self.qv), all(&self.qa)]
    }

    /// The state in modal coordinates, for saving.
    pub fn state(&self) -> NewmarkState {
        NewmarkState {
            u: self.q.clone(),
            v: self.qv.clone(),
            a: self.qa.clone(),
            modal: true,
        }
    }

    /// Restore a state from [`ModalNewmark::state`] of a system of the same size.
    pub fn set_state(&mut self, s: &NewmarkState) -> Result<(), String> {
        s.check(self.n, true)?;
        self.q.copy_from_slice(&s.u);
        self.qv.copy_from_slice(&s.v);
        self.qa.copy_from_slice(&s.a);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::newmark::Newmark;

    const RAYLEIGH: (f64, f64) = (0.4, 0.003);

    /// A 4-DOF chain with one massless DOF, Rayleigh damping plus a damper between DOFs 1
    /// and 2 (a rank-one remainder): the modal step follows the DOF step to rounding.
    fn system(extra_damper: f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let m = DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 1.5, 0.0, 1.0]));
        let k = DMatrix::from_row_slice(
            4,
            4,
            &[
                400.0, -200.0, 0.0, 0.0, -200.0, 500.0, -300.0, 0.0, 0.0, -300.0, 700.0, -400.0,
                0.0, 0.0, -400.0, 400.0,
            ],
        );
        let mut c = &m * RAYLEIGH.0 + &k * RAYLEIGH.1;
        c[(1, 1)] += extra_damper;
        c[(2, 2)] += extra_damper;
        c[(1, 2)] -= extra_damper;
        c[(2, 1)] -= extra_damper;
        (m, c, k)
    }

    fn compare(extra_damper: f64, rank: usize) {
        let (m, c, k) = system(extra_damper);
        let h = 1e-3;
        let shapes = [
            DVector::from_vec(vec![1.0, 0.0, 0.0, 0.0]),
            DVector::from_vec(vec![0.0, 0.0, 1.0, -0.5]),
        ];
        let mut modal = ModalNewmark::new(&m, &c, &k, RAYLEIGH, h, &shapes)
            .unwrap()
            .unwrap();
        assert_eq!(modal.coupling_rank(), rank);
        let mut dense = Newmark::new(m, c, k, h).unwrap();
        modal.set_output_dofs(&[3, 0]).unwrap();
        assert!(modal.set_output_dofs(&[4]).is_err());
        let load = |t: f64| [(9.0 * t).sin(), 0.3 + (2.0 * t).cos()];
        let full = |s: [f64; 2]| &shapes[0] * s[0] + &shapes[1] * s[1];
        dense.start_at_rest(&full(load(0.0))).unwrap();
        modal.start_at_rest(&full(load(0.0))).unwrap();
        let mut peak: f64 = 0.0;
        for n in 1..=5000 {
            let s = load(n as f64 * h);
            dense.step(&full(s));
            modal.step(&s);
            let [u, v, _] = modal.dof_vectors();
            peak = peak.max(dense.u().amax());
            let err = (&u - dense.u()).amax().max(h * (&v - dense.v()).amax());
            assert!(err <= 1e-10 * peak.max(1e-3), "step {n}: {err:e}");
            assert!((modal.displacement(3) - dense.u()[3]).abs() <= 1e-10 * peak.max(1e-3));
            let out = modal.outputs();
            assert!((out[0] - dense.u()[3]).abs() <= 1e-10 * peak.max(1e-3));
            assert!((out[1] - dense.u()[0]).abs() <= 1e-10 * peak.max(1e-3));
            assert_eq!(out[2], 0.0);
        }
        assert!(peak > 1e-3, "the load moved the system");
    }

    #[test]
    fn rayleigh_damping_is_diagonal_in_the_modes() {
        compare(0.0, 0);
    }

    #[test]
    fn a_local_damper_is_a_low_rank_remainder() {
        compare(2.5, 1);
    }

    /// A new step size refactorises D, Z and G: the two forms still agree after it.
    #[test]
    fn a_new_step_size_keeps_the_forms_together() {
        let (m, c, k) = system(2.0);
        let shapes = [DVector::from_vec(vec![1.0, 0.0, 0.0, 0.0])];
        let mut modal = ModalNewmark::new(&m, &c, &k, RAYLEIGH, 1e-3, &shapes)
            .unwrap()
            .unwrap();
        let mut dense = Newmark::new(m, c, k, 1e-3).unwrap();
        for (n, h) in [(200, 1e-3), (300, 2.5e-4), (100, 4e-3)] {
            modal.set_step_size(h).unwrap();
            dense.set_step_size(h).unwrap();
            for _ in 0..n {
                modal.step(&[1.0]);
                dense.step(&shapes[0]);
            }
        }
        let [u, _, _] = modal.dof_vectors();
        let err = (&u - dense.u()).amax() / dense.u().amax();
        assert!(err <= 1e-9, "{err:e}"); // rounding: a stale factor would be O(1)
        assert!(dense.u().amax() > 1e-4);
        assert!(modal.set_step_size(0.0).is_err());
    }

    #[test]
    fn declines_what_it_cannot_take() {
        let (m, c, k) = system(0.0);
        let h = 1e-3;
        let mut asym = k.clone();
        asym[(0, 1)] += 1.0;
        let new = |m: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>, h: f64| {
            ModalNewmark::new(m, c, k, RAYLEIGH, h, &[])
        };
        assert!(new(&m, &c, &asym, h).unwrap().is_none());
        let singular = DMatrix::zeros(4, 4);
        assert!(new(&m, &c, &singular, h).unwrap().is_none());
        // a damping matrix unlike Rayleigh on more DOFs than MAX_RANK
        let (n, many) = (MAX_RANK + 2, DMatrix::identity(MAX_RANK + 2, MAX_RANK + 2));
        let wide = DMatrix::from_fn(n, n, |i, j| 1.0 + (i * j) as f64);
        let wide = &wide * wide.transpose();
        assert!(new(&many, &wide, &(&many * 50.0), h).unwrap().is_none());
        assert!(new(&m, &c, &k, -1.0).is_err());
    }

    #[test]
    fn states_restore_bit_identically_and_refuse_the_dof_form() {
        let (m, c, k) = system(1.0);
        let shapes = [DVector::from_vec(vec![1.0, 0.0, 0.0, 0.0])];
        let mut a = ModalNewmark::new(&m, &c, &k, RAYLEIGH, 1e-3, &shapes)
            .unwrap()
            .unwrap();
        for _ in 0..10 {
            a.step(&[1.0]);
        }
        let mut b = a.clone();
        b.set_state(&a.state()).unwrap();
        a.step(&[0.5]);
        b.step(&[0.5]);
        assert_eq!(a.state(), b.state());
        let dof_form = NewmarkState {
            modal: false,
            ..a.state()
        };
        assert!(b.set_state(&dof_form).unwrap_err().contains("DOF"));
    }
}
