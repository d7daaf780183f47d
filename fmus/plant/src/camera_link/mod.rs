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
//! - `marths_camera::RoiLayout` and `marths_camera::NodeTracker` (shared with the tracker
//!   FMU): only a window [`WINDOW_MARGIN_PX`] larger than the ROI on each side is drawn and
//!   read back, placed where the ROI is predicted to be, and the tracked face point becomes the
//!   node's motion;
//! - culling.rs: only the boxes whose image can reach the window are sent to the renderer;
//! - patch.rs: the coupler is drawn as the patch of it the window sees;
//! - scene.rs: the bay's bodies as the renderer's boxes, refilled in one reused buffer;
//! - memory.rs: what the camera carries from frame to frame (FMU state, resume).
//!
//! The tracker converts pixels with the renderer's own lens (an exact calibration; the crate's
//! virtual Zhang calibration recovers it within 0.1 %). The PNG of `frames_dir` is the window.
//!
//! `tracker = external`: the frames are drawn exactly as for the built-in tracker, but in the
//! window the caller gives for each frame (the plant's inputs `aoi_*`, which a tracker FMU
//! predicts as the built-in tracker would), and not tracked: each is kept encoded
//! (`marths_camera::gray_frame`, the plant's Binary output `image`) with its frame index, and
//! the reading is 0 with the frame counted. The patch of the coupler is sized for the window of
//! each frame.
//!
//! `tracker = events` (events.rs): no frame tracker; the camera's reading at each instant is
//! the event tracker's, from the DVS events of a fixed window around the ROI rendered by the
//! CPU ray caster at adaptive times between the instants (the wgpu camera is opened but draws
//! nothing).
//!
//! Timing: frame `j` is taken at the instant `j / camera_rate` (the plant cuts its step there,
//! `marths_core::sample_clock`), from the poses at that instant, and its reading is output in
//! the same communication step (no delay at `camera_rate` = 1024 Hz; a zero-order hold between
//! frames), or one communication step later with `camera_pipeline` (crate::camera_pipeline).
//! The reference frame (frame 0, reading 0) is the bay at rest, rendered when the camera is
//! built.

mod culling;
mod events;
mod geometry;
mod memory;
mod patch;
mod scene;
mod settings;

use marths_camera::gray_frame::encode_into;
use marths_camera::{
    Calibration, Camera, CameraError, CameraParams, NodeTracker, PixelRect, RigidMotion, SceneBox,
};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

pub use events::{
    encode_packet, event_window, EventCamera, EventCameraMemory, EVENT_WINDOW_MARGIN_PX,
    PACKET_EVENT_BYTES,
};
pub use geometry::AIM_OFFSET_M;
pub use marths_camera::WINDOW_MARGIN_PX;
pub use memory::CameraMemory;
pub use settings::{
    CameraSettings, EventSettings, DEFAULT_HEIGHT, DEFAULT_RATE_HZ, DEFAULT_ROI_PX, DEFAULT_WIDTH,
};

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
    /// The built-in tracker; None with `tracker = external` or `events`.
    node: Option<NodeTracker>,
    /// The event camera of `tracker = events` (events.rs).
    events: Option<Box<EventCamera>>,
    /// The last frame encoded (`tracker = external`; empty otherwise).
    image: Vec<u8>,
    scene: Vec<SceneBox>,
    reading: CameraReading,
    /// Half extents of the coupler plate [m] (the patch is cut from it, patch.rs).
    plate_half: [f64; 3],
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
    /// its poses) and take the reference frame (with `tracker = external` in the window `aoi`,
    /// else where the built-in tracker's would be drawn).
    pub fn new(
        settings: &CameraSettings,
        rest: &[BodyPose],
        aoi: Option<PixelRect>,
    ) -> Result<CameraLink, String> {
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
        let lever = geometry::rest_lever(&node, &settings.roi(), &params);
        let events = match &settings.events {
            Some(_) => Some(Box::new(EventCamera::new(
                settings,
                &params,
                calibration,
                lever,
                coupler.half_extents,
                rest,
            )?)),
            None => None,
        };
        let tracker = (!settings.external && events.is_none())
            .then(|| NodeTracker::new(settings.tracker, settings.layout(), calibration, lever))
            .transpose()
            .map_err(|e| format!("virtual camera: {e}"))?;
        let camera = Camera::new(params).map_err(camera_error)?;
        let mut link = CameraLink {
            settings: settings.clone(),
            camera,
            node: tracker,
            events,
            image: Vec::new(),
            scene: Vec::with_capacity(rest.len()),
            reading: CameraReading::default(),
            plate_half: coupler.half_extents,
            rest: rest.to_vec(),
        };
        let reference = link.take(rest, aoi, 0)?;
        debug_assert_eq!(reference, (0.0, 0.0));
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

    /// The event camera (`tracker = events`).
    pub fn event_camera(&self) -> Option<&EventCamera> {
        self.events.as_deref()
    }

    /// The event camera (`tracker = events`), to take its packet.
    pub fn event_camera_mut(&mut self) -> Option<&mut EventCamera> {
        self.events.as_deref_mut()
    }

    /// The last frame encoded with its index (`tracker = external`; empty otherwise).
    pub fn image(&self) -> &[u8] {
        &self.image
    }

    /// Take the next frame of the bodies at `poses`: draw them in the window around the
    /// predicted ROI (with `tracker = external`: in `aoi`), track the ROI (or keep the frame
    /// encoded) and return the reading.
    pub fn capture(
        &mut self,
        poses: &[BodyPose],
        aoi: Option<PixelRect>,
    ) -> Result<CameraReading, String> {
        let frame = self.reading.frame.saturating_add(1);
        let (x, theta) = self.take(poses, aoi, frame)?;
        self.reading = CameraReading { x, theta, frame };
        Ok(self.reading)
    }

    /// Draw and track (or encode) frame `index` (module doc): the node's displacement and
    /// rotation, 0 with `tracker = external`.
    fn take(
        &mut self,
        poses: &[BodyPose],
        aoi: Option<PixelRect>,
        index: i32,
    ) -> Result<(f64, f64), String> {
        if let Some(ev) = self.events.as_mut() {
            // the reference is the sensor's start (events.rs)
            return if index == 0 {
                Ok((0.0, 0.0))
            } else {
                ev.take(poses, index)
            };
        }
        let window = match (&self.node, aoi) {
            (Some(node), _) => node.next_window(),
            (None, Some(aoi)) => aoi,
            (None, None) => self.settings.window(&RigidMotion::default()),
        };
        self.camera.set_window(window).map_err(camera_error)?;
        let params = self.camera.params();
        let (cam, k) = (params.camera_from_world, params.intrinsics);
        let patch_half = patch::patch_half(&window, &k, self.plate_half);
        scene::fill_scene(&mut self.scene, poses, patch_half, &window, &cam, &k);
        let frame = self.camera.render(&self.scene).map_err(camera_error)?;
        match &mut self.node {
            Some(node) => node
                .track(frame)
                .map_err(|e| format!("virtual camera: {e}")),
            None => {
                encode_into(frame, index.max(0) as u32, &mut self.image).map_err(camera_error)?;
                Ok((0.0, 0.0))
            }
        }
    }
}
