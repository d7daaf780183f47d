//! Whether a camera's GL context still stands: the EGL display it was opened on belongs to the
//! whole process, and any other EGL user of the process can terminate it under the camera.
//!
//! wgpu-hal's GL backend counts the references to the display in its own library copy and
//! terminates the display with the last one; adapter.rs keeps one for the rest of the
//! process in this copy, but another copy that does not (a plant FMU of an earlier build, a
//! second wgpu FMU, the host's own GL) still terminates it when its last camera goes, and
//! `eglTerminate` destroys every context on the display, this camera's too. wgpu-hal then
//! panics at the next draw (`BadDisplay` making the context current), and when the device is
//! dropped it panics again inside a destructor, which aborts the process (gles/egl.rs). So
//! the camera asks before each frame whether the display is still initialised ([`lost`]: a
//! query of its version), and before dropping its device whether its context can still be
//! made current ([`unusable`]); a camera whose context is gone opens a new one (the display is
//! initialised again) and leaves the dead device undropped (camera.rs).
//!
//! Only GL on EGL (Linux) has the shared display; a Vulkan device, or GL elsewhere, is never
//! lost this way.

/// `EGL_VERSION` (eglQueryString).
#[cfg(target_os = "linux")]
const EGL_VERSION: i32 = 0x3054;

/// Whether `device` is a GL device whose EGL display is no longer initialised (terminated by
/// another EGL user of the process): drawing with it would fail (module doc).
#[cfg(target_os = "linux")]
pub(super) fn lost(device: &wgpu::Device) -> bool {
    // SAFETY: the hal device is only read (its EGL instance and display handle), and nothing
    // of it is kept past this call.
    let Some(hal) = (unsafe { device.as_hal::<wgpu::hal::api::Gles>() }) else {
        return false;
    };
    let context = hal.context();
    match (context.egl_instance(), context.raw_display()) {
        (Some(egl), Some(display)) => egl.query_string(Some(*display), EGL_VERSION).is_err(),
        _ => false,
    }
}

/// Whether `device` is a GL device whose context cannot be made current any more: its display
/// is terminated ([`lost`]), or it was terminated and initialised again (the context went with
/// the first). Dropping such a device aborts the process (module doc); it is left undropped.
/// The check makes the context current and releases it, so it is for a device no other thread
/// uses (a camera being dropped); a failure prints the panic of wgpu-hal's check.
#[cfg(target_os = "linux")]
pub(super) fn unusable(device: &wgpu::Device) -> bool {
    if lost(device) {
        return true;
    }
    // SAFETY: as in `lost`; the context is made current and released at once.
    let Some(hal) = (unsafe { device.as_hal::<wgpu::hal::api::Gles>() }) else {
        return false;
    };
    let context = hal.context();
    if context.egl_instance().is_none() {
        return false;
    }
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| drop(context.lock()))).is_err()
}

#[cfg(not(target_os = "linux"))]
pub(super) fn lost(_device: &wgpu::Device) -> bool {
    false
}

#[cfg(not(target_os = "linux"))]
pub(super) fn unusable(_device: &wgpu::Device) -> bool {
    false
}
