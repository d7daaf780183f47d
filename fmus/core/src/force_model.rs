//! The feedback force model of the physical bay (docs/MODEL.md "Force model"): what the "load cells" return to the numerical substructure.
//!
//! A 5-DOF planar frame, axial deformation neglected, DOFs (SI units, rotations
//! counterclockwise, x positive to the right):
//! `q = [x, theta_a, theta_b, theta_c, theta_d]` = floor sway (x27), rotation of the interface
//! top joint (joint 7, theta21), of the other top joint (joint 6, theta29), of the pinned base
//! under the interface column (joint 3) and under the other column (joint 2).
//!
//! - Stiffness, assembled from Euler-Bernoulli elements: each column (EIc over Lc, base
//!   rotation `tb`, top rotation `tt`, lateral `x`) adds `EI/L^3 [12, 6L, 6L; 6L, 4L^2, 2L^2;
//!   6L, 2L^2, 4L^2]` on `[x, tb, tt]` (a rigid tilt `tb = tt = -x/L` is force free); the beam
//!   (EIb over Lb) adds `EI/L [4, 2; 2, 4]` on `[theta_a, theta_b]`.
//!   Lc = 641.35 mm, Ic = 0.7 x 2.520 in^4, Lb = 762 mm, Ib = 4.21372e-7 m^4, E = 200 GPa.
//! - Lumped masses x 1.1 with rho = 7850, `mb = rho Ab Lb` (Ab = 7.56e-4 m^2),
//!   `mc = rho Ac Lc` (Ac = 1.670 in^2): `m_x = (mb + 2 mc)/2`, top joints
//!   `(mb/2 Lb^2 + mc/2 Lc^2)/3`, bases `mc/2 Lc^2/3`; an optional coupler mass and
//!   rotational inertia add to `x` and `theta_a` ([`FrameParams::coupler_mass`]).
//! - Damping 5 % in every mode: `C = M Phi diag(2 zeta w_i) Phi^T M`, `Phi^T M Phi = I`.
//! - The measured DOFs `t = [x, theta_a]` drive the model; the others follow statically,
//!   `q_o = -Koo^-1 Kot t`, so `q = T t` with `T = [I; -Koo^-1 Kot]` and
//!   `F = K T t + C T t' + M T t''`; F27, M21, M29 are rows x, theta_a, theta_b of `F`.
//!   (Row theta_b of `K T` is zero: the static part of M29 vanishes, only inertia and damping
//!   remain.)
//! - Derivatives from the sampled history ([`FeedbackForce`]), backward differences at the
//!   loop's step h (as a sampled-data derivative block does it):
//!   `t'[k] = (t[k] - t[k-1]) / h`, `t''[k] = (t[k] - 2 t[k-1] + t[k-2]) / h^2`,
//!   starting from rest at zero (`t[-1] = t[-2] = 0`).

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// 5x5 matrix of the frame model.
pub type Matrix5 = SMatrix<f64, 5, 5>;

/// One inch [m].
const INCH: f64 = 0.0254;

/// Index of each DOF in `q`.
pub mod dof {
    pub const X: usize = 0;
    pub const THETA_A: usize = 1;
    pub const THETA_B: usize = 2;
    pub const BASE_A: usize = 3;
    pub const BASE_B: usize = 4;
}

/// Geometry, section and mass data of the 5-DOF frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameParams {
    /// Young's modulus [Pa].
    pub e: f64,
    /// Column length [m] and second moment of area [m^4] (already scaled).
    pub lc: f64,
    pub ic: f64,
    /// Column cross-section area [m^2] (mass only).
    pub ac: f64,
    /// Beam length [m], second moment [m^4], area [m^2].
    pub lb: f64,
    pub ib: f64,
    pub ab: f64,
    /// Density [kg/m^3].
    pub rho: f64,
    /// Factor on every lumped mass.
    pub mass_factor: f64,
    /// Modal damping ratio of every mode.
    pub zeta: f64,
    /// Extra mass on x [kg] and rotational inertia on theta_a [kg m^2] (the coupler; 0 in the
    /// benchmark's feedback model).
    pub coupler_mass: f64,
    pub coupler_inertia: f64,
}

