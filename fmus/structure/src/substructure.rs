//! The numerical substructure (docs/MODEL.md "Structure and substructuring"): the reference structure less the
//! ideal physical bay, on the 3 x 3 block of DOFs (27, 29, 21) only:
//!
//! - `K_N = K_ref - KP` and `C_N = C_ref - CP` on that block, the reference elsewhere;
//! - `M_N = M_ref` except `M_N(27,27) = M_ref(27,27) - m1`.
//!
//! (Subtracting a full 29-DOF bay model instead leaves negative-stiffness modes.) Its equation
//! of motion is `M_N u'' + C_N u' + K_N u = -M_N iota a_g - F_phys`, with `F_phys` the restoring
//! force of the physical bay on (27, 29, 21) in SAP2000 signs.

use nalgebra::DMatrix;

use crate::bay::IdealBay;
use crate::reference::ReferenceStructure;

/// Matrices of a structure model integrated by Newmark.
#[derive(Clone, Debug)]
pub struct StructuralMatrices {
    pub k: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub m: DMatrix<f64>,
}

/// `K_N`, `C_N`, `M_N` of the numerical substructure for an ideal bay.
pub fn numerical_substructure(
    reference: &ReferenceStructure,
    bay: &IdealBay,
) -> StructuralMatrices {
    let block = reference.dofs.bay_block();
    let mut k = reference.k.clone();
    let mut c = reference.c.clone();
    let mut m = reference.m.clone();
    for (i, &gi) in block.iter().enumerate() {
        for (j, &gj) in block.iter().enumerate() {
            k[(gi, gj)] -= bay.kp[(i, j)];
            c[(gi, gj)] -= bay.cp[(i, j)];
        }
    }
    m[(block[0], block[0])] -= bay.m1;
    StructuralMatrices { k, c, m }
}

/// The reference structure's own matrices in the same form.
pub fn reference_matrices(reference: &ReferenceStructure) -> StructuralMatrices {
    StructuralMatrices {
        k: reference.k.clone(),
        c: reference.c.clone(),
        m: reference.m.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bay::{DENSITY_BENCHMARK, DENSITY_STEEL};
    use marths_core::data::BenchmarkDir;

    #[test]
    fn only_the_bay_block_and_m27_change() {
        let r = ReferenceStructure::load(&BenchmarkDir::locate(None).unwrap()).unwrap();
        for rho in [DENSITY_BENCHMARK, DENSITY_STEEL] {
            let bay = IdealBay::new(rho).unwrap();
            let n = numerical_substructure(&r, &bay);
            let block = [26, 28, 20];
            for i in 0..29 {
                for j in 0..29 {
                    let inside = block.contains(&i) && block.contains(&j);
                    let bi = block.iter().position(|&x| x == i);
                    let bj = block.iter().position(|&x| x == j);
                    let (dk, dc) = (r.k[(i, j)] - n.k[(i, j)], r.c[(i, j)] - n.c[(i, j)]);
                    if inside {
                        let (bi, bj) = (bi.unwrap(), bj.unwrap());
                        assert!((dk - bay.kp[(bi, bj)]).abs() <= 1e-6 * bay.kp.amax());
                        assert!((dc - bay.cp[(bi, bj)]).abs() <= 1e-6 * bay.cp.amax());
                    } else {
                        assert_eq!((dk, dc), (0.0, 0.0), "({i},{j}) changed");
                    }
                    let dm = r.m[(i, j)] - n.m[(i, j)];
                    let want = if i == 26 && j == 26 { bay.m1 } else { 0.0 };
                    assert!((dm - want).abs() < 1e-9, "M({i},{j})");
                }
            }
            // the numerical substructure stays positive definite (no negative-stiffness mode)
            assert!(n.k.clone().cholesky().is_some());
        }
    }
}
