//! Discrete algebraic Riccati equation (DARE), control form as `scipy.linalg.solve_discrete_are`:
//!
//! `X = A' X A - A' X B (R + B' X B)^-1 B' X A + Q`,
//!
//! solved for the stabilising `X` (all eigenvalues of `A - B K` inside the unit circle,
//! `K = (R + B' X B)^-1 B' X A`) by the structure-preserving doubling algorithm (Chu, Fan and
//! Lin, "A structure-preserving doubling algorithm for periodic discrete-time algebraic Riccati
//! equations", 2005): with `G = B R^-1 B'`, `A0 = A`, `G0 = G`, `H0 = Q`,
//!
//! `W = I + G_k H_k`, `A_{k+1} = A_k W^-1 A_k`, `G_{k+1} = G_k + A_k W^-1 G_k A_k'`,
//! `H_{k+1} = H_k + A_k' H_k W^-1 A_k`, and `H_k -> X` quadratically.
//!
//! The estimator (Kalman filter) uses the dual equation: `A -> A'`, `B -> C'`, `Q -> G Qn G'`.
//!
//! Checks, each a [`DareError`] naming the cause: square and matching sizes, finite entries,
//! `R` symmetric positive definite, `Q` symmetric positive semidefinite, `(A, B)` stabilisable
//! and `(Q, A)` detectable (Popov-Belevitch-Hautus tests on the eigenvalues with `|l| >= 1`),
//! convergence, and the relative residual of the equation at the solution.

use nalgebra::{Complex, DMatrix};

/// Largest relative residual `|X - A'XA + A'XB(R+B'XB)^-1B'XA - Q| / max(|X|, |Q|)` accepted.
pub const RESIDUAL_TOL: f64 = 1e-9;
/// Iteration limit of the doubling algorithm (it converges in 10-30 steps when it does).
const MAX_ITER: usize = 100;

/// Why the DARE has no (computable) stabilising solution.
#[derive(Clone, Debug, PartialEq)]
pub enum DareError {
    /// Matrix sizes do not fit together.
    Shape(String),
    /// A matrix has a NaN or infinite entry.
    NotFinite(&'static str),
    /// `R` is not symmetric positive definite.
    RNotPositiveDefinite(String),
    /// `Q` is not symmetric positive semidefinite (a negative covariance or weight).
    QNotPositiveSemidefinite(String),
    /// An eigenvalue of `A` on or outside the unit circle cannot be moved through `B`.
    NotStabilisable(Complex<f64>),
    /// An eigenvalue of `A` on or outside the unit circle is not seen by `Q`.
    NotDetectable(Complex<f64>),
    /// The doubling iteration did not converge (or produced non-finite numbers).
    NoConvergence(String),
    /// The solution does not satisfy the equation to [`RESIDUAL_TOL`].
    Residual(f64),
}

impl std::fmt::Display for DareError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DareError::Shape(m) => write!(f, "Riccati equation: {m}"),
            DareError::NotFinite(name) => {
                write!(f, "Riccati equation: {name} has a NaN or infinite entry; give finite numbers")
            }
            DareError::RNotPositiveDefinite(m) => write!(
                f,
                "Riccati equation: R (measurement noise covariance / input weight) is not \
                 symmetric positive definite ({m}); give positive variances"
            ),
            DareError::QNotPositiveSemidefinite(m) => write!(
                f,
                "Riccati equation: Q (process noise covariance / state weight) is not \
                 symmetric positive semidefinite ({m}); a covariance cannot be negative"
            ),
            DareError::NotStabilisable(l) => write!(
                f,
                "Riccati equation: (A, B) is not stabilisable: the mode at eigenvalue {:.6}{:+.6}i \
                 (|l| = {:.6}) cannot be reached from the inputs; no stabilising gain exists",
                l.re,
                l.im,
                l.norm()
            ),
            DareError::NotDetectable(l) => write!(
                f,
                "Riccati equation: (Q, A) is not detectable: the mode at eigenvalue {:.6}{:+.6}i \
                 (|l| = {:.6}) is not weighted by Q; give Q weight on it (q > 0)",
                l.re,
                l.im,
                l.norm()
            ),
            DareError::NoConvergence(m) => write!(f, "Riccati equation: no convergence ({m})"),
            DareError::Residual(r) => write!(
                f,
                "Riccati equation: the solution's relative residual {r:.3e} exceeds {RESIDUAL_TOL:.0e} \
                 (the problem is too ill-conditioned; use a balanced realisation)"
            ),
        }
    }
}
impl std::error::Error for DareError {}

/// The stabilising solution and what it gives.
#[derive(Clone, Debug)]
pub struct DareSolution {
    /// `X`, symmetric positive semidefinite.
    pub x: DMatrix<f64>,
    /// `K = (R + B' X B)^-1 B' X A` (state feedback `u = -K x`).
    pub k: DMatrix<f64>,
    /// Relative residual of the equation at `X`.
    pub residual: f64,
    /// Spectral radius of `A - B K` (< 1).
    pub closed_loop_radius: f64,
    /// Doubling iterations taken.
    pub iterations: usize,
}

