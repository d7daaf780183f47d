//! Renderer behaviour the trackers rely on: black background, the render window is exactly the
//! matching crop of the full picture, PNG dumps read back identically, and bad parameters are
//! errors that name the parameter; cameras live side by side and are freed in any order.
use marths_camera::validation::block;
use marths_camera::{Camera, CameraError, CameraParams, Frame, Material, PixelRect, SceneBox};
use nalgebra::{Point3, Vector3};

fn params() -> CameraParams {
    CameraParams::seed(320, 240, Point3::origin())
}

/// A full-frame camera and one rendering only the 96x80 window at (100, 60).
fn full_and_windowed() -> (Camera, Camera, PixelRect) {
    let win = PixelRect {
        x: 100,
        y: 60,
        width: 96,
        height: 80,
    };
    let windowed = Camera::new(CameraParams {
        window: Some(win),
        ..params()
    })
    .expect("camera");
    (Camera::new(params()).expect("camera"), windowed, win)
}

#[test]
fn window_is_the_crop_of_the_full_frame() {
    let (mut full, mut windowed, win) = full_and_windowed();
    let scene = [block(0.0031)];
    let a = full.render(&scene).expect("full").clone();
    let b = windowed.render(&scene).expect("window").clone();
    assert_eq!(b.rect, win);
    let mut worst = 0i32;
    let mut differing = 0usize;
    for y in win.y..win.y + win.height {
        for x in win.x..win.x + win.width {
            let d = (a.get(x, y).expect("in full") as i32 - b.get(x, y).expect("in window") as i32)
                .abs();
            worst = worst.max(d);
            differing += (d > 0) as usize;
        }
    }
    // Only float rounding of the shifted viewport may flip a grey level here and there.
    assert!(
        worst <= 1 && differing * 100 < (win.width * win.height) as usize,
        "worst {worst}, {differing} pixels differ"
    );
}

#[test]
fn background_is_black_and_the_block_is_lit() {
    let mut cam = Camera::new(params()).expect("camera");
    let f = cam.render(&[block(0.0)]).expect("render").clone();
    assert_eq!(f.get(0, 0), Some(0), "corner is background");
    let centre: Vec<u8> = (150..170).map(|x| f.get(x, 120).expect("inside")).collect();
    let mean = centre.iter().map(|&v| v as f64).sum::<f64>() / centre.len() as f64;
    assert!(mean > 40.0, "speckle face is dark: {centre:?}");
    assert!(
        centre.iter().max() != centre.iter().min(),
        "speckle face has no texture"
    );
    assert_eq!(
        cam.render(&[]).expect("empty scene").index,
        1,
        "frame counter"
    );
}

#[test]
fn png_dump_reads_back_identically() {
    let dir = std::env::temp_dir().join(format!("marths_camera_png_{}", std::process::id()));
    let mut cam = Camera::new(CameraParams {
        png_dir: Some(dir.clone()),
        ..params()
    })
    .expect("camera");
    let f = cam.render(&[block(0.0)]).expect("render").clone();
    let back = Frame::load_png(&dir.join("frame_000000.png")).expect("png");
    assert_eq!(back.pixels, f.pixels);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_parameters_are_errors_naming_the_parameter() {
    let e = Camera::new(CameraParams {
        msaa: 3,
        ..params()
    })
    .err()
    .expect("msaa 3 rejected");
    assert!(
        matches!(e, CameraError::Parameter { name: "msaa", .. }),
        "{e}"
    );
    let e = Camera::new(CameraParams {
        window: Some(PixelRect {
            x: 300,
            y: 0,
            width: 64,
            height: 64,
        }),
        ..params()
    })
    .err()
    .expect("window outside rejected");
    assert!(e.to_string().contains("window"), "{e}");
    let mut cam = Camera::new(params()).expect("camera");
    let mut bad = block(0.0);
    bad.size.x = f64::NAN;
    let e = cam.render(&[bad]).expect_err("NaN size rejected");
    assert!(matches!(e, CameraError::Scene { index: 0, .. }), "{e}");
}

#[test]
fn moved_window_is_the_crop_at_its_new_place() {
    let (mut full, mut windowed, _) = full_and_windowed();
    windowed.move_window(130, 90).expect("inside the sensor");
    let scene = [block(-0.002)];
    let a = full.render(&scene).expect("full").clone();
    let b = windowed.render(&scene).expect("window").clone();
    assert_eq!(
        (b.rect.x, b.rect.y, b.rect.width, b.rect.height),
        (130, 90, 96, 80)
    );
    let worst = (90..170)
        .flat_map(|y| (130..226).map(move |x| (x, y)))
        .map(|(x, y)| {
            (a.get(x, y).expect("full") as i32 - b.get(x, y).expect("window") as i32).abs()
        })
        .max()
        .unwrap_or(0);
    assert!(
        worst <= 1,
        "moved window differs from the crop by {worst} grey levels"
    );
    let e = windowed
        .move_window(300, 0)
        .expect_err("window leaving the sensor");
    assert!(e.to_string().contains("window"), "{e}");
}

/// Two cameras live at once, freed in either order, each drawing the same picture until it is
/// freed (the plant FMU's case, two camera-on instances in one host, is
/// tests/python/test_plant_virtual.py::test_two_live_camera_plants_are_freed_in_either_order).
#[test]
fn two_live_cameras_are_freed_in_either_order() {
    let draw = |c: &mut Camera| {
        c.render(&[SceneBox::planar(
            Vector3::new(0.1, 0.1, 0.05),
            Point3::new(0.0, 0.0, -0.025),
            0.0,
            Material::Speckle {
                dark: 0.1,
                bright: 0.95,
                offset: [0.0, 0.0],
            },
        )])
        .expect("render")
        .pixels
        .clone()
    };
    for second_first in [true, false] {
        let mut a = Camera::new(params()).expect("camera a");
        let mut b = Camera::new(params()).expect("camera b");
        let (pa, pb) = (draw(&mut a), draw(&mut b));
        assert_eq!(pa, pb, "the same scene, the same picture");
        if second_first {
            drop(b);
            assert_eq!(draw(&mut a), pa);
            drop(a);
        } else {
            drop(a);
            assert_eq!(draw(&mut b), pb);
            drop(b);
        }
    }
}
