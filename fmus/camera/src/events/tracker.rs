//! Event-based node tracker (docs/MODEL.md "Event camera"): registers the events against the
//! reference render of the speckle, the known pattern, with each pixel's level kept absolute.
//!
//! Levels. A DVS pixel's reference after an event is its log intensity at the event, and
//! through its refractory period `T_ref` it follows the log intensity (held in reset), so
//! from the rest level `T(x) = ln(I_ref(x) + eps)` (the reference render) the level of pixel
//! `x` after `n_on` ON and `n_off` OFF events is
//!
//! ```text
//! l(x) = T(x) + n_on Cp_x - n_off Cm_x + D_x,    D_x = sum_events L(t_e + T_ref) - L(t_e)
//! ```
//!
//! with no pose in its counts: an error of the tracker does not enter them, and the tracker
//! does not drift. The refractory drift `D_x` is the one term that takes the motion: after
//! each instant, `T(W(x; p(t_e + T_ref))) - T(W(x; p(t_e)))` for each of its events along the
//! instant's registered motion (taken on linearly past `t_k`), a difference over the `T_ref`
//! of one event, so an error of the pose enters it only as an error of the velocity. The
//! thresholds are `Cp_x = Cp + d_x / 2`, `Cm_x = Cm - d_x / 2`: the asymmetry
//! `d_x` is estimated per pixel (below), because an oscillating pixel fires ON and OFF in turn
//! and its level error `n_on (Cp_x - Cp) - n_off (Cm_x - Cm)` grows with the number of cycles
//! by `d_x`; the common part of the mismatch errs in proportion to the net count
//! `n_on - n_off` (bounded by the pixel's excursion), by sigma_C / sqrt 2 per net event.
//!
//! Registration. Over the region, the event window less a [`BORDER_PX`] border (the cubic's
//! reach: all of the window's pixels that see the speckle, for the longest lever on the
//! rotation), with the rigid motion `p = (tx, ty, phi)` about the ROI's centre `c` (x = c +
//! R(phi) (x_ref - c) + t, as the frame trackers', lucas_kanade/mod.rs) and `W(x; p) = c +
//! R(-phi)(x - c - t)` the reference point of pixel `x`, the motion `p_k` at instant `t_k`
//! minimises
//!
//! ```text
//! sum_events rho(T(W(x_e; p_e)) - l_e)           p_e = p_k-1 + s_e (p_k - p_k-1),
//!                                                 s_e = (t_e - t_k-1) / (t_k - t_k-1)
//! + sum_region pixels rho(dz_x(T(W(x; p_k)) - l(x)))
//! + LEVEL_SIGMA^2 (p_k - p_pred)^T P_pp^-1 (p_k - p_pred) / 2
//! ```
//!
//! The first sum: an event says that its pixel's level reached `l_e` (after it) at `t_e`, and
//! the motion is linear in time within the step. The second: a pixel that has not fired since
//! its last event has its level within the thresholds, so `dz_x(r)` is 0 for
//! `-Cm_x - w_x < r < Cp_x + w_x` and the excess outside (a dead zone), widened by
//! `w_x = 2 sigma_C / sqrt 2 |n_on - n_off|`, twice the level's uncertainty. The third: the
//! motion model's prior (motion_filter.rs, a constant-velocity Kalman filter whose
//! acceleration spreads are the [`MotionModel`]'s), its prediction `p_pred` for `t_k` and that
//! position's covariance `P_pp` (phi scaled by the region's half diagonal, in px at its
//! corners); the registration's minimum and its Hessian there update the filter. Without a
//! motion model ([`MotionModel::OFF`]) it is `DAMPING |p_k - p_k-1|^2 / 2`, which only decides
//! where the events and the dead zones leave the motion free. `rho` is Huber's
//! (quadratic within min(Cp, Cm) / 2); `T` and its gradient by Keys' cubic convolution;
//! Gauss-Newton from `p_k-1`, [`ITERATIONS`] iterations, each step halved (down to
//! [`MIN_STEP`]) until the cost falls: the dead zones are one-sided, and a full step out of
//! one side's violations overshoots into the other side's. The dead zones are linearised in
//! `p` at the point of a [`LINEARISE_GRID_PX`] grid of (tx, ty, r phi) nearest the motion,
//! again where the motion leaves that grid cell; the reference's samples at a grid point are
//! kept from one instant to the next while the motion stays in its cell (only the levels are
//! taken anew), so a still or slow motion does not resample the whole region each instant.
//!
//! Thresholds. After the instant, each region event's level at its pose gives
//! `z = T(W(x_e; p_e)) - T(x_e) - n_on Cp + n_off Cm - D_x = u d_x` with
//! `u = (n_on + n_off) / 2`,
//! and `d_x = sum u z / (sum u^2 + lambda)`, the prior `d = 0` weighted by
//! `lambda = (LEVEL_SIGMA / sigma_C)^2 / 2` (sigma_C = 0: `d_x = 0`).
//!
//! An instant with no event in the region holds the motion (no pixel's level has moved by a
//! threshold: the dead zones alone would only move it within what they leave free, and did so
//! with a bias), and the motion model takes it as a stop, its velocity 0: at velocity `v` the
//! region's pixels fire about `lambda = sum_x |grad T(x) . v| dt / C` events in the instant
//! (each pixel once per threshold its level moves), so an instant with none has the
//! likelihood `exp(-lambda)`, which over the region's thousands of pixels leaves `|v|` within
//! about a tenth of a px/s of 0. A registration that moves a corner of the region more than
//! [`MAX_JUMP_PX`] is refused, the motion holds and the motion model restarts there at rest.
//! The node's displacement and rotation follow from `p_k` through the
//! calibration as for the frame trackers (`Tracker::to_metric`).
//!
//! Memory. What the tracker carries from one instant to the next (the per-pixel counts, the
//! thresholds' estimates and their sums, the refractory drifts, the last motion and its time,
//! the events used, the instants refused) is one value, [`EventTrackerMemory`] (tracker_memory.rs):
//! [`EventTracker::memory`] reads it, and [`EventTracker::set_memory`] gives it to a tracker
//! built with the same arguments, which then tracks on as the first, bit for bit (the
//! event_tracker FMU's state).

