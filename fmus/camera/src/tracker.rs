//! The node measurement the plant FMU reads each camera frame (docs/MODEL.md "Tracker": the
//! image motion of the ROI gives the node's horizontal displacement and rotation).
//!
//! A tracker (`seed-lk` or `improved`, see `crate::lucas_kanade`) gives the rigid image motion of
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

/// What a tracker carries from one frame to the next beyond its reference frame (the part of
/// an FMU state a tracker has): given to a tracker of the same mode and ROI that has seen the
/// same reference frame, it measures the next frames exactly as the tracker it came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TrackerMemory {
    /// No reference frame seen yet.
    Waiting,
    /// `seed-lk`: the previous frame's ROI (with its margin) and the motion so far.
    Seed {
        previous: Vec<f32>,
        total: RigidMotion,
    },
    /// `improved`: the last two motions (the next frame's starting guess).
    Improved { motions: [RigidMotion; 2] },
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

    /// What it carries to the next frame (see [`TrackerMemory`]).
    pub fn memory(&self) -> TrackerMemory {
        match &self.engine {
            Engine::Waiting => TrackerMemory::Waiting,
            Engine::Seed(t) => {
                let (previous, total) = t.memory();
                TrackerMemory::Seed { previous, total }
            }
            Engine::Improved(t) => TrackerMemory::Improved {
                motions: t.memory(),
            },
        }
    }

    /// Take up `memory` from [`Tracker::memory`] of a tracker of the same mode and ROI that
    /// saw the same reference frame; a memory of another mode, or one with a reference where
    /// this tracker has none (or the reverse), is refused.
    pub fn set_memory(&mut self, memory: &TrackerMemory) -> Result<(), CameraError> {
        match (&mut self.engine, memory) {
            (Engine::Waiting, TrackerMemory::Waiting) => Ok(()),
            (Engine::Seed(t), TrackerMemory::Seed { previous, total }) => {
                t.set_memory(previous, *total)
            }
            (Engine::Improved(t), TrackerMemory::Improved { motions }) => {
                t.set_memory(*motions);
                Ok(())
            }
            _ => Err(CameraError::Parameter {
                name: "tracker memory",
                cause: format!(
                    "a {} memory does not fit this {:?} tracker (it comes from another \
                     tracker, or from one before or after its reference frame)",
                    match memory {
                        TrackerMemory::Waiting => "waiting",
                        TrackerMemory::Seed { .. } => "seed-lk",
                        TrackerMemory::Improved { .. } => "improved",
                    },
                    self.mode
                ),
            }),
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(rect: PixelRect) -> Frame {
        // A smooth texture so that the template is well conditioned.
        let pixels = (0..rect.width * rect.height)
            .map(|k| {
                let (x, y) = ((k % rect.width) as f64, (k / rect.width) as f64);
                (128.0 + 60.0 * (0.7 * x).sin() * (0.45 * y + 0.3 * x).cos()) as u8
            })
            .collect();
        Frame {
            rect,
            full_width: 640,
            full_height: 480,
            pixels,
            index: 0,
        }
    }

    fn calibration() -> Calibration {
        Calibration {
            intrinsics: Intrinsics::seed(640, 480),
            distance_m: 0.375,
        }
    }

    #[test]
    fn roi_outside_the_picture_is_an_error_with_a_remedy() {
        let window = PixelRect {
            x: 200,
            y: 150,
            width: 160,
            height: 160,
        };
        for mode in [TrackerMode::Improved, TrackerMode::SeedLk] {
            let roi = PixelRect {
                x: 300,
                y: 200,
                width: 96,
                height: 96,
            };
            let mut t = Tracker::new(mode, roi, calibration()).expect("tracker");
            let e = t
                .track(&frame(window))
                .expect_err("ROI sticks out of the window");
            assert!(matches!(e, CameraError::RoiOutside { .. }), "{e}");
            assert!(e.to_string().contains("Remedy"), "{e}");
        }
    }

    #[test]
    fn unknown_mode_and_tiny_roi_are_errors() {
        assert!(
            "seed-lk".parse::<TrackerMode>().is_ok() && "improved".parse::<TrackerMode>().is_ok()
        );
        let e = "fast".parse::<TrackerMode>().expect_err("unknown mode");
        assert!(e.to_string().contains("seed-lk"), "{e}");
        let tiny = PixelRect {
            x: 10,
            y: 10,
            width: 4,
            height: 4,
        };
        assert!(Tracker::new(TrackerMode::Improved, tiny, calibration()).is_err());
    }

    #[test]
    fn metric_conversion_uses_m_equals_d_over_f() {
        let roi = PixelRect {
            x: 272,
            y: 192,
            width: 96,
            height: 96,
        };
        let t = Tracker::new(TrackerMode::Improved, roi, calibration()).expect("tracker");
        // 10 px right at the image centre: 10 / 923.365 * 375 mm, within the lens's tiny
        // distortion there.
        let (x, th) = t.to_metric(&RigidMotion {
            tx: 10.0,
            ty: 0.0,
            phi: 0.0,
        });
        assert!((x - 10.0 / 923.365 * 0.375).abs() < 1e-7, "{x}");
        assert!(th.abs() < 1e-9);
        // A clockwise image turn is a counterclockwise node rotation.
        let (_, th) = t.to_metric(&RigidMotion {
            tx: 0.0,
            ty: 0.0,
            phi: -0.002,
        });
        assert!((th - 0.002).abs() < 2e-5, "{th}");
    }
}
