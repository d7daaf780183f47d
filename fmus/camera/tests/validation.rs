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
