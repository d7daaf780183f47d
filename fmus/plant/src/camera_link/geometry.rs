//! Where the camera looks and how its measurement becomes the node's motion.
//!
//! The optical axis is normal to the coupler face, 375 mm in front of it, aimed at the face
//! point [`AIM_OFFSET_M`] to the right of joint 7 at rest (on the plate, clear of the column in
//! front of the node and of the actuator rods). A pixel `p` sees the face point
//! `X = T_wc [Z n(p).x, Z n(p).y, Z]` ([`face_point`]), with `n` the undistorted normalised
//! coordinates, `Z` = 375 mm and `T_wc` the world-from-camera pose.
//!
//! The tracker measures the displacement `x_c` of the face point `c` under the ROI's centre and
//! the turn `theta` of the ROI; with `d` the rest offset of that point from joint 7 (metres on
//! the face, [`rest_lever`]) the node moved by
//! `x_node = x_c + (1 - cos theta) d_x + sin theta d_y` (`marths_camera::node_reading`, shared
//! with the tracker FMU, whose `lever_x`, `lever_y` default to this camera's `d`).

use marths_camera::camera::SEED_DISTANCE_M;
use marths_camera::{CameraParams, Intrinsics, PixelRect};
use nalgebra::{Isometry3, Point2, Point3};

use crate::virtual_bay::BodyPose;

pub use marths_camera::camera::AIM_OFFSET_M;

/// Joint 7 on the coupler's face, world [m]: the plate's centre minus half its width along its
/// axis (the plate runs from the node towards +x, state.rs / params.rs of the bay).
pub(super) fn node_on_face(coupler: &BodyPose) -> Point3<f64> {
    let (s, c) = coupler.angle.sin_cos();
    let w = coupler.half_extents[0];
    let t = coupler.translation;
    Point3::new(t[0] - c * w, t[1] - s * w, t[2] + coupler.half_extents[2])
}

/// The face point seen at pixel `px`, world [m]: the face is normal to the optical axis,
/// 375 mm before the camera (module doc).
pub(super) fn face_point(px: Point2<f64>, cam: &Isometry3<f64>, k: &Intrinsics) -> Point3<f64> {
    let n = k.undistort(px);
    let z = SEED_DISTANCE_M;
    cam.inverse() * Point3::new(n.x * z, n.y * z, z)
}

/// The lever `d` [m] from joint 7 (`node`) to the face point seen at the centre of `roi` at
/// rest by the camera `params` (module doc).
pub(super) fn rest_lever(node: &Point3<f64>, roi: &PixelRect, params: &CameraParams) -> [f64; 2] {
    let (cx, cy) = roi.centre();
    let seen = face_point(
        Point2::new(cx, cy),
        &params.camera_from_world,
        &params.intrinsics,
    );
    [seen.x - node.x, seen.y - node.y]
}