use nalgebra::{Matrix3, Vector2, Vector3};

use super::motion_filter::{MotionFilter, MotionModel};
use super::{DvsParams, Event, EventTrackerMemory, MIN_THRESHOLD};
use crate::error::CameraError;
use crate::frame::PixelRect;
use crate::lucas_kanade::RigidMotion;
use crate::tracker::{Calibration, Measurement, Tracker, TrackerMode};

/// The spread [log intensity] of a pixel's level at its event about the model's (the pose's
/// error, the refractory period's loss), against the thresholds' mismatch sigma_C: the weight
/// of the prior (Cp, Cm) in each pixel's threshold estimate is (LEVEL_SIGMA / sigma_C)^2.
pub const LEVEL_SIGMA: f64 = 0.02;

/// Gauss-Newton iterations per instant.
pub const ITERATIONS: usize = 4;

/// Weight [log intensity^2 / px^2] of the last instant's motion in an instant's registration
/// (a Levenberg damping: it decides only where the events leave the motion free).
pub const DAMPING: f64 = 1e-3;

/// The grid [px] of the motions (tx, ty, r phi) at which the dead zones are linearised: at the
/// grid point nearest the motion, the reference sampled there kept while the motion stays in
/// its cell.
pub const LINEARISE_GRID_PX: f64 = 0.25;

/// Largest move of a corner of the region [px] from the last instant's motion that an instant's
/// registration may make; a larger one is taken as a false minimum and the motion holds.
pub const MAX_JUMP_PX: f64 = 1.0;

/// The window's border [px] left out of the registration: the cubic convolution's reach.
pub const BORDER_PX: u32 = 3;

