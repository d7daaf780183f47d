//! The reference structure (docs/MODEL.md "Structure and substructuring"): the 29-DOF planar frame from
//! the benchmark's finite element model, `M u'' + C u' + K u = -M iota a_g`.
//!
//! - `K_matrix.csv`, `M_matrix.csv` (29 x 29, SI) and `joint_dof.csv` (joint -> 1-based equation
//!   numbers of ux, uz, ry; 0 = restrained) are read through [`BenchmarkDir`]. The companion
//!   package has no `joint_dof.csv`; then the benchmark's published numbering
//!   ([`BENCHMARK_JOINT_DOFS`]) is used.
//! - Rotational DOFs carry no mass; they are condensed out statically for the modal analysis
//!   (2.291, 12.748, 26.280, 26.535, 29.912 Hz ...). The dynamics keep all 29 DOFs.
//! - Rayleigh damping, 5 % at 13.493 and 165.125 rad/s.
//! - `iota` = 1 on the floors' horizontal (rigid diaphragm) DOFs.
//!
//! Rotations in these matrices are SAP2000's: `U = -theta_ccw`.

use marths_core::data::{read_matrix_csv, BenchmarkDir};
use nalgebra::{DMatrix, DVector};

use crate::modal;

/// Number of active DOFs of the benchmark's frame.
pub const NDOF: usize = 29;
/// Rayleigh damping ratio of the reference structure.
pub const DAMPING_RATIO: f64 = 0.05;
/// Circular frequencies [rad/s] at which the Rayleigh damping is 5 %.
pub const DAMPING_FREQUENCIES: (f64, f64) = (13.493, 165.125);

/// One row of `joint_dof.csv`: 1-based equation numbers, 0 = restrained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct JointDofs {
    pub joint: usize,
    pub ux: usize,
    pub uz: usize,
    pub ry: usize,
}

/// The benchmark's published DOF numbering (the content of `joint_dof.csv`), used when the data
/// directory has no such file (the official companion package).
pub const BENCHMARK_JOINT_DOFS: [[usize; 4]; 16] = [
    [1, 0, 0, 0],
    [2, 0, 0, 19],
    [3, 0, 0, 18],
    [4, 0, 0, 0],
    [5, 27, 1, 2],
    [6, 27, 28, 29],
    [7, 27, 20, 21],
    [8, 27, 16, 17],
    [9, 26, 12, 11],
    [10, 26, 6, 5],
    [11, 26, 25, 24],
    [12, 26, 23, 22],
    [13, 13, 8, 7],
    [14, 13, 15, 14],
    [15, 13, 9, 10],
    [16, 13, 4, 3],
];

/// 1-based equation numbers of the DOFs the FMU's interface and the indices use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dofs {
    /// floor 1 horizontal (27)
    pub x1: usize,
    /// rotation of joint 7, the controlled interface joint (21)
    pub theta_interface: usize,
    /// rotation of joint 6, the other top joint of the bay (29)
    pub theta_other: usize,
    /// floor 2 horizontal (26) and rotation of joint 12 (22)
    pub x2: usize,
    pub theta12: usize,
    /// floor 3 horizontal (13) and rotation of joint 16 (3)
    pub x3: usize,
    pub theta16: usize,
}

impl Dofs {
    /// Interface DOFs of the physical bay in the ideal model's order (x27, theta29, theta21),
    /// 0-based.
    pub fn bay_block(&self) -> [usize; 3] {
        [self.x1 - 1, self.theta_other - 1, self.theta_interface - 1]
    }

    /// The DOFs of a [`Response`](crate::simulation::Response), in its order (x27, theta21,
    /// theta29, x26, theta22, x13, theta3), 1-based.
    pub fn responses(&self) -> [usize; 7] {
        [
            self.x1,
            self.theta_interface,
            self.theta_other,
            self.x2,
            self.theta12,
            self.x3,
            self.theta16,
        ]
    }
}

/// The reference structure's matrices and DOF map.
#[derive(Clone, Debug)]
pub struct ReferenceStructure {
    pub k: DMatrix<f64>,
    pub m: DMatrix<f64>,
    /// Rayleigh damping, 5 % at 13.493 and 165.125 rad/s: `C = rayleigh.0 M + rayleigh.1 K`.
    pub c: DMatrix<f64>,
    pub rayleigh: (f64, f64),
    pub joints: Vec<JointDofs>,
    pub dofs: Dofs,
    /// `iota`: 1 on the floors' horizontal DOFs, 0 elsewhere.
    pub iota: DVector<f64>,
}

