//! Bodies and joints of the virtual bay in rapier (mod.rs explains the choices).
//!
//! Plane x (horizontal, actuator direction, +x towards the actuators) and y (up); joint 2 (left
//! base) at the origin, joint 6 at `(0, Lc)`, joint 7 at `(Lb, Lc)`, joint 3 at `(Lb, 0)`.
//!
//! - Left multibody: ground -> left column segments (bottom to top) -> node 6 -> the beam's
//!   left segments -> a stub at the beam's midspan. Right multibody: ground -> right column
//!   segments -> coupler (joint 7) -> the beam's right segments (right to left). Revolute joints
//!   at every cut, with the implicit springs of chain.rs (`set_spring`, backward Euler in the
//!   multibody solve); pinned bases have none.
//! - A weld (fixed impulse joint) joins the stub to the beam's right half at midspan: the bay's
//!   only loop, where sway puts no moment through it (mod.rs).
//! - Each actuator: ground -> rod on a horizontal slide (prismatic multibody joint) with the
//!   servo spring `k (s_cmd - s)` (its rest position is the command) and damper `c`; the rod
//!   holds the coupler's pin through a joint that locks the horizontal direction only (a long
//!   actuator on swivels: the pin moves freely up and down and turns).
//! - Masses (lumped as the feedback model lumps them, `FrameModel::m`): node 6 carries half of
//!   `m_x` and the top-joint inertia; the coupler the other half, the top-joint inertia and its
//!   plate; the bottom column segments the base-joint inertia about their hinge; every segment
//!   keeps `member_mass_fraction` of its steel.

use super::chain::chain_springs;
use super::params::{BayParams, Supports};
use super::state::BodyKind;
use marths_core::force_model::{dof, FrameModel};
use marths_core::transform::{XV, YV};
use rapier2d::prelude::*;
use serde::{Deserialize, Serialize};

/// Axis index of a revolute joint's rotation and of a slide's translation in rapier's 2D
/// spatial layout (x, y, angle).
const ANGLE_AXIS: usize = 2;
const SLIDE_AXIS: usize = 0;

/// Section depth and flange width of the S3x5.7 columns [m] (drawing only).
const COLUMN_DEPTH: f64 = 0.0762;
const COLUMN_FLANGE: f64 = 0.0592;
/// Rod drawing: length beyond the pin and half-size [m].
const ROD_LENGTH: f64 = 0.3;
const ROD_HALF: f64 = 0.0254;

/// One body as the renderer draws it: a box in the body's frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(super) struct Drawn {
    pub handle: RigidBodyHandle,
    pub name: String,
    pub kind: BodyKind,
    /// Box centre in the body's frame [m].
    pub centre: [f64; 2],
    /// Box half extents (x, y, and z out of the plane) [m].
    pub half_extents: [f64; 3],
}

/// One actuator's handles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(super) struct Rod {
    pub body: RigidBodyHandle,
    pub slide: MultibodyJointHandle,
    pub pin: ImpulseJointHandle,
    /// Pin position at zero stroke [m].
    pub pin_x0: f64,
}

/// The handles the bay reads and drives.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(super) struct Layout {
    pub node6: RigidBodyHandle,
    pub coupler: RigidBodyHandle,
    pub rods: Vec<Rod>,
    pub drawn: Vec<Drawn>,
    /// Joint 7's position at rest [m].
    pub node7_x0: f64,
}