/// The smallest fraction of a Gauss-Newton step tried before the registration stops.
pub const MIN_STEP: f64 = 1.0 / 16.0;

/// The event tracker of one sensor window.
pub struct EventTracker {
    rect: PixelRect,
    roi: PixelRect,
    template: Vec<f32>,
    /// What it has learnt from the events: per window pixel the counts, the thresholds'
    /// estimate (Cp_i, Cm_i) and the sums of their least squares (module doc); the last
    /// instant's motion and time, the events used, the instants refused.
    memory: EventTrackerMemory,
    c_on: f64,
    c_off: f64,
    /// Weight of the prior (Cp, Cm) in the thresholds' least squares.
    prior: f64,
    /// The thresholds' mismatch sigma_C / sqrt(2): the spread of a level per net event.
    sigma: f64,
    /// The pixels' refractory period T_ref [us].
    refractory_us: f64,
    metric: Tracker,
    /// The motion model's acceleration variances sigma_a^2 in (tx, ty, r phi) [px^2/s^4].
    sigma_a2: Vector3<f64>,
    /// The region's pixels (window indices).
    region_pixels: Vec<usize>,
    region: PixelRect,
    /// Scratch: the dead zones of the region's pixels, linearised (`linearise_zones`).
    zones: Vec<(f64, f64, Vector3<f64>)>,
    /// Scratch: the reference sampled for the dead zones at the last grid motion.
    samples: ZoneSamples,
    /// Scratch: per region event (pixel index, level, s, counts after it).
    scratch: Vec<(usize, f64, f64, [i32; 2])>,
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
        motion: MotionModel,
        t0_us: i64,
    ) -> Result<Self, CameraError> {
        params.validate().map_err(|cause| CameraError::Parameter {
            name: "event camera",
            cause,
        })?;
        motion.validate().map_err(|cause| CameraError::Parameter {
            name: "event tracker motion model",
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
        // the registration's region: the window less the border the cubic samples need
        if rect.width <= 2 * BORDER_PX || rect.height <= 2 * BORDER_PX {
            return Err(CameraError::Parameter {
                name: "event tracker window",
                cause: format!(
                    "a {} x {} px window leaves no pixel inside its {BORDER_PX} px border: \
                     enlarge the window",
                    rect.width, rect.height
                ),
            });
        }
        let region = PixelRect {
            x: rect.x + BORDER_PX,
            y: rect.y + BORDER_PX,
            width: rect.width - 2 * BORDER_PX,
            height: rect.height - 2 * BORDER_PX,
        };
        let eps = params.eps as f32;
        let template: Vec<f32> = reference.iter().map(|&i| (i.max(0.0) + eps).ln()).collect();
        let n = template.len();
        let prior = if params.threshold_sigma > 0.0 {
            0.5 * (LEVEL_SIGMA / params.threshold_sigma).powi(2)
        } else {
            f64::INFINITY
        };
        Ok(Self {
            rect,
            roi,
            template,
            memory: EventTrackerMemory::new(
                params,
                n,
                t0_us,
                motion
                    .is_on()
                    .then(|| MotionFilter::new(Vector3::zeros(), t0_us)),
            ),
            sigma_a2: {
                let px_per_m = |f: f64| f / calibration.distance_m;
                let (fx, fy) = (calibration.intrinsics.fx, calibration.intrinsics.fy);
                Vector3::new(
                    motion.acceleration * px_per_m(fx),
                    motion.acceleration * px_per_m(fy),
                    motion.angular_acceleration * half_diagonal(&region),
                )
                .map(|a| a * a)
            },
            c_on: params.threshold_on,
            c_off: params.threshold_off,
            prior,
            sigma: params.threshold_sigma * std::f64::consts::FRAC_1_SQRT_2,
            refractory_us: params.refractory_s * 1e6,
            zones: Vec::new(),
            samples: ZoneSamples::default(),
            region_pixels: (region.y - rect.y..region.y - rect.y + region.height)
                .flat_map(|y| {
                    (region.x - rect.x..region.x - rect.x + region.width)
                        .map(move |x| (y * rect.width + x) as usize)
                })
                .collect(),
            region,
            metric: Tracker::new(TrackerMode::Improved, roi, calibration)?,
            scratch: Vec::new(),
        })
    }

    /// Events used so far.
    pub fn events(&self) -> u64 {
        self.memory.events
    }

    /// Instants whose registration jumped by more than [`MAX_JUMP_PX`] from the guess and was
    /// refused (the motion held).
    pub fn rejected(&self) -> u64 {
        self.memory.rejected
    }

    /// What it has learnt from the events tracked (see [`EventTrackerMemory`]).
    pub fn memory(&self) -> EventTrackerMemory {
        self.memory.clone()
    }

    /// Take up `memory` from [`EventTracker::memory`] of a tracker built with the same
    /// arguments: this tracker then tracks on as that one, bit for bit. A memory that cannot
    /// be this tracker's (per-pixel lists of another window's size, values that are not
    /// finite) is refused, the tracker left as it was.
    pub fn set_memory(&mut self, memory: &EventTrackerMemory) -> Result<(), CameraError> {
        let misfit = memory
            .misfit(self.rect.width, self.rect.height)
            .or_else(|| {
                (memory.filter.is_some() != self.memory.filter.is_some()).then(|| {
                    "it is of a tracker with a motion model where this one has none, or the other \
                 way round: restore the memory of a tracker of the same event_acceleration"
                        .to_string()
                })
            });
        if let Some(cause) = misfit {
            return Err(CameraError::Parameter {
                name: "event tracker memory",
                cause,
            });
        }
        self.memory = memory.clone();
        Ok(())
    }

    /// The reference log intensity at window coordinates (u, v) [px] and its gradient (Keys'
    /// cubic convolution, a = -0.5, and its derivative; None within 2 px of the window's edge).
    fn sample(&self, u: f64, v: f64) -> Option<(f64, Vector2<f64>)> {
        let (w, h) = (self.rect.width as usize, self.rect.height as usize);
        if !(u >= 2.0 && v >= 2.0 && u < (w - 3) as f64 && v < (h - 3) as f64) {
            return None;
        }
        // u, v >= 2: the conversion's truncation is the floor (and no call of floor)
        let (i, j) = (u as usize, v as usize);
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
        self.warp(m).back(x)
    }

    /// The warp `W(x; m)` of motion `m` about the ROI's centre, for many pixels.
    fn warp(&self, m: &RigidMotion) -> Warp {
        let (cx, cy) = self.roi.centre();
        let c = Vector2::new(cx - self.rect.x as f64, cy - self.rect.y as f64);
        let (sin, cos) = m.phi.sin_cos();
        Warp {
            c,
            t: Vector2::new(m.tx, m.ty),
            sin,
            cos,
        }
    }

    /// The node's displacement and rotation at `t_us` from `events`, those since the last call
    /// (time-ordered, inside the window).
    pub fn track(&mut self, events: &[Event], t_us: i64) -> Result<Measurement, CameraError> {
        self.count(events, t_us)?;
        let prev = self.memory.last;
        let reach = self.reach();
        if self.scratch.is_empty() {
            // no event: nothing has changed by a threshold, the reading holds and the motion
            // has stopped (module doc)
            if let Some(f) = self.memory.filter.as_mut() {
                f.stop();
                f.predict_to(t_us, &self.sigma_a2);
            }
            return Ok(self.measure(prev, t_us));
        }
        // the prior: the motion model's prediction, or a light damping towards the last motion
        let level_var = LEVEL_SIGMA * LEVEL_SIGMA;
        let sigma_a2 = self.sigma_a2;
        let prior = self.memory.filter.as_mut().and_then(|f| {
            f.predict_to(t_us, &sigma_a2);
            let to_p = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, reach));
            let weight = f.position_covariance().try_inverse()? * level_var;
            Some((from_px(&f.position(), reach), to_p * weight * to_p))
        });
        let (start, weight) = prior.unwrap_or_else(|| {
            let damping = Vector3::new(DAMPING, DAMPING, DAMPING * reach * reach);
            (prev, Matrix3::from_diagonal(&damping))
        });
        let (m, data) = self.register(&prev, &start, &weight);
        // A false minimum: a corner of the region moved more than MAX_JUMP_PX from the last pose.
        let jump = (m.tx - prev.tx).hypot(m.ty - prev.ty) + (m.phi - prev.phi).abs() * reach;
        let m = if jump.is_finite() && jump <= MAX_JUMP_PX {
            if let Some(f) = self.memory.filter.as_mut() {
                // the data's Hessian in (tx, ty, r phi): d/d(r phi) = d/dphi / r
                let per_px = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 1.0 / reach));
                f.condition(to_px(&m, reach), &(per_px * data * per_px / level_var));
            }
            self.learn(&prev, &m, t_us);
            m
        } else {
            self.memory.rejected += 1;
            if let Some(f) = self.memory.filter.as_mut() {
                *f = MotionFilter::new(to_px(&prev, reach), t_us);
            }
            prev
        };
        Ok(self.measure(m, t_us))
    }

    /// Take `m` as the motion at `t_us`: the node's displacement and rotation.
    fn measure(&mut self, m: RigidMotion, t_us: i64) -> Measurement {
        self.memory.last = m;
        self.memory.t_last_us = t_us;
        let (x_m, theta_rad) = self.metric.to_metric(&m);
        Measurement {
            x_m,
            theta_rad,
            motion: m,
            iterations: 0,
        }
    }

    /// Half the region's diagonal [px]: how far a rotation moves its corners per radian.
    fn reach(&self) -> f64 {
        half_diagonal(&self.region)
    }

    /// Count `events` per pixel; the region's events with their levels and their place in the
    /// step to `t_us` into the scratch.
    fn count(&mut self, events: &[Event], t_us: i64) -> Result<(), CameraError> {
        let (r, region) = (self.rect, self.region);
        self.scratch.clear();
        let t_last = self.memory.t_last_us;
        let span = self.span_us(t_us);
        for e in events {
            let (x, y) = (e.x as u32, e.y as u32);
            if !r.contains_pixel(x, y) {
                return Err(CameraError::Parameter {
                    name: "events",
                    cause: format!(
                        "event at ({x}, {y}) lies outside the tracker's window {r:?}: feed the \
                         tracker the events of its own sensor"
                    ),
                });
            }
            let i = ((y - r.y) * r.width + (x - r.x)) as usize;
            let n = &mut self.memory.counts[i];
            n[usize::from(!e.on)] += 1;
            let n = *n;
            if region.contains_pixel(x, y) {
                let level = self.level(i, n);
                let s = ((e.t_us - t_last) as f64 / span).clamp(0.0, 1.0);
                self.scratch.push((i, level, s, n));
            }
        }
        self.memory.events += events.len() as u64;
        Ok(())
    }

    /// The step [us] from the last instant to `t_us` (at least 1), over which an event's place
    /// `s` runs from 0 to 1.
    fn span_us(&self, t_us: i64) -> f64 {
        (t_us - self.memory.t_last_us).max(1) as f64
    }

    /// Pixel `i`'s level after `n` = [ON, OFF] events:
    /// `T(x) + n_on Cp_i - n_off Cm_i + D_i`, `D_i` its refractory drift.
    fn level(&self, i: usize, n: [i32; 2]) -> f64 {
        let [cp, cm] = self.memory.thresholds[i];
        self.template[i] as f64 + n[0] as f64 * cp - n[1] as f64 * cm + self.memory.refractory[i]
    }

    /// The instant's motion from the last one `prev` (module doc): Gauss-Newton from `start` on
    /// the events' equations and the quiet pixels' dead zones, plus the prior `(p - start)^T
    /// weight (p - start) / 2`, each step halved until the cost falls (the dead zones are
    /// one-sided, and a full step from one side's violations can overshoot into the other's);
    /// and the data's Gauss-Newton Hessian at that motion, in (tx, ty, phi).
    fn register(
        &mut self,
        prev: &RigidMotion,
        start: &RigidMotion,
        weight: &Matrix3<f64>,
    ) -> (RigidMotion, Matrix3<f64>) {
        let mut m = *start;
        let mut base = self.grid_point(start);
        self.linearise_zones(&base);
        for _ in 0..ITERATIONS {
            // the zones linearised again where the motion left the grid cell
            let nearest = self.grid_point(&m);
            if nearest != base {
                self.linearise_zones(&nearest);
                base = nearest;
            }
            let (h, g) = self.normal_equations(prev, &m, &base);
            let h = h + weight;
            let g = g + weight * offset(&m, start);
            let Some(delta) = h.try_inverse().map(|inv| -(inv * g)) else {
                break;
            };
            let now = self.cost(prev, (start, weight), &m, &base);
            let mut scale = 1.0;
            let next = loop {
                let trial = RigidMotion {
                    tx: m.tx + scale * delta.x,
                    ty: m.ty + scale * delta.y,
                    phi: m.phi + scale * delta.z,
                };
                if self.cost(prev, (start, weight), &trial, &base) <= now {
                    break Some(trial);
                }
                scale *= 0.5;
                if scale < MIN_STEP {
                    break None;
                }
            };
            let Some(next) = next else {
                break;
            };
            m = next;
            if scale * delta.norm() < 1e-6 {
                break;
            }
        }
        (m, self.normal_equations(prev, &m, &base).0)
    }

    /// The data's Gauss-Newton normal equations at `m`, the events' and the violated dead
    /// zones' (linearised at `base`), Huber-weighted: the Hessian `sum w J J^T` and the
    /// gradient `sum w J r`, in (tx, ty, phi).
    fn normal_equations(
        &self,
        prev: &RigidMotion,
        m: &RigidMotion,
        base: &RigidMotion,
    ) -> (Matrix3<f64>, Vector3<f64>) {
        let w = self.rect.width as usize;
        let huber = self.huber();
        let (mut h, mut g) = (Matrix3::zeros(), Vector3::zeros());
        let mut add = |res: f64, jac: Vector3<f64>| {
            let weight = huber_weight(res, huber);
            h += weight * jac * jac.transpose();
            g += weight * jac * res;
        };
        for &(i, level, s, _) in &self.scratch {
            let x = Vector2::new((i % w) as f64, (i / w) as f64);
            let (q, dq) = self.back(x, &lerp(prev, m, s));
            if let Some((t, grad)) = self.sample(q.x, q.y) {
                add(t - level, (grad.transpose() * dq).transpose() * s);
            }
        }
        let step = offset(m, base);
        for &(below, above, jac) in &self.zones {
            let r = jac.dot(&step);
            if r > above {
                add(r - above, jac);
            } else if r < below {
                add(r - below, jac);
            }
        }
        (h, g)
    }

    /// Huber's threshold [log intensity]: half the smaller threshold.
    fn huber(&self) -> f64 {
        0.5 * self.c_on.min(self.c_off)
    }

    /// The registration's cost at `m` (module doc), the dead zones linearised at `base`.
    fn cost(
        &self,
        prev: &RigidMotion,
        (start, weight): (&RigidMotion, &Matrix3<f64>),
        m: &RigidMotion,
        base: &RigidMotion,
    ) -> f64 {
        let w = self.rect.width as usize;
        let huber = self.huber();
        let rho = |r: f64| {
            if r.abs() <= huber {
                0.5 * r * r
            } else {
                huber * (r.abs() - 0.5 * huber)
            }
        };
        let d = offset(m, start);
        let mut cost = 0.5 * d.dot(&(weight * d));
        for &(i, level, s, _) in &self.scratch {
            let x = Vector2::new((i % w) as f64, (i / w) as f64);
            let (q, _) = self.back(x, &lerp(prev, m, s));
            if let Some((t, _)) = self.sample(q.x, q.y) {
                cost += rho(t - level);
            }
        }
        let step = offset(m, base);
        for &(below, above, jac) in &self.zones {
            let r = jac.dot(&step);
            cost += rho((r - above).max(0.0) + (r - below).min(0.0));
        }
        cost
    }

    /// The motion of [`LINEARISE_GRID_PX`]'s grid in (tx, ty, r phi) nearest `m`.
    fn grid_point(&self, m: &RigidMotion) -> RigidMotion {
        let reach = self.reach();
        let snap = |v: f64| (v / LINEARISE_GRID_PX).round() * LINEARISE_GRID_PX;
        RigidMotion {
            tx: snap(m.tx),
            ty: snap(m.ty),
            phi: snap(m.phi * reach) / reach,
        }
    }

    /// The quiet pixels' dead zones (module doc) linearised at the motion `base`: per region
    /// pixel `(below, above, J)`, the zone of `J . (p - base)` (a step within a grid cell keeps
    /// the linearisation of `T` within its cubic's accuracy, and the zone is a coarse
    /// constraint). The reference's samples at `base` are kept for the next call at the same
    /// `base` (they depend on nothing else), the levels taken anew.
    fn linearise_zones(&mut self, base: &RigidMotion) {
        let w = self.rect.width as usize;
        let ZoneSamples { at, mut samples } = std::mem::take(&mut self.samples);
        if at != Some(*base) {
            samples.clear();
            let warp = self.warp(base);
            for &i in &self.region_pixels {
                let x = Vector2::new((i % w) as f64, (i / w) as f64);
                let (q, dq) = warp.back(x);
                if let Some((t, grad)) = self.sample(q.x, q.y) {
                    samples.push((i, t, (grad.transpose() * dq).transpose()));
                }
            }
        }
        self.zones.clear();
        for &(i, t, jac) in &samples {
            let [cp, cm] = self.memory.thresholds[i];
            let [on, off] = self.memory.counts[i];
            let r0 = t - self.level(i, [on, off]);
            let wide = 2.0 * self.sigma * (on - off).unsigned_abs() as f64;
            self.zones.push((-cm - wide - r0, cp + wide - r0, jac));
        }
        self.samples = ZoneSamples {
            at: Some(*base),
            samples,
        };
    }

    /// What the instant's events teach, the motion `prev` -> `m` registered (module doc): each
    /// region pixel that fired, its threshold asymmetry `d_i` from the levels at its events'
    /// poses, and its refractory drift `D_i += T(W(x; p(t_e + T_ref))) - T(W(x; p(t_e)))`, the
    /// motion taken on linearly past `t_us`.
    fn learn(&mut self, prev: &RigidMotion, m: &RigidMotion, t_us: i64) {
        let w = self.rect.width as usize;
        let ds = self.refractory_us / self.span_us(t_us);
        let calibrate = self.prior.is_finite();
        for k in 0..self.scratch.len() {
            let (i, _, s, [on, off]) = self.scratch[k];
            let x = Vector2::new((i % w) as f64, (i / w) as f64);
            let (q, _) = self.back(x, &lerp(prev, m, s));
            let Some((t, _)) = self.sample(q.x, q.y) else {
                continue;
            };
            let drift = self.memory.refractory[i];
            if calibrate {
                let (on, off) = (on as f64, off as f64);
                let z = t - self.template[i] as f64 - on * self.c_on + off * self.c_off - drift;
                let u = 0.5 * (on + off);
                let a = &mut self.memory.sums[i];
                a[0] += u * u;
                a[1] += u * z;
                let d = a[1] / (a[0] + self.prior);
                self.memory.thresholds[i] = [
                    (self.c_on + 0.5 * d).max(MIN_THRESHOLD),
                    (self.c_off - 0.5 * d).max(MIN_THRESHOLD),
                ];
            }
            if ds > 0.0 {
                let (q, _) = self.back(x, &lerp(prev, m, s + ds));
                if let Some((t_end, _)) = self.sample(q.x, q.y) {
                    self.memory.refractory[i] = drift + (t_end - t);
                }
            }
        }
    }
}