impl ReferenceStructure {
    /// Load from a benchmark data directory (errors name the file and the problem).
    pub fn load(dir: &BenchmarkDir) -> Result<ReferenceStructure, String> {
        let k_path = dir.file("reference_structure/K_matrix.csv")?;
        let m_path = dir.file("reference_structure/M_matrix.csv")?;
        let k = read_matrix_csv(&k_path)?;
        let m = read_matrix_csv(&m_path)?;
        check_square_symmetric(&k, &k_path.display().to_string())?;
        check_square_symmetric(&m, &m_path.display().to_string())?;
        if k.shape() != m.shape() {
            return Err(format!(
                "{} is {}x{} but {} is {}x{}; K and M must describe the same DOFs",
                k_path.display(),
                k.nrows(),
                k.ncols(),
                m_path.display(),
                m.nrows(),
                m.ncols()
            ));
        }
        let joints = match dir.file("reference_structure/joint_dof.csv") {
            Ok(p) => read_joint_dofs(
                &std::fs::read_to_string(&p)
                    .map_err(|e| format!("cannot read {}: {e}", p.display()))?,
            )
            .map_err(|e| format!("{}: {e}", p.display()))?,
            Err(_) => BENCHMARK_JOINT_DOFS
                .iter()
                .map(|r| JointDofs {
                    joint: r[0],
                    ux: r[1],
                    uz: r[2],
                    ry: r[3],
                })
                .collect(),
        };
        ReferenceStructure::from_parts(k, m, joints)
    }

    /// Build from matrices and a joint map (checks the map against the matrices).
    pub fn from_parts(
        k: DMatrix<f64>,
        m: DMatrix<f64>,
        joints: Vec<JointDofs>,
    ) -> Result<ReferenceStructure, String> {
        let n = k.nrows();
        let dofs = interface_dofs(&joints, n)?;
        let mut iota = DVector::zeros(n);
        for j in &joints {
            if j.ux > 0 {
                iota[j.ux - 1] = 1.0;
            }
        }
        for r in rotation_dofs(&joints) {
            if (0..n).any(|j| m[(r, j)] != 0.0) {
                return Err(format!(
                    "the mass matrix has mass on rotational DOF {}; the benchmark's rotations \
                     are massless (check the matrix files)",
                    r + 1
                ));
            }
        }
        let (w1, w2) = DAMPING_FREQUENCIES;
        let c = modal::rayleigh(&m, &k, DAMPING_RATIO, w1, w2);
        Ok(ReferenceStructure {
            k,
            m,
            c,
            rayleigh: modal::rayleigh_coefficients(DAMPING_RATIO, w1, w2),
            joints,
            dofs,
            iota,
        })
    }

    /// Undamped natural frequencies [Hz], ascending, with the massless rotations condensed out.
    pub fn natural_frequencies_hz(&self) -> Result<Vec<f64>, String> {
        let drop = rotation_dofs(&self.joints);
        let keep: Vec<usize> = (0..self.k.nrows()).filter(|i| !drop.contains(i)).collect();
        let kc = modal::condense(&self.k, &keep, &drop)?;
        let mc = DMatrix::from_fn(keep.len(), keep.len(), |i, j| self.m[(keep[i], keep[j])]);
        Ok(modal::natural_frequencies(&kc, &mc)?
            .into_iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect())
    }
}

/// 0-based indices of the rotational DOFs, ascending.
pub fn rotation_dofs(joints: &[JointDofs]) -> Vec<usize> {
    let mut r: Vec<usize> = joints
        .iter()
        .filter(|j| j.ry > 0)
        .map(|j| j.ry - 1)
        .collect();
    r.sort_unstable();
    r
}

/// Square, finite and symmetric to 1e-10 of the largest entry; `what` names the file.
pub fn check_square_symmetric(a: &DMatrix<f64>, what: &str) -> Result<(), String> {
    if a.nrows() != a.ncols() {
        return Err(format!(
            "{what}: the matrix is {}x{}, not square; it must be the {NDOF}x{NDOF} matrix of \
             the benchmark's frame",
            a.nrows(),
            a.ncols()
        ));
    }
    let scale = a.amax();
    for i in 0..a.nrows() {
        for j in 0..i {
            if (a[(i, j)] - a[(j, i)]).abs() > 1e-10 * scale {
                return Err(format!(
                    "{what}: the matrix is not symmetric (entry ({},{}) = {:e} but ({},{}) = \
                     {:e}); stiffness and mass matrices must be symmetric",
                    i + 1,
                    j + 1,
                    a[(i, j)],
                    j + 1,
                    i + 1,
                    a[(j, i)]
                ));
            }
        }
    }
    Ok(())
}

/// Parse `joint_dof.csv` (`joint,eq_ux,eq_uz,eq_ry` header, then integers).
pub fn read_joint_dofs(text: &str) -> Result<Vec<JointDofs>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with("joint") {
            continue;
        }
        let f: Vec<usize> = line
            .split(',')
            .map(|s| s.trim().parse::<usize>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("line {}: expected four non-negative integers", i + 1))?;
        if f.len() != 4 {
            return Err(format!(
                "line {}: {} fields, expected joint,eq_ux,eq_uz,eq_ry",
                i + 1,
                f.len()
            ));
        }
        out.push(JointDofs {
            joint: f[0],
            ux: f[1],
            uz: f[2],
            ry: f[3],
        });
    }
    Ok(out)
}

