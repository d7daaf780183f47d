//! Lucas-Kanade trackers of a region of interest (docs/MODEL.md "Tracker").
//!
//! Both estimate a rigid image motion of the ROI, x' = c + R(phi) (x - c) + t, about the ROI
//! centre c (pixels, image y down); `tracker.rs` turns it into metres and radians.
//!
//! `SeedLk` (`seed-lk`), the seed study's method as MATLAB's opticalFlowLK computes it: on
//! images scaled to 0..1, spatial derivatives with the kernel [-1 8 0 -8 1]/12 and its
//! transpose, temporal derivative I_k - I_{k-1} between consecutive frames, the normal matrix
//! A = sum w [Ix^2, IxIy; IxIy, Iy^2] and b = -sum w [Ix It; Iy It] over the separable window
//! w = 1/16 [1 4 6 4 1] (x) its transpose, and the noise threshold tau on the eigenvalues of A:
//! both >= tau: v = A^-1 b; otherwise no full flow at that pixel. A rigid motion is fitted by
//! least squares to the flow of the fixed ROI and accumulated frame after frame (so errors
//! accumulate: drift).
//!
//! `InverseCompositional` (`improved`): Baker & Matthews' inverse-compositional image
//! alignment (IJCV 56, 2004) of the reference frame's ROI T against each new frame I with the
//! rigid warp W(x; tx, ty, phi). Steepest-descent images SD = grad T . dW/dp at p = 0 and the
//! inverse Hessian H^-1 = (sum SD^T SD)^-1 are computed once; each iteration samples I at W(x)
//! (bilinear), solves dp = H^-1 sum SD^T (I(W(x)) - T(x)) and composes W <- W o W(dp)^-1,
//! until the update moves every ROI pixel by less than `tolerance_px`. Always against the
//! reference, so there is no drift; the previous motion extrapolated at constant velocity is the
//! starting guess.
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

use nalgebra::{Matrix3, Vector2, Vector3};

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

/// Sampling of the new frame between pixels. Both have the same phase error (a shift of
/// about 0.01 px, periodic in the sub-pixel position, for the speckle's spectrum); the half-pixel
/// template grid cancels its first harmonic (see the module doc), so bilinear is the default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// 2 x 2 pixels.
    #[default]
    Bilinear,
    /// 4 x 4 pixels, Keys' cubic convolution (better magnitude response, twice the cost).
    Bicubic,
}

/// Bilinear sample of an 8-bit buffer of row length `fw` at (x, y), x, y >= 0 inside.
#[inline(always)]
fn bilinear(px: &[u8], fw: usize, x: f32, y: f32) -> f32 {
    let (x0, y0) = (x as usize, y as usize);
    let (fx, fy) = (x - x0 as f32, y - y0 as f32);
    let i = y0 * fw + x0;
    let q = &px[i..i + fw + 2];
    let (a, b) = (q[0] as f32, q[1] as f32);
    let (c, d) = (q[fw] as f32, q[fw + 1] as f32);
    let top = a + fx * (b - a);
    let bottom = c + fx * (d - c);
    top + fy * (bottom - top)
}

/// Keys' cubic convolution weights (a = -0.5) for the 4 taps around a fraction t in [0, 1).
#[inline(always)]
fn keys(t: f32) -> [f32; 4] {
    let t2 = t * t;
    let t3 = t2 * t;
    [
        0.5 * (-t3 + 2.0 * t2 - t),
        0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
        0.5 * (-3.0 * t3 + 4.0 * t2 + t),
        0.5 * (t3 - t2),
    ]
}

/// Bicubic (Keys) sample at (x, y), x, y >= 1 and 2 px inside the far edges.
#[inline(always)]
fn bicubic(px: &[u8], fw: usize, x: f32, y: f32) -> f32 {
    let (x0, y0) = (x as usize, y as usize);
    let (wx, wy) = (keys(x - x0 as f32), keys(y - y0 as f32));
    let i = (y0 - 1) * fw + x0 - 1;
    let q = &px[i..i + 3 * fw + 4];
    let mut v = 0.0;
    for (r, wyr) in wy.iter().enumerate() {
        let row = &q[r * fw..r * fw + 4];
        v += wyr
            * (wx[0] * row[0] as f32
                + wx[1] * row[1] as f32
                + wx[2] * row[2] as f32
                + wx[3] * row[3] as f32);
    }
    v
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
    use super::*;

    /// A smooth random pattern (sum of sinusoids below 0.2 cycle/px) moved by (tx, ty, phi)
    /// about (cx, cy), sampled at pixel centres, 8-bit.
    fn pattern_frame(w: u32, h: u32, m: RigidMotion, cx: f64, cy: f64) -> Frame {
        let waves: Vec<(f64, f64, f64)> = (0..24)
            .map(|k| {
                let a = k as f64 * 2.39996;
                let f = 0.05 + 0.15 * ((k * 7 % 24) as f64 / 23.0);
                (f * a.cos(), f * a.sin(), k as f64 * 1.7)
            })
            .collect();
        let (s, c) = m.phi.sin_cos();
        let mut pixels = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            for x in 0..w {
                // Inverse motion: where this pixel was in the reference.
                let (dx, dy) = (x as f64 - cx - m.tx, y as f64 - cy - m.ty);
                let (rx, ry) = (c * dx + s * dy, -s * dx + c * dy);
                let v: f64 = waves
                    .iter()
                    .map(|(fx, fy, ph)| {
                        (2.0 * std::f64::consts::PI * (fx * rx + fy * ry) + ph).cos()
                    })
                    .sum();
                pixels.push((127.5 + 8.0 * v).round().clamp(0.0, 255.0) as u8);
            }
        }
        Frame {
            rect: PixelRect {
                x: 0,
                y: 0,
                width: w,
                height: h,
            },
            full_width: w,
            full_height: h,
            pixels,
            index: 0,
        }
    }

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
