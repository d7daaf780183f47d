//! Modal tools shared by the reference structure and the ideal bay (docs/MODEL.md
//! "Structure and substructuring"):
//! - static condensation of DOFs without mass: `K_c = K_tt - K_to K_oo^-1 K_ot`;
//! - undamped natural frequencies of `K phi = omega^2 M phi` (M symmetric positive definite),
//!   from the symmetric eigenproblem `L^-1 K L^-T` with `M = L L^T`;
//! - Rayleigh damping `C = a0 M + a1 K` with ratio `zeta` at `w1` and `w2`:
//!   `a0 = 2 zeta w1 w2 / (w1 + w2)`, `a1 = 2 zeta / (w1 + w2)`.

use nalgebra::DMatrix;

/// `K_tt - K_to K_oo^-1 K_ot` for the kept DOFs `keep` and the condensed DOFs `drop` (0-based).
pub fn condense(k: &DMatrix<f64>, keep: &[usize], drop: &[usize]) -> Result<DMatrix<f64>, String> {
    let sub = |rows: &[usize], cols: &[usize]| {
        DMatrix::from_fn(rows.len(), cols.len(), |i, j| k[(rows[i], cols[j])])
    };
    let koo = sub(drop, drop);
    let kot = sub(drop, keep);
    let x = koo.lu().solve(&kot).ok_or_else(|| {
        "static condensation: the stiffness block of the condensed DOFs is singular \
         (is a massless DOF unrestrained?)"
            .to_string()
    })?;
    Ok(sub(keep, keep) - sub(keep, drop) * x)
}

/// Undamped natural circular frequencies [rad/s] of `(k, m)`, ascending.
pub fn natural_frequencies(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Result<Vec<f64>, String> {
    let l = m.clone().cholesky().ok_or_else(|| {
        "modal analysis: the mass matrix is not positive definite (condense massless DOFs first)"
            .to_string()
    })?;
    let l = l.l();
    let linv = l
        .clone()
        .try_inverse()
        .ok_or_else(|| "modal analysis: singular mass factor".to_string())?;
    let a = &linv * k * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let mut w2: Vec<f64> = a.symmetric_eigenvalues().iter().copied().collect();
    w2.sort_by(f64::total_cmp);
    w2.iter()
        .map(|&x| {
            if x > 0.0 {
                Ok(x.sqrt())
            } else {
                Err(format!(
                    "modal analysis: eigenvalue omega^2 = {x:e} is not positive \
                     (the stiffness matrix is not positive definite)"
                ))
            }
        })
        .collect()
}

/// Rayleigh coefficients `(a0, a1)` for damping ratio `zeta` at circular frequencies `w1`, `w2`.
pub fn rayleigh_coefficients(zeta: f64, w1: f64, w2: f64) -> (f64, f64) {
    (2.0 * zeta * w1 * w2 / (w1 + w2), 2.0 * zeta / (w1 + w2))
}

/// `C = a0 M + a1 K` with ratio `zeta` at `w1` and `w2` [rad/s].
pub fn rayleigh(m: &DMatrix<f64>, k: &DMatrix<f64>, zeta: f64, w1: f64, w2: f64) -> DMatrix<f64> {
    let (a0, a1) = rayleigh_coefficients(zeta, w1, w2);
    m * a0 + k * a1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_dof_frequencies_and_condensation() {
        // k = [[2,-1],[-1,1]] * 100, m = I: omega^2 = 100 (3 -+ sqrt 5)/2
        let k = DMatrix::from_row_slice(2, 2, &[200.0, -100.0, -100.0, 100.0]);
        let m = DMatrix::identity(2, 2);
        let w = natural_frequencies(&k, &m).unwrap();
        let s5 = 5f64.sqrt();
        assert!((w[0] - (50.0 * (3.0 - s5)).sqrt()).abs() < 1e-12);
        assert!((w[1] - (50.0 * (3.0 + s5)).sqrt()).abs() < 1e-12);
        // condensing DOF 1 leaves 100 - 100*100/200 = 50 on DOF 0 ... of the swapped problem
        let c = condense(&k, &[1], &[0]).unwrap();
        assert!((c[(0, 0)] - 50.0).abs() < 1e-12);
    }

    #[test]
    fn rayleigh_hits_the_ratio_at_both_frequencies() {
        let (a0, a1) = rayleigh_coefficients(0.05, 13.493, 165.125);
        for w in [13.493, 165.125] {
            assert!((a0 / (2.0 * w) + a1 * w / 2.0 - 0.05).abs() < 1e-15);
        }
    }

    #[test]
    fn rejects_bad_matrices() {
        let k = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let m = DMatrix::identity(2, 2);
        assert!(natural_frequencies(&k, &m)
            .unwrap_err()
            .contains("not positive"));
        assert!(natural_frequencies(&m, &k)
            .unwrap_err()
            .contains("mass matrix"));
    }
}
