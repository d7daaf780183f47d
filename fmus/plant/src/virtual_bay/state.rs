//! What the virtual bay reports: the sensors after a step ([`BayState`]) and the body poses a
//! renderer draws ([`BodyPose`]).
//!
//! Conventions (docs/MODEL.md, docs/transform.md): x horizontal,
//! positive towards the actuators; rotations counterclockwise (about +z, z out of the frame's
//! plane towards the viewer); strokes positive when the rod moves towards +x; load-cell forces
//! positive when the actuator pushes the coupler towards +x. The nodal force and moment are what
//! the two load cells deliver at joint 7 through the coupler's geometry (attachment `i` at height
//! `y_i = dv sin(theta + alpha_i)` above the node): `F = f1 + f2`, `M = -(y1 f1 + y2 f2)`.

use serde::{Deserialize, Serialize};

/// Sensors of the bay after a step (all "true" values: no sensor noise here).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BayState {
    /// Rod displacements [mm] (the actuators' LVDTs).
    pub stroke_mm: [f64; 2],
    /// Horizontal displacement of joint 7 [m] (x27).
    pub x_node: f64,
    /// Rotation of joint 7 [rad] (theta21, counterclockwise).
    pub theta_node: f64,
    /// Rotation of joint 6 [rad] (theta29, counterclockwise).
    pub theta_other: f64,
    /// Load-cell forces of actuators 1 and 2 [N].
    pub load: [f64; 2],
    /// Nodal force [N] and moment [N m] of the actuators at joint 7 (module doc).
    pub node_force: f64,
    pub node_moment: f64,
}

/// What a body is, for the renderer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BodyKind {
    ColumnSegment,
    BeamSegment,
    /// Joint 6's connection.
    Node,
    /// The plate at joint 7 (the camera's target).
    Coupler,
    ActuatorRod,
}

/// One body as a box: `world = translation + rotation * local` for a point `local` of the box
/// `[-h, h]` (h = `half_extents`) centred at the origin of this pose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyPose {
    /// Stable name (`column_left_0` .. `column_right_7`, `beam_0`.., `node_6`, `coupler`,
    /// `rod_1`, `rod_2`).
    pub name: String,
    pub kind: BodyKind,
    /// Box centre in the world [m], z = 0 in the frame's plane.
    pub translation: [f64; 3],
    /// Rotation about +z [rad] (counterclockwise).
    pub angle: f64,
    /// The same rotation as a unit quaternion `[x, y, z, w]`.
    pub quaternion: [f64; 4],
    /// Half extents of the box [m] (x, y in the plane; z its depth out of the plane).
    pub half_extents: [f64; 3],
}
