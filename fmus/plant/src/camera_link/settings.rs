//! The camera's parameters as the plant FMU takes them (`camera_width`, `camera_height`,
//! `camera_rate`, `tracker`, `frames_dir`, `roi_width`, `roi_height`, `camera_pipeline`), their
//! checks and the region of interest and drawn window they define (`marths_camera::RoiLayout`,
//! the rule the tracker FMU follows too).

use std::path::PathBuf;

use marths_camera::events::MotionModel;
use marths_camera::{PixelRect, RigidMotion, RoiLayout, TrackerMode};
use marths_core::identified_plant::SAMPLE_TIME;
use serde::{Deserialize, Serialize};

/// Default sensor size [px].
pub const DEFAULT_WIDTH: u32 = 320;
pub const DEFAULT_HEIGHT: u32 = 240;
/// Default ROI width and height [px]: 52 x 13 mm on the face. A wide ROI measures the turn over
/// a long lever for few pixels (the drawn pixels set the camera's cost on a software renderer):
/// the rotation's variance goes as 1 / sum(r^2) over the ROI, W H (W^2 + H^2) / 12, 2.1 times
/// that of a 64 px square for as many pixels.
pub const DEFAULT_ROI_PX: [u32; 2] = [128, 32];
/// Default camera rate [Hz] (every plant sample).
pub const DEFAULT_RATE_HZ: f64 = 1024.0;

/// How the camera is set up (the plant's camera parameters).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraSettings {
    /// Sensor size [px].
    pub width: u32,
    pub height: u32,
    /// Frames per second [Hz], at most the plant's 1024.
    pub rate_hz: f64,
    /// The built-in tracker (unused when `external`).
    pub tracker: TrackerMode,
    /// `tracker = external`: frames are drawn where the inputs `aoi_*` say and output as the
    /// Binary `image`; the plant tracks nothing (its `x_camera`, `theta_camera` stay 0).
    #[serde(default)]
    pub external: bool,
    /// Save every frame (the drawn window) as PNG here.
    pub frames_dir: Option<PathBuf>,
    /// ROI width and height [px].
    pub roi_px: [u32; 2],
    /// Draw and track each step's frames on a second thread, their reading output one
    /// communication step later (crate::camera_pipeline).
    #[serde(default)]
    pub pipelined: bool,
    /// `tracker = events`: the event camera's settings (camera_link/events.rs); None: a frame
    /// tracker.
    #[serde(default)]
    pub events: Option<EventSettings>,
}

/// The event camera of `tracker = events` (the plant's parameters `event_*`, `events_file`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventSettings {
    /// ON and OFF contrast threshold Cp = Cm [natural log of intensity] (`event_threshold`).
    pub threshold: f64,
    /// Per-pixel threshold mismatch sigma_C [log intensity] (`event_threshold_sigma`).
    pub threshold_sigma: f64,
    /// Refractory period [s] (`event_refractory`).
    pub refractory_s: f64,
    /// Photoreceptor low-pass cutoff [Hz], 0: none (`event_cutoff`).
    pub cutoff_hz: f64,
    /// Least render rate [Hz] (`event_render_rate`): each camera interval is cut into
    /// ceil(event_render_rate / camera_rate) parts, each refined adaptively.
    pub render_rate_hz: f64,
    /// The event tracker's motion model (`event_acceleration`, `event_angular_acceleration`).
    #[serde(default)]
    pub motion: MotionModel,
    /// The EVT 3.0 file of the events (`events_file`), None: none.
    pub file: Option<PathBuf>,
}

impl Default for EventSettings {
    fn default() -> Self {
        EventSettings {
            threshold: 0.2,
            threshold_sigma: 0.03,
            refractory_s: 100e-6,
            cutoff_hz: 0.0,
            render_rate_hz: DEFAULT_RATE_HZ,
            motion: MotionModel::default(),
            file: None,
        }
    }
}

