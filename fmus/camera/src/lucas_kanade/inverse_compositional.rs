//! Drift-free inverse-compositional rigid tracker (`improved`): Baker & Matthews'
//! inverse-compositional image alignment (IJCV 56, 2004) of the reference frame's ROI T against
//! each new frame I with the rigid warp W(x; tx, ty, phi). Steepest-descent images
//! SD = grad T . dW/dp at p = 0 and the inverse Hessian H^-1 = (sum SD^T SD)^-1 are computed
//! once; each iteration samples I at W(x) (bilinear), solves dp = H^-1 sum SD^T (I(W(x)) - T(x))
//! and composes W <- W o W(dp)^-1, until the update moves every ROI pixel by less than
//! `tolerance_px`. Always against the reference, so there is no drift; the previous motion
//! extrapolated at constant velocity is the starting guess.
//!
//! Sub-pixel bias: interpolating the new frame at a fractional position f shifts the estimate
//! by eps(f) ~ A sin(2 pi f) (0.012 px on the test pattern, same for bilinear and Keys cubic).
//! Half of the template's pixels are therefore taken from the reference resampled on the grid
//! shifted by (1/2, 1/2) px; those see the phase f + 1/2, whose error -A sin(2 pi f) cancels
//! the first harmonic (measured: bias 0.012 -> 0.0013 px). The half-pixel grid is smoother
//! (its values are 2 x 2 means), so its pixels are weighted to carry the same gradient energy
//! as the whole-pixel grid; otherwise the cancellation is partial (the rendered rotation test
//! read 0.5 % too large unweighted, 0.17 % weighted). In each grid only the fraction
//! `keep` of the pixels with the strongest gradient is used (they carry most of the
//! information, the estimate's covariance being H^-1 times the noise variance).

use nalgebra::{Matrix3, Vector3};

use super::interpolation::{bicubic, bilinear, Interpolation};
use super::{crop, derivative, grown, RigidMotion};
use crate::error::CameraError;
use crate::frame::{Frame, PixelRect};

/// Drift-free inverse-compositional rigid tracker against the reference frame.
pub struct InverseCompositional {
    roi: PixelRect,
    /// Offsets of the used pixels from the ROI centre [px].
    dx: Vec<f32>,
    dy: Vec<f32>,
    template: Vec<f32>,
    sd: [Vec<f32>; 3],
    hinv: Matrix3<f64>,
    motion: RigidMotion,
    previous: RigidMotion,
    /// Largest number of Gauss-Newton iterations per frame.
    pub max_iterations: usize,
    /// Convergence: the update moves no ROI pixel more than this [px].
    pub tolerance_px: f64,
    /// Iterations used on the last frame.
    pub last_iterations: usize,
    /// How the new frame is sampled at the warped positions.
    pub interpolation: Interpolation,
}

/// Border the improved tracker reads around its ROI in the reference frame (derivative kernel
/// on the half-pixel grid).
pub const IC_MARGIN: u32 = 3;
/// Fraction of the ROI's pixels the improved tracker uses: those with the strongest template
/// gradient (they carry nearly all the information: the alignment's variance is H^-1).
pub const IC_KEEP: f64 = 0.35;

impl InverseCompositional {
    /// What it carries to the next frame: the last two motions (its warm start).
    pub(crate) fn memory(&self) -> [RigidMotion; 2] {
        [self.previous, self.motion]
    }

    /// Take up `memory` (from [`InverseCompositional::memory`]).
    pub(crate) fn set_memory(&mut self, [previous, motion]: [RigidMotion; 2]) {
        self.previous = previous;
        self.motion = motion;
    }

