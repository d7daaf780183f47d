//! One structure model under a ground motion, stepped at the communication points
//! (docs/MODEL.md "Structure and substructuring"):
//!
//! `M u'' + C u' + K u = -M iota s a_g(t) + B F_in`,
//!
//! with `s` the record's scale and, in numerical mode, `F_in` the restoring force of the
//! physical bay `(F27, M21, M29)` (moments counterclockwise) entering with `B` so that the
//! force on DOF 27 is `-F27` and on the rotations 21 / 29 (SAP2000, `U = -theta_ccw`) is
//! `+M21` / `+M29`. The reference mode has no inputs. Outputs are the interface and upper-floor
//! responses with rotations counterclockwise (`theta = -U`).

use nalgebra::DVector;

use crate::bay::IdealBay;
use crate::ground_motion::GroundMotion;
use crate::integrator::Integrator;
use crate::newmark::NewmarkState;
use crate::reference::{Dofs, ReferenceStructure};
use crate::substructure::{numerical_substructure, reference_matrices, StructuralMatrices};

/// Which structure is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The numerical substructure; the physical bay's force comes from the inputs.
    Numerical,
    /// The whole reference frame; no inputs.
    Reference,
}

impl Mode {
    /// Parse `numerical` / `reference`.
    pub fn parse(s: &str) -> Result<Mode, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "numerical" => Ok(Mode::Numerical),
            "reference" => Ok(Mode::Reference),
            _ => Err(format!("unknown mode {s:?}: use numerical or reference")),
        }
    }
}

/// Restoring forces of the physical bay [N, N.m], moments counterclockwise.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InterfaceForces {
    pub f27: f64,
    pub m21: f64,
    pub m29: f64,
}

/// Response at one instant: displacements [m], rotations counterclockwise [rad], and the
/// scaled ground acceleration applied [m/s^2].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Response {
    pub x27: f64,
    pub theta21: f64,
    pub theta29: f64,
    pub x26: f64,
    pub theta22: f64,
    pub x13: f64,
    pub theta3: f64,
    pub ag: f64,
}

/// A structure model with its ground motion and integrator.
#[derive(Clone, Debug)]
pub struct Simulation {
    pub mode: Mode,
    dofs: Dofs,
    /// Load shapes: `-M iota` (per unit ground acceleration), then in numerical mode the
    /// interface inputs `-e27`, `+e21`, `+e29` (SAP2000 signs).
    integrator: Integrator,
    /// The shapes' coefficients of the current load: `a_g`, then `F27`, `M21`, `M29`.
    load: Vec<f64>,
    ground: GroundMotion,
    scale: f64,
    ag: f64,
    /// Interval of the record last evaluated ([`GroundMotion::at_from`]).
    cursor: usize,
}

impl Simulation {
    /// The model of `mode` (numerical substructure for the bay of `density`), at rest.
    pub fn new(
        mode: Mode,
        reference: &ReferenceStructure,
        density: f64,
        ground: GroundMotion,
        scale: f64,
        h: f64,
    ) -> Result<Simulation, String> {
        let matrices = match mode {
            Mode::Reference => reference_matrices(reference),
            Mode::Numerical => numerical_substructure(reference, &IdealBay::new(density)?),
        };
        let rayleigh = Some(reference.rayleigh);
        Simulation::with_matrices(mode, matrices, rayleigh, reference, ground, scale, h)
    }

