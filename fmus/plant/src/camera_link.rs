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
//! face whatever `camera_width` x `camera_height`. The ROI (`roi_width` x `roi_height`) is
//! centred on the principal point. The tracker measures the face point under the ROI's centre
//! and the turn (`marths_camera::Tracker::to_metric`: `x_c = Z (n(c').x - n(c).x)`, Z = 375 mm,
//! n the undistorted normalised coordinates; theta from the turn of the ROI), and the plate is
//! rigid, so the node follows from the rest offset `d` of that point from joint 7 (metres on the
//! face, from the ROI centre's pixel through the lens):
//!
//! `x_node = x_c - [(R(theta) - I) d].x = x_c + (1 - cos theta) d_x + sin theta d_y`.
//!
//! (Carrying the ROI's image motion to the node's pixel instead would misread x by the lens's
//! change of scale between the two pixels: -0.15 % at 295 px from the centre.) The tracker
//! converts pixels with the renderer's own lens (an exact calibration; the crate's virtual
//! Zhang calibration recovers it within 0.1 %).
//!
//! Speed: only a render window [`WINDOW_MARGIN_PX`] larger than the ROI on each side is drawn
//! and read back, and for the improved tracker (which aligns the moving ROI; `seed-lk` measures
//! the flow through the fixed ROI, its window stays put) it follows the ROI: before each frame
//! it is centred on where the ROI is
//! predicted to be (the last image motion extrapolated at constant velocity, the tracker's own
//! starting guess), so the window stays small however far the coupler moves. The margin holds
//! the rotated ROI (64 px x |phi| for the default ROI), the bilinear sampling's pixel and the
//! prediction error (hundredths of a pixel at 1024 Hz); a larger turn is a clear error. Only
//! the boxes whose image can reach the window are sent to the renderer, and the coupler (292 x 305 mm, some 1900 triangles
//! once tessellated for the lens) is drawn as the patch of it the window sees: a box of the
//! plate's thickness, of fixed size (the window's footprint on the face plus 4 mm), centred on
//! the plate point seen at the window's centre and kept inside the plate, with the speckle
//! offset by the patch's centre so the pattern stays the plate's (`uv` is the box-local face
//! position: `uv_patch + c = uv_plate`). The scene buffer is reused frame after frame. The PNG
//! of `frames_dir` is that window.
//!
//! Timing: frame `j` is taken at the instant `j / camera_rate` (the plant cuts its step there,
//! `marths_core::sample_clock`), from the poses at that instant, and its reading is output in
//! the same communication step (no delay at `camera_rate` = 1024 Hz; a zero-order hold between
//! frames), or one communication step later with `camera_pipeline` (crate::camera_pipeline). The reference frame (frame 0, reading 0) is the bay at rest,
//! rendered when the camera is built.
//!
//! Figures (El Centro x0.8, 41.18 s at 1024 Hz, improved controller, camera feedback, nominal
//! plant; 2-core machine without a GPU, Mesa llvmpipe, shared with other builds, load 3-4):
//! `XDG_RUNTIME_DIR=/tmp target/release/marths run --plant virtual --feedback camera
//! --set controller.mode=improved --trials 1 [--set plant.camera_width=640
//! --set plant.camera_height=480]`: tracker normalised RMSE 0.0057 % (x) / 0.075 % (theta),
//! delay 0 samples, J2 1.39 % / 0.71 %, 1.7x real time at 320x240 and 1.8x at 640x480 (2.0x
//! and 2.1x with `LP_NUM_THREADS=0`: llvmpipe rasterizing on the calling thread suits a window
//! this small); `seed-lk`: 3.9 % / 6.9 %. `cargo bench -p plant --bench virtual_plant`: one
//! step 76 us without the camera, 590 us with it.

use std::path::PathBuf;

use marths_camera::lucas_kanade::IC_MARGIN;
use marths_camera::{
    Calibration, Camera, CameraError, CameraParams, Material, PixelRect, RigidMotion, SceneBox,
    Tracker, TrackerMemory, TrackerMode,
};
use marths_core::identified_plant::SAMPLE_TIME;
use nalgebra::{Isometry3, Point2, Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::virtual_bay::{BodyKind, BodyPose};

/// Horizontal distance from joint 7 to the face point the camera is aimed at [m].
pub const AIM_OFFSET_M: f64 = 0.12;
/// Border drawn around the predicted ROI [px] (module doc): for the default 128 px wide ROI it
/// holds a turn of the coupler of (5 - 1 - 1) / 64 = 0.047 rad (the El Centro x0.8 loop turns
/// it by 0.016 rad), one pixel for the bilinear samples and one for the rounding of the
/// window's origin and the prediction error.
pub const WINDOW_MARGIN_PX: u32 = 5;
/// Margin of the coupler patch beyond the window's footprint on the face [m].
const PATCH_MARGIN_M: f64 = 0.004;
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
}

