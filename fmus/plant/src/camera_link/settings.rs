//! The camera's parameters as the plant FMU takes them (`camera_width`, `camera_height`,
//! `camera_rate`, `tracker`, `frames_dir`, `roi_width`, `roi_height`, `camera_pipeline`), their
//! checks and the region of interest they define.

use std::path::PathBuf;

use marths_camera::lucas_kanade::IC_MARGIN;
use marths_camera::{PixelRect, TrackerMode};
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
    pub tracker: TrackerMode,
    /// Save every frame (the drawn window) as PNG here.
    pub frames_dir: Option<PathBuf>,
    /// ROI width and height [px].
    pub roi_px: [u32; 2],
    /// Draw and track each step's frames on a second thread, their reading output one
    /// communication step later (crate::camera_pipeline).
    #[serde(default)]
    pub pipelined: bool,
}

impl Default for CameraSettings {
    fn default() -> Self {
        CameraSettings {
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
            rate_hz: DEFAULT_RATE_HZ,
            tracker: TrackerMode::Improved,
            frames_dir: None,
            roi_px: DEFAULT_ROI_PX,
            pipelined: false,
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
        if !(16..=16384).contains(&self.width) || !(16..=16384).contains(&self.height) {
            return Err(format!(
                "camera_width x camera_height = {} x {} px must be 16..16384 px on each side",
                self.width, self.height
            ));
        }
        for (name, roi, side) in [
            ("roi_width", self.roi_px[0], self.width),
            ("roi_height", self.roi_px[1], self.height),
        ] {
            let most = side.saturating_sub(2 * IC_MARGIN + 2);
            if roi < 8 || roi > most {
                return Err(format!(
                    "{name} = {roi} px must be in 8..={most} px for a {} x {} px camera (the ROI \
                     and the tracker's {IC_MARGIN} px border must lie inside the picture): \
                     shrink {name} or enlarge the camera",
                    self.width, self.height
                ));
            }
        }
        Ok(())
    }

    /// The ROI: `roi_px` centred on the principal point.
    pub fn roi(&self) -> PixelRect {
        PixelRect::centred(
            (self.width as f64 - 1.0) / 2.0,
            (self.height as f64 - 1.0) / 2.0,
            self.roi_px[0],
            self.roi_px[1],
        )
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
        CameraSettings::default().validate().unwrap();
    }
}
