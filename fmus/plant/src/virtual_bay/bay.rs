//! The virtual bay as a stepped model: commanded strokes in, sensors out (mod.rs has the model).
//!
//! `step(stroke_cmd_mm, h)`: the servo springs' rest positions become the commands, the engine
//! advances `h` seconds in `substeps` implicit multibody solves, then the sensors are read:
//! strokes from the rods' slides, node motion from the coupler's pose, load cells from the rod
//! pin joints' impulses (`f = -impulse / (h / substeps)`: the last substep's constraint force
//! on the coupler), nodal force and moment from the load cells and the coupler geometry
//! (state.rs). A bad input changes nothing; a step that would leave a non-finite body (it
//! cannot with valid inputs) marks the bay failed: every later step reports the same error and
//! `state()` keeps the last finite sensors.

use super::assembly::{assemble, Layout};
use super::params::BayParams;
use super::state::{BayState, BodyPose};
use marths_core::portable_math;
use marths_core::transform::{alpha, dv};
use rapier2d::prelude::*;
use serde::{Deserialize, Serialize};

/// Largest step [s] (the implicit solve stays accurate far below the frame's periods; 10 ms
/// already blurs its 44 Hz mode).
const MAX_STEP: f64 = 0.01;

/// The virtual-realistic experimental substructure (module doc of `virtual_bay`).
#[derive(Serialize, Deserialize)]
pub struct VirtualBay {
    params: BayParams,
    world: PhysicsWorld,
    layout: Layout,
    state: BayState,
    /// Persistent load on joint 7: force [N] (x) and moment [N m].
    node_load: [f64; 2],
    failed: Option<String>,
}

impl Clone for VirtualBay {
    /// A copy that steps exactly like the original (the engine's pipelines are workspaces and
    /// start empty).
    fn clone(&self) -> Self {
        let w = &self.world;
        VirtualBay {
            params: self.params.clone(),
            world: PhysicsWorld {
                gravity: w.gravity,
                integration_parameters: w.integration_parameters,
                physics_pipeline: PhysicsPipeline::new(),
                collision_pipeline: CollisionPipeline::new(),
                islands: w.islands.clone(),
                broad_phase: w.broad_phase.clone(),
                narrow_phase: w.narrow_phase.clone(),
                bodies: w.bodies.clone(),
                colliders: w.colliders.clone(),
                impulse_joints: w.impulse_joints.clone(),
                multibody_joints: w.multibody_joints.clone(),
                soft_bodies: w.soft_bodies.clone(),
                ccd_solver: CCDSolver::new(),
            },
            layout: self.layout.clone(),
            state: self.state,
            node_load: self.node_load,
            failed: self.failed.clone(),
        }
    }
}

impl std::fmt::Debug for VirtualBay {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VirtualBay")
            .field("params", &self.params)
            .field("state", &self.state)
            .field("failed", &self.failed)
            .finish_non_exhaustive()
    }
}

impl VirtualBay {
    /// Build the bay at rest in its undeformed geometry.
    pub fn new(params: &BayParams) -> Result<VirtualBay, String> {
        let (world, layout) = assemble(params)?;
        Ok(VirtualBay {
            params: params.clone(),
            world,
            layout,
            state: BayState::default(),
            node_load: [0.0; 2],
            failed: None,
        })
    }

    pub fn params(&self) -> &BayParams {
        &self.params
    }

    /// The sensors after the last step (zeros before the first).
    pub fn state(&self) -> &BayState {
        &self.state
    }

    /// Apply a constant horizontal force [N] and counterclockwise moment [N m] at joint 7 from
    /// the next step on (0, 0 removes it): the static and free-vibration checks push the frame
    /// with it.
    pub fn set_node_load(&mut self, force: f64, moment: f64) -> Result<(), String> {
        if !(force.is_finite() && moment.is_finite()) {
            return Err(format!(
                "node load {force} N, {moment} N m must be finite (no load: 0, 0)"
            ));
        }
        self.node_load = [force, moment];
        Ok(())
    }

