//! Acceptance of docs/MODEL.md "Structure and substructuring" on the whole El Centro record (scale 0.8):
//! - identity: the numerical substructure plus the ideal 3-DOF bay, solved together with the
//!   ground motion acting on both, reproduces the reference structure to 1e-9 relative RMS,
//!   for both densities; once assembled into one system, and once through the FMU's inputs
//!   (F27, M21, M29 counterclockwise), iterated to convergence within each step;
//! - the scheme's floor: the feedback force model (marths_core::force_model), explicit
//!   one-step coupling and perfect tracking give J7 / J8 (printed; `--nocapture`).

use crate::common;

use common::*;
use marths_core::force_model::FeedbackForce;
use structure::bay::{IdealBay, DENSITY_BENCHMARK, DENSITY_STEEL};
use structure::simulation::{run, InterfaceForces, Mode, Response, Simulation};
use structure::substructure::{numerical_substructure, StructuralMatrices};

const SCALE: f64 = 0.8;
/// The benchmark's problem statement: the bay's DOFs (x27, theta29, theta21), 1-based.
const BAY_DOFS: [usize; 3] = [27, 29, 21];

fn reference_history() -> Vec<Response> {
    let (_, r, g) = data();
    let n = elcentro_steps(&g);
    run(
        &mut Simulation::new(Mode::Reference, &r, DENSITY_BENCHMARK, g, SCALE, H).unwrap(),
        H,
        n,
    )
    .unwrap()
}

fn assert_identity(got: &[Response], want: &[Response], what: &str) {
    for name in CHECKED {
        let e = relative_rms(&series(got, name), &series(want, name));
        println!("{what}: {name} relative RMS vs reference = {e:.3e}");
        assert!(e < 1e-9, "{what}: {name} {e:e}");
    }
}

/// The numerical substructure with the ideal bay added back on (27, 29, 21): K, C from
/// KP, CP and the mass m1 on x27.
fn monolithic(num: &StructuralMatrices, bay: &IdealBay) -> StructuralMatrices {
    let mut s = num.clone();
    for (i, gi) in BAY_DOFS.iter().enumerate() {
        for (j, gj) in BAY_DOFS.iter().enumerate() {
            s.k[(gi - 1, gj - 1)] += bay.kp[(i, j)];
            s.c[(gi - 1, gj - 1)] += bay.cp[(i, j)];
        }
    }
    s.m[(26, 26)] += bay.m1;
    s
}

#[test]
fn identity_monolithic_both_densities() {
    let (_, r, g) = data();
    let want = reference_history();
    for rho in [DENSITY_BENCHMARK, DENSITY_STEEL] {
        let bay = IdealBay::new(rho).unwrap();
        let mono = monolithic(&numerical_substructure(&r, &bay), &bay);
        // the ground load -M iota a_g of the assembled system acts on M_N and on m1
        let mut sim = Simulation::with_matrices(
            Mode::Reference,
            mono,
            Some(r.rayleigh),
            &r,
            g.clone(),
            SCALE,
            H,
        )
        .unwrap();
        let got = run(&mut sim, H, elcentro_steps(&g)).unwrap();
        assert_identity(&got, &want, &format!("monolithic rho={rho}"));
    }
}

/// The ideal bay's restoring force on the numerical substructure, as the FMU's inputs:
/// `KP q + CP q' + m1 (x'' + a_g)` in SAP2000 signs on (x27, theta29, theta21), rotations'
/// moments turned counterclockwise.
fn bay_forces(sim: &Simulation, bay: &IdealBay, ag: f64) -> InterfaceForces {
    let [u, v, a] = sim.integrator().dof_vectors();
    let pick =
        |v: &nalgebra::DVector<f64>| nalgebra::DVector::from_fn(3, |i, _| v[BAY_DOFS[i] - 1]);
    let f = &bay.kp * pick(&u) + &bay.cp * pick(&v);
    InterfaceForces {
        f27: f[0] + bay.m1 * (a[26] + ag),
        m29: -f[1],
        m21: -f[2],
    }
}

fn as_vec(f: &InterfaceForces) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(f.f27, f.m21, f.m29)
}

fn as_forces(v: &nalgebra::Vector3<f64>) -> InterfaceForces {
    InterfaceForces {
        f27: v[0],
        m21: v[1],
        m29: v[2],
    }
}

/// The bay's force after a trial step from the saved state with inputs `f`.
fn trial(
    sim: &mut Simulation,
    saved: &(structure::newmark::NewmarkState, f64),
    t: f64,
    f: &InterfaceForces,
    bay: &IdealBay,
) -> nalgebra::Vector3<f64> {
    sim.set_state(&saved.0, saved.1).unwrap();
    let resp = sim.step(t, H, f).unwrap();
    as_vec(&bay_forces(sim, bay, resp.ag))
}

