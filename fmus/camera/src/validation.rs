//! Validation run of the camera and trackers (docs/MODEL.md "Camera and calibration": a cube
//! moving sideways in a 10 mm sine, as the seed study validated its camera, with a tracking
//! RMSE of 2.02 mm raw).
//!
//! A speckled block (100 x 100 x 50 mm) moves as x(t) = A sin(2 pi f t) (A = 10 mm, f = 1 Hz)
//! with its face 375 mm in front of the camera; each frame k at t = k / rate is rendered once
//! and tracked by both trackers; the error is the measured x minus x(t), and
//! RMSE = sqrt(mean(error^2)) over all frames.

use std::time::Instant;

use nalgebra::{Point3, Vector3};
use serde::Serialize;

use crate::camera::{Camera, CameraParams};
use crate::error::CameraError;
use crate::frame::PixelRect;
use crate::scene::{Material, SceneBox};
use crate::tracker::{Calibration, Tracker, TrackerMode};

/// Settings of a validation run.
#[derive(Clone, Debug, Serialize)]
pub struct ValidationConfig {
    /// Sensor size [px].
    pub width: u32,
    /// Sensor height [px].
    pub height: u32,
    /// Frame rate [Hz].
    pub rate_hz: f64,
    /// Length [s].
    pub duration_s: f64,
    /// Sine amplitude [m].
    pub amplitude_m: f64,
    /// Sine frequency [Hz].
    pub frequency_hz: f64,
    /// Square ROI side [px], centred on the image centre.
    pub roi_px: u32,
    /// Render only a window this much larger than the ROI on each side [px] (None: full frame).
    pub window_margin_px: Option<u32>,
}

impl Default for ValidationConfig {
    fn default() -> Self {
        Self {
            width: 640,
            height: 480,
            rate_hz: 1024.0,
            duration_s: 1.0,
            amplitude_m: 0.010,
            frequency_hz: 1.0,
            roi_px: 96,
            window_margin_px: Some(32),
        }
    }
}

/// Figures of one tracker.
#[derive(Clone, Debug, Default, Serialize)]
pub struct TrackerFigures {
    /// Root mean square error of the displacement [mm].
    pub rmse_mm: f64,
    /// Largest absolute displacement error [mm].
    pub max_error_mm: f64,
    /// Root mean square rotation (the block does not turn) [rad].
    pub rms_rotation_rad: f64,
    /// Mean tracking time per frame [ms].
    pub ms_per_frame: f64,
}

/// Outcome of a validation run.
#[derive(Clone, Debug, Serialize)]
pub struct ValidationReport {
    /// The settings.
    pub config: ValidationConfig,
    /// Frames rendered.
    pub frames: usize,
    /// Adapter that rendered them.
    pub adapter: String,
    /// Mean render time per frame [ms].
    pub render_ms_per_frame: f64,
    /// The improved tracker.
    pub improved: TrackerFigures,
    /// The seed study's tracker.
    pub seed_lk: TrackerFigures,
}

/// The validation block at lateral position `x` [m], face at z = 0.
pub fn block(x: f64) -> SceneBox {
    SceneBox::planar(
        Vector3::new(0.1, 0.1, 0.05),
        Point3::new(x, 0.0, -0.025),
        0.0,
        Material::Speckle {
            dark: 0.1,
            bright: 0.95,
            offset: [0.0, 0.0],
        },
    )
}

/// Camera parameters of the run (the seed camera, optionally a window around the ROI).
pub fn camera_params(cfg: &ValidationConfig) -> CameraParams {
    let mut p = CameraParams::seed(cfg.width, cfg.height, Point3::origin());
    if let Some(m) = cfg.window_margin_px {
        p.window = Some(window(cfg, m));
    }
    p
}

/// The ROI of the run: `roi_px` square at the image centre.
pub fn roi(cfg: &ValidationConfig) -> PixelRect {
    PixelRect::centred(
        (cfg.width as f64 - 1.0) / 2.0,
        (cfg.height as f64 - 1.0) / 2.0,
        cfg.roi_px,
        cfg.roi_px,
    )
}

fn window(cfg: &ValidationConfig, margin: u32) -> PixelRect {
    let r = roi(cfg);
    let x = r.x.saturating_sub(margin);
    let y = r.y.saturating_sub(margin);
    PixelRect {
        x,
        y,
        width: (r.width + 2 * margin).min(cfg.width - x),
        height: (r.height + 2 * margin).min(cfg.height - y),
    }
}

/// Renders and tracks the sine; both trackers see the same frames.
pub fn run_validation(cfg: &ValidationConfig) -> Result<ValidationReport, CameraError> {
    let params = camera_params(cfg);
    let calibration = Calibration {
        intrinsics: params.intrinsics,
        distance_m: crate::camera::SEED_DISTANCE_M,
    };
    let mut camera = Camera::new(params)?;
    let mut improved = Tracker::new(TrackerMode::Improved, roi(cfg), calibration)?;
    let mut seed = Tracker::new(TrackerMode::SeedLk, roi(cfg), calibration)?;
    let n = (cfg.duration_s * cfg.rate_hz).round() as usize + 1;
    let (mut t_render, mut t_imp, mut t_seed) = (0.0, 0.0, 0.0);
    let mut err_imp = Vec::with_capacity(n);
    let mut err_seed = Vec::with_capacity(n);
    let mut rot_imp = Vec::with_capacity(n);
    let mut rot_seed = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 / cfg.rate_hz;
        let x = cfg.amplitude_m * (2.0 * std::f64::consts::PI * cfg.frequency_hz * t).sin();
        let t0 = Instant::now();
        let frame = camera.render(&[block(x)])?;
        let t1 = Instant::now();
        let mi = improved.track(frame)?;
        let t2 = Instant::now();
        let ms = seed.track(frame)?;
        let t3 = Instant::now();
        t_render += (t1 - t0).as_secs_f64();
        t_imp += (t2 - t1).as_secs_f64();
        t_seed += (t3 - t2).as_secs_f64();
        err_imp.push(mi.x_m - x);
        err_seed.push(ms.x_m - x);
        rot_imp.push(mi.theta_rad);
        rot_seed.push(ms.theta_rad);
    }
    let rms = |v: &[f64]| (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt();
    let figures = |e: &[f64], r: &[f64], time: f64| TrackerFigures {
        rmse_mm: rms(e) * 1e3,
        max_error_mm: e.iter().fold(0.0f64, |m, v| m.max(v.abs())) * 1e3,
        rms_rotation_rad: rms(r),
        ms_per_frame: time / n as f64 * 1e3,
    };
    Ok(ValidationReport {
        config: cfg.clone(),
        frames: n,
        adapter: camera.adapter().to_string(),
        render_ms_per_frame: t_render / n as f64 * 1e3,
        improved: figures(&err_imp, &rot_imp, t_imp),
        seed_lk: figures(&err_seed, &rot_seed, t_seed),
    })
}
