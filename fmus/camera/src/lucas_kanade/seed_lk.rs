//! The seed study's frame-to-frame Lucas-Kanade on a fixed ROI (`seed-lk`), as MATLAB's
//! opticalFlowLK computes it: on images scaled to 0..1, spatial derivatives with the kernel
//! [-1 8 0 -8 1]/12 and its transpose, temporal derivative I_k - I_{k-1} between consecutive
//! frames, the normal matrix A = sum w [Ix^2, IxIy; IxIy, Iy^2] and b = -sum w [Ix It; Iy It]
//! over the separable window w = 1/16 [1 4 6 4 1] (x) its transpose, and the noise threshold
//! tau on the eigenvalues of A: both >= tau: v = A^-1 b; otherwise no full flow at that pixel.
//! A rigid motion is fitted by least squares to the flow of the fixed ROI and accumulated frame
//! after frame (so errors accumulate: drift).

use nalgebra::{Matrix3, Vector2, Vector3};

use super::{crop, derivative, grown, RigidMotion};
use crate::error::CameraError;
use crate::frame::{Frame, PixelRect};

/// The seed study's frame-to-frame Lucas-Kanade on a fixed ROI.
pub struct SeedLk {
    roi: PixelRect,
    region: PixelRect,
    threshold: f32,
    previous: Vec<f32>,
    current: Vec<f32>,
    total: RigidMotion,
    products: [Vec<f32>; 5],
    scratch: Vec<f32>,
}

/// Border the seed tracker reads around its ROI: 2 px for the derivative kernel, 2 for the window.
pub const SEED_MARGIN: u32 = 4;
/// MATLAB opticalFlowLK's default noise threshold (images in 0..1).
pub const SEED_NOISE_THRESHOLD: f32 = 0.0039;

impl SeedLk {
    /// What it carries to the next frame: the previous frame's ROI and the motion so far.
    pub(crate) fn memory(&self) -> (Vec<f32>, RigidMotion) {
        (self.previous.clone(), self.total)
    }

    /// Take up `memory` (from [`SeedLk::memory`] of a tracker of the same ROI).
    pub(crate) fn set_memory(
        &mut self,
        previous: &[f32],
        total: RigidMotion,
    ) -> Result<(), CameraError> {
        if previous.len() != self.previous.len() {
            return Err(CameraError::Parameter {
                name: "tracker memory",
                cause: format!(
                    "a seed-lk memory of {} pixels does not fit this ROI's {}",
                    previous.len(),
                    self.previous.len()
                ),
            });
        }
        self.previous.copy_from_slice(previous);
        self.total = total;
        Ok(())
    }

    /// Starts on `reference`; `threshold` is the eigenvalue noise threshold.
    pub fn new(roi: PixelRect, reference: &Frame, threshold: f32) -> Result<Self, CameraError> {
        let region = grown(&roi, SEED_MARGIN)?;
        let mut previous = Vec::new();
        crop(
            reference,
            (&roi, SEED_MARGIN),
            &region,
            1.0 / 255.0,
            &mut previous,
        )?;
        let n = (region.width * region.height) as usize;
        Ok(Self {
            roi,
            region,
            threshold,
            previous,
            current: Vec::with_capacity(n),
            total: RigidMotion::default(),
            products: std::array::from_fn(|_| vec![0.0; n]),
            scratch: vec![0.0; n],
        })
    }