    /// Builds the template, its steepest-descent images and inverse Hessian from `reference`,
    /// keeping the fraction `keep` (0..1] of the ROI's pixels with the strongest gradient.
    pub fn new(roi: PixelRect, reference: &Frame, keep: f64) -> Result<Self, CameraError> {
        let region = grown(&roi, IC_MARGIN)?;
        let mut img = Vec::new();
        crop(reference, (&roi, IC_MARGIN), &region, 1.0, &mut img)?;
        if !(keep > 0.0 && keep <= 1.0) {
            return Err(CameraError::Parameter {
                name: "keep",
                cause: format!("fraction of ROI pixels must lie in (0, 1], got {keep}"),
            });
        }
        let (w, h, m) = (
            region.width as usize,
            region.height as usize,
            IC_MARGIN as usize,
        );
        let (cx, cy) = (
            (roi.width as f32 - 1.0) / 2.0,
            (roi.height as f32 - 1.0) / 2.0,
        );
        // Grid B: the reference sampled half a pixel right and down (mean of 2 x 2 pixels).
        let mut half = vec![0.0f32; w * h];
        for y in 0..h - 1 {
            for x in 0..w - 1 {
                let i = y * w + x;
                half[i] = 0.25 * (img[i] + img[i + 1] + img[i + w] + img[i + w + 1]);
            }
        }
        // Per grid: (|grad|^2, dx, dy, value, gx, gy) of every ROI pixel, strongest first.
        let n_roi = (roi.width * roi.height) as usize;
        let n_grid = ((n_roi as f64 * keep / 2.0).ceil() as usize).clamp(1, n_roi);
        let mut grids = Vec::with_capacity(2);
        for (grid, offset) in [(&img, 0.0f32), (&half, 0.5f32)] {
            let mut cand = Vec::with_capacity(n_roi);
            for ry in 0..roi.height as usize {
                for rx in 0..roi.width as usize {
                    let i = (ry + m) * w + rx + m;
                    let gx = derivative(grid[i - 2], grid[i - 1], grid[i + 1], grid[i + 2]);
                    let gy = derivative(grid[i - 2 * w], grid[i - w], grid[i + w], grid[i + 2 * w]);
                    cand.push((
                        gx * gx + gy * gy,
                        rx as f32 + offset - cx,
                        ry as f32 + offset - cy,
                        grid[i],
                        gx,
                        gy,
                    ));
                }
            }
            if n_grid < cand.len() {
                cand.select_nth_unstable_by(n_grid - 1, |a, b| b.0.total_cmp(&a.0));
                cand.truncate(n_grid);
            }
            grids.push(cand);
        }
        // Weight the half-pixel grid (smoother, so weaker gradients) to carry the same
        // information as the whole-pixel grid: the two biases then cancel (the weight sits in
        // the first tuple field from here on).
        let info =
            |g: &Vec<(f32, f32, f32, f32, f32, f32)>| g.iter().map(|p| p.0 as f64).sum::<f64>();
        let weight_b = (info(&grids[0]) / info(&grids[1]).max(1e-30)) as f32;
        let mut pixels = Vec::with_capacity(2 * n_grid);
        for (k, grid) in grids.into_iter().enumerate() {
            let wgt = if k == 0 { 1.0 } else { weight_b };
            pixels.extend(grid.into_iter().map(|p| (wgt, p.1, p.2, p.3, p.4, p.5)));
        }
        // Row-major order: the samples then walk the frame buffer forwards.
        pixels.sort_by(|a, b| {
            (a.2, a.1)
                .partial_cmp(&(b.2, b.1))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let n_keep = pixels.len();
        let mut t = Self {
            roi,
            dx: Vec::with_capacity(n_keep),
            dy: Vec::with_capacity(n_keep),
            template: Vec::with_capacity(n_keep),
            sd: std::array::from_fn(|_| Vec::with_capacity(n_keep)),
            hinv: Matrix3::zeros(),
            motion: RigidMotion::default(),
            previous: RigidMotion::default(),
            max_iterations: 10,
            tolerance_px: 5e-3,
            last_iterations: 0,
            interpolation: Interpolation::default(),
        };
        let mut hess = Matrix3::<f64>::zeros();
        for &(wgt, dx, dy, value, gx, gy) in &pixels {
            let sd = [gx, gy, -gx * dy + gy * dx];
            t.dx.push(dx);
            t.dy.push(dy);
            t.template.push(value);
            // Stored weighted, so that sum SD^T e is the weighted sum.
            for (column, v) in t.sd.iter_mut().zip(sd) {
                column.push(wgt * v);
            }
            let v = Vector3::new(sd[0] as f64, sd[1] as f64, sd[2] as f64);
            hess += v * v.transpose() * wgt as f64;
        }
        t.hinv = hess.try_inverse().filter(|_| hess.determinant() > 1e-9).ok_or_else(|| CameraError::TrackingLost {
            frame: reference.index,
            cause: "the reference ROI has no texture to align (singular Hessian): put it on the speckled face".into(),
        })?;
        Ok(t)
    }

    /// Aligns the template to `frame`; returns the motion of the ROI since the reference.
    pub fn track(&mut self, frame: &Frame) -> Result<RigidMotion, CameraError> {
        // Constant-velocity prediction.
        let mut p = RigidMotion {
            tx: 2.0 * self.motion.tx - self.previous.tx,
            ty: 2.0 * self.motion.ty - self.previous.ty,
            phi: 2.0 * self.motion.phi - self.previous.phi,
        };
        let radius = 0.5 * (self.roi.width as f64).hypot(self.roi.height as f64);
        let mut iterations = 0;
        for it in 0..self.max_iterations {
            iterations = it + 1;
            let b = self.residual_projection(frame, &p)?;
            let dp = self.hinv * b;
            // W <- W o W(dp)^-1: phi - dphi, t - R(phi - dphi) dt.
            let phi = p.phi - dp.z;
            let (s, c) = phi.sin_cos();
            p = RigidMotion {
                tx: p.tx - (c * dp.x - s * dp.y),
                ty: p.ty - (s * dp.x + c * dp.y),
                phi,
            };
            if dp.x.hypot(dp.y) + dp.z.abs() * radius < self.tolerance_px {
                break;
            }
        }
        if ![p.tx, p.ty, p.phi].iter().all(|v| v.is_finite()) {
            return Err(CameraError::TrackingLost {
                frame: frame.index,
                cause: "alignment diverged".into(),
            });
        }
        self.last_iterations = iterations;
        self.previous = self.motion;
        self.motion = p;
        Ok(p)
    }

    /// sum SD^T (I(W(x; p)) - T(x)) over the used pixels, bilinear sampling of `frame`.
    fn residual_projection(
        &self,
        frame: &Frame,
        p: &RigidMotion,
    ) -> Result<Vector3<f64>, CameraError> {
        let (cx, cy) = self.roi.centre();
        let (s, c) = p.phi.sin_cos();
        // Frame-buffer coordinates of the warped ROI centre.
        let ox = cx + p.tx - frame.rect.x as f64;
        let oy = cy + p.ty - frame.rect.y as f64;
        let (hw, hh) = (
            (self.roi.width as f64 - 1.0) / 2.0,
            (self.roi.height as f64 - 1.0) / 2.0,
        );
        // The warped ROI is convex: its four corners inside the buffer keep every sample inside.
        let fw = frame.rect.width as usize;
        // Bilinear reads pixels x0..x0+1, bicubic x0-1..x0+2.
        let (lo, hi) = match self.interpolation {
            Interpolation::Bilinear => (0.0, 1.0),
            Interpolation::Bicubic => (1.0, 2.0),
        };
        let (maxx, maxy) = (frame.rect.width as f64 - hi, frame.rect.height as f64 - hi);
        for (dx, dy) in [(-hw, -hh), (hw, -hh), (-hw, hh), (hw, hh)] {
            let (x, y) = (ox + c * dx - s * dy, oy + s * dx + c * dy);
            if !(x >= lo && y >= lo && x < maxx && y < maxy) {
                return Err(CameraError::TrackingLost {
                    frame: frame.index,
                    cause: format!(
                        "the tracked ROI moved out of the picture (offset {:.1}, {:.1} px): enlarge the render window or shrink the ROI",
                        p.tx, p.ty
                    ),
                });
            }
        }
        let px = &frame.pixels;
        let (cf, sf, oxf, oyf) = (c as f32, s as f32, ox as f32, oy as f32);
        let mut acc = [0.0f64; 3];
        // Chunks keep the f32 partial sums short (rounding) and the loop body simple.
        const CHUNK: usize = 256;
        let n = self.template.len();
        let mut start = 0;
        while start < n {
            let end = (start + CHUNK).min(n);
            let mut part = [0.0f32; 3];
            let it = self.dx[start..end]
                .iter()
                .zip(&self.dy[start..end])
                .zip(&self.template[start..end])
                .zip(
                    self.sd[0][start..end]
                        .iter()
                        .zip(&self.sd[1][start..end])
                        .zip(&self.sd[2][start..end]),
                );
            for (((&dx, &dy), &t), ((&s0, &s1), &s2)) in it {
                let x = oxf + cf * dx - sf * dy;
                let y = oyf + sf * dx + cf * dy;
                let e = match self.interpolation {
                    Interpolation::Bilinear => bilinear(px, fw, x, y),
                    Interpolation::Bicubic => bicubic(px, fw, x, y),
                } - t;
                part[0] += s0 * e;
                part[1] += s1 * e;
                part[2] += s2 * e;
            }
            for (a, p) in acc.iter_mut().zip(part) {
                *a += p as f64;
            }
            start = end;
        }
        Ok(Vector3::new(acc[0], acc[1], acc[2]))
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_pattern::pattern_frame;
    use super::*;

    #[test]
    fn improved_tracker_recovers_sub_pixel_rigid_motion() {
        let roi = PixelRect {
            x: 32,
            y: 32,
            width: 64,
            height: 64,
        };
        let (cx, cy) = roi.centre();
        let reference = pattern_frame(128, 128, RigidMotion::default(), cx, cy);
        for interpolation in [Interpolation::Bilinear, Interpolation::Bicubic] {
            let mut t = InverseCompositional::new(roi, &reference, 1.0).expect("template");
            t.interpolation = interpolation;
            let mut worst: f64 = 0.0;
            for k in 1..=40 {
                let truth = RigidMotion {
                    tx: 0.137 * k as f64,
                    ty: -0.041 * k as f64,
                    phi: 2e-4 * k as f64,
                };
                let m = t
                    .track(&pattern_frame(128, 128, truth, cx, cy))
                    .expect("tracks");
                worst = worst
                    .max((m.tx - truth.tx).abs())
                    .max((m.ty - truth.ty).abs())
                    .max((m.phi - truth.phi).abs() * 32.0);
            }
            println!("{interpolation:?}: worst error {worst:.4} px");
            // Without the half-pixel grid the bias alone is 0.012 px on this pattern.
            assert!(worst < 0.005, "{interpolation:?}: worst error {worst} px");
        }
    }
}
