//! The camera in the loop of `mode = virtual` (BENCHMARK.md "The seed study's virtual-realistic
//! experimental substructure" (camera) and "The seed study's tracker"): each camera frame the
//! bay's bodies are drawn at their poses by `marths-camera`, the tracker aligns the region of
//! interest on the coupler's speckled face and reports the node's displacement and rotation.
//!
//! Geometry (the seed study's camera, `CameraParams::seed`): the optical axis is normal to the
//! coupler face, 375 mm in front of it, aimed at the face point [`AIM_OFFSET_M`] to the right of
//! joint 7 at rest (on the plate, clear of the column in front of the node and of the actuator
//! rods); seed intrinsics (f = 923.365 / 923.802 px, principal point at the image centre,
//! Brown-Conrady k1 = -0.008, k2 = 0.074) at every sensor size, so a pixel is 0.406 mm on the
//! face whatever `camera_width` x `camera_height`. The ROI (`roi_size` px square) is centred on
//! the principal point; the tracker's anchor is joint 7's pixel, so the rigid image motion of the
//! ROI is carried to the node (`marths_camera::Tracker::to_metric`: `x = Z (n(a').x - n(a).x)`,
//! Z = 375 mm, n the undistorted normalised coordinates; theta from the turn of the ROI). The
//! tracker converts pixels with the renderer's own lens (an exact calibration; the crate's
//! virtual Zhang calibration recovers it within 0.1 %).
//!
//! Speed: only the render window ([`WINDOW_MARGIN_PX`] around the ROI, clipped to the sensor)
//! is drawn and read back, and only the boxes whose image can reach that window are sent to the
//! renderer (the coupler, in the default view). The scene buffer is reused frame after frame.
//!
//! Timing: frame `j` is taken at the first plant sample `k` with `k >= j fs / camera_rate`
//! (fs = 1024 Hz), from the poses at the end of that sample, and its reading is output in the
//! same communication step (no delay at `camera_rate` = 1024 Hz; a zero-order hold between
//! frames at lower rates). The reference frame (frame 0, reading 0) is the bay at rest,
//! rendered when the camera is built.

use std::path::PathBuf;

use marths_camera::lucas_kanade::IC_MARGIN;
use marths_camera::{
    Calibration, Camera, CameraError, CameraParams, Material, PixelRect, SceneBox, Tracker,
    TrackerMode,
};
use marths_core::identified_plant::SAMPLE_TIME;
use nalgebra::{Isometry3, Point2, Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::virtual_bay::{BodyKind, BodyPose};

/// Horizontal distance from joint 7 to the face point the camera is aimed at [m].
pub const AIM_OFFSET_M: f64 = 0.12;
/// Border drawn around the ROI [px]: the ROI may move this far minus the tracker's own border
/// (3 px) before it leaves the drawn window (37 px = 15 mm on the face).
pub const WINDOW_MARGIN_PX: u32 = 40;
/// Default sensor and ROI size [px].
pub const DEFAULT_WIDTH: u32 = 320;
pub const DEFAULT_HEIGHT: u32 = 240;
pub const DEFAULT_ROI_PX: u32 = 96;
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
    /// Side of the square ROI [px].
    pub roi_px: u32,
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
        let side = self.width.min(self.height);
        if !(16..=16384).contains(&self.width) || !(16..=16384).contains(&self.height) {
            return Err(format!(
                "camera_width x camera_height = {} x {} px must be 16..16384 px on each side",
                self.width, self.height
            ));
        }
        let most = side.saturating_sub(2 * IC_MARGIN + 2);
        if self.roi_px < 8 || self.roi_px > most {
            return Err(format!(
                "roi_size = {} px must be in 8..={most} px for a {} x {} px camera (the ROI and \
                 the tracker's {IC_MARGIN} px border must lie inside the picture): shrink \
                 roi_size or enlarge the camera",
                self.roi_px, self.width, self.height
            ));
        }
        Ok(())
    }

    /// The ROI: `roi_px` square centred on the principal point.
    pub fn roi(&self) -> PixelRect {
        PixelRect::centred(
            (self.width as f64 - 1.0) / 2.0,
            (self.height as f64 - 1.0) / 2.0,
            self.roi_px,
            self.roi_px,
        )
    }

    /// The drawn window: the ROI grown by [`WINDOW_MARGIN_PX`], clipped to the sensor.
    pub fn window(&self) -> PixelRect {
        let r = self.roi();
        let x = r.x.saturating_sub(WINDOW_MARGIN_PX);
        let y = r.y.saturating_sub(WINDOW_MARGIN_PX);
        PixelRect {
            x,
            y,
            width: (r.x + r.width + WINDOW_MARGIN_PX).min(self.width) - x,
            height: (r.y + r.height + WINDOW_MARGIN_PX).min(self.height) - y,
        }
    }

    /// True when a frame is taken at plant sample `k` (k >= 1; module doc).
    pub fn due(&self, k: u64) -> bool {
        let fs = 1.0 / SAMPLE_TIME;
        if self.rate_hz >= fs {
            return k >= 1;
        }
        let frames = |k: u64| (k as f64 * self.rate_hz / fs + 1e-9).floor();
        k >= 1 && frames(k) > frames(k - 1)
    }
}

