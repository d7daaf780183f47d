//! Choosing the graphics adapter and opening the device.
//!
//! A real GPU when present (discrete > integrated > virtual > CPU; on a GPU Vulkan first), else
//! Mesa's software renderers (GL llvmpipe preferred, Vulkan lavapipe otherwise). The adapter
//! must multisample R8Unorm when `msaa > 1` and hold the render window in one texture; every
//! refusal is a [`CameraError`] naming the remedy.

use std::sync::{Arc, Mutex};

use crate::camera_params::{Backend, CameraParams};
use crate::error::CameraError;
use crate::frame::PixelRect;

use super::targets::TARGET_FORMAT;

/// The opened device, its queue, the adapter's name and the sink of its uncaptured errors.
pub(super) struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub name: String,
    pub errors: Arc<Mutex<Option<String>>>,
}

fn rank(kind: wgpu::DeviceType) -> u8 {
    match kind {
        wgpu::DeviceType::DiscreteGpu => 4,
        wgpu::DeviceType::IntegratedGpu => 3,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 1,
        wgpu::DeviceType::Other => 0,
    }
}

/// `auto`: the platform's own backends (Vulkan; Direct3D 12 on Windows, Metal on macOS) and GL,
/// or those `WGPU_BACKEND` names.
fn backends_of(b: Backend) -> wgpu::Backends {
    let native =
        (wgpu::Backends::PRIMARY | wgpu::Backends::GL) & wgpu::Instance::enabled_backend_features();
    match b {
        Backend::Auto => match std::env::var("WGPU_BACKEND") {
            Ok(_) => wgpu::Backends::from_env().unwrap_or(native),
            Err(_) => native,
        },
        Backend::Vulkan => wgpu::Backends::VULKAN,
        Backend::Gl => wgpu::Backends::GL,
    }
}

/// Mesa's Vulkan device-select layer asks the display server which GPU drives the screen and,
/// on a machine without one (no `XDG_RUNTIME_DIR`, `WAYLAND_DISPLAY` or `DISPLAY`: a headless
/// server, CI), prints "error: XDG_RUNTIME_DIR is invalid or not set" on every instance. There
/// is no screen to follow then, so the layer is switched off (`NODEVICE_SELECT=1`, read by the
/// layer when the Vulkan instance is created); the adapter choice below does not depend on it.
fn quiet_headless_vulkan() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let headless = ["XDG_RUNTIME_DIR", "WAYLAND_DISPLAY", "DISPLAY"]
            .iter()
            .all(|v| std::env::var_os(v).is_none());
        if headless && std::env::var_os("NODEVICE_SELECT").is_none() {
            std::env::set_var("NODEVICE_SELECT", "1");
        }
    });
}

/// A graphics instance of `backends` without a display handle.
fn instance(backends: wgpu::Backends) -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends,
        flags: wgpu::InstanceFlags::empty(),
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    })
}

/// Keeps one graphics instance of `backends` for the rest of the process, so that the EGL
/// display is never terminated under a live camera. wgpu-hal's GL instance counts the
/// references to the EGL display and terminates it with the last, but the count lives in
/// this library while the display is the process's: a host that loads the FMU's library twice
/// (fmpy extracts each instance's archive apart) has two counts, and freeing a camera-on plant
/// terminated the display the other copy's camera still drew with (that camera then failed,
/// and freeing it aborted in wgpu-hal: `BadDisplay` making its EGL context current). The kept
/// instance holds a reference in this copy's count; each camera still opens its own instance
/// (its own EGL context, so cameras on other threads do not share one). Another EGL user that
/// keeps none (an FMU of an earlier build, another wgpu library, the host) still terminates the
/// display when it is done with it: display.rs.
fn keep_display(backends: wgpu::Backends) {
    static KEPT: Mutex<Vec<(wgpu::Backends, wgpu::Instance)>> = Mutex::new(Vec::new());
    let mut kept = KEPT.lock().unwrap_or_else(|e| e.into_inner());
    if !kept.iter().any(|(b, _)| *b == backends) {
        kept.push((backends, instance(backends)));
    }
}

/// The best adapter of `backends` (module doc).
fn choose_adapter(
    instance: &wgpu::Instance,
    backends: wgpu::Backends,
) -> Result<wgpu::Adapter, CameraError> {
    let adapters = pollster::block_on(instance.enumerate_adapters(backends));
    // Highest device class first; on a GPU Vulkan first, on the CPU GL (llvmpipe drew a
    // 116 px window in 0.50 ms against lavapipe's 0.54 ms, best of 4, loaded 2-core machine).
    adapters
        .into_iter()
        .max_by_key(|a| {
            let info = a.get_info();
            let preferred = if info.device_type == wgpu::DeviceType::Cpu {
                wgpu::Backend::Gl
            } else {
                wgpu::Backend::Vulkan
            };
            (rank(info.device_type), info.backend == preferred)
        })
        .ok_or_else(|| CameraError::NoAdapter {
            tried: format!("{backends:?}"),
            remedy: crate::error::NO_ADAPTER_REMEDY,
        })
}

/// Whether `adapter` (named `name`) can draw `samples` samples into a target of `window`.
fn check_adapter(
    adapter: &wgpu::Adapter,
    name: &str,
    samples: u32,
    window: PixelRect,
) -> Result<(), CameraError> {
    let features = adapter.get_texture_format_features(TARGET_FORMAT);
    if samples > 1
        && !(features.flags.sample_count_supported(samples)
            && features
                .flags
                .contains(wgpu::TextureFormatFeatureFlags::MULTISAMPLE_RESOLVE))
    {
        return Err(CameraError::Adapter {
            adapter: name.to_string(),
            cause: format!("{samples}x multisampling of R8Unorm is not supported"),
            remedy: "set msaa = 1".into(),
        });
    }
    let limits = adapter.limits();
    if window.width > limits.max_texture_dimension_2d
        || window.height > limits.max_texture_dimension_2d
    {
        return Err(CameraError::Parameter {
            name: "width/height",
            cause: format!(
                "render target {}x{} exceeds the adapter's maximum texture size {}",
                window.width, window.height, limits.max_texture_dimension_2d
            ),
        });
    }
    Ok(())
}

/// Open the device of the best adapter for the camera `p` drawing `window` (module doc); the
/// device's uncaptured errors are kept (the first one) for the next check.
pub(super) fn open(p: &CameraParams, window: PixelRect) -> Result<Gpu, CameraError> {
    let backends = backends_of(p.backend);
    quiet_headless_vulkan();
    super::raster_threads::choose(window);
    keep_display(backends);
    let instance = instance(backends);
    let adapter = choose_adapter(&instance, backends)?;
    let info = adapter.get_info();
    let name = format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type);
    check_adapter(&adapter, &name, p.msaa, window)?;
    let limits = adapter.limits();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("marths camera"),
        required_features: wgpu::Features::empty(),
        required_limits: wgpu::Limits::downlevel_defaults().using_resolution(limits),
        ..Default::default()
    }))
    .map_err(|e| CameraError::Adapter {
        adapter: name.clone(),
        cause: e.to_string(),
        remedy: "update the graphics driver or Mesa (apt-get install -y mesa-vulkan-drivers libgl1-mesa-dri)"
            .into(),
    })?;
    let errors: Arc<Mutex<Option<String>>> = Arc::default();
    let sink = errors.clone();
    device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
        if let Ok(mut slot) = sink.lock() {
            slot.get_or_insert_with(|| e.to_string());
        }
    }));
    Ok(Gpu {
        device,
        queue,
        name,
        errors,
    })
}