impl FrameParams {
    /// The benchmark's feedback force model.
    pub fn benchmark() -> FrameParams {
        FrameParams {
            e: 200e9,
            lc: 0.64135,
            ic: 0.7 * 2.520 * INCH.powi(4),
            ac: 1.670 * INCH.powi(2),
            lb: 0.762,
            ib: 4.21372e-7,
            ab: 7.56e-4,
            rho: 7850.0,
            mass_factor: 1.1,
            zeta: 0.05,
            coupler_mass: 0.0,
            coupler_inertia: 0.0,
        }
    }

    fn check(&self) -> Result<(), String> {
        let positive = [
            ("E", self.e),
            ("Lc", self.lc),
            ("Ic", self.ic),
            ("Ac", self.ac),
            ("Lb", self.lb),
            ("Ib", self.ib),
            ("Ab", self.ab),
            ("rho", self.rho),
            ("mass factor", self.mass_factor),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "frame parameter {name} = {v} must be finite and positive"
                ));
            }
        }
        for (name, v) in [
            ("zeta", self.zeta),
            ("coupler mass", self.coupler_mass),
            ("coupler inertia", self.coupler_inertia),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "frame parameter {name} = {v} must be finite and >= 0"
                ));
            }
        }
        Ok(())
    }
}

/// The assembled 5-DOF model: stiffness, mass, damping, undamped modes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameModel {
    pub params: FrameParams,
    pub k: Matrix5,
    pub m: Matrix5,
    pub c: Matrix5,
    /// Undamped circular frequencies [rad/s], ascending.
    pub omega: SVector<f64, 5>,
}

impl FrameModel {
    /// The benchmark's feedback force model.
    pub fn benchmark() -> FrameModel {
        FrameModel::new(FrameParams::benchmark()).expect("benchmark parameters are valid")
    }

    /// Assemble K, M and the modal damping C (module doc).
    pub fn new(params: FrameParams) -> Result<FrameModel, String> {
        params.check()?;
        let p = &params;
        let mut k = Matrix5::zeros();
        let (eic, l) = (p.e * p.ic, p.lc);
        for (base, top) in [(dof::BASE_A, dof::THETA_A), (dof::BASE_B, dof::THETA_B)] {
            let idx = [dof::X, base, top];
            let kc = [
                [12.0 / l.powi(3), 6.0 / l.powi(2), 6.0 / l.powi(2)],
                [6.0 / l.powi(2), 4.0 / l, 2.0 / l],
                [6.0 / l.powi(2), 2.0 / l, 4.0 / l],
            ];
            for r in 0..3 {
                for s in 0..3 {
                    k[(idx[r], idx[s])] += eic * kc[r][s];
                }
            }
        }
        let eib_l = p.e * p.ib / p.lb;
        let (a, b) = (dof::THETA_A, dof::THETA_B);
        k[(a, a)] += 4.0 * eib_l;
        k[(b, b)] += 4.0 * eib_l;
        k[(a, b)] += 2.0 * eib_l;
        k[(b, a)] += 2.0 * eib_l;

        let mb = p.rho * p.ab * p.lb;
        let mc = p.rho * p.ac * p.lc;
        let f = p.mass_factor;
        let top = f * (mb / 2.0 * p.lb.powi(2) + mc / 2.0 * p.lc.powi(2)) / 3.0;
        let base = f * (mc / 2.0 * p.lc.powi(2)) / 3.0;
        let m = Matrix5::from_diagonal(&SVector::<f64, 5>::from([
            f * (mb + 2.0 * mc) / 2.0 + p.coupler_mass,
            top + p.coupler_inertia,
            top,
            base,
            base,
        ]));

        // Modes of M^-1/2 K M^-1/2 (symmetric), mass-normalised Phi = M^-1/2 V.
        let s = m.diagonal().map(|v| 1.0 / v.sqrt());
        let s_mat = Matrix5::from_diagonal(&s);
        let kt = s_mat * k * s_mat;
        let eig = nalgebra::SymmetricEigen::new(kt);
        let mut order: Vec<usize> = (0..5).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        if eig.eigenvalues.iter().any(|&l| l <= 0.0) {
            return Err("the frame model is not positive definite (check the parameters)".into());
        }
        let omega = SVector::<f64, 5>::from_fn(|i, _| eig.eigenvalues[order[i]].sqrt());
        // C = M Phi diag(2 zeta w) Phi^T M = M^1/2 V diag(2 zeta w) V^T M^1/2
        let sq = Matrix5::from_diagonal(&m.diagonal().map(f64::sqrt));
        let w = eig.eigenvalues.map(|l| 2.0 * p.zeta * l.sqrt());
        let c =
            sq * eig.eigenvectors * Matrix5::from_diagonal(&w) * eig.eigenvectors.transpose() * sq;
        Ok(FrameModel {
            params,
            k,
            m,
            c,
            omega,
        })
    }

