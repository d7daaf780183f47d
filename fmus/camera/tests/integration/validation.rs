//! Acceptance of the tracker validation (docs/MODEL.md "Camera and calibration"): a block moving sideways in a 10 mm, 1 Hz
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

/// The block turns in a 0.004 rad, 4 Hz sine about the optical axis while sliding 2 mm (one
/// period, 257 frames at 1024 Hz, 128 px ROI), rendered and tracked by `mode`: the true and
/// the measured (rotation, displacement) of every frame.
fn turning_block(mode: marths_camera::TrackerMode) -> Vec<[f64; 4]> {
    use marths_camera::validation::{camera_params, roi};
    use marths_camera::{Calibration, Camera, Material, SceneBox, Tracker};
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
    let mut tracker = Tracker::new(mode, roi(&cfg), calibration).expect("tracker");
    (0..257)
        .map(|k| {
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
            [theta, m.theta_rad, x, m.x_m]
        })
        .collect()
}

fn rmse(r: &[[f64; 4]], truth: usize, measured: usize) -> f64 {
    (r.iter()
        .map(|v| (v[measured] - v[truth]).powi(2))
        .sum::<f64>()
        / r.len() as f64)
        .sqrt()
}

/// The improved tracker's rotation through the renderer (see [`turning_block`]): the rotation
/// RMSE is printed and must stay below 1 % of the amplitude.
#[test]
fn rotation_is_measured_counterclockwise_positive() {
    let r = turning_block(marths_camera::TrackerMode::Improved);
    let (rmse_theta, rmse_x) = (rmse(&r, 0, 1), rmse(&r, 2, 3));
    println!(
        "rotation RMSE {rmse_theta:.3e} rad (amplitude 4e-3), displacement RMSE {:.5} mm",
        rmse_x * 1e3
    );
    assert!(rmse_theta < 0.01 * 0.004, "rotation RMSE {rmse_theta}");
    assert!(rmse_x < 0.05e-3, "displacement RMSE {rmse_x}");
}

/// `seed-lk` on the same turning block against the rendered truth: the least-squares gain of
/// the measured on the true rotation is 1 within 10 % (a sign error reads -1, a lost or doubled
/// scale 0 or 2), and what the gain does not explain stays below 10 % of the amplitude (the
/// seed tracker integrates frame-to-frame flow, so it drifts, unlike the improved one).
#[test]
fn seed_lk_measures_the_rotation_with_its_sign_and_scale() {
    let r = turning_block(marths_camera::TrackerMode::SeedLk);
    let gain = |t: usize, m: usize| {
        r.iter().map(|v| v[t] * v[m]).sum::<f64>() / r.iter().map(|v| v[t] * v[t]).sum::<f64>()
    };
    let (g_theta, g_x) = (gain(0, 1), gain(2, 3));
    let (rmse_theta, rmse_x) = (rmse(&r, 0, 1), rmse(&r, 2, 3));
    println!(
        "seed-lk: rotation gain {g_theta:.4}, RMSE {rmse_theta:.3e} rad (amplitude 4e-3); \
         displacement gain {g_x:.4}, RMSE {:.4} mm (amplitude 2 mm)",
        rmse_x * 1e3
    );
    assert!((g_theta - 1.0).abs() < 0.1, "rotation gain {g_theta}");
    assert!(rmse_theta < 0.1 * 0.004, "rotation RMSE {rmse_theta}");
    assert!((g_x - 1.0).abs() < 0.1, "displacement gain {g_x}");
    assert!(rmse_x < 0.1 * 0.002, "displacement RMSE {rmse_x}");
}
