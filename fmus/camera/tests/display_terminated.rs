//! GL cameras whose EGL display another user of the process terminates (renderer/display.rs):
//! an FMU of another build, a second wgpu library or the host's own GL calls `eglTerminate`
//! on the process's display, which destroys every context on it. The cameras used to panic
//! at their next frame (wgpu-hal: `BadDisplay` making the context current) and to abort the
//! process when they were dropped (a panic in a destructor during cleanup). They now open a
//! new context and draw the same pictures, and drop cleanly; a camera opened afterwards draws
//! them too. One test in its own binary: the terminate reaches every camera of the process.
#![cfg(target_os = "linux")]

use marths_camera::validation::block;
use marths_camera::{Backend, Camera, CameraParams, PixelRect};
use nalgebra::Point3;

/// Another GL user of the process terminates the EGL display the cameras draw on: its own
/// device, whose display is theirs (the surfaceless platform's display is one per process).
fn terminate_the_display() {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::GL,
        flags: wgpu::InstanceFlags::empty(),
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))
        .expect("a GL adapter (Mesa llvmpipe: apt-get install -y libgl1-mesa-dri libegl1)");
    let (device, queue) =
        pollster::block_on(adapter.request_device(&Default::default())).expect("a GL device");
    {
        // SAFETY: only the EGL instance and display handle are read, and used at once.
        let hal = unsafe { device.as_hal::<wgpu::hal::api::Gles>() }.expect("a GL device");
        let context = hal.context();
        let egl = context.egl_instance().expect("an EGL context");
        let display = *context.raw_display().expect("an EGL display");
        egl.terminate(display).expect("eglTerminate");
    }
    // its own context went with the display: dropping its device would abort like the
    // cameras' did, so it is left undropped
    std::mem::forget((queue, device, adapter, instance));
}

/// Three frames of each camera, a windowed one's window moved (a GPU call before the draw)
/// to the same places each time.
fn pictures(cams: &mut [Camera]) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for cam in cams.iter_mut() {
        for (i, x) in [0.0, 0.0017, -0.0031].into_iter().enumerate() {
            if cam.params().window.is_some() {
                cam.move_window(100 + 3 * i as u32, 60)
                    .expect("move the window");
            }
            out.push(cam.render(&[block(x)]).expect("render").pixels.clone());
        }
    }
    out
}

#[test]
fn gl_cameras_draw_on_after_the_display_is_terminated_and_drop_cleanly() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", "/tmp");
    }
    let params = CameraParams {
        backend: Backend::Gl,
        ..CameraParams::seed(320, 240, Point3::origin())
    };
    let window = PixelRect {
        x: 100,
        y: 60,
        width: 138,
        height: 42,
    };
    let make = || {
        vec![
            Camera::new(params.clone()).expect("camera"),
            Camera::new(CameraParams {
                window: Some(window),
                ..params.clone()
            })
            .expect("camera"),
        ]
    };
    let mut cams = make();
    assert!(cams[0].adapter().contains("Gl"), "{}", cams[0].adapter());
    let before = pictures(&mut cams);
    terminate_the_display();
    assert_eq!(
        pictures(&mut cams),
        before,
        "the same pictures after the terminate"
    );
    terminate_the_display();
    // dropped, one of them right after the terminate (no frame drawn in between)
    drop(cams);
    let mut late = make();
    assert_eq!(pictures(&mut late), before, "a camera opened afterwards");
}