/// What the camera reports after a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CameraReading {
    /// Node displacement [m] and counterclockwise rotation [rad] since the reference frame.
    pub x: f64,
    pub theta: f64,
    /// Frames since the reference.
    pub frame: i32,
}

/// The camera, its tracker and the scene buffer (GPU state: neither cloned nor serialized).
pub struct CameraLink {
    settings: CameraSettings,
    camera: Camera,
    tracker: Tracker,
    scene: Vec<SceneBox>,
    reading: CameraReading,
}

impl std::fmt::Debug for CameraLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CameraLink")
            .field("settings", &self.settings)
            .field("adapter", &self.camera.adapter())
            .field("reading", &self.reading)
            .finish_non_exhaustive()
    }
}

fn camera_error(e: CameraError) -> String {
    match e {
        CameraError::NoAdapter { .. } | CameraError::Adapter { .. } => format!(
            "virtual camera: {e}; or run the virtual plant without the camera (parameter camera = false)"
        ),
        e => format!("virtual camera: {e}"),
    }
}

/// World from box of a drawn body (the bay is planar: a turn about +z).
fn box_of(p: &BodyPose) -> SceneBox {
    let h = p.half_extents;
    let material = match p.kind {
        BodyKind::Coupler => Material::Speckle {
            dark: 0.1,
            bright: 0.95,
            offset: [0.0, 0.0],
        },
        BodyKind::ActuatorRod => Material::Plain { albedo: 0.35 },
        _ => Material::Plain { albedo: 0.6 },
    };
    SceneBox::planar(
        Vector3::new(2.0 * h[0], 2.0 * h[1], 2.0 * h[2]),
        Point3::new(p.translation[0], p.translation[1], p.translation[2]),
        p.angle,
        material,
    )
}

/// Joint 7 on the coupler's face, world [m]: the plate's centre minus half its width along its
/// axis (the plate runs from the node towards +x, state.rs / params.rs of the bay).
fn node_on_face(coupler: &BodyPose) -> Point3<f64> {
    let (s, c) = coupler.angle.sin_cos();
    let w = coupler.half_extents[0];
    let t = coupler.translation;
    Point3::new(t[0] - c * w, t[1] - s * w, t[2] + coupler.half_extents[2])
}