/// Solve the DARE (module doc) for its stabilising solution.
pub fn solve_dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DareSolution, DareError> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || n == 0 {
        return Err(DareError::Shape(format!(
            "A is {}x{}, it must be square and non-empty",
            n,
            a.ncols()
        )));
    }
    if b.nrows() != n {
        return Err(DareError::Shape(format!(
            "B has {} rows, A has {n}",
            b.nrows()
        )));
    }
    if q.shape() != (n, n) {
        return Err(DareError::Shape(format!(
            "Q is {}x{}, it must be {n}x{n}",
            q.nrows(),
            q.ncols()
        )));
    }
    if r.shape() != (m, m) {
        return Err(DareError::Shape(format!(
            "R is {}x{}, it must be {m}x{m}",
            r.nrows(),
            r.ncols()
        )));
    }
    for (name, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        if mat.iter().any(|v| !v.is_finite()) {
            return Err(DareError::NotFinite(name));
        }
    }
    check_symmetric(r, "R").map_err(DareError::RNotPositiveDefinite)?;
    check_symmetric(q, "Q").map_err(DareError::QNotPositiveSemidefinite)?;
    let r_chol = r.clone().cholesky().ok_or_else(|| {
        DareError::RNotPositiveDefinite(format!(
            "smallest eigenvalue {:.3e}",
            r.clone().symmetric_eigenvalues().min()
        ))
    })?;
    let q_min = q.clone().symmetric_eigenvalues().min();
    if q_min < -1e-12 * q.norm().max(f64::MIN_POSITIVE) {
        return Err(DareError::QNotPositiveSemidefinite(format!(
            "smallest eigenvalue {q_min:.3e}"
        )));
    }
    pbh_checks(a, b, q)?;

    // Doubling iteration.
    let eye = DMatrix::<f64>::identity(n, n);
    let mut ak = a.clone();
    let mut gk = b * r_chol.solve(&b.transpose());
    symmetrize(&mut gk);
    let mut hk = q.clone();
    let mut iterations = 0;
    loop {
        iterations += 1;
        if iterations > MAX_ITER {
            return Err(DareError::NoConvergence(format!(
                "{MAX_ITER} doubling steps"
            )));
        }
        let w = (&eye + &gk * &hk).lu();
        let w_a = w
            .solve(&ak)
            .ok_or_else(|| DareError::NoConvergence("I + G H is singular".into()))?;
        let w_g = w
            .solve(&gk)
            .ok_or_else(|| DareError::NoConvergence("I + G H is singular".into()))?;
        let h_next = &hk + ak.transpose() * &hk * &w_a;
        let g_next = &gk + &ak * w_g * ak.transpose();
        let a_next = &ak * w_a;
        if h_next.iter().any(|v| !v.is_finite()) {
            return Err(DareError::NoConvergence(format!(
                "non-finite iterate at step {iterations}"
            )));
        }
        let change = (&h_next - &hk).norm();
        let scale = h_next.norm().max(f64::MIN_POSITIVE);
        hk = h_next;
        gk = g_next;
        ak = a_next;
        symmetrize(&mut hk);
        symmetrize(&mut gk);
        if change <= 1e-14 * scale {
            break;
        }
    }
    let x = hk;
    let btx = b.transpose() * &x;
    let s = (r + &btx * b).cholesky().ok_or_else(|| {
        DareError::NoConvergence("R + B' X B is not positive definite at the solution".into())
    })?;
    let k = s.solve(&(&btx * a));
    let res = a.transpose() * &x * a - &x - (&btx * a).transpose() * &k + q;
    let residual = res.norm() / x.norm().max(q.norm()).max(f64::MIN_POSITIVE);
    if residual.is_nan() || residual > RESIDUAL_TOL {
        return Err(DareError::Residual(residual));
    }
    let closed_loop_radius = spectral_radius(&(a - b * &k));
    if closed_loop_radius.is_nan() || closed_loop_radius >= 1.0 {
        return Err(DareError::NoConvergence(format!(
            "the solution is not stabilising (closed-loop spectral radius {closed_loop_radius:.6})"
        )));
    }
    Ok(DareSolution {
        x,
        k,
        residual,
        closed_loop_radius,
        iterations,
    })
}

/// Largest eigenvalue modulus of a square matrix.
pub fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

fn symmetrize(m: &mut DMatrix<f64>) {
    let t = m.transpose();
    *m += t;
    *m *= 0.5;
}

fn check_symmetric(m: &DMatrix<f64>, name: &str) -> Result<(), String> {
    let asym = (m - m.transpose()).norm();
    if asym > 1e-10 * m.norm().max(f64::MIN_POSITIVE) {
        return Err(format!(
            "{name} is not symmetric (|{name} - {name}'| = {asym:.3e})"
        ));
    }
    Ok(())
}

