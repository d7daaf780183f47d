//! Acceptance of the tracker validation (issue 6): a block moving sideways in a 10 mm, 1 Hz
//! sine 375 mm in front of the camera, one full period at 1024 Hz (1025 frames, 640x480 sensor,
//! 96 px ROI, 160 px render window): RMSE of the improved tracker <= 0.05 mm; the seed-lk
//! figure is printed beside it.
use marths_camera::validation::{run_validation, ValidationConfig};

#[test]
fn sine_validation_meets_the_rmse_target() {
    let cfg = ValidationConfig::default();
    let report = run_validation(&cfg).expect("validation runs");
    println!("{}", serde_json::to_string_pretty(&report).expect("json"));
    assert!(
        report.improved.rmse_mm <= 0.05,
        "improved RMSE {} mm",
        report.improved.rmse_mm
    );
    // The block does not turn: the improved tracker must not see rotation either.
    assert!(
        report.improved.rms_rotation_rad < 1e-4,
        "rotation {}",
        report.improved.rms_rotation_rad
    );
}

/// The improved tracker's rotation through the renderer: the block turns in a 0.004 rad,
/// 4 Hz sine about the optical axis while sliding 2 mm (one period, 257 frames at 1024 Hz,
/// 128 px ROI); the rotation RMSE is printed and must stay below 1 % of the amplitude.
#[test]
fn rotation_is_measured_counterclockwise_positive() {
    use marths_camera::validation::{camera_params, roi};
    use marths_camera::{Calibration, Camera, Material, SceneBox, Tracker, TrackerMode};
    use nalgebra::{Point3, Vector3};
    let cfg = ValidationConfig {
        roi_px: 128,
        ..Default::default()
    };
    let params = camera_params(&cfg);
    let calibration = Calibration {
        intrinsics: params.intrinsics,
        distance_m: 0.375,
    };
    let mut camera = Camera::new(params).expect("camera");
    let mut tracker = Tracker::new(TrackerMode::Improved, roi(&cfg), calibration).expect("tracker");
    let (mut se_theta, mut se_x, n) = (0.0, 0.0, 257);
    for k in 0..n {
        let w = 2.0 * std::f64::consts::PI * 4.0 * k as f64 / 1024.0;
        let (theta, x) = (0.004 * w.sin(), 0.002 * w.sin());
        let b = SceneBox::planar(
            Vector3::new(0.1, 0.1, 0.05),
            Point3::new(x, 0.0, -0.025),
            theta,
            Material::Speckle {
                dark: 0.1,
                bright: 0.95,
                offset: [0.0, 0.0],
            },
        );
        let m = tracker
            .track(camera.render(&[b]).expect("render"))
            .expect("track");
        se_theta += (m.theta_rad - theta).powi(2);
        se_x += (m.x_m - x).powi(2);
    }
    let (rmse_theta, rmse_x) = ((se_theta / n as f64).sqrt(), (se_x / n as f64).sqrt());
    println!(
        "rotation RMSE {rmse_theta:.3e} rad (amplitude 4e-3), displacement RMSE {:.5} mm",
        rmse_x * 1e3
    );
    assert!(rmse_theta < 0.01 * 0.004, "rotation RMSE {rmse_theta}");
    assert!(rmse_x < 0.05e-3, "displacement RMSE {rmse_x}");
}
