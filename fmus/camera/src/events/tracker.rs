//! Event-based node tracker (docs/MODEL.md "Event camera"): registers the events since the last
//! instant against the reference render of the speckle, the known pattern.
//!
//! An event of pixel x at time t_e says that its log intensity changed by +Cp (ON) or -Cm (OFF)
//! since the pixel's previous event: its level is `l_e = A(x) +/- C`, with `A(x)` the level the
//! tracker gave that pixel at its previous event (at the start the reference's `T(x)`). With the
//! reference log image `T = ln(I_ref + eps)` and the ROI's rigid motion `p = (tx, ty, phi)`
//! (x = c + R(phi) (x_ref - c) + t, as the frame trackers', lucas_kanade/mod.rs), brightness
//! constancy in the log domain gives one equation per event,
//!
//! ```text
//! r_e(p_k) = T(c + R(-phi_e) (x - c - t_e)) - l_e = 0,   p_e = p_k-1 + s_e (p_k - p_k-1),
//! s_e = (t_e - t_k-1) / (t_k - t_k-1)
//! ```
//!
//! (the motion is linear in time within the step, so an early event speaks of an early pose), and
//! the instant's motion `p_k` is the Gauss-Newton solution of `min sum rho(r_e)` with Huber weights
//! (`rho` quadratic within Cp / 2), from `p_k-1 + (p_k-1 - p_k-2)`, `T` and its gradient by Keys' cubic
//! convolution; three iterations. Each pixel that fired then takes `A(x) = T` at its last event's
//! pose, so a threshold mismatch errs by (Cp_i - Cp) on one event and does not pile up. Fewer than
//! `MIN_EVENTS` events: the motion holds. The node's displacement and rotation follow from `p_k`
//! through the calibration as for the frame trackers (`Tracker::to_metric`).

use nalgebra::{Matrix3, Vector2, Vector3};

use super::{DvsParams, Event};
use crate::error::CameraError;
use crate::frame::PixelRect;
use crate::lucas_kanade::RigidMotion;
use crate::tracker::{Calibration, Measurement, Tracker, TrackerMode};

/// Fewest events of an instant that update the motion.
pub const MIN_EVENTS: usize = 12;

/// Largest move of an ROI corner [px] from the constant-velocity guess that an instant's
/// registration may make; a larger one is taken as a false minimum (few events, near a turning
/// point of the motion, leave the rotation ill-determined) and the motion holds, as with fewer
/// than [`MIN_EVENTS`] events. The node moves far less than this per instant at 1024 Hz (the El
/// Centro x0.8 loop: at most 0.1 px).
pub const MAX_JUMP_PX: f64 = 1.0;

/// The event tracker of one sensor window.
pub struct EventTracker {
    rect: PixelRect,
    roi: PixelRect,
    template: Vec<f32>,
    anchor: Vec<f32>,
    c_on: f64,
    c_off: f64,
    metric: Tracker,
    motions: [RigidMotion; 2],
    t_last_us: i64,
    events: u64,
    /// Instants whose registration was refused ([`MAX_JUMP_PX`]).
    rejected: u64,
    /// Scratch: per event (pixel index, level, s).
    scratch: Vec<(usize, f64, f64)>,
}

impl EventTracker {
    /// A tracker of `roi` (inside `rect`, the event sensor's window) whose reference is the
    /// linear intensity `reference` over `rect` at time `t0_us`.
    pub fn new(
        params: &DvsParams,
        reference: &[f32],
        rect: PixelRect,
        roi: PixelRect,
        calibration: Calibration,
        t0_us: i64,
    ) -> Result<Self, CameraError> {
        params.validate().map_err(|cause| CameraError::Parameter {
            name: "event camera",
            cause,
        })?;
        if reference.len() != rect.width as usize * rect.height as usize {
            return Err(CameraError::Parameter {
                name: "event tracker reference",
                cause: format!(
                    "{} pixels for a {} x {} px window",
                    reference.len(),
                    rect.width,
                    rect.height
                ),
            });
        }
        if !rect.contains(&roi) {
            return Err(CameraError::Parameter {
                name: "roi",
                cause: format!(
                    "the event tracker's ROI {roi:?} must lie inside the event sensor's window \
                     {rect:?}: enlarge the window or move the ROI"
                ),
            });
        }
        let eps = params.eps as f32;
        let template: Vec<f32> = reference.iter().map(|&i| (i.max(0.0) + eps).ln()).collect();
        Ok(Self {
            rect,
            roi,
            anchor: template.clone(),
            template,
            c_on: params.threshold_on,
            c_off: params.threshold_off,
            metric: Tracker::new(TrackerMode::Improved, roi, calibration)?,
            motions: [RigidMotion::default(); 2],
            t_last_us: t0_us,
            events: 0,
            rejected: 0,
            scratch: Vec::new(),
        })
    }

