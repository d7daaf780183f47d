//! What fixes the virtual camera's picture, apart from the GPU that draws it: the graphics
//! API to open ([`Backend`]), the sensor, intrinsics, pose, light, region of interest,
//! speckle and PNG output ([`CameraParams`], checked before a camera opens), the seed study's
//! pose (docs/MODEL.md "Camera and calibration": [`SEED_DISTANCE_M`] from the coupler, aimed
//! [`AIM_OFFSET_M`] beside the node). The renderer and the camera both read it.

use std::path::PathBuf;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::error::CameraError;
use crate::frame::PixelRect;
use crate::intrinsics::Intrinsics;
use crate::speckle::SpeckleParams;

/// Seed study's camera distance from the coupler face [m].
pub const SEED_DISTANCE_M: f64 = 0.375;

/// Horizontal distance from the node (joint 7) to the coupler-face point the plant's camera is
/// aimed at [m] (the lever of the tracked point at rest, the tracker FMU's default `lever_x`).
pub const AIM_OFFSET_M: f64 = 0.12;

/// Which graphics API to open.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Backend {
    /// Vulkan or GL, whichever offers the best device (the `WGPU_BACKEND` variable narrows it).
    #[default]
    Auto,
    /// Vulkan only (Mesa lavapipe without a GPU: `apt-get install -y mesa-vulkan-drivers`).
    Vulkan,
    /// OpenGL ES through EGL only (Mesa llvmpipe without a GPU: `libgl1-mesa-dri libegl1`).
    Gl,
}

/// Everything that fixes what the camera sees and how.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraParams {
    /// Sensor width [px].
    pub width: u32,
    /// Sensor height [px].
    pub height: u32,
    /// Lens: focal lengths, principal point, distortion.
    pub intrinsics: Intrinsics,
    /// Camera from world (camera axes: x right, y down, z along the optical axis).
    pub camera_from_world: Isometry3<f64>,
    /// Point light position, world [m].
    pub light_position: Point3<f64>,
    /// World point at which a face turned to the light receives unit irradiance.
    pub light_reference: Point3<f64>,
    /// Ambient fraction of the lighting, 0..1.
    pub ambient: f64,
    /// Draw only this window of the sensor (a small target around the ROI is 3-4x cheaper);
    /// None: the whole sensor.
    pub window: Option<PixelRect>,
    /// Multisample count, 1 (off, the default: patterns are band-limited already) or 4
    /// (anti-aliased silhouettes too).
    pub msaa: u32,
    /// Graphics API.
    pub backend: Backend,
    /// Largest tessellation cell of the box faces [m] (bounds the lens-distortion chord error).
    pub max_cell_m: f64,
    /// Speckle texture of the patterned faces.
    pub speckle: SpeckleParams,
    /// Save every frame as `frame_NNNNNN.png` in this directory.
    pub png_dir: Option<PathBuf>,
}

impl CameraParams {
    /// The seed study's camera: `width` x `height` sensor with the seed intrinsics, on the
    /// world Z axis through `target`, `SEED_DISTANCE_M` in front of it, looking at it along -Z
    /// (image x = world X, image y = -world Y); the point light at the camera (a lens-mounted
    /// light: its irradiance on the face is symmetric about the optical axis, so the
    /// illumination does not pull a centred ROI's translation or rotation; a light 150 mm above
    /// the camera made the rotation read 0.5 % too large).
    pub fn seed(width: u32, height: u32, target: Point3<f64>) -> Self {
        let position = target + Vector3::new(0.0, 0.0, SEED_DISTANCE_M);
        Self {
            width,
            height,
            intrinsics: Intrinsics::seed(width, height),
            camera_from_world: facing_minus_z(position),
            light_position: position,
            light_reference: target,
            ambient: 0.15,
            window: None,
            msaa: 1,
            backend: Backend::Auto,
            max_cell_m: 0.010,
            speckle: SpeckleParams::default(),
            png_dir: None,
        }
    }

    /// Position of the camera's optical centre in the world [m].
    pub fn position(&self) -> Point3<f64> {
        self.camera_from_world.inverse() * Point3::origin()
    }

    pub(crate) fn validate(&self) -> Result<PixelRect, CameraError> {
        let param = |name, cause: String| Err(CameraError::Parameter { name, cause });
        if !(1..=16384).contains(&self.width) || !(1..=16384).contains(&self.height) {
            return param(
                "width/height",
                format!(
                    "sensor must be 1..16384 px on each side, got {}x{}",
                    self.width, self.height
                ),
            );
        }
        if let Err(e) = self.intrinsics.validate() {
            return param("intrinsics", e);
        }
        let full = PixelRect {
            x: 0,
            y: 0,
            width: self.width,
            height: self.height,
        };
        let window = self.window.unwrap_or(full);
        if window.width == 0 || window.height == 0 || !full.contains(&window) {
            return param(
                "window",
                format!(
                    "render window {window:?} must be non-empty and inside the {}x{} sensor",
                    self.width, self.height
                ),
            );
        }
        if self.msaa != 1 && self.msaa != 4 {
            return param(
                "msaa",
                format!("multisample count must be 1 or 4, got {}", self.msaa),
            );
        }
        if !(self.ambient.is_finite() && (0.0..=1.0).contains(&self.ambient)) {
            return param(
                "ambient",
                format!("ambient fraction must lie in 0..1, got {}", self.ambient),
            );
        }
        if !(self.max_cell_m.is_finite() && self.max_cell_m > 1e-5) {
            return param(
                "max_cell_m",
                format!(
                    "tessellation cell must be > 0.01 mm, got {} m",
                    self.max_cell_m
                ),
            );
        }
        let s = &self.speckle;
        if !s.tile_texels.is_power_of_two() || !(2..=4096).contains(&s.tile_texels) {
            return param(
                "speckle.tile_texels",
                format!("must be a power of two in 2..4096, got {}", s.tile_texels),
            );
        }
        if !(s.texel_m.is_finite()
            && s.texel_m > 0.0
            && s.sigma_texels.is_finite()
            && s.sigma_texels > 0.0)
        {
            return param(
                "speckle",
                format!(
                    "texel size and blur must be positive, got {} m, {} texels",
                    s.texel_m, s.sigma_texels
                ),
            );
        }
        let finite = |p: &Point3<f64>| p.iter().all(|v| v.is_finite());
        if !finite(&self.light_position)
            || !finite(&self.light_reference)
            || !finite(&self.position())
        {
            return param(
                "pose",
                "camera pose and light positions must be finite".into(),
            );
        }
        if (self.light_position - self.light_reference).norm() < 1e-6 {
            return param(
                "light_reference",
                "must differ from the light position".into(),
            );
        }
        if let Some(dir) = &self.png_dir {
            std::fs::create_dir_all(dir).map_err(|e| CameraError::Io {
                path: dir.clone(),
                cause: e.to_string(),
            })?;
        }
        Ok(window)
    }
}

/// Camera at `position` looking along world -Z, image x along world X, image y along -Y.
pub fn facing_minus_z(position: Point3<f64>) -> Isometry3<f64> {
    // Rotation by pi about X maps world (X, Y, Z) to camera (X, -Y, -Z).
    let rotation = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    Isometry3::from_parts(Translation3::from(-(rotation * position.coords)), rotation)
}
