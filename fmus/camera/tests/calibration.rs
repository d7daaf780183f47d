//! Acceptance of the virtual calibration (docs/MODEL.md "Camera and calibration"): the checkerboard rendered in 9 poses at
//! 375 mm, corners detected, Zhang's method: focal length within 0.1 % of the renderer's, the
//! principal point within 2 px, k1 and k2 within half their true values, and a mean
//! reprojection error below 0.1 px.
use marths_camera::calibration::virtual_calibration;
use marths_camera::checkerboard::Board;
use marths_camera::CameraParams;
use nalgebra::Point3;

#[test]
fn virtual_calibration_recovers_the_renderer_camera() {
    let params = CameraParams::seed(640, 480, Point3::origin());
    let truth = params.intrinsics;
    let (res, frames) = virtual_calibration(&params, &Board::default()).expect("calibrates");
    if let Ok(dir) = std::env::var("MARTHS_CALIBRATION_DUMP") {
        let dir = std::path::PathBuf::from(dir);
        std::fs::create_dir_all(&dir).expect("dump dir");
        for (k, f) in frames.iter().enumerate() {
            f.save_png(&dir.join(format!("board_{k}.png")))
                .expect("png");
        }
        std::fs::write(
            dir.join("calibration.json"),
            serde_json::to_string_pretty(&res).expect("json"),
        )
        .expect("write");
    }
    let k = res.intrinsics;
    println!(
        "fx {:.3} (truth {:.3}), fy {:.3} ({:.3}), cx {:.3} ({}), cy {:.3} ({}), k1 {:.4}, k2 {:.4}, p1 {:.2e}, p2 {:.2e}, mean error {:.4} px, rms {:.4} px",
        k.fx, truth.fx, k.fy, truth.fy, k.cx, truth.cx, k.cy, truth.cy, k.k1, k.k2, k.p1, k.p2, res.mean_error_px, res.rms_error_px
    );
    assert!(
        (k.fx / truth.fx - 1.0).abs() < 1e-3,
        "fx {} vs {}",
        k.fx,
        truth.fx
    );
    assert!(
        (k.fy / truth.fy - 1.0).abs() < 1e-3,
        "fy {} vs {}",
        k.fy,
        truth.fy
    );
    assert!(
        res.mean_error_px < 0.1,
        "mean reprojection error {}",
        res.mean_error_px
    );
    // the principal point within 2 px of the renderer's (as OpenCV's agreement is checked in
    // tests/python/test_camera_calibration.py), and the lens's k1, k2 within half their true
    // values: a distortion read with the wrong sign, or lost, fails
    assert!(
        (k.cx - truth.cx).abs() < 2.0 && (k.cy - truth.cy).abs() < 2.0,
        "principal point ({}, {}) vs ({}, {})",
        k.cx,
        k.cy,
        truth.cx,
        truth.cy
    );
    assert!(
        (k.k1 - truth.k1).abs() < 0.5 * truth.k1.abs(),
        "k1 {} vs {}",
        k.k1,
        truth.k1
    );
    assert!(
        (k.k2 - truth.k2).abs() < 0.5 * truth.k2.abs(),
        "k2 {} vs {}",
        k.k2,
        truth.k2
    );
}

/// The renderer draws the board corners where the lens model of `Intrinsics::project` puts
/// them, and the detector finds them there (independent of Zhang's method).
#[test]
fn detected_corners_match_the_projected_board() {
    use marths_camera::checkerboard::{calibration_poses, detect_corners};
    let params = CameraParams::seed(640, 480, Point3::origin());
    let board = Board::default();
    let mut cam = marths_camera::Camera::new(params.clone()).expect("camera");
    let mut worst: f64 = 0.0;
    for pose in calibration_poses(Point3::origin()) {
        let frame = cam
            .render(&[board.scene_box(&pose)])
            .expect("render")
            .clone();
        let found = detect_corners(&frame, &board).expect("corners");
        let errs: Vec<(f64, f64)> = board
            .corners()
            .iter()
            .zip(&found)
            .map(|(c, f)| {
                let p = params
                    .intrinsics
                    .project(&(params.camera_from_world * pose * Point3::new(c.x, c.y, 0.0)));
                (f.x - p.x, f.y - p.y)
            })
            .collect();
        let mean = errs
            .iter()
            .fold((0.0, 0.0), |a, e| (a.0 + e.0 / 9.0, a.1 + e.1 / 9.0));
        println!(
            "mean offset {:+.4} {:+.4}  {:?}",
            mean.0,
            mean.1,
            errs.iter()
                .map(|e| format!("{:+.3},{:+.3}", e.0, e.1))
                .collect::<Vec<_>>()
        );
        worst = errs.iter().map(|e| e.0.hypot(e.1)).fold(worst, f64::max);
    }
    println!("largest corner error {worst:.4} px");
    assert!(worst < 0.1, "largest corner error {worst} px");
}