    /// A model of given matrices on the reference's DOF map (tests, other substructurings).
    /// `rayleigh`: the Rayleigh coefficients `(alpha, beta)` the damping is built on, which
    /// lets the step run in modal coordinates (see [`Integrator::new`]); `None` keeps it in
    /// DOFs.
    pub fn with_matrices(
        mode: Mode,
        mats: StructuralMatrices,
        rayleigh: Option<(f64, f64)>,
        reference: &ReferenceStructure,
        ground: GroundMotion,
        scale: f64,
        h: f64,
    ) -> Result<Simulation, String> {
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(format!(
                "scale {scale} is not a non-negative number; use for example 0.8 (the seed \
                 study's) or 0.4 (the benchmark tool's default)"
            ));
        }
        let n = mats.k.nrows();
        let unit = |dof: usize, sign: f64| {
            let mut e = DVector::zeros(n);
            e[dof - 1] = sign;
            e
        };
        let d = reference.dofs;
        let mut shapes = vec![-(&mats.m * &reference.iota)];
        if mode == Mode::Numerical {
            shapes.push(unit(d.x1, -1.0));
            shapes.push(unit(d.theta_interface, 1.0));
            shapes.push(unit(d.theta_other, 1.0));
        }
        let load = vec![0.0; shapes.len()];
        let mut integrator = Integrator::new(mats.m, mats.c, mats.k, rayleigh, h, shapes)?;
        let out = d.responses();
        integrator.set_output_dofs(&out.map(|dof| dof - 1))?;
        Ok(Simulation {
            mode,
            dofs: reference.dofs,
            integrator,
            load,
            ground,
            scale,
            ag: 0.0,
            cursor: 0,
        })
    }

    /// Start at rest at time `t0` (zero interface forces).
    pub fn start(&mut self, t0: f64) -> Result<Response, String> {
        self.set_load(t0, &InterfaceForces::default());
        self.integrator.start_at_rest(&self.load)?;
        Ok(self.response())
    }

    fn set_load(&mut self, t: f64, f: &InterfaceForces) {
        self.ag = self.scale * self.ground.at_from(t, &mut self.cursor);
        self.load[0] = self.ag;
        if self.mode == Mode::Numerical {
            self.load[1..].copy_from_slice(&[f.f27, f.m21, f.m29]);
        }
    }

    /// Advance to `t_next = t + h` with the interface forces `f` acting at `t_next`
    /// (refactorises when `h` changes). Allocation-free for a constant `h`.
    pub fn step(&mut self, t_next: f64, h: f64, f: &InterfaceForces) -> Result<Response, String> {
        self.integrator.set_step_size(h)?;
        self.set_load(t_next, f);
        self.integrator.step(&self.load);
        let r = self.response();
        if !(r.x27.is_finite() && r.theta21.is_finite() && r.x13.is_finite()) {
            return Err(format!(
                "the structure's response is not finite at t = {t_next} s (inputs F27 = {}, \
                 M21 = {}, M29 = {}); check the interface forces",
                f.f27, f.m21, f.m29
            ));
        }
        Ok(r)
    }

    /// The current response.
    pub fn response(&self) -> Response {
        // in the order of Dofs::responses (set_output_dofs in with_matrices)
        let u = self.integrator.outputs();
        Response {
            x27: u[0],
            theta21: -u[1],
            theta29: -u[2],
            x26: u[3],
            theta22: -u[4],
            x13: u[5],
            theta3: -u[6],
            ag: self.ag,
        }
    }

    /// Velocity of the interface DOFs `(x27', theta21')`, counterclockwise.
    pub fn interface_velocity(&self) -> (f64, f64) {
        let v = |dof: usize| self.integrator.velocity(dof - 1);
        (v(self.dofs.x1), -v(self.dofs.theta_interface))
    }

    /// The integrator (its form, and the displacements, velocities, accelerations of all DOFs).
    pub fn integrator(&self) -> &Integrator {
        &self.integrator
    }

    /// The integrator's state and the last ground acceleration.
    pub fn state(&self) -> (NewmarkState, f64) {
        (self.integrator.state(), self.ag)
    }

    /// Restore a state from [`Simulation::state`].
    pub fn set_state(&mut self, s: &NewmarkState, ag: f64) -> Result<(), String> {
        self.integrator.set_state(s)?;
        self.ag = ag;
        Ok(())
    }

    /// Step size the integrator is factorised for.
    pub fn step_size(&self) -> f64 {
        self.integrator.step_size()
    }
}

/// Integrate from rest at `t = 0` for `n` steps of `h` with no interface forces; the response
/// at every communication point, the start included.
pub fn run(sim: &mut Simulation, h: f64, n: usize) -> Result<Vec<Response>, String> {
    let mut out = Vec::with_capacity(n + 1);
    out.push(sim.start(0.0)?);
    let f = InterfaceForces::default();
    for k in 1..=n {
        out.push(sim.step(k as f64 * h, h, &f)?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use marths_core::data::BenchmarkDir;

    fn reference() -> ReferenceStructure {
        ReferenceStructure::load(&BenchmarkDir::locate(None).unwrap()).unwrap()
    }

    #[test]
    fn parses_modes_and_rejects_bad_scale() {
        assert_eq!(Mode::parse("Reference").unwrap(), Mode::Reference);
        assert!(Mode::parse("hybrid")
            .unwrap_err()
            .contains("numerical or reference"));
        let g = GroundMotion::new("t", vec![0.0, 1.0], vec![0.0, 0.0]).unwrap();
        for s in [-0.1, f64::NAN] {
            let e = Simulation::new(
                Mode::Reference,
                &reference(),
                785e3,
                g.clone(),
                s,
                1.0 / 1024.0,
            )
            .unwrap_err();
            assert!(e.contains("scale"), "{e}");
        }
    }

    /// Static check of the input signs: a constant F27 with no ground motion settles to
    /// u = K_N^-1 B F, and the inputs enter with the signs of the module doc.
    #[test]
    fn interface_forces_enter_with_sap2000_signs() {
        let r = reference();
        let g = GroundMotion::new("t", vec![0.0, 1.0], vec![0.0, 0.0]).unwrap();
        let h = 1.0 / 64.0;
        let mut sim = Simulation::new(Mode::Numerical, &r, 785e3, g, 1.0, h).unwrap();
        sim.start(0.0).unwrap();
        let f = InterfaceForces {
            f27: 1000.0,
            m21: 50.0,
            m29: -20.0,
        };
        let mut resp = Response::default();
        for k in 1..=4000 {
            resp = sim.step(k as f64 * h, h, &f).unwrap();
        }
        let kn = crate::substructure::numerical_substructure(&r, &IdealBay::new(785e3).unwrap()).k;
        let mut b = DVector::zeros(29);
        b[26] = -1000.0;
        b[20] = 50.0;
        b[28] = -20.0;
        let u = kn.lu().solve(&b).unwrap();
        assert!((resp.x27 - u[26]).abs() < 1e-9 * u[26].abs());
        assert!((resp.theta21 + u[20]).abs() < 1e-9 * u[20].abs());
        assert!((resp.theta29 + u[28]).abs() < 1e-9 * u[28].abs());
    }
}
