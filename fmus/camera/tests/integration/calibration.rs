//! Acceptance of the virtual calibration (docs/MODEL.md "Camera and calibration"): the checkerboard rendered in 9 poses at
//! 375 mm, corners detected, Zhang's method: every intrinsic (focal lengths, principal point,
//! k1, k2, p1, p2) within 3 of the fit's own standard deviations of the renderer's camera, and
//! a mean reprojection error below 0.1 px.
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
    let (k, sd) = (res.intrinsics, res.std_dev);
    println!(
        "fx {:.3} (truth {:.3}, sd {:.3}), fy {:.3} ({:.3}, {:.3}), cx {:.3} ({}, {:.3}), cy {:.3} ({}, {:.3}), \
         k1 {:.4} ({}, {:.4}), k2 {:.4} ({}, {:.4}), p1 {:.2e} (0, {:.1e}), p2 {:.2e} (0, {:.1e}), \
         mean error {:.4} px, rms {:.4} px",
        k.fx, truth.fx, sd.fx, k.fy, truth.fy, sd.fy, k.cx, truth.cx, sd.cx, k.cy, truth.cy, sd.cy,
        k.k1, truth.k1, sd.k1, k.k2, truth.k2, sd.k2, k.p1, sd.p1, k.p2, sd.p2, res.mean_error_px,
        res.rms_error_px
    );
    assert!(
        res.mean_error_px < 0.1,
        "mean reprojection error {}",
        res.mean_error_px
    );
    // every intrinsic within 3 standard deviations of the renderer's, the deviations those of
    // the least-squares fit itself (CalibrationResult::std_dev: the residual variance through
    // (J^T J)^-1), not a figure chosen here; the renderer's lens has no tangential distortion
    let params = [
        ("fx", k.fx, truth.fx, sd.fx),
        ("fy", k.fy, truth.fy, sd.fy),
        ("cx", k.cx, truth.cx, sd.cx),
        ("cy", k.cy, truth.cy, sd.cy),
        ("k1", k.k1, truth.k1, sd.k1),
        ("k2", k.k2, truth.k2, sd.k2),
        ("p1", k.p1, truth.p1, sd.p1),
        ("p2", k.p2, truth.p2, sd.p2),
    ];
    for (name, got, want, sd) in params {
        assert!(
            sd.is_finite() && sd > 0.0,
            "{name}: standard deviation {sd}"
        );
        assert!(
            (got - want).abs() < 3.0 * sd,
            "{name} {got} vs the renderer's {want}: {:.2} standard deviations ({sd:e})",
            (got - want) / sd
        );
    }
    // and the nine views pin the lens down well enough that the check can fail: a distortion
    // coefficient of the wrong sign, or lost, lies beyond the bound
    for (name, want, sd) in [("k1", truth.k1, sd.k1), ("k2", truth.k2, sd.k2)] {
        assert!(
            3.0 * sd < want.abs(),
            "{name}: 3 sd = {} does not tell {want} from 0",
            3.0 * sd
        );
    }
    // the focal length to 0.2 %, as OpenCV's agreement is checked in
    // tests/python/test_camera_calibration.py
    assert!(
        3.0 * sd.fx < 2e-3 * truth.fx && 3.0 * sd.fy < 2e-3 * truth.fy,
        "focal length determined to {} / {} px only",
        3.0 * sd.fx,
        3.0 * sd.fy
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