    /// Advance `h` seconds with the rods driven towards `stroke_cmd_mm` (mod.rs). Commands must
    /// be finite and within the stroke limit; without actuators they must be zero.
    pub fn step(&mut self, stroke_cmd_mm: [f64; 2], h: f64) -> Result<BayState, String> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        if !(h.is_finite() && h > 0.0 && h <= MAX_STEP) {
            return Err(format!(
                "virtual bay step h = {h} s must be in (0, {MAX_STEP}] s (the loop runs at 1/1024 s)"
            ));
        }
        let limit = self.params.stroke_limit_mm;
        for (i, c) in stroke_cmd_mm.iter().enumerate() {
            if !c.is_finite() || c.abs() > limit {
                return Err(format!(
                    "actuator {} stroke command {c} mm is outside the stroke +/-{limit} mm \
                     (or not a number): clamp the controller output",
                    i + 1
                ));
            }
            if self.layout.rods.is_empty() && *c != 0.0 {
                return Err(format!(
                    "this bay has no actuators (BayParams::actuators = false): stroke command \
                     {c} mm for actuator {} must be 0",
                    i + 1
                ));
            }
        }
        let k = self.params.servo.stiffness;
        for (rod, cmd) in self.layout.rods.iter().zip(stroke_cmd_mm) {
            let (mb, link) = self
                .world
                .multibody_joints
                .get_mut(rod.slide)
                .expect("the bay's slides exist");
            let l = mb.link_mut(link).expect("the bay's slides exist");
            l.joint.set_spring(0, k, cmd * 1e-3);
        }
        self.apply_node_load();
        self.world.integration_parameters.dt = h;
        self.world.step();
        let state = self.read_sensors(h);
        let finite = self
            .world
            .bodies
            .iter()
            .all(|(_, b)| b.translation().is_finite() && b.rotation().angle().is_finite());
        if !finite || !state_is_finite(&state) {
            let e = "the virtual bay's engine produced a non-finite state; rebuild the bay \
                     (VirtualBay::new) and report the inputs that led here"
                .to_string();
            self.failed = Some(e.clone());
            return Err(e);
        }
        self.state = state;
        Ok(state)
    }

    /// Poses of every drawn body, for the camera (state.rs).
    pub fn body_poses(&self) -> Vec<BodyPose> {
        self.layout
            .drawn
            .iter()
            .map(|d| {
                let b = &self.world.bodies[d.handle];
                let pose = b.position();
                let c = pose.transform_point(Vector::new(d.centre[0], d.centre[1]));
                let angle = pose.rotation.angle();
                BodyPose {
                    name: d.name.clone(),
                    kind: d.kind,
                    translation: [c.x, c.y, 0.0],
                    angle,
                    quaternion: [0.0, 0.0, (angle / 2.0).sin(), (angle / 2.0).cos()],
                    half_extents: d.half_extents,
                }
            })
            .collect()
    }

    /// The state as bytes (postcard), for the FMU's state save.
    pub fn to_bytes(&self) -> Result<Vec<u8>, String> {
        postcard::to_stdvec(self).map_err(|e| format!("virtual bay state: {e}"))
    }

    /// A bay from [`Self::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<VirtualBay, String> {
        let hint = "(not bytes from VirtualBay::to_bytes of this build?)";
        let bay: VirtualBay =
            postcard::from_bytes(bytes).map_err(|e| format!("virtual bay state: {e} {hint}"))?;
        let w = &bay.world;
        let l = &bay.layout;
        let bodies_ok = l.drawn.iter().all(|d| w.bodies.contains(d.handle))
            && w.bodies.contains(l.node6)
            && w.bodies.contains(l.coupler);
        let rods_ok = l
            .rods
            .iter()
            .all(|r| w.multibody_joints.get(r.slide).is_some() && w.impulse_joints.contains(r.pin));
        if !(bodies_ok && rods_ok) {
            return Err(format!(
                "virtual bay state: bodies or joints missing {hint}"
            ));
        }
        Ok(bay)
    }

    fn apply_node_load(&mut self) {
        let [force, moment] = self.node_load;
        let c = &mut self.world.bodies[self.layout.coupler];
        c.reset_forces(false);
        c.reset_torques(false);
        if force != 0.0 || moment != 0.0 {
            // a force at the node is the force plus its moment about the centre of mass
            let node = c.translation();
            let com = c
                .position()
                .transform_point(c.mass_properties().local_mprops.local_com);
            let r = node - com;
            c.add_force(Vector::new(force, 0.0), true);
            c.add_torque(moment - r.y * force, true);
        }
    }

    fn read_sensors(&self, h: f64) -> BayState {
        let bodies = &self.world.bodies;
        let coupler = &bodies[self.layout.coupler];
        let theta = coupler.rotation().angle();
        let h_sub = h / self.params.substeps as f64;
        let mut stroke_mm = [0.0; 2];
        let mut load = [0.0; 2];
        for (i, rod) in self.layout.rods.iter().enumerate() {
            stroke_mm[i] = (bodies[rod.body].translation().x - rod.pin_x0) * 1e3;
            // rapier's joint impulse acts on body 1 (the rod) along +x: the coupler gets minus it
            let joint = self.world.impulse_joints.get(rod.pin);
            load[i] = -joint.map_or(0.0, |j| j.impulses[0]) / h_sub;
        }
        let (dv, a) = (dv(), alpha());
        let y = [0, 1].map(|i| dv * portable_math::sin(theta + a[i]));
        BayState {
            stroke_mm,
            x_node: coupler.translation().x - self.layout.node7_x0,
            theta_node: theta,
            theta_other: bodies[self.layout.node6].rotation().angle(),
            load,
            node_force: load[0] + load[1],
            node_moment: -(y[0] * load[0] + y[1] * load[1]),
        }
    }
}

fn state_is_finite(s: &BayState) -> bool {
    [
        s.stroke_mm[0],
        s.stroke_mm[1],
        s.x_node,
        s.theta_node,
        s.theta_other,
        s.load[0],
        s.load[1],
        s.node_force,
        s.node_moment,
    ]
    .iter()
    .all(|v| v.is_finite())
}
