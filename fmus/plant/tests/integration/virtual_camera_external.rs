//! The virtual plant with `tracker = external` (docs/MODEL.md "Tracker"): the frames come out as
//! the Binary `image` (marths_camera::gray_frame) drawn in the window of the inputs `aoi_*`
//! (start values: the whole sensor), counted by `frame`, with `x_camera`, `theta_camera` 0; a
//! window outside the sensor and a step holding two camera frames are errors naming the inputs
//! and the remedy. (The tracker FMU's loop with it: fmus/tracker/tests.) These need a graphics
//! adapter, like the other camera tests.

use crate::common;

use common::{ready, H};
use marths_camera::gray_frame::decode;
use plant::fmu::vr;

#[test]
fn external_frames_come_out_in_the_asked_window_and_bad_requests_are_errors() {
    let (mut p, mut v) = ready("external", |_| {});
    let (index, f) = decode(v.binary(vr::IMAGE)).expect("the reference frame at build");
    assert_eq!(
        (index, f.rect.width, f.rect.height),
        (0, 320, 240),
        "whole sensor"
    );
    v.set_integer(vr::AOI_X, 100);
    v.set_integer(vr::AOI_Y, 90);
    v.set_integer(vr::AOI_WIDTH, 64);
    v.set_integer(vr::AOI_HEIGHT, 40);
    v.set_real(vr::U1, 2.0);
    p.advance(&mut v, 0.0, H).unwrap();
    let (index, f) = decode(v.binary(vr::IMAGE)).unwrap();
    assert_eq!(
        (index, f.rect.x, f.rect.y, f.rect.width, f.rect.height),
        (1, 100, 90, 64, 40)
    );
    assert!(
        f.pixels.iter().any(|&g| g > 50),
        "the coupler's speckle is in view"
    );
    assert_eq!(v.integer(vr::FRAME), 1);
    assert_eq!((v.real(vr::X_CAMERA), v.real(vr::THETA_CAMERA)), (0.0, 0.0));

    let before = v.clone();
    let e = p.advance(&mut v, H, 2.0 * H).unwrap_err().message;
    assert!(
        e.contains("holds 2 camera frames") && e.contains("1 / camera_rate"),
        "{e}"
    );
    v.set_integer(vr::AOI_X, 300);
    let e = p.advance(&mut v, H, H).unwrap_err().message;
    assert!(
        e.contains("aoi_x") && e.contains("outside the 320 x 240 px sensor"),
        "{e}"
    );
    v.set_integer(vr::AOI_X, 100);
    assert_eq!(v, before, "refused steps change nothing");
    p.advance(&mut v, H, H).unwrap();
    assert_eq!(decode(v.binary(vr::IMAGE)).unwrap().0, 2);
}