    /// Undamped natural frequencies [Hz], ascending.
    pub fn frequencies_hz(&self) -> [f64; 5] {
        std::array::from_fn(|i| self.omega[i] / (2.0 * std::f64::consts::PI))
    }

    /// The condensation `q = T [x, theta_a]`, `T = [I; -Koo^-1 Kot]` (5x2).
    pub fn condensation(&self) -> SMatrix<f64, 5, 2> {
        let koo = self.k.fixed_view::<3, 3>(2, 2).into_owned();
        let kot = self.k.fixed_view::<3, 2>(2, 0).into_owned();
        let qo = -koo
            .lu()
            .solve(&kot)
            .expect("Koo of a positive definite K is invertible");
        let mut t = SMatrix::<f64, 5, 2>::zeros();
        t[(0, 0)] = 1.0;
        t[(1, 1)] = 1.0;
        t.fixed_view_mut::<3, 2>(2, 0).copy_from(&qo);
        t
    }

    /// Static lateral stiffness at x [N/m] with every rotation free (all four condensed):
    /// `Kxx - Kxr Krr^-1 Krx`.
    pub fn lateral_stiffness(&self) -> f64 {
        let krr = self.k.fixed_view::<4, 4>(1, 1).into_owned();
        let krx = self.k.fixed_view::<4, 1>(1, 0).into_owned();
        let y = krr
            .lu()
            .solve(&krx)
            .expect("Krr of a positive definite K is invertible");
        self.k[(0, 0)] - (krx.transpose() * y)[(0, 0)]
    }
}

/// Nodal restoring forces of the bay: F27 [N], M21 [N m], M29 [N m] (counterclockwise).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NodalForces {
    pub f27: f64,
    pub m21: f64,
    pub m29: f64,
}

/// Evaluates the feedback force model on a sampled history of `[x, theta_a]` (module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeedbackForce {
    /// Rows x, theta_a, theta_b of `K T`, `C T`, `M T`.
    kt: SMatrix<f64, 3, 2>,
    ct: SMatrix<f64, 3, 2>,
    mt: SMatrix<f64, 3, 2>,
    h: f64,
    /// `t[k-1]`, `t[k-2]`.
    prev: [[f64; 2]; 2],
}