fn interface_dofs(joints: &[JointDofs], n: usize) -> Result<Dofs, String> {
    let get = |joint: usize| {
        joints
            .iter()
            .find(|j| j.joint == joint)
            .ok_or_else(|| format!("joint {joint} is missing from the joint-DOF map"))
    };
    let active = |eq: usize, what: &str| {
        if eq == 0 || eq > n {
            Err(format!(
                "the joint-DOF map gives {what} equation {eq}, outside 1..={n} of the matrices"
            ))
        } else {
            Ok(eq)
        }
    };
    for j in joints {
        for eq in [j.ux, j.uz, j.ry] {
            if eq > n {
                return Err(format!(
                    "joint {} has equation {eq}, outside 1..={n} of the matrices",
                    j.joint
                ));
            }
        }
    }
    Ok(Dofs {
        x1: active(get(7)?.ux, "joint 7 ux")?,
        theta_interface: active(get(7)?.ry, "joint 7 ry")?,
        theta_other: active(get(6)?.ry, "joint 6 ry")?,
        x2: active(get(12)?.ux, "joint 12 ux")?,
        theta12: active(get(12)?.ry, "joint 12 ry")?,
        x3: active(get(16)?.ux, "joint 16 ux")?,
        theta16: active(get(16)?.ry, "joint 16 ry")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shared() -> ReferenceStructure {
        let dir = BenchmarkDir::locate(None).expect("benchmark data beside the checkout");
        ReferenceStructure::load(&dir).unwrap()
    }

    /// The benchmark's problem statement lists 2.291, 12.748, 26.280, 26.535, 29.912 Hz (three decimals). Every
    /// mode agrees to that precision (half a unit, 0.0005 Hz); modes 2-5 also to 0.01 %. Mode 1
    /// is 2.29126 Hz, 0.011 % above the rounded 2.291 (a half unit of the third decimal is
    /// 0.022 % there), so 0.01 % cannot hold for it against the rounded figure.
    #[test]
    fn frequencies_match_the_benchmark() {
        let f = shared().natural_frequencies_hz().unwrap();
        assert_eq!(f.len(), 15, "29 DOFs less 14 rotations");
        for (i, (got, want)) in f
            .iter()
            .zip([2.291, 12.748, 26.280, 26.535, 29.912])
            .enumerate()
        {
            let rel = (got / want - 1.0) * 100.0;
            println!("mode {}: {got:.5} Hz, {rel:+.4} % from {want} Hz", i + 1);
            assert!(
                (got - want).abs() < 5e-4,
                "mode {}: {got} Hz vs {want} Hz",
                i + 1
            );
            if i > 0 {
                assert!(
                    (got / want - 1.0).abs() < 1e-4,
                    "mode {}: {got} Hz vs {want} Hz",
                    i + 1
                );
            }
        }
    }

    #[test]
    fn dof_map_matches_the_benchmark() {
        let s = shared();
        let d = s.dofs;
        assert_eq!(d.responses(), [27, 21, 29, 26, 22, 13, 3]);
        assert_eq!(s.iota.sum(), 3.0);
        assert_eq!(rotation_dofs(&s.joints).len(), 14);
        let table: Vec<JointDofs> = BENCHMARK_JOINT_DOFS
            .iter()
            .map(|r| JointDofs {
                joint: r[0],
                ux: r[1],
                uz: r[2],
                ry: r[3],
            })
            .collect();
        assert_eq!(s.joints, table, "built-in table equals joint_dof.csv");
    }

    #[test]
    fn rejects_bad_matrices() {
        let ns = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        let e = check_square_symmetric(&ns, "K_matrix.csv").unwrap_err();
        assert!(
            e.contains("K_matrix.csv") && e.contains("not symmetric"),
            "{e}"
        );
        let rect = DMatrix::zeros(2, 3);
        let e = check_square_symmetric(&rect, "M_matrix.csv").unwrap_err();
        assert!(
            e.contains("M_matrix.csv") && e.contains("not square"),
            "{e}"
        );
        assert!(read_joint_dofs("joint,a,b,c\n1,2,3\n")
            .unwrap_err()
            .contains("line 2"));
    }

    #[test]
    fn load_names_a_bad_file() {
        let tmp = std::env::temp_dir().join(format!("marths-structure-ref-{}", std::process::id()));
        let d = tmp.join("reference_structure");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("K_matrix.csv"), "1,2\n3,4\n").unwrap();
        std::fs::write(d.join("M_matrix.csv"), "1,0\n0,1\n").unwrap();
        let e = ReferenceStructure::load(&BenchmarkDir::at(&tmp)).unwrap_err();
        assert!(
            e.contains("K_matrix.csv") && e.contains("not symmetric"),
            "{e}"
        );
        std::fs::write(d.join("K_matrix.csv"), "1,2,3\n3,4,5\n").unwrap();
        let e = ReferenceStructure::load(&BenchmarkDir::at(&tmp)).unwrap_err();
        assert!(
            e.contains("K_matrix.csv") && e.contains("not square"),
            "{e}"
        );
        std::fs::remove_dir_all(&tmp).unwrap();
    }
}
