//! The ideal 3-DOF model of the physical bay (docs/MODEL.md "Structure and substructuring"): DOFs
//! (x27, theta29, theta21), axial deformation neglected, E = 200 GPa, columns S3x5.7 pinned at
//! the base (Ac = 1.670 in^2, Ic = 2.520 in^4, Lc = 635 mm), beam Ab = 0.947 in^2,
//! Ib = 0.6132 in^4, Lb = 762 mm; with a = E Ic, b = E Ib:
//!
//! ```text
//! KP = [[ 6a/Lc^3,      -3a/Lc^2,       -3a/Lc^2     ],
//!       [-3a/Lc^2,  3a/Lc + 4b/Lb,      -2b/Lb       ],
//!       [-3a/Lc^2,      -2b/Lb,      3a/Lc + 4b/Lb   ]]
//! ```
//!
//! in the reference model's (SAP2000) rotation convention, as the benchmark's tool writes it.
//! Lumped mass m1 = rho (Ab Lb + Ac Lc) on x27; for the eigen-analysis only
//! m2 = (rho Ab Lb / 2) Lb^2/12 + (rho Ac Lc / 2) Lc^2/12 on each rotation, MP = diag(m1, m2, m2).
//! CP = Rayleigh (a0 MP + a1 KP), 5 % at the first and third frequencies of (KP, MP).
//!
//! The density is an option: 785e3 kg/m^3 (100 x steel, the benchmark tool's value, default;
//! m1 about 902.6 kg) or 7850 (steel; m1 about 9 kg).

use nalgebra::DMatrix;

use crate::modal;

/// Young's modulus [Pa].
pub const E: f64 = 200e9;
/// One inch [m].
pub const INCH: f64 = 0.0254;
/// Column S3x5.7: area [in^2], second moment [in^4], length [m].
pub const COLUMN_AREA_IN2: f64 = 1.670;
pub const COLUMN_INERTIA_IN4: f64 = 2.520;
pub const COLUMN_LENGTH: f64 = 0.635;
/// Beam: area [in^2], second moment [in^4], length [m].
pub const BEAM_AREA_IN2: f64 = 0.947;
pub const BEAM_INERTIA_IN4: f64 = 0.6132;
pub const BEAM_LENGTH: f64 = 0.762;
/// The benchmark tool's density [kg/m^3] (100 x steel), the default.
pub const DENSITY_BENCHMARK: f64 = 785e3;
/// Steel [kg/m^3].
pub const DENSITY_STEEL: f64 = 7850.0;
/// Damping ratio of CP.
pub const DAMPING_RATIO: f64 = 0.05;

/// The ideal bay's matrices in the order (x27, theta29, theta21), SAP2000 rotations.
#[derive(Clone, Debug)]
pub struct IdealBay {
    pub kp: DMatrix<f64>,
    /// Eigen-analysis mass diag(m1, m2, m2).
    pub mp: DMatrix<f64>,
    pub cp: DMatrix<f64>,
    /// Lumped mass on x27, the only mass the dynamics remove from the reference.
    pub m1: f64,
    pub m2: f64,
    /// Circular frequencies [rad/s] of (KP, MP), ascending.
    pub omega: Vec<f64>,
}

impl IdealBay {
    /// The ideal bay for a material density [kg/m^3] (> 0, finite).
    pub fn new(density: f64) -> Result<IdealBay, String> {
        if !(density.is_finite() && density > 0.0) {
            return Err(format!(
                "density {density} kg/m3 is not a positive number; use 785e3 (benchmark) or \
                 7850 (steel)"
            ));
        }
        let ac = COLUMN_AREA_IN2 * INCH.powi(2);
        let ic = COLUMN_INERTIA_IN4 * INCH.powi(4);
        let ab = BEAM_AREA_IN2 * INCH.powi(2);
        let ib = BEAM_INERTIA_IN4 * INCH.powi(4);
        let (lc, lb) = (COLUMN_LENGTH, BEAM_LENGTH);
        let (a, b) = (E * ic, E * ib);
        let kxx = 6.0 * a / lc.powi(3);
        let kxr = -3.0 * a / lc.powi(2);
        let krr = 3.0 * a / lc + 4.0 * b / lb;
        let krs = -2.0 * b / lb;
        let kp = DMatrix::from_row_slice(3, 3, &[kxx, kxr, kxr, kxr, krr, krs, kxr, krs, krr]);
        let m1 = density * (ab * lb + ac * lc);
        let m2 = density * ab * lb / 2.0 * lb.powi(2) / 12.0
            + density * ac * lc / 2.0 * lc.powi(2) / 12.0;
        let mp = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![m1, m2, m2]));
        let omega = modal::natural_frequencies(&kp, &mp)?;
        let cp = modal::rayleigh(&mp, &kp, DAMPING_RATIO, omega[0], omega[2]);
        Ok(IdealBay {
            kp,
            mp,
            cp,
            m1,
            m2,
            omega,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn removed_mass_matches_the_benchmark() {
        // the benchmark's problem statement: about 902.6 kg with 785e3, about 9 kg with 7850
        let b = IdealBay::new(DENSITY_BENCHMARK).unwrap();
        assert!((b.m1 - 902.6).abs() < 0.1, "m1 = {}", b.m1);
        let s = IdealBay::new(DENSITY_STEEL).unwrap();
        assert!(
            (s.m1 * 100.0 - b.m1).abs() < 1e-9 && (s.m1 - 9.03).abs() < 0.01,
            "{}",
            s.m1
        );
    }

    #[test]
    fn stiffness_is_the_portal_formula() {
        let b = IdealBay::new(DENSITY_BENCHMARK).unwrap();
        // 6 E Ic / Lc^3 with Ic = 2.52 in^4 = 1.04890e-6 m^4
        let ic = 2.52 * 0.0254f64.powi(4);
        assert!((b.kp[(0, 0)] / (6.0 * 200e9 * ic / 0.635f64.powi(3)) - 1.0).abs() < 1e-14);
        assert_eq!(b.kp, b.kp.transpose());
        assert!(b.kp.clone().cholesky().is_some(), "KP positive definite");
    }

    #[test]
    fn damping_is_five_percent_at_modes_one_and_three() {
        for rho in [DENSITY_BENCHMARK, DENSITY_STEEL] {
            let b = IdealBay::new(rho).unwrap();
            // modal damping ratio phi^T C phi / (2 w phi^T M phi) from the eigenvectors
            let l = b.mp.map(|x| x.sqrt()).try_inverse().unwrap();
            let eig = (&l * &b.kp * &l).symmetric_eigen();
            let mut pairs: Vec<(f64, nalgebra::DVector<f64>)> = (0..3)
                .map(|i| (eig.eigenvalues[i].sqrt(), &l * eig.eigenvectors.column(i)))
                .collect();
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
            for i in [0, 2] {
                let (w, phi) = &pairs[i];
                let zeta = (phi.transpose() * &b.cp * phi)[0]
                    / (2.0 * w * (phi.transpose() * &b.mp * phi)[0]);
                assert!((zeta - 0.05).abs() < 1e-12, "mode {} zeta {zeta}", i + 1);
            }
        }
    }

    #[test]
    fn rejects_bad_density() {
        for rho in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(IdealBay::new(rho).unwrap_err().contains("density"));
        }
    }
}
