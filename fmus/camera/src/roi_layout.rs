//! Where the region of interest lies on the sensor and which window around it is drawn and read
//! back each frame: the one rule the plant's built-in tracker and the tracker FMU share
//! (docs/MODEL.md "Tracker").
//!
//! The ROI is `roi_px` centred on the sensor's centre `((W - 1) / 2, (H - 1) / 2)` (the
//! principal point of the renderer's lens). The window is the ROI grown by
//! [`WINDOW_MARGIN_PX`] on each side (at most the sensor), centred on where the ROI is
//! predicted to be and shifted inside the sensor. The prediction ([`predicted_motion`]) is the
//! tracker's own starting guess: the improved tracker aligns the moving ROI, so its window
//! follows the last image motion extrapolated at constant velocity,
//! `m_pred = 2 m[j-1] - m[j-2]` (each of tx, ty, phi); `seed-lk` measures the flow through the
//! fixed ROI, so its window stays on it. The margin holds the rotated ROI (half the ROI width
//! times |phi|), one pixel for the bilinear samples and one for the rounding of the window's
//! origin and the prediction error; a larger turn of the coupler is a clear error that names
//! `roi_width`.

use serde::{Deserialize, Serialize};

use crate::frame::PixelRect;
use crate::lucas_kanade::{RigidMotion, IC_MARGIN};
use crate::tracker::TrackerMode;

/// Border drawn around the predicted ROI [px] (module doc): for the default 128 px wide ROI it
/// holds a turn of the coupler of (5 - 1 - 1) / 64 = 0.047 rad (the El Centro x0.8 loop turns
/// it by 0.016 rad), one pixel for the bilinear samples and one for the rounding of the
/// window's origin and the prediction error.
pub const WINDOW_MARGIN_PX: u32 = 5;

/// A sensor and the size of its centred ROI.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RoiLayout {
    /// Sensor width and height [px] (`camera_width`, `camera_height`).
    pub sensor: [u32; 2],
    /// ROI width and height [px] (`roi_width`, `roi_height`).
    pub roi_px: [u32; 2],
}

impl RoiLayout {
    /// Check the sizes; the message names the parameter and the accepted range.
    pub fn validate(&self) -> Result<(), String> {
        let [width, height] = self.sensor;
        if !(16..=16384).contains(&width) || !(16..=16384).contains(&height) {
            return Err(format!(
                "camera_width x camera_height = {width} x {height} px must be 16..16384 px on \
                 each side"
            ));
        }
        for (name, roi, side) in [
            ("roi_width", self.roi_px[0], width),
            ("roi_height", self.roi_px[1], height),
        ] {
            let most = side.saturating_sub(2 * IC_MARGIN + 2);
            if roi < 8 || roi > most {
                return Err(format!(
                    "{name} = {roi} px must be in 8..={most} px for a {width} x {height} px \
                     camera (the ROI and the tracker's {IC_MARGIN} px border must lie inside \
                     the picture): shrink {name} or enlarge the camera"
                ));
            }
        }
        Ok(())
    }

    /// The ROI: `roi_px` centred on the sensor's centre.
    pub fn roi(&self) -> PixelRect {
        PixelRect::centred(
            (self.sensor[0] as f64 - 1.0) / 2.0,
            (self.sensor[1] as f64 - 1.0) / 2.0,
            self.roi_px[0],
            self.roi_px[1],
        )
    }

    /// The whole sensor.
    pub fn sensor_rect(&self) -> PixelRect {
        PixelRect {
            x: 0,
            y: 0,
            width: self.sensor[0],
            height: self.sensor[1],
        }
    }

    /// The drawn window for the ROI moved by `m`: the ROI grown by [`WINDOW_MARGIN_PX`] on
    /// each side (at most the sensor), centred on the moved ROI, shifted inside the sensor.
    pub fn window(&self, m: &RigidMotion) -> PixelRect {
        let r = self.roi();
        let [width, height] = self.sensor;
        let (w, h) = (
            (r.width + 2 * WINDOW_MARGIN_PX).min(width),
            (r.height + 2 * WINDOW_MARGIN_PX).min(height),
        );
        let (cx, cy) = r.centre();
        let origin = |c: f64, size: u32, full: u32| {
            let o = (c - (size as f64 - 1.0) / 2.0).round();
            if o.is_finite() {
                o.clamp(0.0, (full - size) as f64) as u32
            } else {
                0
            }
        };
        PixelRect {
            x: origin(cx + m.tx, w, width),
            y: origin(cy + m.ty, h, height),
            width: w,
            height: h,
        }
    }

    /// The largest turn of the coupler [rad] the window's margin holds (module doc).
    pub fn largest_turn_rad(&self) -> f64 {
        (WINDOW_MARGIN_PX as f64 - 2.0) / (0.5 * self.roi_px[0] as f64)
    }
}

/// Where the ROI is expected in the next frame, from its image motion in the last two frames
/// `[m0, m1]` (module doc).
pub fn predicted_motion(tracker: TrackerMode, [m0, m1]: [RigidMotion; 2]) -> RigidMotion {
    match tracker {
        TrackerMode::Improved => RigidMotion {
            tx: 2.0 * m1.tx - m0.tx,
            ty: 2.0 * m1.ty - m0.ty,
            phi: 2.0 * m1.phi - m0.phi,
        },
        TrackerMode::SeedLk => RigidMotion::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_holds_the_roi_inside_the_sensor() {
        for (w, h, r) in [
            (320, 240, 96),
            (640, 480, 96),
            (160, 120, 100),
            (64, 64, 48),
        ] {
            let s = RoiLayout {
                sensor: [w, h],
                roi_px: [r, r / 2],
            };
            let full = s.sensor_rect();
            assert!(
                s.window(&RigidMotion::default()).contains(&s.roi()),
                "{s:?}"
            );
            for (tx, ty) in [(0.0, 0.0), (7.3, -2.6), (-400.0, 900.0), (f64::NAN, 0.0)] {
                let m = RigidMotion { tx, ty, phi: 0.0 };
                let win = s.window(&m);
                assert!(full.contains(&win), "{s:?} {m:?}: {win:?}");
                let moved = PixelRect {
                    x: (s.roi().x as f64 + tx) as u32,
                    y: (s.roi().y as f64 + ty) as u32,
                    ..s.roi()
                };
                if full.contains(&moved) && tx.abs() < 100.0 && w >= 320 {
                    assert!(win.contains(&moved), "{s:?} {m:?}: {win:?} {moved:?}");
                }
            }
        }
    }

    #[test]
    fn sizes_are_checked_by_name() {
        let bad = |sensor, roi_px| RoiLayout { sensor, roi_px }.validate().unwrap_err();
        assert!(bad([4, 240], [64, 32]).contains("camera_width"));
        assert!(bad([320, 240], [316, 32]).contains("roi_width"));
        assert!(bad([320, 240], [64, 4]).contains("roi_height"));
        assert!(bad([320, 240], [64, 300]).contains("roi_height"));
        RoiLayout {
            sensor: [320, 240],
            roi_px: [128, 32],
        }
        .validate()
        .unwrap();
    }
}
