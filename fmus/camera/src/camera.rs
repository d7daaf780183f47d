//! The virtual camera the plant FMU calls once per camera frame (docs/MODEL.md "Camera and
//! calibration": camera 375 mm from the coupler, seed intrinsics, black background, one point
//! light).
//!
//! `Camera::new(params)` opens the GPU (or Mesa's software renderer) once; `render(boxes)`
//! draws the boxes at their current poses and returns the picture, optionally saving it as PNG.
//! What the camera sees and how is its [`CameraParams`] (`camera_params.rs`, re-exported here).

use std::mem::ManuallyDrop;

pub use crate::camera_params::{
    facing_minus_z, Backend, CameraParams, AIM_OFFSET_M, SEED_DISTANCE_M,
};
use crate::error::CameraError;
use crate::frame::{Frame, PixelRect};
use crate::renderer::Renderer;
use crate::scene::SceneBox;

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