/// Build the bay's world (bodies, joints, integration settings except the step).
pub(super) fn assemble(p: &BayParams) -> Result<(PhysicsWorld, Layout), String> {
    p.validate()?;
    let f = &p.frame;
    let model = FrameModel::new(f.clone())?;
    let (lc, lb) = (f.lc, f.lb);
    let col = chain_springs(f.e * f.ic, lc, p.column_segments)?;
    let beam = chain_springs(f.e * f.ib, lb, p.beam_segments)?;
    let damping = |k: f64| p.stiffness_damping * k;

    let mut w = PhysicsWorld {
        gravity: Vector::new(0.0, -p.gravity),
        integration_parameters: IntegrationParameters {
            num_solver_iterations: p.substeps,
            num_internal_pgs_iterations: p.solver_iterations,
            max_ccd_substeps: 0,
            ..IntegrationParameters::default()
        },
        ..PhysicsWorld::default()
    };

    let mut drawn = Vec::new();
    let body = |w: &mut PhysicsWorld, at: Vector, com: Vector, m: f64, j: f64| {
        let b = RigidBodyBuilder::dynamic()
            .can_sleep(false)
            .translation(at)
            .additional_mass_properties(MassProperties::new(com, m, j));
        w.bodies.insert(b)
    };
    // a revolute multibody joint with its spring (k = 0: a free hinge)
    let hinge = |w: &mut PhysicsWorld, b1, b2, a1: Vector, a2: Vector, k: f64| {
        let joint: GenericJoint = RevoluteJointBuilder::new()
            .local_anchor1(a1)
            .local_anchor2(a2)
            .build()
            .into();
        let h = w
            .multibody_joints
            .insert(b1, b2, joint, true)
            .ok_or("the bay's joints must form trees (internal error)")?;
        let (mb, link) = w.multibody_joints.get_mut(h).expect("just inserted");
        let l = mb.link_mut(link).expect("just inserted");
        l.joint.set_spring(ANGLE_AXIS, k, 0.0);
        let id = l.assembly_id();
        mb.damping_mut()[id] = damping(k);
        Ok::<_, String>(h)
    };

    let mass = |area: f64, length: f64| p.member_mass_fraction * f.rho * area * length;
    let (lcs, lbs) = (lc / p.column_segments as f64, lb / p.beam_segments as f64);
    let (mcs, mbs) = (mass(f.ac, lcs), mass(f.ab, lbs));
    let (jcs, jbs) = (mcs * lcs * lcs / 12.0, mbs * lbs * lbs / 12.0);
    let m_x = model.m[(dof::X, dof::X)];
    let (j_top7, j_top6) = (
        model.m[(dof::THETA_A, dof::THETA_A)],
        model.m[(dof::THETA_B, dof::THETA_B)],
    );
    let j_base = model.m[(dof::BASE_A, dof::BASE_A)];
    let base_spring = match p.supports {
        Supports::Pinned => 0.0,
        Supports::Fixed => col.end,
    };

    // a column from the ground at x up to (x, lc); returns its top segment
    let column = |w: &mut PhysicsWorld, drawn: &mut Vec<Drawn>, x: f64, side: &str| {
        let ground = w.bodies.insert(RigidBodyBuilder::fixed());
        let (mut prev, mut anchor) = (ground, Vector::new(x, 0.0));
        for i in 0..p.column_segments {
            // the bottom segment also carries the base joint's inertia about its hinge
            let j = if i == 0 { jcs + j_base } else { jcs };
            let s = body(
                w,
                Vector::new(x, (i as f64 + 0.5) * lcs),
                Vector::ZERO,
                mcs,
                j,
            );
            let k = if i == 0 { base_spring } else { col.interior };
            hinge(w, prev, s, anchor, Vector::new(0.0, -lcs / 2.0), k)?;
            drawn.push(Drawn {
                handle: s,
                name: format!("column_{side}_{i}"),
                kind: BodyKind::ColumnSegment,
                centre: [0.0, 0.0],
                half_extents: [COLUMN_DEPTH / 2.0, lcs / 2.0, COLUMN_FLANGE / 2.0],
            });
            (prev, anchor) = (s, Vector::new(0.0, lcs / 2.0));
        }
        Ok::<_, String>(prev)
    };

    // left multibody: column, node 6, beam, beam end
    let top_left = column(&mut w, &mut drawn, 0.0, "left")?;
    let node6 = body(
        &mut w,
        Vector::new(0.0, lc),
        Vector::ZERO,
        m_x / 2.0,
        j_top6,
    );
    hinge(
        &mut w,
        top_left,
        node6,
        Vector::new(0.0, lcs / 2.0),
        Vector::ZERO,
        col.end,
    )?;
    drawn.push(Drawn {
        handle: node6,
        name: "node_6".into(),
        kind: BodyKind::Node,
        centre: [0.0, 0.0],
        half_extents: [COLUMN_DEPTH / 2.0, COLUMN_DEPTH / 2.0, COLUMN_FLANGE / 2.0],
    });
    // the beam: segments 0..cut hang from node 6 (left multibody) and end in a stub at the cut;
    // segments cut..N hang from the coupler (right multibody); the stub is welded to segment
    // `cut` at the cut, the beam's midspan for an even N (in sway, its inflection point)
    let cut = p.beam_segments / 2;
    let beam_segment = |w: &mut PhysicsWorld, drawn: &mut Vec<Drawn>, i: usize| {
        let s = body(
            w,
            Vector::new((i as f64 + 0.5) * lbs, lc),
            Vector::ZERO,
            mbs,
            jbs,
        );
        drawn.push(Drawn {
            handle: s,
            name: format!("beam_{i}"),
            kind: BodyKind::BeamSegment,
            centre: [0.0, 0.0],
            half_extents: [lbs / 2.0, COLUMN_DEPTH / 2.0, COLUMN_FLANGE / 2.0],
        });
        s
    };
    let (mut prev, mut anchor) = (node6, Vector::ZERO);
    for i in 0..cut {
        let s = beam_segment(&mut w, &mut drawn, i);
        let k = if i == 0 { beam.end } else { beam.interior };
        hinge(&mut w, prev, s, anchor, Vector::new(-lbs / 2.0, 0.0), k)?;
        (prev, anchor) = (s, Vector::new(lbs / 2.0, 0.0));
    }
    let stub = body(
        &mut w,
        Vector::new(cut as f64 * lbs, lc),
        Vector::ZERO,
        mbs,
        jbs,
    );
    hinge(&mut w, prev, stub, anchor, Vector::ZERO, beam.interior)?;

    // right multibody: column, coupler (node 7 with half of m_x and the plate), beam from the
    // right
    let top_right = column(&mut w, &mut drawn, lb, "right")?;
    let (mc, cx) = (p.coupler.mass(), p.coupler.com_offset());
    let m7 = m_x / 2.0 + mc;
    let com7 = mc * cx / m7;
    // about the node: j_top7 + the plate's; about the body's centre of mass: minus m7 com7^2
    let j7 = j_top7 + p.coupler.inertia_about_node() - m7 * com7 * com7;
    let coupler = body(&mut w, Vector::new(lb, lc), Vector::new(com7, 0.0), m7, j7);
    hinge(
        &mut w,
        top_right,
        coupler,
        Vector::new(0.0, lcs / 2.0),
        Vector::ZERO,
        col.end,
    )?;
    let (cw, ch) = p.coupler.size();
    drawn.push(Drawn {
        handle: coupler,
        name: "coupler".into(),
        kind: BodyKind::Coupler,
        centre: [cw / 2.0, 0.0],
        half_extents: [cw / 2.0, ch / 2.0, p.coupler.thickness / 2.0],
    });
    let (mut prev, mut anchor) = (coupler, Vector::ZERO);
    for i in (cut..p.beam_segments).rev() {
        let s = beam_segment(&mut w, &mut drawn, i);
        let k = if i == p.beam_segments - 1 {
            beam.end
        } else {
            beam.interior
        };
        hinge(&mut w, prev, s, anchor, Vector::new(lbs / 2.0, 0.0), k)?;
        (prev, anchor) = (s, Vector::new(-lbs / 2.0, 0.0));
    }

    // the loop: the stub welded to the beam's right part at the cut
    let weld = FixedJointBuilder::new()
        .local_anchor1(Vector::ZERO)
        .local_anchor2(anchor)
        .build();
    w.impulse_joints.insert(stub, prev, weld, true);

    let mut rods = Vec::new();
    if p.actuators {
        for (i, yv) in YV.iter().enumerate() {
            let pin = Vector::new(lb + XV, lc + yv);
            let ground = w.bodies.insert(RigidBodyBuilder::fixed());
            let (mr, lr) = (p.servo.rod_mass, ROD_LENGTH);
            let r = body(
                &mut w,
                pin,
                Vector::new(lr / 2.0, 0.0),
                mr,
                mr * lr * lr / 12.0,
            );
            let slide: GenericJoint = PrismaticJointBuilder::new(Vector::X)
                .local_anchor1(pin)
                .local_anchor2(Vector::ZERO)
                .build()
                .into();
            let slide = w
                .multibody_joints
                .insert(ground, r, slide, true)
                .ok_or("actuator slide (internal error)")?;
            let (mb, link) = w.multibody_joints.get_mut(slide).expect("just inserted");
            let l = mb.link_mut(link).expect("just inserted");
            l.joint.set_spring(SLIDE_AXIS, p.servo.stiffness, 0.0);
            let id = l.assembly_id();
            mb.damping_mut()[id] = p.servo.damping();
            let holder = GenericJointBuilder::new(JointAxesMask::LIN_X)
                .local_anchor1(Vector::ZERO)
                .local_anchor2(Vector::new(XV, *yv))
                .build();
            let pin_joint = w.impulse_joints.insert(r, coupler, holder, true);
            drawn.push(Drawn {
                handle: r,
                name: format!("rod_{}", i + 1),
                kind: BodyKind::ActuatorRod,
                centre: [ROD_LENGTH / 2.0, 0.0],
                half_extents: [ROD_LENGTH / 2.0, ROD_HALF, ROD_HALF],
            });
            rods.push(Rod {
                body: r,
                slide,
                pin: pin_joint,
                pin_x0: pin.x,
            });
        }
    }
    Ok((
        w,
        Layout {
            node6,
            coupler,
            rods,
            drawn,
            node7_x0: lb,
        },
    ))
}
