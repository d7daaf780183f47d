//! The render window: the part of the sensor that is drawn and read back each frame.
//!
//! The window is the ROI grown by [`WINDOW_MARGIN_PX`] on each side (at most the sensor),
//! centred on where the ROI is predicted to be and shifted inside the sensor. The prediction
//! ([`predicted_motion`]) is the tracker's own starting guess: the improved tracker aligns the
//! moving ROI, so its window follows the last image motion extrapolated at constant velocity,
//! `m_pred = 2 m[j-1] - m[j-2]` (each of tx, ty, phi); `seed-lk` measures the flow through the
//! fixed ROI, so its window stays on it. The margin holds the rotated ROI (half the ROI width
//! times |phi|), one pixel for the bilinear samples and one for the rounding of the window's
//! origin and the prediction error; a larger turn of the coupler is a clear error that names
//! `roi_width`.

use marths_camera::{PixelRect, RigidMotion, TrackerMode};

use super::settings::CameraSettings;

/// Border drawn around the predicted ROI [px] (module doc): for the default 128 px wide ROI it
/// holds a turn of the coupler of (5 - 1 - 1) / 64 = 0.047 rad (the El Centro x0.8 loop turns
/// it by 0.016 rad), one pixel for the bilinear samples and one for the rounding of the
/// window's origin and the prediction error.
pub const WINDOW_MARGIN_PX: u32 = 5;

impl CameraSettings {
    /// The drawn window for the ROI moved by `m`: the ROI grown by [`WINDOW_MARGIN_PX`] on
    /// each side (at most the sensor), centred on the moved ROI, shifted inside the sensor.
    pub fn window(&self, m: &RigidMotion) -> PixelRect {
        let r = self.roi();
        let (w, h) = (
            (r.width + 2 * WINDOW_MARGIN_PX).min(self.width),
            (r.height + 2 * WINDOW_MARGIN_PX).min(self.height),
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
            x: origin(cx + m.tx, w, self.width),
            y: origin(cy + m.ty, h, self.height),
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
            let s = CameraSettings {
                width: w,
                height: h,
                roi_px: [r, r / 2],
                ..CameraSettings::default()
            };
            let full = PixelRect {
                x: 0,
                y: 0,
                width: w,
                height: h,
            };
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
}