/// The reference sampled for the dead zones at one grid motion (`linearise_zones`).
#[derive(Default)]
struct ZoneSamples {
    /// The grid motion sampled at (None: none yet).
    at: Option<RigidMotion>,
    /// Per region pixel that samples the reference: (pixel, T(W(x; at)), its Jacobian in
    /// (tx, ty, phi)).
    samples: Vec<(usize, f64, Vector3<f64>)>,
}

/// The warp of one motion (`EventTracker::warp`): the ROI's centre `c` in window coordinates,
/// the translation `t` and the rotation's sine and cosine.
struct Warp {
    c: Vector2<f64>,
    t: Vector2<f64>,
    sin: f64,
    cos: f64,
}

impl Warp {
    /// `W(x) = c + R(-phi)(x - c - t)`, the reference point of pixel `x`, and its derivative
    /// in (tx, ty, phi).
    fn back(&self, x: Vector2<f64>) -> (Vector2<f64>, nalgebra::Matrix2x3<f64>) {
        let (s, co) = (self.sin, self.cos);
        let d = x - self.c - self.t;
        let q = self.c + Vector2::new(co * d.x + s * d.y, -s * d.x + co * d.y);
        let dphi = Vector2::new(-s * d.x + co * d.y, -co * d.x - s * d.y);
        let j = nalgebra::Matrix2x3::new(-co, -s, dphi.x, s, -co, dphi.y);
        (q, j)
    }
}