    /// Events used so far.
    pub fn events(&self) -> u64 {
        self.events
    }

    /// Instants whose registration jumped by more than [`MAX_JUMP_PX`] from the guess and was
    /// refused (the motion held).
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// The reference log intensity at window coordinates (u, v) [px] and its gradient (Keys'
    /// cubic convolution, a = -0.5, and its derivative; None within 2 px of the window's edge).
    fn sample(&self, u: f64, v: f64) -> Option<(f64, Vector2<f64>)> {
        let (w, h) = (self.rect.width as usize, self.rect.height as usize);
        if !(u >= 2.0 && v >= 2.0 && u < (w - 3) as f64 && v < (h - 3) as f64) {
            return None;
        }
        let (i, j) = (u.floor() as usize, v.floor() as usize);
        let (wx, dx) = keys(u - i as f64);
        let (wy, dy) = keys(v - j as f64);
        let (mut t, mut gx, mut gy) = (0.0, 0.0, 0.0);
        for r in 0..4 {
            let row = &self.template[(j + r - 1) * w + i - 1..(j + r - 1) * w + i + 3];
            let (mut a, mut b) = (0.0, 0.0);
            for c in 0..4 {
                a += wx[c] * row[c] as f64;
                b += dx[c] * row[c] as f64;
            }
            t += wy[r] * a;
            gx += wy[r] * b;
            gy += dy[r] * a;
        }
        Some((t, Vector2::new(gx, gy)))
    }

    /// Reference point (window coordinates) of current pixel `x` (window coordinates) under
    /// motion `m`, and d(point)/d(tx, ty, phi).
    fn back(&self, x: Vector2<f64>, m: &RigidMotion) -> (Vector2<f64>, nalgebra::Matrix2x3<f64>) {
        let (cx, cy) = self.roi.centre();
        let c = Vector2::new(cx - self.rect.x as f64, cy - self.rect.y as f64);
        let d = x - c - Vector2::new(m.tx, m.ty);
        let (s, co) = m.phi.sin_cos();
        // R(-phi) d and its derivatives
        let q = c + Vector2::new(co * d.x + s * d.y, -s * d.x + co * d.y);
        let dphi = Vector2::new(-s * d.x + co * d.y, -co * d.x - s * d.y);
        let j = nalgebra::Matrix2x3::new(-co, -s, dphi.x, s, -co, dphi.y);
        (q, j)
    }