    /// Flow from the previous frame to `frame`, fitted and accumulated; returns the total motion.
    pub fn track(&mut self, frame: &Frame) -> Result<RigidMotion, CameraError> {
        crop(
            frame,
            (&self.roi, SEED_MARGIN),
            &self.region,
            1.0 / 255.0,
            &mut self.current,
        )?;
        let (w, h) = (self.region.width as usize, self.region.height as usize);
        // Products Ix^2, IxIy, Iy^2, IxIt, IyIt where the derivative kernel fits (2 px in).
        for p in self.products.iter_mut() {
            p.iter_mut().for_each(|v| *v = 0.0);
        }
        let cur = &self.current;
        for y in 2..h - 2 {
            for x in 2..w - 2 {
                let i = y * w + x;
                let ix = derivative(cur[i - 2], cur[i - 1], cur[i + 1], cur[i + 2]);
                let iy = derivative(cur[i - 2 * w], cur[i - w], cur[i + w], cur[i + 2 * w]);
                let it = cur[i] - self.previous[i];
                self.products[0][i] = ix * ix;
                self.products[1][i] = ix * iy;
                self.products[2][i] = iy * iy;
                self.products[3][i] = ix * it;
                self.products[4][i] = iy * it;
            }
        }
        // Separable window 1/16 [1 4 6 4 1] on each product.
        const WIN: [f32; 5] = [1.0 / 16.0, 4.0 / 16.0, 6.0 / 16.0, 4.0 / 16.0, 1.0 / 16.0];
        for p in self.products.iter_mut() {
            for y in 0..h {
                for x in 2..w - 2 {
                    let i = y * w + x;
                    self.scratch[i] = WIN[0] * p[i - 2]
                        + WIN[1] * p[i - 1]
                        + WIN[2] * p[i]
                        + WIN[3] * p[i + 1]
                        + WIN[4] * p[i + 2];
                }
            }
            for y in 2..h - 2 {
                for x in 0..w {
                    let i = y * w + x;
                    let s = &self.scratch;
                    p[i] = WIN[0] * s[i - 2 * w]
                        + WIN[1] * s[i - w]
                        + WIN[2] * s[i]
                        + WIN[3] * s[i + w]
                        + WIN[4] * s[i + 2 * w];
                }
            }
        }
        // Per-pixel flow over the ROI and the rigid least-squares fit
        // u = tx - omega dy, v = ty + omega dx (small rotation about the ROI centre).
        let m = SEED_MARGIN as usize;
        let (cx, cy) = (
            (self.roi.width as f64 - 1.0) / 2.0,
            (self.roi.height as f64 - 1.0) / 2.0,
        );
        let mut normal = Matrix3::<f64>::zeros();
        let mut rhs = Vector3::<f64>::zeros();
        let mut valid = 0usize;
        for ry in 0..self.roi.height as usize {
            for rx in 0..self.roi.width as usize {
                let i = (ry + m) * w + rx + m;
                let (a11, a12, a22) = (
                    self.products[0][i],
                    self.products[1][i],
                    self.products[2][i],
                );
                let (b1, b2) = (-self.products[3][i], -self.products[4][i]);
                let tr = 0.5 * (a11 + a22);
                let disc = (0.25 * (a11 - a22) * (a11 - a22) + a12 * a12).sqrt();
                if tr - disc < self.threshold {
                    continue;
                }
                let det = a11 * a22 - a12 * a12;
                let u = ((a22 * b1 - a12 * b2) / det) as f64;
                let v = ((a11 * b2 - a12 * b1) / det) as f64;
                let (dx, dy) = (rx as f64 - cx, ry as f64 - cy);
                // rows of the model: [1 0 -dy] for u, [0 1 dx] for v
                normal += Matrix3::new(1.0, 0.0, -dy, 0.0, 1.0, dx, -dy, dx, dx * dx + dy * dy);
                rhs += Vector3::new(u, v, -dy * u + dx * v);
                valid += 1;
            }
        }
        std::mem::swap(&mut self.previous, &mut self.current);
        if valid < 3 {
            return Err(CameraError::TrackingLost {
                frame: frame.index,
                cause:
                    "no pixel of the ROI passes the eigenvalue noise threshold (untextured ROI?)"
                        .into(),
            });
        }
        let step =
            normal
                .try_inverse()
                .map(|inv| inv * rhs)
                .ok_or_else(|| CameraError::TrackingLost {
                    frame: frame.index,
                    cause: "rigid fit of the flow is singular".into(),
                })?;
        // Compose: total <- step o total.
        let delta = RigidMotion {
            tx: step.x,
            ty: step.y,
            phi: step.z,
        };
        let t = delta.apply(Vector2::new(self.total.tx, self.total.ty));
        self.total = RigidMotion {
            tx: t.x,
            ty: t.y,
            phi: self.total.phi + delta.phi,
        };
        Ok(self.total)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_pattern::pattern_frame;
    use super::*;

    #[test]
    fn seed_tracker_follows_slow_translation() {
        let roi = PixelRect {
            x: 32,
            y: 32,
            width: 64,
            height: 64,
        };
        let (cx, cy) = roi.centre();
        let reference = pattern_frame(128, 128, RigidMotion::default(), cx, cy);
        let mut t = SeedLk::new(roi, &reference, SEED_NOISE_THRESHOLD).expect("seed");
        let mut m = RigidMotion::default();
        for k in 1..=20 {
            m = t
                .track(&pattern_frame(
                    128,
                    128,
                    RigidMotion {
                        tx: 0.1 * k as f64,
                        ty: 0.0,
                        phi: 0.0,
                    },
                    cx,
                    cy,
                ))
                .expect("tracks");
        }
        assert!((m.tx - 2.0).abs() < 0.1, "{m:?}");
    }
}