/// Implicit coupling through the inputs: within a step the bay's force is affine in the
/// inputs, `b(F) = b0 + J F` (J from unit trial steps); the coupled step solves
/// `F = (I - J)^-1 b0` and is then taken with that F (a Schur complement on the interface).
#[test]
fn identity_through_the_interface_inputs_both_densities() {
    let (_, r, g) = data();
    let want = reference_history();
    let steps = elcentro_steps(&g);
    for rho in [DENSITY_BENCHMARK, DENSITY_STEEL] {
        let bay = IdealBay::new(rho).unwrap();
        let mut sim = Simulation::new(Mode::Numerical, &r, rho, g.clone(), SCALE, H).unwrap();
        let mut got = vec![sim.start(0.0).unwrap()];
        let zero = InterfaceForces::default();
        let mut worst: f64 = 0.0;
        let mut inv: Option<nalgebra::Matrix3<f64>> = None;
        for k in 1..=steps {
            let t = k as f64 * H;
            let saved = sim.state();
            let b0 = trial(&mut sim, &saved, t, &zero, &bay);
            let inv = inv.get_or_insert_with(|| {
                let unit = [1e3, 1e2, 1e2];
                let mut j = nalgebra::Matrix3::zeros();
                for i in 0..3 {
                    let mut e = nalgebra::Vector3::zeros();
                    e[i] = unit[i];
                    let col = (trial(&mut sim, &saved, t, &as_forces(&e), &bay) - b0) / unit[i];
                    j.set_column(i, &col);
                }
                (nalgebra::Matrix3::identity() - j)
                    .try_inverse()
                    .expect("I - J invertible")
            });
            let f = *inv * b0;
            sim.set_state(&saved.0, saved.1).unwrap();
            let resp = sim.step(t, H, &as_forces(&f)).unwrap();
            // the force the bay returns for that step is the one applied
            let back = as_vec(&bay_forces(&sim, &bay, resp.ag));
            worst = worst.max((back - f).norm() / (1.0 + f.norm()));
            got.push(resp);
        }
        println!("rho={rho}: largest interface residual {worst:.2e}");
        assert!(worst < 1e-9, "interface residual {worst:e}");
        assert_identity(&got, &want, &format!("inputs rho={rho}"));
    }
}

/// J7 (x27, theta21) and J8 (x26, theta22, x13, theta3) of the hybrid loop with perfect
/// tracking: the feedback model sees the numerical interface motion and its forces enter the
/// next step.
fn hybrid_indices(rho: f64) -> ([f64; 2], [f64; 4]) {
    let (_, r, g) = data();
    let steps = elcentro_steps(&g);
    let want = reference_history();
    let mut sim = Simulation::new(Mode::Numerical, &r, rho, g, SCALE, H).unwrap();
    let mut got = vec![sim.start(0.0).unwrap()];
    let mut ff = FeedbackForce::benchmark();
    let nf = ff.step(got[0].x27, got[0].theta21);
    let mut f = InterfaceForces {
        f27: nf.f27,
        m21: nf.m21,
        m29: nf.m29,
    };
    for k in 1..=steps {
        let resp = sim.step(k as f64 * H, H, &f).unwrap();
        let nf = ff.step(resp.x27, resp.theta21);
        f = InterfaceForces {
            f27: nf.f27,
            m21: nf.m21,
            m29: nf.m29,
        };
        got.push(resp);
    }
    let j = |name| normalised_error_percent(&series(&got, name), &series(&want, name));
    (
        [j("x27"), j("theta21")],
        [j("x26"), j("theta22"), j("x13"), j("theta3")],
    )
}

/// The benchmark's problem statement reports what an independent implementation finds: J7 about 9.6 / 7.7 % and J8
/// 6.4-7.0 % with 785e3; 7.9 / 6.0 % and about 5 % with 7850. Checked to the published digits
/// (J7 +-0.1 point, J8 within the range +-0.05, "about 5" as 4.5-5.5).
#[test]
fn feedback_model_floor_of_the_scheme() {
    for (rho, j7_want, j8_range) in [
        (DENSITY_BENCHMARK, [9.6, 7.7], (6.35, 7.05)),
        (DENSITY_STEEL, [7.9, 6.0], (4.5, 5.5)),
    ] {
        let (j7, j8) = hybrid_indices(rho);
        println!(
            "rho={rho}: J7 x27 {:.2} % theta21 {:.2} %; J8 x26 {:.2} % theta22 {:.2} % x13 {:.2} % theta3 {:.2} %",
            j7[0], j7[1], j8[0], j8[1], j8[2], j8[3]
        );
        for (got, want) in j7.iter().zip(j7_want) {
            assert!(
                (got - want).abs() <= 0.1,
                "rho={rho}: J7 {got:.3} % vs about {want} %"
            );
        }
        for got in j8 {
            assert!(
                got >= j8_range.0 && got <= j8_range.1,
                "rho={rho}: J8 {got:.3} % outside {j8_range:?}"
            );
        }
    }
}
