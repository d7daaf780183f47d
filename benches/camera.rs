//! Camera costs: render time per frame at four sensor sizes and with render
//! windows around ROIs of three sizes; tracker time per frame (improved and seed-lk) for three
//! ROI sizes, on frames of the validation sine (speckled block moving 10 mm at 1 Hz, 1024 Hz).
//!
//! `cargo bench -p marths-camera --bench camera` (XDG_RUNTIME_DIR=/tmp silences Mesa).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use marths_camera::validation::{block, camera_params, roi, ValidationConfig};
use marths_camera::{Calibration, Camera, CameraParams, Frame, Tracker, TrackerMode};
use nalgebra::Point3;

fn x_at(k: usize) -> f64 {
    0.010 * (2.0 * std::f64::consts::PI * k as f64 / 1024.0).sin()
}

fn render(c: &mut Criterion) {
    let mut g = c.benchmark_group("render");
    g.sample_size(20);
    for (w, h) in [(160u32, 120u32), (320, 240), (640, 480), (1280, 960)] {
        let mut camera = match Camera::new(CameraParams::seed(w, h, Point3::origin())) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("render bench skipped: {e}");
                return;
            }
        };
        let mut k = 0;
        g.bench_function(BenchmarkId::new("full", format!("{w}x{h}")), |b| {
            b.iter(|| {
                k += 1;
                camera
                    .render(&[block(x_at(k))])
                    .map(|f| f.pixels[0])
                    .unwrap_or(0)
            })
        });
    }
    for roi_px in [64u32, 96, 128] {
        let cfg = ValidationConfig {
            roi_px,
            ..Default::default()
        };
        let p = camera_params(&cfg);
        let win = p
            .window
            .map(|w| format!("{}x{}", w.width, w.height))
            .unwrap_or_default();
        let mut camera = match Camera::new(p) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("render bench skipped: {e}");
                return;
            }
        };
        let mut k = 0;
        g.bench_function(
            BenchmarkId::new("window_640x480", format!("roi{roi_px}_win{win}")),
            |b| {
                b.iter(|| {
                    k += 1;
                    camera
                        .render(&[block(x_at(k))])
                        .map(|f| f.pixels[0])
                        .unwrap_or(0)
                })
            },
        );
    }
    g.finish();
}

fn track(c: &mut Criterion) {
    let mut g = c.benchmark_group("track");
    g.sample_size(20);
    for (w, h, roi_px) in [
        (320u32, 240u32, 96u32),
        (640, 480, 64),
        (640, 480, 96),
        (640, 480, 128),
    ] {
        let cfg = ValidationConfig {
            width: w,
            height: h,
            roi_px,
            ..Default::default()
        };
        let p = camera_params(&cfg);
        let calibration = Calibration {
            intrinsics: p.intrinsics,
            distance_m: marths_camera::camera::SEED_DISTANCE_M,
        };
        let mut camera = match Camera::new(p) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("track bench skipped: {e}");
                return;
            }
        };
        // 256 consecutive frames (a quarter period), tracked over and over in order.
        let frames: Vec<Frame> = (0..256)
            .map(|k| camera.render(&[block(x_at(k))]).cloned())
            .collect::<Result<_, _>>()
            .expect("frames");
        for (name, mode) in [
            ("improved", TrackerMode::Improved),
            ("seed-lk", TrackerMode::SeedLk),
        ] {
            let mut tracker = Tracker::new(mode, roi(&cfg), calibration).expect("tracker");
            tracker.track(&frames[0]).expect("reference");
            let mut k = 0usize;
            g.bench_function(
                BenchmarkId::new(name, format!("{w}x{h}_roi{roi_px}")),
                |b| {
                    b.iter(|| {
                        k = k % 255 + 1;
                        if k == 1 {
                            // Start over from the reference so that the motion stays continuous.
                            tracker = Tracker::new(mode, roi(&cfg), calibration).expect("tracker");
                            tracker.track(&frames[0]).expect("reference");
                        }
                        tracker.track(&frames[k]).map(|m| m.x_m).unwrap_or(f64::NAN)
                    })
                },
            );
        }
    }
    g.finish();
}

criterion_group!(benches, render, track);
criterion_main!(benches);
