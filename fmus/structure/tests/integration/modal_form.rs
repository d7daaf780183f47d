//! The modal form of the Newmark step (structure::modal_newmark) against the DOF form on the
//! benchmark's own structures: the reference (Rayleigh damping, no remainder) and the numerical
//! substructure for both densities (a remainder on the three bay DOFs), under El Centro x0.8
//! and, for the substructure, interface forces that vary in time. Both forms must be the same
//! discrete system: 1e-10 relative RMS on every output over the whole record.

use crate::common;

use common::*;
use structure::bay::{IdealBay, DENSITY_BENCHMARK, DENSITY_STEEL};
use structure::simulation::{InterfaceForces, Mode, Simulation};
use structure::substructure::{numerical_substructure, reference_matrices};

#[test]
fn the_modal_step_is_the_dof_step() {
    let (_, r, g) = data();
    let steps = elcentro_steps(&g);
    let cases = [
        (Mode::Reference, DENSITY_BENCHMARK),
        (Mode::Numerical, DENSITY_BENCHMARK),
        (Mode::Numerical, DENSITY_STEEL),
    ];
    for (mode, rho) in cases {
        let mats = match mode {
            Mode::Reference => reference_matrices(&r),
            Mode::Numerical => numerical_substructure(&r, &IdealBay::new(rho).unwrap()),
        };
        let make = |rayleigh| {
            Simulation::with_matrices(mode, mats.clone(), rayleigh, &r, g.clone(), 0.8, H).unwrap()
        };
        let (mut modal, mut dofs) = (make(Some(r.rayleigh)), make(None));
        assert!(
            modal.integrator().is_modal(),
            "{mode:?}: the modal form was declined"
        );
        assert!(!dofs.integrator().is_modal());
        let (mut a, mut b) = (
            vec![modal.start(0.0).unwrap()],
            vec![dofs.start(0.0).unwrap()],
        );
        for k in 1..=steps {
            let t = k as f64 * H;
            // forces of the bay's size, varying at the structure's frequencies
            let f = InterfaceForces {
                f27: 2e3 * (14.4 * t).sin(),
                m21: 60.0 * (80.0 * t).cos(),
                m29: -40.0 * (165.0 * t).sin(),
            };
            a.push(modal.step(t, H, &f).unwrap());
            b.push(dofs.step(t, H, &f).unwrap());
        }
        for name in CHECKED {
            let e = relative_rms(&series(&a, name), &series(&b, name));
            println!("{mode:?} rho={rho}: {name} modal vs DOF form {e:.2e}");
            assert!(e < 1e-10, "{mode:?} rho={rho}: {name} {e:e}");
        }
        let (vm, vd) = (modal.interface_velocity(), dofs.interface_velocity());
        assert!((vm.0 - vd.0).abs() <= 1e-9 * vd.0.abs().max(1e-6));
    }
}

#[test]
fn the_benchmark_structures_take_the_modal_form() {
    let (_, r, g) = data();
    for (mode, rho) in [
        (Mode::Reference, DENSITY_BENCHMARK),
        (Mode::Numerical, DENSITY_BENCHMARK),
        (Mode::Numerical, DENSITY_STEEL),
    ] {
        let sim = Simulation::new(mode, &r, rho, g.clone(), 0.8, H).unwrap();
        assert!(sim.integrator().is_modal(), "{mode:?} rho={rho}");
    }
}
