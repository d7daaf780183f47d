//! The bay's bodies as the renderer's boxes: the coupler speckled (its speckle is patch.rs's),
//! the actuator rods dark, the frame grey; each frame the coupler is replaced by the patch of
//! it the window sees (patch.rs) and the boxes that cannot reach the window are left out
//! (culling.rs).

use marths_camera::{Intrinsics, Material, PixelRect, SceneBox};
use nalgebra::{Isometry3, Point2, Point3, Vector3};

use super::culling::may_reach;
use super::patch::{coupler_patch, coupler_speckle};
use crate::virtual_bay::{BodyKind, BodyPose};

/// World from box of a drawn body (the bay is planar: a turn about +z).
pub(super) fn box_of(p: &BodyPose) -> SceneBox {
    let h = p.half_extents;
    let material = match p.kind {
        BodyKind::Coupler => coupler_speckle([0.0, 0.0]),
        BodyKind::ActuatorRod => Material::Plain { albedo: 0.35 },
        _ => Material::Plain { albedo: 0.6 },
    };
    SceneBox::planar(
        Vector3::new(2.0 * h[0], 2.0 * h[1], 2.0 * h[2]),
        Point3::new(p.translation[0], p.translation[1], p.translation[2]),
        p.angle,
        material,
    )
}

/// Replace the contents of `scene` by the boxes of `poses` drawn in `window`: the coupler as its
/// patch of half size `patch_half` [m], only the boxes that may reach the window.
pub(super) fn fill_scene(
    scene: &mut Vec<SceneBox>,
    poses: &[BodyPose],
    patch_half: [f64; 2],
    window: &PixelRect,
    cam: &Isometry3<f64>,
    k: &Intrinsics,
) {
    let (cx, cy) = window.centre();
    let centre = Point2::new(cx, cy);
    scene.clear();
    scene.extend(
        poses
            .iter()
            .map(|p| match p.kind {
                BodyKind::Coupler => coupler_patch(&box_of(p), patch_half, centre, cam, k),
                _ => box_of(p),
            })
            .filter(|b| may_reach(b, cam, k, window)),
    );
}