    /// The node's displacement and rotation at `t_us` from `events`, those since the last call
    /// (time-ordered, inside the window).
    pub fn track(&mut self, events: &[Event], t_us: i64) -> Result<Measurement, CameraError> {
        let r = self.rect;
        let roi = self.roi;
        let span = (t_us - self.t_last_us).max(1) as f64;
        self.scratch.clear();
        // Levels: chained per pixel within the instant, from its anchor.
        for e in events {
            let (x, y) = (e.x as u32, e.y as u32);
            if x < r.x || y < r.y || x >= r.x + r.width || y >= r.y + r.height {
                return Err(CameraError::Parameter {
                    name: "events",
                    cause: format!(
                        "event at ({x}, {y}) lies outside the tracker's window {r:?}: feed the \
                         tracker the events of its own sensor"
                    ),
                });
            }
            let i = ((y - r.y) * r.width + (x - r.x)) as usize;
            let level = self.anchor[i] as f64 + if e.on { self.c_on } else { -self.c_off };
            self.anchor[i] = level as f32;
            let inside =
                x >= roi.x && y >= roi.y && x < roi.x + roi.width && y < roi.y + roi.height;
            if inside {
                let s = ((e.t_us - self.t_last_us) as f64 / span).clamp(0.0, 1.0);
                self.scratch.push((i, level, s));
            }
        }
        self.events += events.len() as u64;
        let [prev, before] = self.motions;
        let lerp = |a: &RigidMotion, b: &RigidMotion, s: f64| RigidMotion {
            tx: a.tx + s * (b.tx - a.tx),
            ty: a.ty + s * (b.ty - a.ty),
            phi: a.phi + s * (b.phi - a.phi),
        };
        let mut m = if self.scratch.len() >= MIN_EVENTS {
            lerp(&before, &prev, 2.0) // constant velocity guess
        } else {
            prev
        };
        let guess = m;
        if self.scratch.len() >= MIN_EVENTS {
            let huber = 0.5 * self.c_on.min(self.c_off);
            let w = r.width as usize;
            for _ in 0..3 {
                let mut h = Matrix3::<f64>::zeros();
                let mut g = Vector3::<f64>::zeros();
                for &(i, level, s) in &self.scratch {
                    let x = Vector2::new((i % w) as f64, (i / w) as f64);
                    let pe = lerp(&prev, &m, s);
                    let (q, dq) = self.back(x, &pe);
                    let Some((t, grad)) = self.sample(q.x, q.y) else {
                        continue;
                    };
                    let res = t - level;
                    let jac = (grad.transpose() * dq).transpose() * s; // d r / d p_k
                    let weight = if res.abs() <= huber {
                        1.0
                    } else {
                        huber / res.abs()
                    };
                    h += weight * jac * jac.transpose();
                    g += weight * jac * res;
                }
                let Some(delta) = h.try_inverse().map(|inv| -(inv * g)) else {
                    break;
                };
                m.tx += delta.x;
                m.ty += delta.y;
                m.phi += delta.z;
                if delta.norm() < 1e-6 {
                    break;
                }
            }
            // A false minimum: an ROI corner moved more than MAX_JUMP_PX from the guess.
            let reach = 0.5 * (roi.width as f64).hypot(roi.height as f64);
            let jump = (m.tx - guess.tx).hypot(m.ty - guess.ty) + (m.phi - guess.phi).abs() * reach;
            if jump.is_nan() || jump > MAX_JUMP_PX {
                self.rejected += 1;
                self.motions = [prev, prev];
                self.t_last_us = t_us;
                let (x_m, theta_rad) = self.metric.to_metric(&prev);
                return Ok(Measurement {
                    x_m,
                    theta_rad,
                    motion: prev,
                    iterations: 0,
                });
            }
            // Anchors of the pixels that fired: the template at their events' poses.
            for k in 0..self.scratch.len() {
                let (i, _, s) = self.scratch[k];
                let x = Vector2::new((i % w) as f64, (i / w) as f64);
                let (q, _) = self.back(x, &lerp(&prev, &m, s));
                if let Some((t, _)) = self.sample(q.x, q.y) {
                    self.anchor[i] = t as f32;
                }
            }
        }
        if !(m.tx.is_finite() && m.ty.is_finite() && m.phi.is_finite()) {
            return Err(CameraError::TrackingLost {
                frame: t_us as u64,
                cause: "the event registration diverged".into(),
            });
        }
        self.motions = [m, prev];
        self.t_last_us = t_us;
        let (x_m, theta_rad) = self.metric.to_metric(&m);
        Ok(Measurement {
            x_m,
            theta_rad,
            motion: m,
            iterations: 0,
        })
    }
}

/// Keys' cubic convolution weights (a = -0.5) of the 4 taps around a fraction t in [0, 1), and
/// their derivatives in t.
fn keys(t: f64) -> ([f64; 4], [f64; 4]) {
    let t2 = t * t;
    let t3 = t2 * t;
    (
        [
            0.5 * (-t3 + 2.0 * t2 - t),
            0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
            0.5 * (-3.0 * t3 + 4.0 * t2 + t),
            0.5 * (t3 - t2),
        ],
        [
            0.5 * (-3.0 * t2 + 4.0 * t - 1.0),
            0.5 * (9.0 * t2 - 10.0 * t),
            0.5 * (-9.0 * t2 + 8.0 * t + 1.0),
            0.5 * (3.0 * t2 - 2.0 * t),
        ],
    )
}
