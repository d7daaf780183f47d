//! Headless wgpu renderer of the virtual camera (docs/MODEL.md "Camera and calibration": black
//! background, one point light, pinhole camera with Brown-Conrady distortion).
//!
//! Choices:
//! - Lens distortion is applied in the vertex shader to finely tessellated faces (see
//!   `mesh.rs` for the chord error bound): it costs no extra pass and no resampling blur, and
//!   it is exactly the model of `intrinsics.rs` at every vertex.
//! - Anti-aliasing: the surface patterns are band-limited (speckle blurred below the camera's
//!   Nyquist frequency, sampled bilinearly; checkerboard tent-filtered over the pixel
//!   footprint), so what the trackers and the calibration look at does not alias; 4x MSAA
//!   (`msaa = 4`) also smooths the silhouette edges of the boxes, at a multiple of the cost on
//!   a software renderer, so it is off by default.
//! - Only the faces turned towards the camera are drawn (pass.rs).
//! - Monochrome 8-bit target (R8Unorm), read back each frame; only the render window (the
//!   whole sensor or a small window around the ROI) is drawn (targets.rs).
//! - Adapter: a real GPU when present, else Mesa's software renderers (adapter.rs), which
//!   draw a small window on the calling thread (raster_threads.rs).
//! - A GL device whose EGL display another user of the process terminated is replaced, not
//!   dropped (display.rs; the camera opens a new renderer and goes on).
//!
//! Files: adapter.rs (adapter and device), display.rs (a GL context lost with the process's EGL
//! display), frame_bindings.rs (lens, window and light uniforms,
//! speckle texture), objects.rs (per-box uniforms), meshes.rs (GPU meshes per box size),
//! pipelines.rs (shader and pipelines), raster_threads.rs (Mesa's rasterizer threads),
//! targets.rs (render targets and read-back), pass.rs (the draw calls of a frame).

mod adapter;
mod display;
mod frame_bindings;
mod meshes;
mod objects;
mod pass;
mod pipelines;
mod raster_threads;
mod targets;

use std::sync::{Arc, Mutex};

use nalgebra::Isometry3;

use crate::camera_params::CameraParams;
use crate::error::CameraError;
use crate::frame::PixelRect;
use crate::scene::SceneBox;

use frame_bindings::FrameBindings;
use meshes::MeshCache;
use objects::ObjectBuffer;
use pipelines::Pipelines;
use targets::Targets;

/// GPU state of one camera.
pub(crate) struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: String,
    objects: ObjectBuffer,
    frame: FrameBindings,
    pipelines: Pipelines,
    targets: Targets,
    window: PixelRect,
    msaa: u32,
    meshes: MeshCache,
    errors: Arc<Mutex<Option<String>>>,
}

impl Renderer {
    pub(crate) fn new(p: &CameraParams, window: PixelRect) -> Result<Self, CameraError> {
        let gpu = adapter::open(p, window)?;
        let device = gpu.device;
        let frame = FrameBindings::new(&device, &gpu.queue, p, window);
        let objects = ObjectBuffer::new(&device);
        let pipelines = Pipelines::new(&device, &frame.layout, &objects.layout, p.msaa);
        let targets = Targets::new(&device, window, p.msaa);
        let renderer = Self {
            device,
            queue: gpu.queue,
            adapter: gpu.name,
            objects,
            frame,
            pipelines,
            targets,
            window,
            msaa: p.msaa,
            meshes: MeshCache::new(p.max_cell_m),
            errors: gpu.errors,
        };
        renderer.check_errors()?;
        Ok(renderer)
    }

    /// Moves the render window's origin to full-image pixel (x, y); its size stays (the
    /// caller checks that it lies inside the sensor).
    pub(crate) fn move_window(&mut self, x: u32, y: u32) {
        self.window.x = x;
        self.window.y = y;
        self.frame.move_window(&self.queue, x, y);
    }

    /// Sets the render window to `window` (the caller checks that it lies inside the sensor):
    /// a move when the size stays, new targets of the new size otherwise.
    pub(crate) fn set_window(&mut self, window: PixelRect) -> Result<(), CameraError> {
        if (window.width, window.height) != (self.window.width, self.window.height) {
            let most = self.device.limits().max_texture_dimension_2d;
            if window.width > most || window.height > most {
                return Err(CameraError::Parameter {
                    name: "window",
                    cause: format!(
                        "render window {} x {} px exceeds the adapter's {most} px texture limit",
                        window.width, window.height
                    ),
                });
            }
            self.targets = Targets::new(&self.device, window, self.msaa);
        }
        self.window = window;
        self.frame.set_window(&self.queue, window);
        Ok(())
    }

    /// Adapter name, backend and device type.
    pub(crate) fn adapter(&self) -> &str {
        &self.adapter
    }

    /// Whether its GL display was terminated under it (display.rs): it cannot draw again.
    pub(crate) fn lost(&self) -> bool {
        display::lost(&self.device)
    }

    /// Whether its GL context cannot be made current any more (display.rs): dropping it would
    /// abort the process. For a renderer no other thread uses.
    pub(crate) fn unusable(&self) -> bool {
        display::unusable(&self.device)
    }

    fn check_errors(&self) -> Result<(), CameraError> {
        let taken = self.errors.lock().ok().and_then(|mut e| e.take());
        match taken {
            Some(cause) => Err(CameraError::Render {
                adapter: self.adapter.clone(),
                cause,
            }),
            None => Ok(()),
        }
    }

    /// Draws `boxes` seen from `camera_from_world` and writes the grey levels, row-major and
    /// tightly packed, into `out`.
    pub(crate) fn render(
        &mut self,
        camera_from_world: &Isometry3<f64>,
        boxes: &[SceneBox],
        out: &mut Vec<u8>,
    ) -> Result<(), CameraError> {
        self.objects
            .upload(&self.device, &self.queue, camera_from_world, boxes);
        self.meshes.prepare(&self.device, boxes);
        let mut encoder = self.device.create_command_encoder(&Default::default());
        self.encode_pass(&mut encoder, camera_from_world, boxes);
        self.targets.copy_to_readback(&mut encoder, self.window);
        let index = self.queue.submit(Some(encoder.finish()));
        let render_err = |cause: String| CameraError::Render {
            adapter: self.adapter.clone(),
            cause,
        };
        self.targets
            .read(&self.device, index, self.window, out, render_err)?;
        self.check_errors()
    }
}
