//! Errors of the camera crate: each names the cause and what to do about it.

use std::path::PathBuf;

/// What gives this platform a graphics adapter.
#[cfg(target_os = "windows")]
pub const NO_ADAPTER_REMEDY: &str =
    "install or update the GPU driver (Direct3D 12, Vulkan or OpenGL \
     3.3); Windows' own WARP software adapter serves Direct3D 12 without a GPU, unless the system \
     (e.g. Wine without Vulkan) has none; `WGPU_BACKEND=dx12|vulkan|gl` picks one backend";
#[cfg(target_os = "macos")]
pub const NO_ADAPTER_REMEDY: &str =
    "macOS serves Metal on every Mac since 2012; `WGPU_BACKEND=metal|gl` picks one backend";
#[cfg(not(any(target_os = "windows", target_os = "macos")))]
pub const NO_ADAPTER_REMEDY: &str =
    "on a machine without a GPU install Mesa's software renderers, \
     `apt-get install -y mesa-vulkan-drivers libgl1-mesa-dri libegl1` (Vulkan lavapipe and GL \
     llvmpipe), or a GPU driver; `WGPU_BACKEND=vulkan|gl` picks one backend";

/// Everything that can go wrong when rendering, calibrating or tracking.
#[derive(Debug, thiserror::Error)]
pub enum CameraError {
    /// No graphics adapter (GPU or software renderer) could be opened.
    #[error("no graphics adapter found for the virtual camera (backends tried: {tried}). Remedy: {remedy}")]
    NoAdapter {
        /// Backends that were asked for.
        tried: String,
        /// What to install on this platform ([`NO_ADAPTER_REMEDY`]).
        remedy: &'static str,
    },
    /// The adapter refused a device or a needed capability.
    #[error("graphics adapter {adapter} cannot serve the camera: {cause}. Remedy: {remedy}")]
    Adapter {
        /// Adapter name and backend.
        adapter: String,
        /// What it refused.
        cause: String,
        /// What to change.
        remedy: String,
    },
    /// A GPU operation failed at run time (device lost, out of memory, validation).
    #[error("rendering failed on {adapter}: {cause}")]
    Render {
        /// Adapter name and backend.
        adapter: String,
        /// The driver's message.
        cause: String,
    },
    /// A parameter is out of range.
    #[error("invalid camera parameter `{name}`: {cause}")]
    Parameter {
        /// Parameter name.
        name: &'static str,
        /// Why it is rejected, and the accepted range.
        cause: String,
    },
    /// A scene box cannot be drawn.
    #[error("scene box {index} cannot be drawn: {cause}")]
    Scene {
        /// Its position in the list.
        index: usize,
        /// Why.
        cause: String,
    },
    /// The tracker's region of interest does not fit the picture.
    #[error(
        "region of interest {roi:?} (plus a {margin} px border for the derivative kernels) does not \
         lie inside the camera picture {frame:?}. Remedy: move or shrink `roi`, or enlarge the \
         render window so that it contains the ROI"
    )]
    RoiOutside {
        /// ROI asked for, full-image pixels.
        roi: crate::pixel_rect::PixelRect,
        /// Border the tracker needs around it [px].
        margin: u32,
        /// Pixels the frame holds.
        frame: crate::pixel_rect::PixelRect,
    },
    /// The tracked surface left the picture or the image carries no texture to track.
    #[error("tracking lost at frame {frame}: {cause}")]
    TrackingLost {
        /// Frame counter.
        frame: u64,
        /// Why.
        cause: String,
    },
    /// A camera frame's bytes (the Binary `image`, gray_frame.rs) cannot be read or written.
    #[error("camera frame bytes: {0}")]
    FrameBytes(String),
    /// Calibration could not be computed.
    #[error("calibration failed: {0}")]
    Calibration(String),
    /// File input or output failed.
    #[error("cannot access {path}: {cause}")]
    Io {
        /// File.
        path: PathBuf,
        /// The system's message.
        cause: String,
    },
}