/// What the camera reports after a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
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
    /// Image motion of the ROI in the last two frames (the window's prediction).
    motion: [RigidMotion; 2],
    /// Half size of the coupler patch [m] (fixed: one mesh in the renderer).
    patch_half: [f64; 2],
    /// The face point under the ROI's centre from joint 7, at rest [m] (module doc).
    offset: [f64; 2],
    /// The bodies at rest (the reference frame's poses).
    rest: Vec<BodyPose>,
}

/// What the camera carries from one frame to the next (the part of the plant's FMU state that
/// is the camera's): the last reading, the last two image motions (the window's prediction)
/// and the tracker's memory. Given to a camera built with the same settings for the same bay
/// at rest, it takes the next frames exactly as the camera it came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraMemory {
    reading: CameraReading,
    motion: [RigidMotion; 2],
    tracker: TrackerMemory,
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

/// Speckle of the coupler face: `offset` [m] is the box centre in the plate's frame.
fn coupler_speckle(offset: [f64; 2]) -> Material {
    Material::Speckle {
        dark: 0.1,
        bright: 0.95,
        offset: [offset[0] as f32, offset[1] as f32],
    }
}

/// World from box of a drawn body (the bay is planar: a turn about +z).
fn box_of(p: &BodyPose) -> SceneBox {
    let h = p.half_extents;
    let material = match p.kind {
        BodyKind::Coupler => coupler_speckle([0.0, 0.0]),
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

/// The part of the coupler `plate` that the window centred at pixel `centre` sees: a box of
/// half size `half` [m] (at most the plate's) centred on the plate point seen at `centre`,
/// moved inside the plate (module doc).
fn coupler_patch(
    plate: &SceneBox,
    half: [f64; 2],
    centre: Point2<f64>,
    cam: &Isometry3<f64>,
    k: &marths_camera::Intrinsics,
) -> SceneBox {
    // the face is normal to the optical axis, 375 mm before the camera
    let n = k.undistort(centre);
    let z = marths_camera::camera::SEED_DISTANCE_M;
    let world = cam.inverse() * Point3::new(n.x * z, n.y * z, z);
    let local = plate.pose.inverse() * world;
    let c = [0, 1].map(|i| {
        let room = plate.size[i] / 2.0 - half[i];
        if local[i].is_finite() {
            local[i].clamp(-room, room)
        } else {
            0.0
        }
    });
    SceneBox {
        size: Vector3::new(2.0 * half[0], 2.0 * half[1], plate.size.z),
        pose: plate.pose * nalgebra::Translation3::new(c[0], c[1], 0.0),
        material: coupler_speckle(c),
    }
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
        params.window = Some(settings.window(&RigidMotion::default()));
        params.png_dir = settings.frames_dir.clone();
        let calibration = Calibration {
            intrinsics: params.intrinsics,
            distance_m: marths_camera::camera::SEED_DISTANCE_M,
        };
        // the face point under the ROI's centre at rest, from joint 7 (module doc)
        let (cx, cy) = settings.roi().centre();
        let n = params.intrinsics.undistort(Point2::new(cx, cy));
        let z = marths_camera::camera::SEED_DISTANCE_M;
        let seen = params.camera_from_world.inverse() * Point3::new(n.x * z, n.y * z, z);
        let offset = [seen.x - node.x, seen.y - node.y];
        // the window's footprint on the face: its half diagonal, metres at 375 mm
        let win = settings.window(&RigidMotion::default());
        let half_diag = 0.5 * (win.width as f64).hypot(win.height as f64);
        let metres = half_diag * marths_camera::camera::SEED_DISTANCE_M / params.intrinsics.fx;
        let h = coupler.half_extents;
        let patch_half = [0, 1].map(|i| (metres + PATCH_MARGIN_M).min(h[i]));
        let camera = Camera::new(params).map_err(camera_error)?;
        let tracker =
            Tracker::new(settings.tracker, settings.roi(), calibration).map_err(camera_error)?;
        let mut link = CameraLink {
            settings: settings.clone(),
            camera,
            tracker,
            scene: Vec::with_capacity(rest.len()),
            reading: CameraReading::default(),
            motion: [RigidMotion::default(); 2],
            patch_half,
            offset,
            rest: rest.to_vec(),
        };
        let reference = link.take(rest)?;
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

    /// Take the next frame of the bodies at `poses`: draw them in the window around the
    /// predicted ROI, track the ROI and return the reading.
    pub fn capture(&mut self, poses: &[BodyPose]) -> Result<CameraReading, String> {
        let mut r = self.take(poses)?;
        r.frame = self.reading.frame.saturating_add(1);
        self.reading = r;
        Ok(r)
    }

    /// Whether this camera was built with `settings` for the bay at rest in `rest` (so that a
    /// [`CameraMemory`] of such a camera fits it).
    pub fn fits(&self, settings: &CameraSettings, rest: &[BodyPose]) -> bool {
        self.settings == *settings && self.rest == rest
    }

    /// What it carries to the next frame (see [`CameraMemory`]).
    pub fn memory(&self) -> CameraMemory {
        CameraMemory {
            reading: self.reading,
            motion: self.motion,
            tracker: self.tracker.memory(),
        }
    }

    /// Take up `memory` from a camera that [`CameraLink::fits`] the same settings and bay.
    pub fn set_memory(&mut self, memory: &CameraMemory) -> Result<(), String> {
        self.tracker
            .set_memory(&memory.tracker)
            .map_err(camera_error)?;
        self.reading = memory.reading;
        self.motion = memory.motion;
        Ok(())
    }

    /// Draw and track one frame (module doc); the reading's frame count is the caller's.
    fn take(&mut self, poses: &[BodyPose]) -> Result<CameraReading, String> {
        // the improved tracker aligns the moving ROI: the window follows it; seed-lk measures
        // the flow through the fixed ROI: the window stays on it
        let [m0, m1] = self.motion;
        let predicted = match self.settings.tracker {
            TrackerMode::Improved => RigidMotion {
                tx: 2.0 * m1.tx - m0.tx,
                ty: 2.0 * m1.ty - m0.ty,
                phi: 2.0 * m1.phi - m0.phi,
            },
            TrackerMode::SeedLk => RigidMotion::default(),
        };
        let window = self.settings.window(&predicted);
        self.camera
            .move_window(window.x, window.y)
            .map_err(camera_error)?;
        let params = self.camera.params();
        let (cam, k) = (params.camera_from_world, params.intrinsics);
        let (cx, cy) = window.centre();
        let (half, centre) = (self.patch_half, Point2::new(cx, cy));
        self.scene.clear();
        self.scene.extend(
            poses
                .iter()
                .map(|p| match p.kind {
                    BodyKind::Coupler => coupler_patch(&box_of(p), half, centre, &cam, &k),
                    _ => box_of(p),
                })
                .filter(|b| may_reach(b, &cam, &k, &window)),
        );
        let frame = self.camera.render(&self.scene).map_err(camera_error)?;
        let m = self.tracker.track(frame).map_err(|e| {
            format!(
                "{} (the ROI left the picture or the speckled face, or the coupler turned more \
                 than the drawn window's {WINDOW_MARGIN_PX} px margin holds, about {:.3} rad: \
                 reduce the motion or roi_size)",
                camera_error(e),
                (WINDOW_MARGIN_PX as f64 - 2.0) / (0.5 * self.settings.roi_px[0] as f64)
            )
        })?;
        self.motion = [m1, m.motion];
        let (s, c) = m.theta_rad.sin_cos();
        let [dx, dy] = self.offset;
        Ok(CameraReading {
            x: m.x_m + (1.0 - c) * dx + s * dy,
            theta: m.theta_rad,
            frame: self.reading.frame,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The coupler patch draws the very pixels the whole plate draws in the window (needs a
    /// graphics adapter, like the camera-loop tests).
    #[test]
    fn the_coupler_patch_looks_like_the_whole_plate() {
        if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
            std::env::set_var("XDG_RUNTIME_DIR", "/tmp");
        }
        let s = CameraSettings::default();
        let plate = SceneBox::planar(
            Vector3::new(0.2921, 0.3048, 0.0127),
            Point3::new(0.02, -0.01, 0.0),
            0.02,
            coupler_speckle([0.0, 0.0]),
        );
        let mut p = CameraParams::seed(s.width, s.height, Point3::new(0.0, 0.0, 0.00635));
        let moved = RigidMotion {
            tx: 3.3,
            ty: -1.2,
            phi: 0.0,
        };
        let window = s.window(&moved);
        p.window = Some(window);
        let (cam, k) = (p.camera_from_world, p.intrinsics);
        let mut camera = Camera::new(p).expect("a graphics adapter (see the camera-loop tests)");
        let whole = camera.render(&[plate]).unwrap().pixels.clone();
        let (cx, cy) = window.centre();
        let patch = coupler_patch(&plate, [0.03, 0.03], Point2::new(cx, cy), &cam, &k);
        assert!(patch.size.x < 0.1 && patch.size.y < 0.1, "{patch:?}");
        let part = camera.render(&[patch]).unwrap().pixels.clone();
        let worst = whole
            .iter()
            .zip(&part)
            .map(|(a, b)| (*a as i32 - *b as i32).abs())
            .max()
            .unwrap();
        let mean = whole
            .iter()
            .zip(&part)
            .map(|(a, b)| (*a as f64 - *b as f64).abs())
            .sum::<f64>()
            / whole.len() as f64;
        println!("patch vs whole plate: largest difference {worst} grey levels, mean {mean:.4}");
        assert!(worst <= 1 && mean < 0.05, "{worst} {mean}");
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
        assert!(bad(|s| s.roi_px = [316, 32]).contains("roi_width"));
        assert!(bad(|s| s.roi_px = [64, 4]).contains("roi_height"));
        assert!(bad(|s| s.roi_px = [64, 300]).contains("roi_height"));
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