/// Half the diagonal of `r` [px].
fn half_diagonal(r: &PixelRect) -> f64 {
    0.5 * (r.width as f64).hypot(r.height as f64)
}

/// Huber's weight of residual `r`, quadratic within `huber`.
fn huber_weight(r: f64, huber: f64) -> f64 {
    if r.abs() <= huber {
        1.0
    } else {
        huber / r.abs()
    }
}

/// `m` in the motion model's (tx, ty, r phi) [px], `r` the region's half diagonal.
fn to_px(m: &RigidMotion, reach: f64) -> Vector3<f64> {
    Vector3::new(m.tx, m.ty, m.phi * reach)
}

/// The motion of `p` in the motion model's (tx, ty, r phi) [px].
fn from_px(p: &Vector3<f64>, reach: f64) -> RigidMotion {
    RigidMotion {
        tx: p.x,
        ty: p.y,
        phi: p.z / reach,
    }
}

/// `a - b` as (tx, ty, phi).
fn offset(a: &RigidMotion, b: &RigidMotion) -> Vector3<f64> {
    Vector3::new(a.tx - b.tx, a.ty - b.ty, a.phi - b.phi)
}

/// The motion a fraction `s` of the way from `a` to `b`.
fn lerp(a: &RigidMotion, b: &RigidMotion, s: f64) -> RigidMotion {
    RigidMotion {
        tx: a.tx + s * (b.tx - a.tx),
        ty: a.ty + s * (b.ty - a.ty),
        phi: a.phi + s * (b.phi - a.phi),
    }
}

/// Keys' cubic convolution weights (a = -0.5) of the 4 taps around a fraction t in [0, 1)
/// (`lucas_kanade::keys`), and their derivatives in t.
fn keys(t: f64) -> ([f64; 4], [f64; 4]) {
    let t2 = t * t;
    (
        crate::lucas_kanade::keys(t),
        [
            0.5 * (-3.0 * t2 + 4.0 * t - 1.0),
            0.5 * (9.0 * t2 - 10.0 * t),
            0.5 * (-9.0 * t2 + 8.0 * t + 1.0),
            0.5 * (3.0 * t2 - 2.0 * t),
        ],
    )
}
