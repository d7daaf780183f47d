//! Without a usable driver the camera reports the cause and the apt packages that fix it
//! instead of panicking. Vulkan is hidden by pointing its loader at no driver (its own test
//! binary, so the variable touches no other test).
use marths_camera::{Backend, Camera, CameraError, CameraParams};
use nalgebra::Point3;

#[test]
fn missing_driver_is_a_clear_error() {
    std::env::set_var("VK_ICD_FILENAMES", "/nonexistent/icd.json");
    std::env::set_var("VK_DRIVER_FILES", "/nonexistent/icd.json");
    let p = CameraParams {
        backend: Backend::Vulkan,
        ..CameraParams::seed(64, 48, Point3::origin())
    };
    match Camera::new(p) {
        Err(e @ CameraError::NoAdapter { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("mesa-vulkan-drivers") && msg.contains("libgl1-mesa-dri"),
                "{msg}"
            );
        }
        Err(other) => panic!("expected NoAdapter, got {other}"),
        Ok(c) => panic!(
            "a Vulkan adapter was found despite no driver: {}",
            c.adapter()
        ),
    }
}
