//! The coupler drawn as the patch of it the window sees, and the coupler face's speckle.
//!
//! The coupler plate (292 x 305 mm, some 1900 triangles once tessellated for the lens) is
//! replaced each frame by a box of the plate's thickness and of fixed half size
//! ([`patch_half`]: the window's half diagonal on the face, `0.5 sqrt(W^2 + H^2) Z / fx`, plus
//! 4 mm, at most the plate's), centred on the plate point seen at the window's centre
//! (geometry.rs) and kept inside the plate. Its speckle is offset by the patch's centre `c` in
//! the plate's frame, so the pattern stays the plate's: `uv_patch + c = uv_plate` (`uv` is the
//! box-local face position). One size per window size means one mesh in the renderer (the
//! built-in tracker's window keeps its size; `tracker = external` may ask for others).

use marths_camera::camera::SEED_DISTANCE_M;
use marths_camera::{Intrinsics, Material, PixelRect, SceneBox};
use nalgebra::{Isometry3, Point2, Vector3};

use super::geometry::face_point;

/// Margin of the coupler patch beyond the window's footprint on the face [m].
const PATCH_MARGIN_M: f64 = 0.004;

/// Speckle of the coupler face: `offset` [m] is the box centre in the plate's frame.
pub(super) fn coupler_speckle(offset: [f64; 2]) -> Material {
    Material::Speckle {
        dark: 0.1,
        bright: 0.95,
        offset: [offset[0] as f32, offset[1] as f32],
    }
}

/// Half size of the patch [m] for the drawn `window` and the plate's half extents `plate_half`
/// (module doc).
pub(super) fn patch_half(window: &PixelRect, k: &Intrinsics, plate_half: [f64; 3]) -> [f64; 2] {
    let half_diag = 0.5 * (window.width as f64).hypot(window.height as f64);
    let metres = half_diag * SEED_DISTANCE_M / k.fx;
    [0, 1].map(|i| (metres + PATCH_MARGIN_M).min(plate_half[i]))
}

/// The part of the coupler `plate` that the window centred at pixel `centre` sees: a box of
/// half size `half` [m] (at most the plate's) centred on the plate point seen at `centre`,
/// moved inside the plate (module doc).
pub(super) fn coupler_patch(
    plate: &SceneBox,
    half: [f64; 2],
    centre: Point2<f64>,
    cam: &Isometry3<f64>,
    k: &Intrinsics,
) -> SceneBox {
    let world = face_point(centre, cam, k);
    let local = plate.pose.inverse() * world;
    let c = [0, 1].map(|i| {
        let room = plate.size[i] / 2.0 - half[i];
        if local[i].is_finite() {
            local[i].clamp(-room, room)
        } else {
            0.0
        }
    });
    SceneBox {
        size: Vector3::new(2.0 * half[0], 2.0 * half[1], plate.size.z),
        pose: plate.pose * nalgebra::Translation3::new(c[0], c[1], 0.0),
        material: coupler_speckle(c),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera_link::CameraSettings;
    use marths_camera::{Camera, CameraParams, RigidMotion};
    use nalgebra::Point3;

    /// The coupler patch draws the very pixels the whole plate draws in the window (needs a
    /// graphics adapter, like the camera-loop tests).
    #[test]
    fn the_coupler_patch_looks_like_the_whole_plate() {
        if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
            std::env::set_var("XDG_RUNTIME_DIR", "/tmp");
        }
        let s = CameraSettings::default();
        let plate = SceneBox::planar(
            Vector3::new(0.2921, 0.3048, 0.0127),
            Point3::new(0.02, -0.01, 0.0),
            0.02,
            coupler_speckle([0.0, 0.0]),
        );
        let mut p = CameraParams::seed(s.width, s.height, Point3::new(0.0, 0.0, 0.00635));
        let moved = RigidMotion {
            tx: 3.3,
            ty: -1.2,
            phi: 0.0,
        };
        let window = s.window(&moved);
        p.window = Some(window);
        let (cam, k) = (p.camera_from_world, p.intrinsics);
        let mut camera = Camera::new(p).expect("a graphics adapter (see the camera-loop tests)");
        let whole = camera.render(&[plate]).unwrap().pixels.clone();
        let (cx, cy) = window.centre();
        let patch = coupler_patch(&plate, [0.03, 0.03], Point2::new(cx, cy), &cam, &k);
        assert!(patch.size.x < 0.1 && patch.size.y < 0.1, "{patch:?}");
        let part = camera.render(&[patch]).unwrap().pixels.clone();
        let worst = whole
            .iter()
            .zip(&part)
            .map(|(a, b)| (*a as i32 - *b as i32).abs())
            .max()
            .unwrap();
        let mean = whole
            .iter()
            .zip(&part)
            .map(|(a, b)| (*a as f64 - *b as f64).abs())
            .sum::<f64>()
            / whole.len() as f64;
        println!("patch vs whole plate: largest difference {worst} grey levels, mean {mean:.4}");
        assert!(worst <= 1 && mean < 0.05, "{worst} {mean}");
    }
}
