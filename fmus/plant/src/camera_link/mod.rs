//! The camera in the loop of `mode = virtual` (docs/MODEL.md "Camera and calibration",
//! "Tracker"): each camera frame the bay's bodies are drawn at their poses by `marths-camera`,
//! the tracker aligns the region of interest on the coupler's speckled face and reports the
//! node's displacement and rotation.
//!
//! - settings.rs: the camera's parameters and the ROI (`roi_width` x `roi_height` centred on
//!   the principal point); the seed study's camera (`CameraParams::seed`: seed intrinsics at
//!   every sensor size, so a pixel is 0.406 mm on the face whatever `camera_width` x
//!   `camera_height`);
//! - geometry.rs: where the camera looks and how the measured face point becomes the node
//!   (`x_node = x_c + (1 - cos theta) d_x + sin theta d_y`);
//! - window.rs: only a window [`WINDOW_MARGIN_PX`] larger than the ROI on each side is drawn
//!   and read back, placed where the ROI is predicted to be;
//! - culling.rs: only the boxes whose image can reach the window are sent to the renderer;
//! - patch.rs: the coupler is drawn as the patch of it the window sees;
//! - scene.rs: the bay's bodies as the renderer's boxes, refilled in one reused buffer;
//! - memory.rs: what the camera carries from frame to frame (FMU state, resume).
//!
//! The tracker converts pixels with the renderer's own lens (an exact calibration; the crate's
//! virtual Zhang calibration recovers it within 0.1 %). The PNG of `frames_dir` is the window.
//!
//! Timing: frame `j` is taken at the instant `j / camera_rate` (the plant cuts its step there,
//! `marths_core::sample_clock`), from the poses at that instant, and its reading is output in
//! the same communication step (no delay at `camera_rate` = 1024 Hz; a zero-order hold between
//! frames), or one communication step later with `camera_pipeline` (crate::camera_pipeline).
//! The reference frame (frame 0, reading 0) is the bay at rest, rendered when the camera is
//! built.

mod culling;
mod geometry;
mod memory;
mod patch;
mod scene;
mod settings;
mod window;

use marths_camera::{
    Calibration, Camera, CameraError, CameraParams, RigidMotion, SceneBox, Tracker,
};
use nalgebra::{Point2, Vector3};
use serde::{Deserialize, Serialize};

pub use geometry::AIM_OFFSET_M;
pub use memory::CameraMemory;
pub use settings::{
    CameraSettings, DEFAULT_HEIGHT, DEFAULT_RATE_HZ, DEFAULT_ROI_PX, DEFAULT_WIDTH,
};
pub use window::WINDOW_MARGIN_PX;

use crate::virtual_bay::{BodyKind, BodyPose};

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
    /// The face point under the ROI's centre from joint 7, at rest [m] (geometry.rs).
    offset: [f64; 2],
    /// The bodies at rest (the reference frame's poses).
    rest: Vec<BodyPose>,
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

impl CameraLink {
    /// Open the graphics adapter, aim the camera at the coupler of the bay at rest (`rest`:
    /// its poses) and take the reference frame.
    pub fn new(settings: &CameraSettings, rest: &[BodyPose]) -> Result<CameraLink, String> {
        settings.validate()?;
        let coupler = rest
            .iter()
            .find(|p| p.kind == BodyKind::Coupler)
            .ok_or("virtual camera: the bay has no coupler to look at")?;
        let node = geometry::node_on_face(coupler);
        let aim = node + Vector3::new(AIM_OFFSET_M, 0.0, 0.0);
        let mut params = CameraParams::seed(settings.width, settings.height, aim);
        params.window = Some(settings.window(&RigidMotion::default()));
        params.png_dir = settings.frames_dir.clone();
        let calibration = Calibration {
            intrinsics: params.intrinsics,
            distance_m: marths_camera::camera::SEED_DISTANCE_M,
        };
        // the face point under the ROI's centre at rest, from joint 7 (geometry.rs)
        let (cx, cy) = settings.roi().centre();
        let seen = geometry::face_point(
            Point2::new(cx, cy),
            &params.camera_from_world,
            &params.intrinsics,
        );
        let offset = [seen.x - node.x, seen.y - node.y];
        let patch_half = patch::patch_half(
            &settings.window(&RigidMotion::default()),
            &params.intrinsics,
            coupler.half_extents,
        );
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

    /// Draw and track one frame (module doc); the reading's frame count is the caller's.
    fn take(&mut self, poses: &[BodyPose]) -> Result<CameraReading, String> {
        let predicted = window::predicted_motion(self.settings.tracker, self.motion);
        let window = self.settings.window(&predicted);
        self.camera
            .move_window(window.x, window.y)
            .map_err(camera_error)?;
        let params = self.camera.params();
        let (cam, k) = (params.camera_from_world, params.intrinsics);
        scene::fill_scene(&mut self.scene, poses, self.patch_half, &window, &cam, &k);
        let frame = self.camera.render(&self.scene).map_err(camera_error)?;
        let m = self.tracker.track(frame).map_err(|e| {
            format!(
                "{} (the ROI left the picture or the speckled face, or the coupler turned more \
                 than the drawn window's {WINDOW_MARGIN_PX} px margin holds, about {:.3} rad: \
                 reduce the motion or roi_width)",
                camera_error(e),
                self.settings.largest_turn_rad()
            )
        })?;
        self.motion = [self.motion[1], m.motion];
        let (x, theta) = geometry::node_reading(&m, self.offset);
        Ok(CameraReading {
            x,
            theta,
            frame: self.reading.frame,
        })
    }
}