/// PBH tests: for every eigenvalue `l` of `A` with `|l| >= 1 - 1e-10`, `[l I - A, B]` must have
/// full row rank (stabilisable) and `[l I - A; Q]` full column rank (detectable).
fn pbh_checks(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<(), DareError> {
    let n = a.nrows();
    let to_c = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
    let (ac, bc, qc) = (to_c(a), to_c(b), to_c(q));
    let scale = a.norm().max(1.0);
    for l in a.complex_eigenvalues().iter() {
        if l.norm() < 1.0 - 1e-10 {
            continue;
        }
        let shifted = DMatrix::<Complex<f64>>::identity(n, n) * *l - &ac;
        let mut row = DMatrix::<Complex<f64>>::zeros(n, n + b.ncols());
        row.view_mut((0, 0), (n, n)).copy_from(&shifted);
        row.view_mut((0, n), (n, b.ncols()))
            .copy_from(&(&bc * Complex::new(scale / b.norm().max(f64::MIN_POSITIVE), 0.0)));
        if min_singular(row) <= 1e-10 * scale {
            return Err(DareError::NotStabilisable(*l));
        }
        let mut col = DMatrix::<Complex<f64>>::zeros(2 * n, n);
        col.view_mut((0, 0), (n, n)).copy_from(&shifted);
        col.view_mut((n, 0), (n, n))
            .copy_from(&(&qc * Complex::new(scale / q.norm().max(f64::MIN_POSITIVE), 0.0)));
        if min_singular(col) <= 1e-10 * scale {
            return Err(DareError::NotDetectable(*l));
        }
    }
    Ok(())
}

fn min_singular(m: DMatrix<Complex<f64>>) -> f64 {
    m.singular_values()
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn residual_of(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        q: &DMatrix<f64>,
        r: &DMatrix<f64>,
        x: &DMatrix<f64>,
    ) -> f64 {
        let btx = b.transpose() * x;
        let inner = (r + &btx * b).try_inverse().unwrap();
        (a.transpose() * x * a - x - (&btx * a).transpose() * inner * (&btx * a) + q).norm()
    }

    #[test]
    fn scalar_case_matches_the_closed_form() {
        // x = a^2 x - a^2 x^2 b^2 / (r + b^2 x) + q  =>  b^2 x^2 + (r - a^2 r - q b^2) x - q r = 0
        let (a, b, q, r) = (1.2f64, 0.5f64, 2.0f64, 0.3f64);
        let (qa, qb, qc) = (b * b, r - a * a * r - q * b * b, -q * r);
        let exact = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let s = solve_dare(&m(a), &m(b), &m(q), &m(r)).unwrap();
        assert!(
            (s.x[(0, 0)] - exact).abs() < 1e-12 * exact,
            "{} vs {exact}",
            s.x[(0, 0)]
        );
        assert!(s.closed_loop_radius < 1.0);
    }

    #[test]
    fn unstable_mimo_case_satisfies_the_equation() {
        let a = DMatrix::from_row_slice(3, 3, &[1.1, 0.2, 0.0, 0.0, 0.9, 0.3, 0.1, 0.0, 1.05]);
        let b = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 0.5, 0.2, 1.0]);
        let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 0.0, 2.0]));
        let r = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.1, 2.0]);
        let s = solve_dare(&a, &b, &q, &r).unwrap();
        assert!(residual_of(&a, &b, &q, &r, &s.x) < 1e-10 * s.x.norm());
        assert!(s.closed_loop_radius < 1.0 && s.residual < RESIDUAL_TOL);
        assert!(s.x.clone().symmetric_eigenvalues().min() > 0.0);
    }

    #[test]
    fn clear_errors() {
        let eye = DMatrix::<f64>::identity(2, 2);
        let a = DMatrix::from_row_slice(2, 2, &[1.5, 0.0, 0.0, 0.5]);
        // the unstable first state has no input
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let e = solve_dare(&a, &b, &eye, &DMatrix::identity(1, 1)).unwrap_err();
        assert!(
            matches!(e, DareError::NotStabilisable(l) if (l.re - 1.5).abs() < 1e-12),
            "{e}"
        );
        assert!(e.to_string().contains("not stabilisable"));
        // the unstable state is not weighted
        let q = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.0]);
        let e = solve_dare(&a, &eye, &q, &eye).unwrap_err();
        assert!(matches!(e, DareError::NotDetectable(_)), "{e}");
        // negative covariance
        let e = solve_dare(&a, &eye, &(-&eye), &eye).unwrap_err();
        assert!(matches!(e, DareError::QNotPositiveSemidefinite(_)), "{e}");
        assert!(e.to_string().contains("cannot be negative"));
        let e = solve_dare(&a, &eye, &eye, &(&eye * 0.0)).unwrap_err();
        assert!(matches!(e, DareError::RNotPositiveDefinite(_)), "{e}");
        let mut bad = eye.clone();
        bad[(0, 1)] = f64::NAN;
        assert_eq!(
            solve_dare(&a, &eye, &bad, &eye).unwrap_err(),
            DareError::NotFinite("Q")
        );
        assert!(matches!(
            solve_dare(&a, &b, &eye, &eye).unwrap_err(),
            DareError::Shape(_)
        ));
    }
}