impl FeedbackForce {
    /// An evaluator at rest for samples `h` [s] apart.
    pub fn new(model: &FrameModel, h: f64) -> Result<FeedbackForce, String> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "feedback force step {h} s must be finite and positive"
            ));
        }
        let t = model.condensation();
        let rows = |a: &Matrix5| (a * t).fixed_view::<3, 2>(0, 0).into_owned();
        Ok(FeedbackForce {
            kt: rows(&model.k),
            ct: rows(&model.c),
            mt: rows(&model.m),
            h,
            prev: [[0.0; 2]; 2],
        })
    }

    /// The benchmark's model at the loop step 1/1024 s.
    pub fn benchmark() -> FeedbackForce {
        FeedbackForce::new(&FrameModel::benchmark(), 1.0 / 1024.0).expect("valid")
    }

    /// Forces for the next sample `x` [m], `theta` [rad, counterclockwise] of the interface;
    /// advances the history.
    pub fn step(&mut self, x: f64, theta: f64) -> NodalForces {
        let q = SVector::<f64, 2>::new(x, theta);
        let q1 = SVector::<f64, 2>::from(self.prev[0]);
        let q2 = SVector::<f64, 2>::from(self.prev[1]);
        let v = (q - q1) / self.h;
        let a = (q - q1 * 2.0 + q2) / (self.h * self.h);
        let f = self.kt * q + self.ct * v + self.mt * a;
        self.prev = [[x, theta], self.prev[0]];
        NodalForces {
            f27: f[0],
            m21: f[1],
            m29: f[2],
        }
    }

    /// Back to rest at zero.
    pub fn reset(&mut self) {
        self.prev = [[0.0; 2]; 2];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_tilt_of_a_column_is_force_free() {
        // The columns alone (beam removed): x with both rotations of each column = -x/L.
        let mut p = FrameParams::benchmark();
        p.ib = 1e-30;
        let m = FrameModel::new(p.clone()).unwrap();
        let x = 1e-3;
        let r = -x / p.lc;
        let q = SVector::<f64, 5>::from([x, r, r, r, r]);
        let f = m.k * q;
        assert!(f.norm() < 1e-9 * (m.k * SVector::<f64, 5>::from([x, 0.0, 0.0, 0.0, 0.0])).norm());
    }

    #[test]
    fn lateral_stiffness_of_two_pinned_columns_under_a_rigid_beam() {
        // With a very stiff beam the top joints cannot rotate: each pinned-base column is a
        // cantilever of stiffness 3 EI / L^3.
        let mut p = FrameParams::benchmark();
        p.ib *= 1e8;
        let m = FrameModel::new(p.clone()).unwrap();
        let expected = 2.0 * 3.0 * p.e * p.ic / p.lc.powi(3);
        assert!((m.lateral_stiffness() / expected - 1.0).abs() < 1e-6);
    }

    #[test]
    fn damping_is_five_percent_in_every_mode() {
        let m = FrameModel::benchmark();
        let s = m.m.diagonal().map(|v| 1.0 / v.sqrt());
        let s = Matrix5::from_diagonal(&s);
        let eig = nalgebra::SymmetricEigen::new(s * m.k * s);
        let phi = s * eig.eigenvectors;
        let cm = phi.transpose() * m.c * phi;
        for i in 0..5 {
            let w = eig.eigenvalues[i].sqrt();
            assert!((cm[(i, i)] / (2.0 * w) - 0.05).abs() < 1e-10);
            for j in 0..5 {
                if i != j {
                    assert!(cm[(i, j)].abs() < 1e-9 * cm[(i, i)]);
                }
            }
        }
        assert!(m
            .omega
            .iter()
            .zip(m.omega.iter().skip(1))
            .all(|(a, b)| a <= b));
    }

    #[test]
    fn static_forces_and_condensation() {
        let m = FrameModel::benchmark();
        let t = m.condensation();
        let kt = m.k * t;
        // rows of the condensed DOFs vanish: their forces are zero in the static solution
        for r in 2..5 {
            assert!(kt.row(r).norm() < 1e-9 * kt.row(0).norm());
        }
        // a constant displacement held long enough gives the static force K T t
        let mut ff = FeedbackForce::benchmark();
        let mut f = NodalForces::default();
        for _ in 0..3 {
            f = ff.step(2e-3, 1e-3);
        }
        let st = kt * SVector::<f64, 2>::new(2e-3, 1e-3);
        assert!((f.f27 - st[0]).abs() < 1e-9 * st[0].abs());
        assert!((f.m21 - st[1]).abs() < 1e-9 * st[1].abs());
        assert!(
            f.m29.abs() < 1e-9 * st[1].abs(),
            "static M29 is zero: {}",
            f.m29
        );
    }

    #[test]
    fn derivatives_are_backward_differences() {
        let m = FrameModel::benchmark();
        let mut ff = FeedbackForce::new(&m, 0.01).unwrap();
        let t = m.condensation();
        let (kt, ct, mt) = (m.k * t, m.c * t, m.m * t);
        // x = k^2 * 1e-4: t' = (2k - 1) 1e-2, t'' = 2 (units of the test)
        let mut last = NodalForces::default();
        for k in 0..4 {
            last = ff.step((k * k) as f64 * 1e-4, 0.0);
        }
        let x = 9e-4;
        let v = (9e-4 - 4e-4) / 0.01;
        let a = (9e-4 - 2.0 * 4e-4 + 1e-4) / 1e-4;
        let want = kt[(0, 0)] * x + ct[(0, 0)] * v + mt[(0, 0)] * a;
        assert!((last.f27 - want).abs() < 1e-12 * want.abs());
        assert!(FeedbackForce::new(&m, 0.0).is_err());
        let mut bad = FrameParams::benchmark();
        bad.rho = -1.0;
        assert!(FrameModel::new(bad).unwrap_err().contains("rho"));
    }
}