impl Default for CameraSettings {
    fn default() -> Self {
        CameraSettings {
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
            rate_hz: DEFAULT_RATE_HZ,
            tracker: TrackerMode::Improved,
            external: false,
            frames_dir: None,
            roi_px: DEFAULT_ROI_PX,
            pipelined: false,
            events: None,
        }
    }
}

impl CameraSettings {
    /// Check the settings; the message names the parameter and the accepted range.
    pub fn validate(&self) -> Result<(), String> {
        let fs = 1.0 / SAMPLE_TIME;
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0 && self.rate_hz <= fs) {
            return Err(format!(
                "camera_rate = {} Hz must be in (0, {fs}] Hz (one frame per plant sample at most)",
                self.rate_hz
            ));
        }
        if self.external && self.pipelined {
            return Err(
                "tracker = external outputs each frame as the Binary image in the step \
                        that takes it; camera_pipeline = true would output it a step late: set \
                        camera_pipeline = false"
                    .into(),
            );
        }
        if let Some(e) = &self.events {
            if self.pipelined {
                return Err("tracker = events runs inline: set camera_pipeline = false".into());
            }
            if !(e.render_rate_hz.is_finite() && e.render_rate_hz > 0.0 && e.render_rate_hz <= 1e6)
            {
                return Err(format!(
                    "event_render_rate = {} Hz must be in (0, 1e6] Hz (the least render rate \
                     of the event camera)",
                    e.render_rate_hz
                ));
            }
            e.dvs().validate().map_err(|m| {
                m.replace("parameter `threshold_on`", "parameter `event_threshold`")
                    .replace(
                        "parameter `threshold_sigma`",
                        "parameter `event_threshold_sigma`",
                    )
                    .replace("parameter `refractory`", "parameter `event_refractory`")
                    .replace("parameter `cutoff`", "parameter `event_cutoff`")
            })?;
            e.motion.validate()?;
        }
        self.layout().validate()
    }

    /// The sensor and its ROI (`marths_camera::RoiLayout`).
    pub fn layout(&self) -> RoiLayout {
        RoiLayout {
            sensor: [self.width, self.height],
            roi_px: self.roi_px,
        }
    }

    /// The ROI: `roi_px` centred on the principal point ([`RoiLayout::roi`]).
    pub fn roi(&self) -> PixelRect {
        self.layout().roi()
    }

    /// The drawn window for the ROI moved by `m` ([`RoiLayout::window`]).
    pub fn window(&self, m: &RigidMotion) -> PixelRect {
        self.layout().window(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_are_checked_by_name() {
        let bad = |f: fn(&mut CameraSettings)| {
            let mut s = CameraSettings::default();
            f(&mut s);
            s.validate().unwrap_err()
        };
        assert!(bad(|s| s.rate_hz = 2048.0).contains("camera_rate"));
        assert!(bad(|s| s.rate_hz = f64::NAN).contains("camera_rate"));
        assert!(bad(|s| s.width = 4).contains("camera_width"));
        assert!(bad(|s| s.roi_px = [316, 32]).contains("roi_width"));
        assert!(bad(|s| s.roi_px = [64, 4]).contains("roi_height"));
        assert!(bad(|s| s.roi_px = [64, 300]).contains("roi_height"));
        assert!(bad(|s| {
            s.external = true;
            s.pipelined = true
        })
        .contains("camera_pipeline = false"));
        let bad_motion = |a: f64, alpha: f64| {
            let mut s = CameraSettings {
                events: Some(EventSettings::default()),
                ..CameraSettings::default()
            };
            s.events.as_mut().unwrap().motion = MotionModel {
                acceleration: a,
                angular_acceleration: alpha,
            };
            s.validate().unwrap_err()
        };
        assert!(bad_motion(f64::INFINITY, 1.0).starts_with("event_acceleration = inf m/s^2"));
        assert!(bad_motion(0.0, 3.0).contains("set both above 0"));
        CameraSettings::default().validate().unwrap();
    }
}
