//! Which bodies are sent to the renderer: only those whose image can reach the drawn window.
//!
//! A box is left out when every one of its eight corners projects (pinhole, no distortion:
//! `u = fx X / Z + cx`, `v = fy Y / Z + cy`) outside the window grown by 4 px (the seed lens
//! moves pixels near the window by well under 1 px); a box with a corner behind the camera
//! (`Z <= 1 mm`) is kept.

use marths_camera::{Intrinsics, PixelRect, SceneBox};
use nalgebra::{Isometry3, Point2, Point3};

/// True unless every corner of the box projects outside `window` grown by 4 px (module doc).
pub(super) fn may_reach(b: &SceneBox, cam: &Isometry3<f64>, k: &Intrinsics, w: &PixelRect) -> bool {
    let (mut lo, mut hi) = (
        Point2::new(f64::INFINITY, f64::INFINITY),
        Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for corner in 0..8 {
        let sign = |bit: usize| if corner >> bit & 1 == 1 { 0.5 } else { -0.5 };
        let local = Point3::new(sign(0) * b.size.x, sign(1) * b.size.y, sign(2) * b.size.z);
        let p = cam * (b.pose * local);
        if p.z <= 1e-3 {
            return true;
        }
        let (u, v) = (k.fx * p.x / p.z + k.cx, k.fy * p.y / p.z + k.cy);
        lo = Point2::new(lo.x.min(u), lo.y.min(v));
        hi = Point2::new(hi.x.max(u), hi.y.max(v));
    }
    let m = 4.0;
    hi.x >= w.x as f64 - m
        && lo.x <= (w.x + w.width) as f64 + m
        && hi.y >= w.y as f64 - m
        && lo.y <= (w.y + w.height) as f64 + m
}
