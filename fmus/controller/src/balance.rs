//! Balanced realisation of a stable discrete system (docs/MODEL.md "Control plant (state space)"):
//! the Kalman design needs it because `Q = q I` is only meaningful when every state carries
//! comparable energy.
//!
//! - Gramians from the discrete Lyapunov equations `Wc = A Wc A' + B B'` and
//!   `Wo = A' Wo A + C' C`, solved by Smith's doubling: `X <- X + A_k X A_k'`, `A_k <- A_k^2`
//!   (`X = sum_j A^j W A'^j`, converging when the spectral radius of `A` is below 1).
//! - Square-root method (Laub et al., 1987): `Wc = Lc Lc'`, `Wo = Lo Lo'` (Cholesky),
//!   `Lo' Lc = U S V'` (SVD), `T = Lc V S^-1/2`, `T^-1 = S^-1/2 U' Lo'`; then
//!   `(T^-1 A T, T^-1 B, C T, D)` has both Gramians equal to `diag(S)`, the Hankel singular
//!   values.

use marths_core::lti::DiscreteStateSpace;
use nalgebra::DMatrix;

use crate::dare::spectral_radius;

/// A balanced realisation and the transformation that gave it (`x_bal = T^-1 x`).
#[derive(Clone, Debug)]
pub struct Balanced {
    pub sys: DiscreteStateSpace,
    /// Hankel singular values, decreasing.
    pub hankel: Vec<f64>,
    pub t: DMatrix<f64>,
    pub t_inv: DMatrix<f64>,
}

/// Solve `X = A X A' + W` for a stable `A` (module doc).
pub fn discrete_lyapunov(a: &DMatrix<f64>, w: &DMatrix<f64>) -> Result<DMatrix<f64>, String> {
    let rho = spectral_radius(a);
    if rho.is_nan() || rho >= 1.0 {
        return Err(format!(
            "discrete Lyapunov equation: A has spectral radius {rho:.6} >= 1; the system must be \
             stable for its Gramians to exist"
        ));
    }
    let mut x = w.clone();
    let mut ak = a.clone();
    for _ in 0..64 {
        let add = &ak * &x * ak.transpose();
        x += &add;
        ak = &ak * &ak;
        if add.norm() <= 1e-17 * x.norm() || ak.norm() == 0.0 {
            let t = x.transpose();
            return Ok((x + t) * 0.5);
        }
    }
    Err(format!(
        "discrete Lyapunov equation: no convergence (spectral radius {rho:.6})"
    ))
}

/// Balanced realisation of a stable, minimal discrete system (module doc).
pub fn balance(sys: &DiscreteStateSpace) -> Result<Balanced, String> {
    let wc = discrete_lyapunov(&sys.a, &(&sys.b * sys.b.transpose()))?;
    let wo = discrete_lyapunov(&sys.a.transpose(), &(sys.c.transpose() * &sys.c))?;
    let not_minimal = |which: &str| {
        format!(
            "balanced realisation: the {which} Gramian is not positive definite: the system is \
             not minimal (a state is not {}); remove it before balancing",
            if which == "controllability" {
                "reachable from the inputs"
            } else {
                "seen at the outputs"
            }
        )
    };
    let lc = wc
        .cholesky()
        .ok_or_else(|| not_minimal("controllability"))?
        .unpack();
    let lo = wo
        .cholesky()
        .ok_or_else(|| not_minimal("observability"))?
        .unpack();
    let svd = (lo.transpose() * &lc).svd(true, true);
    let (u, v_t) = (svd.u.expect("requested"), svd.v_t.expect("requested"));
    let s = svd.singular_values;
    if s.iter().any(|&x| x.is_nan() || x <= 0.0) {
        return Err(not_minimal("observability"));
    }
    let s_isqrt = DMatrix::from_diagonal(&s.map(|x| 1.0 / x.sqrt()));
    let t = &lc * v_t.transpose() * &s_isqrt;
    let t_inv = &s_isqrt * u.transpose() * lo.transpose();
    let bal = DiscreteStateSpace::new(
        &t_inv * &sys.a * &t,
        &t_inv * &sys.b,
        &sys.c * &t,
        sys.d.clone(),
        sys.ts,
    )?;
    Ok(Balanced {
        sys: bal,
        hankel: s.iter().cloned().collect(),
        t,
        t_inv,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> DiscreteStateSpace {
        // badly scaled on purpose: output weights 1e6 apart
        let a = DMatrix::from_row_slice(3, 3, &[0.9, 0.1, 0.0, 0.0, 0.7, 0.2, 0.0, 0.0, -0.5]);
        let b = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1e-3, 1.0, 1.0]);
        let c = DMatrix::from_row_slice(2, 3, &[1e3, 0.0, 1.0, 0.0, 1e-3, 2.0]);
        DiscreteStateSpace::new(a, b, c, DMatrix::zeros(2, 2), 1.0 / 1024.0).unwrap()
    }

    #[test]
    fn lyapunov_solution_satisfies_the_equation() {
        let s = example();
        let w = &s.b * s.b.transpose();
        let x = discrete_lyapunov(&s.a, &w).unwrap();
        assert!((&s.a * &x * s.a.transpose() + &w - &x).norm() < 1e-12 * x.norm());
        let unstable = DMatrix::from_row_slice(1, 1, &[1.0]);
        assert!(discrete_lyapunov(&unstable, &unstable)
            .unwrap_err()
            .contains("stable"));
    }

    #[test]
    fn balanced_gramians_are_equal_and_diagonal_and_the_system_is_unchanged() {
        let s = example();
        let b = balance(&s).unwrap();
        let wc = discrete_lyapunov(&b.sys.a, &(&b.sys.b * b.sys.b.transpose())).unwrap();
        let wo =
            discrete_lyapunov(&b.sys.a.transpose(), &(b.sys.c.transpose() * &b.sys.c)).unwrap();
        let sig = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(b.hankel.clone()));
        assert!((&wc - &sig).norm() < 1e-9 * sig.norm(), "{wc}");
        assert!((&wo - &sig).norm() < 1e-9 * sig.norm(), "{wo}");
        assert!(b.hankel.windows(2).all(|w| w[0] >= w[1]));
        assert!((&b.t * &b.t_inv - DMatrix::identity(3, 3)).norm() < 1e-9);
        for w in [0.0, 100.0, 2000.0] {
            let (h0, h1) = (s.freq_response(w).unwrap(), b.sys.freq_response(w).unwrap());
            assert!((h0 - h1).norm() < 1e-9 * s.freq_response(0.0).unwrap().norm());
        }
    }

    #[test]
    fn non_minimal_system_is_rejected() {
        let mut s = example();
        s.b.row_mut(2).fill(0.0); // the third state is no longer reachable
        s.a[(1, 2)] = 0.0;
        assert!(balance(&s).unwrap_err().contains("not minimal"));
    }
}
