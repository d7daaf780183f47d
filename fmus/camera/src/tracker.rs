//! The node measurement the plant FMU reads each camera frame (BENCHMARK.md, "The seed study's
//! tracker": "the flow over the ROI gives the node's horizontal displacement and rotation").
//!
//! A tracker (`seed-lk` or `improved`, see `lucas_kanade.rs`) gives the rigid image motion of
//! the ROI. Through the calibration it becomes the node's motion: the anchor pixel a (the node's
//! image, default the ROI centre) and a second pixel b = a + (L, 0), L = half the ROI width, are
//! moved by the image motion, every pixel is undistorted to normalised coordinates n = (X/Z,
//! Y/Z) (`Intrinsics::undistort`) and scaled by the face's distance Z (375 mm, m = d Z / f):
//!
//! ```text
//! x_m       = Z (n(a').x - n(a).x)
//! theta_rad = -(angle(n(b') - n(a')) - angle(n(b) - n(a)))
//! ```
//!
//! The minus sign: the camera looks along world -Z with image y = -Y, so a counterclockwise
//! rotation of the node (the interface convention) turns the image clockwise-negative.

use std::str::FromStr;

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

use crate::error::CameraError;
use crate::frame::{Frame, PixelRect};
use crate::intrinsics::Intrinsics;
use crate::lucas_kanade::{
    Interpolation, InverseCompositional, RigidMotion, SeedLk, IC_KEEP, SEED_NOISE_THRESHOLD,
};

/// Which tracker (the plant's `tracker` parameter).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum TrackerMode {
    /// The seed study's frame-to-frame Lucas-Kanade.
    SeedLk,
    /// Drift-free inverse-compositional rigid alignment against the reference frame.
    #[default]
    Improved,
}

impl FromStr for TrackerMode {
    type Err = CameraError;
    fn from_str(s: &str) -> Result<Self, CameraError> {
        match s {
            "seed-lk" => Ok(Self::SeedLk),
            "improved" => Ok(Self::Improved),
            other => Err(CameraError::Parameter {
                name: "tracker",
                cause: format!("unknown tracker `{other}`: use `improved` (default) or `seed-lk`"),
            }),
        }
    }
}

/// What the trackers need to turn pixels into metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Lens (from the virtual calibration, or the renderer's own).
    pub intrinsics: Intrinsics,
    /// Distance from the camera to the tracked face along the optical axis [m].
    pub distance_m: f64,
}

/// One measurement.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measurement {
    /// Horizontal displacement of the node since the reference frame [m].
    pub x_m: f64,
    /// Counterclockwise rotation of the node since the reference frame [rad].
    pub theta_rad: f64,
    /// Image motion of the ROI behind it.
    pub motion: RigidMotion,
    /// Iterations of the improved tracker on this frame (0 for seed-lk).
    pub iterations: usize,
}

enum Engine {
    Waiting,
    Seed(SeedLk),
    Improved(InverseCompositional),
}

/// A tracker bound to a ROI and a calibration; the first frame it sees is the reference.
pub struct Tracker {
    mode: TrackerMode,
    roi: PixelRect,
    calibration: Calibration,
    anchor: Point2<f64>,
    engine: Engine,
    /// Eigenvalue noise threshold of `seed-lk` (images in 0..1).
    pub noise_threshold: f32,
    /// Fraction of the ROI's pixels `improved` uses (strongest gradients).
    pub keep: f64,
    /// Sampling of the new frame by `improved`.
    pub interpolation: Interpolation,
}

impl Tracker {
    /// A tracker of `roi` (full-image pixels); the anchor (node) is the ROI centre.
    pub fn new(
        mode: TrackerMode,
        roi: PixelRect,
        calibration: Calibration,
    ) -> Result<Self, CameraError> {
        if roi.width < 8 || roi.height < 8 {
            return Err(CameraError::Parameter {
                name: "roi",
                cause: format!(
                    "the ROI must be at least 8 x 8 px, got {} x {}",
                    roi.width, roi.height
                ),
            });
        }
        calibration
            .intrinsics
            .validate()
            .map_err(|cause| CameraError::Parameter {
                name: "calibration",
                cause,
            })?;
        if !(calibration.distance_m.is_finite() && calibration.distance_m > 0.0) {
            return Err(CameraError::Parameter {
                name: "calibration.distance_m",
                cause: format!("must be positive, got {}", calibration.distance_m),
            });
        }
        let (cx, cy) = roi.centre();
        Ok(Self {
            mode,
            roi,
            calibration,
            anchor: Point2::new(cx, cy),
            engine: Engine::Waiting,
            noise_threshold: SEED_NOISE_THRESHOLD,
            keep: IC_KEEP,
            interpolation: Interpolation::default(),
        })
    }

    /// Sets the node's pixel (where the node appears in the reference frame).
    pub fn with_anchor(mut self, anchor: Point2<f64>) -> Self {
        self.anchor = anchor;
        self
    }

    /// Its mode.
    pub fn mode(&self) -> TrackerMode {
        self.mode
    }

    /// Measures the node in `frame`; the first call takes it as the reference (returns zero).
    pub fn track(&mut self, frame: &Frame) -> Result<Measurement, CameraError> {
        let (motion, iterations) = match &mut self.engine {
            Engine::Waiting => {
                self.engine = match self.mode {
                    TrackerMode::SeedLk => {
                        Engine::Seed(SeedLk::new(self.roi, frame, self.noise_threshold)?)
                    }
                    TrackerMode::Improved => {
                        Engine::Improved(InverseCompositional::new(self.roi, frame, self.keep)?)
                    }
                };
                (RigidMotion::default(), 0)
            }
            Engine::Seed(t) => (t.track(frame)?, 0),
            Engine::Improved(t) => {
                let m = t.track(frame)?;
                (m, t.last_iterations)
            }
        };
        let (x_m, theta_rad) = self.to_metric(&motion);
        if !(x_m.is_finite() && theta_rad.is_finite()) {
            return Err(CameraError::TrackingLost {
                frame: frame.index,
                cause: "measurement is not finite".into(),
            });
        }
        Ok(Measurement {
            x_m,
            theta_rad,
            motion,
            iterations,
        })
    }

    /// Image motion -> node displacement [m] and counterclockwise rotation [rad].
    pub fn to_metric(&self, motion: &RigidMotion) -> (f64, f64) {
        let k = &self.calibration.intrinsics;
        let (cx, cy) = self.roi.centre();
        let c = Vector2::new(cx, cy);
        let moved = |p: Point2<f64>| Point2::from(c + motion.apply(p.coords - c));
        let a = self.anchor;
        let b = a + Vector2::new(0.5 * self.roi.width as f64, 0.0);
        let (na, nb) = (k.undistort(a), k.undistort(b));
        let (na1, nb1) = (k.undistort(moved(a)), k.undistort(moved(b)));
        let angle = |v: Vector2<f64>| v.y.atan2(v.x);
        let x_m = self.calibration.distance_m * (na1.x - na.x);
        let theta = -(angle(nb1 - na1) - angle(nb - na));
        (x_m, theta)
    }
}
