//! The virtual camera the plant FMU calls once per camera frame (docs/MODEL.md "Camera and
//! calibration": camera 375 mm from the coupler, seed intrinsics, black background, one point
//! light).
//!
//! `Camera::new(params)` opens the GPU (or Mesa's software renderer) once; `render(boxes)`
//! draws the boxes at their current poses and returns the picture, optionally saving it as PNG.

use std::mem::ManuallyDrop;
use std::path::PathBuf;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::error::CameraError;
use crate::frame::{Frame, PixelRect};
use crate::intrinsics::Intrinsics;
use crate::renderer::Renderer;
use crate::scene::SceneBox;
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

    fn validate(&self) -> Result<PixelRect, CameraError> {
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

/// A camera with its GPU state and its current picture.
pub struct Camera {
    params: CameraParams,
    /// Dropped with the camera unless its GL context was lost (then left undropped: see
    /// [`Camera::render`] and `renderer/display.rs`).
    renderer: ManuallyDrop<Renderer>,
    frame: Frame,
    counter: u64,
}

impl Drop for Camera {
    fn drop(&mut self) {
        // A GL device whose context went with the process's EGL display (terminated by another
        // EGL user) panics in wgpu-hal's destructor, which aborts the process: it is left
        // undropped, its memory with it (renderer/display.rs).
        if !self.renderer.unusable() {
            // SAFETY: dropped once, here, and never used again.
            unsafe { ManuallyDrop::drop(&mut self.renderer) }
        }
    }
}

impl Camera {
    /// Checks the parameters and opens the graphics adapter.
    pub fn new(params: CameraParams) -> Result<Self, CameraError> {
        let window = params.validate()?;
        let renderer = Renderer::new(&params, window)?;
        let frame = Frame {
            rect: window,
            full_width: params.width,
            full_height: params.height,
            pixels: vec![0; (window.width * window.height) as usize],
            index: 0,
        };
        Ok(Self {
            params,
            renderer: ManuallyDrop::new(renderer),
            frame,
            counter: 0,
        })
    }

    /// The parameters it was made with.
    pub fn params(&self) -> &CameraParams {
        &self.params
    }

    /// Adapter in use, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Gl, Cpu)".
    pub fn adapter(&self) -> &str {
        self.renderer.adapter()
    }

    /// Run `op` on the renderer (and the picture's pixels). A GL renderer whose context went
    /// with the process's EGL display (renderer/display.rs) is first replaced by a new one for
    /// the same parameters and window; so is one whose context is found gone when `op` panics
    /// (the display terminated between the check and the call, or terminated and initialised
    /// again), and `op` runs again on the new one. Any other panic goes on unwinding.
    fn gpu<T>(
        &mut self,
        op: impl Fn(&mut Renderer, &mut Vec<u8>) -> Result<T, CameraError>,
    ) -> Result<T, CameraError> {
        if self.renderer.lost() {
            self.reopen()?;
        }
        let done = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            op(&mut self.renderer, &mut self.frame.pixels)
        }));
        match done {
            Ok(done) => done,
            Err(_) if self.renderer.unusable() => {
                self.reopen()?;
                op(&mut self.renderer, &mut self.frame.pixels)
            }
            Err(panic) => std::panic::resume_unwind(panic),
        }
    }

    /// A new renderer for the current parameters and window in place of one whose GL context
    /// is lost; the lost one is left undropped (dropping it aborts: renderer/display.rs).
    fn reopen(&mut self) -> Result<(), CameraError> {
        let fresh = Renderer::new(&self.params, self.frame.rect)?;
        let lost = std::mem::replace(&mut *self.renderer, fresh);
        std::mem::forget(lost);
        Ok(())
    }

    /// Moves the render window to full-image pixel (x, y), keeping its size: a window that
    /// follows the tracked ROI from frame to frame (the next [`Camera::render`] draws there).
    pub fn move_window(&mut self, x: u32, y: u32) -> Result<(), CameraError> {
        let moved = PixelRect {
            x,
            y,
            ..self.frame.rect
        };
        let full = PixelRect {
            x: 0,
            y: 0,
            width: self.params.width,
            height: self.params.height,
        };
        if !full.contains(&moved) {
            return Err(CameraError::Parameter {
                name: "window",
                cause: format!(
                    "render window moved to {moved:?} leaves the {}x{} sensor",
                    self.params.width, self.params.height
                ),
            });
        }
        self.gpu(|renderer, _| {
            renderer.move_window(x, y);
            Ok(())
        })?;
        self.frame.rect = moved;
        self.params.window = Some(moved);
        Ok(())
    }

    /// Sets the render window to `window`, any size inside the sensor (a readout window that a
    /// tracker asks for frame by frame); same size as before: [`Camera::move_window`].
    pub fn set_window(&mut self, window: PixelRect) -> Result<(), CameraError> {
        if (window.width, window.height) == (self.frame.rect.width, self.frame.rect.height) {
            return self.move_window(window.x, window.y);
        }
        let full = PixelRect {
            x: 0,
            y: 0,
            width: self.params.width,
            height: self.params.height,
        };
        if window.width == 0 || window.height == 0 || !full.contains(&window) {
            return Err(CameraError::Parameter {
                name: "window",
                cause: format!(
                    "render window {window:?} must be non-empty and inside the {}x{} sensor",
                    self.params.width, self.params.height
                ),
            });
        }
        self.gpu(|renderer, _| renderer.set_window(window))?;
        self.frame.rect = window;
        self.frame
            .pixels
            .resize((window.width * window.height) as usize, 0);
        self.params.window = Some(window);
        Ok(())
    }

    /// Renders `boxes` at their poses and returns the picture (frame counter increments).
    ///
    /// A GL camera whose context went with the process's EGL display (another EGL user of the
    /// process terminated it: renderer/display.rs) opens a new renderer for the same window
    /// and draws the frame with it, the same picture; the old one is left undropped
    /// ([`Camera::move_window`] and [`Camera::set_window`] the same).
    pub fn render(&mut self, boxes: &[SceneBox]) -> Result<&Frame, CameraError> {
        for (index, b) in boxes.iter().enumerate() {
            b.validate()
                .map_err(|cause| CameraError::Scene { index, cause })?;
        }
        let view = self.params.camera_from_world;
        self.gpu(|renderer, pixels| renderer.render(&view, boxes, pixels))?;
        self.frame.index = self.counter;
        self.counter += 1;
        if let Some(dir) = &self.params.png_dir {
            self.frame
                .save_png(&dir.join(format!("frame_{:06}.png", self.frame.index)))?;
        }
        Ok(&self.frame)
    }
}