/// True unless every corner of the box projects (pinhole, no distortion) outside `window`
/// grown by 4 px (the seed lens moves pixels near the window by well under 1 px); a box with a
/// corner behind the camera is kept.
fn may_reach(
    b: &SceneBox,
    cam: &Isometry3<f64>,
    k: &marths_camera::Intrinsics,
    w: &PixelRect,
) -> bool {
    let (mut lo, mut hi) = (
        Point2::new(f64::INFINITY, f64::INFINITY),
        Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for corner in 0..8 {
        let sign = |bit: usize| if corner >> bit & 1 == 1 { 0.5 } else { -0.5 };
        let local = Point3::new(sign(0) * b.size.x, sign(1) * b.size.y, sign(2) * b.size.z);
        let p = cam * (b.pose * local);
        if p.z <= 1e-3 {
            return true;
        }
        let (u, v) = (k.fx * p.x / p.z + k.cx, k.fy * p.y / p.z + k.cy);
        lo = Point2::new(lo.x.min(u), lo.y.min(v));
        hi = Point2::new(hi.x.max(u), hi.y.max(v));
    }
    let m = 4.0;
    hi.x >= w.x as f64 - m
        && lo.x <= (w.x + w.width) as f64 + m
        && hi.y >= w.y as f64 - m
        && lo.y <= (w.y + w.height) as f64 + m
}

impl CameraLink {
    /// Open the graphics adapter, aim the camera at the coupler of the bay at rest (`rest`:
    /// its poses) and take the reference frame.
    pub fn new(settings: &CameraSettings, rest: &[BodyPose]) -> Result<CameraLink, String> {
        settings.validate()?;
        let coupler = rest
            .iter()
            .find(|p| p.kind == BodyKind::Coupler)
            .ok_or("virtual camera: the bay has no coupler to look at")?;
        let node = node_on_face(coupler);
        let aim = node + Vector3::new(AIM_OFFSET_M, 0.0, 0.0);
        let mut params = CameraParams::seed(settings.width, settings.height, aim);
        params.window = Some(settings.window());
        params.png_dir = settings.frames_dir.clone();
        let calibration = Calibration {
            intrinsics: params.intrinsics,
            distance_m: marths_camera::camera::SEED_DISTANCE_M,
        };
        let anchor = params
            .intrinsics
            .project(&(params.camera_from_world * node));
        let camera = Camera::new(params).map_err(camera_error)?;
        let tracker = Tracker::new(settings.tracker, settings.roi(), calibration)
            .map_err(camera_error)?
            .with_anchor(anchor);
        let mut link = CameraLink {
            settings: settings.clone(),
            camera,
            tracker,
            scene: Vec::with_capacity(rest.len()),
            reading: CameraReading::default(),
        };
        let reference = link.capture(rest)?;
        debug_assert_eq!(reference, CameraReading::default());
        Ok(link)
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &CameraSettings {
        &self.settings
    }

    /// Adapter in use (name, backend, device type).
    pub fn adapter(&self) -> &str {
        self.camera.adapter()
    }

    /// The last reading.
    pub fn reading(&self) -> CameraReading {
        self.reading
    }

    /// Draw the bodies at `poses`, track the ROI and return the reading.
    pub fn capture(&mut self, poses: &[BodyPose]) -> Result<CameraReading, String> {
        let params = self.camera.params();
        let (cam, k, window) = (
            params.camera_from_world,
            params.intrinsics,
            params.window.unwrap_or(PixelRect {
                x: 0,
                y: 0,
                width: params.width,
                height: params.height,
            }),
        );
        self.scene.clear();
        self.scene.extend(
            poses
                .iter()
                .map(box_of)
                .filter(|b| may_reach(b, &cam, &k, &window)),
        );
        let frame = self.camera.render(&self.scene).map_err(camera_error)?;
        let m = self.tracker.track(frame).map_err(|e| {
            format!(
                "{} (the coupler moved more than the drawn window allows, {} px around the ROI, \
                 or the ROI is off the speckled face: reduce the motion or roi_size)",
                camera_error(e),
                WINDOW_MARGIN_PX
            )
        })?;
        self.reading = CameraReading {
            x: m.x_m,
            theta: m.theta_rad,
            frame: i32::try_from(frame.index).unwrap_or(i32::MAX),
        };
        Ok(self.reading)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_due_at_the_camera_rate() {
        let at = |rate: f64| {
            let s = CameraSettings {
                rate_hz: rate,
                ..CameraSettings::default()
            };
            (1..=1024).filter(|&k| s.due(k)).count()
        };
        assert_eq!(at(1024.0), 1024);
        assert_eq!(at(512.0), 512);
        assert_eq!(at(100.0), 100);
        assert_eq!(at(1.0), 1);
    }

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
        assert!(bad(|s| s.roi_px = 300).contains("roi_size"));
        assert!(bad(|s| s.roi_px = 4).contains("roi_size"));
        CameraSettings::default().validate().unwrap();
    }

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
                roi_px: r,
                ..CameraSettings::default()
            };
            let full = PixelRect {
                x: 0,
                y: 0,
                width: w,
                height: h,
            };
            assert!(s.window().contains(&s.roi()), "{s:?}");
            assert!(full.contains(&s.window()), "{s:?}");
        }
    }
}
