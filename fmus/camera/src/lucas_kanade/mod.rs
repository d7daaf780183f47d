//! Lucas-Kanade trackers of a region of interest (docs/MODEL.md "Tracker").
//!
//! Both estimate a rigid image motion of the ROI, x' = c + R(phi) (x - c) + t, about the ROI
//! centre c (pixels, image y down); `tracker.rs` turns it into metres and radians.
//!
//! - [`SeedLk`] (`seed-lk`, `seed_lk`): the seed study's frame-to-frame Lucas-Kanade.
//! - [`InverseCompositional`] (`improved`, `inverse_compositional`): Baker & Matthews'
//!   drift-free inverse-compositional alignment against the reference frame, sampling the new
//!   frame as [`Interpolation`] says (`interpolation`).
//!
//! This module holds what both share: [`RigidMotion`], the derivative kernel
//! [-1 8 0 -8 1]/12 and the cropping of the ROI grown by a margin.

mod interpolation;
mod inverse_compositional;
mod seed_lk;
pub mod test_pattern;

pub(crate) use interpolation::keys;
pub use interpolation::Interpolation;
pub use inverse_compositional::{InverseCompositional, IC_KEEP, IC_MARGIN};
pub use seed_lk::{SeedLk, SEED_MARGIN, SEED_NOISE_THRESHOLD};

use nalgebra::Vector2;

use crate::error::CameraError;
use crate::frame::{Frame, PixelRect};

/// Rigid motion of the ROI about its centre: x' = c + R(phi) (x - c) + t [px, rad].
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RigidMotion {
    /// Translation along image x [px].
    pub tx: f64,
    /// Translation along image y (down) [px].
    pub ty: f64,
    /// Rotation in the image, positive from +x towards +y (clockwise on screen) [rad].
    pub phi: f64,
}

impl RigidMotion {
    /// Maps an offset d from the ROI centre to its moved offset.
    pub fn apply(&self, d: Vector2<f64>) -> Vector2<f64> {
        let (s, c) = self.phi.sin_cos();
        Vector2::new(c * d.x - s * d.y + self.tx, s * d.x + c * d.y + self.ty)
    }
}

/// Derivative kernel of the seed, [-1 8 0 -8 1]/12 as a convolution: the derivative at x is
/// (I[x-2] - 8 I[x-1] + 8 I[x+1] - I[x+2]) / 12.
#[inline]
fn derivative(m2: f32, m1: f32, p1: f32, p2: f32) -> f32 {
    (m2 - 8.0 * m1 + 8.0 * p1 - p2) * (1.0 / 12.0)
}

/// Copies `rect` (full-image pixels: `roi` grown by `margin`) of `frame` as f32 scaled by
/// `scale`; a `rect` outside the frame is the tracker's error for its ROI and margin.
fn crop(
    frame: &Frame,
    (roi, margin): (&PixelRect, u32),
    rect: &PixelRect,
    scale: f32,
    out: &mut Vec<f32>,
) -> Result<(), CameraError> {
    if !frame.rect.contains(rect) {
        return Err(CameraError::RoiOutside {
            roi: *roi,
            margin,
            frame: frame.rect,
        });
    }
    out.clear();
    let fw = frame.rect.width as usize;
    for y in rect.y..rect.y + rect.height {
        let row = (y - frame.rect.y) as usize * fw + (rect.x - frame.rect.x) as usize;
        out.extend(
            frame.pixels[row..row + rect.width as usize]
                .iter()
                .map(|&b| b as f32 * scale),
        );
    }
    Ok(())
}

fn grown(roi: &PixelRect, margin: u32) -> Result<PixelRect, CameraError> {
    if roi.x < margin || roi.y < margin {
        return Err(CameraError::RoiOutside {
            roi: *roi,
            margin,
            frame: PixelRect {
                x: 0,
                y: 0,
                width: 0,
                height: 0,
            },
        });
    }
    Ok(PixelRect {
        x: roi.x - margin,
        y: roi.y - margin,
        width: roi.width + 2 * margin,
        height: roi.height + 2 * margin,
    })
}
