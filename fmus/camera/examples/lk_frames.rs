//! Saves the validation run's frames (the render window around the ROI) as PNG with their
//! ground truth, then times both trackers on the frames read back from those files, so that
//! `scripts/opencv_lk_bench.py` can time OpenCV's calcOpticalFlowPyrLK on the very same input.
//!
//! `cargo run --release -p marths-camera --example lk_frames -- OUT_DIR [width height roi frames rate [keep [bilinear|bicubic]]]`
//! writes OUT_DIR/frame_NNNNNN.png, OUT_DIR/meta.json (ROI in file coordinates, truth,
//! calibration) and OUT_DIR/ours.json (time per frame, RMSE, per-frame x of each tracker).

use std::time::Instant;

use marths_camera::validation::{camera_params, roi, ValidationConfig};
use marths_camera::{Calibration, Camera, Frame, PixelRect, Tracker, TrackerMode};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = std::path::PathBuf::from(
        args.get(1)
            .ok_or("usage: lk_frames OUT_DIR [width height roi frames rate]")?,
    );
    let num = |i: usize, d: f64| args.get(i).map(|s| s.parse::<f64>()).unwrap_or(Ok(d));
    let cfg = ValidationConfig {
        width: num(2, 640.0)? as u32,
        height: num(3, 480.0)? as u32,
        roi_px: num(4, 96.0)? as u32,
        duration_s: (num(5, 1025.0)? - 1.0) / num(6, 1024.0)?,
        rate_hz: num(6, 1024.0)?,
        ..Default::default()
    };
    std::fs::create_dir_all(&out)?;
    let params = camera_params(&cfg);
    let calibration = Calibration {
        intrinsics: params.intrinsics,
        distance_m: marths_camera::camera::SEED_DISTANCE_M,
    };
    let window = params.window.unwrap_or(PixelRect {
        x: 0,
        y: 0,
        width: cfg.width,
        height: cfg.height,
    });
    let mut camera = Camera::new(params)?;
    let n = (cfg.duration_s * cfg.rate_hz).round() as usize + 1;
    let mut truth = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 / cfg.rate_hz;
        let x = cfg.amplitude_m * (2.0 * std::f64::consts::PI * cfg.frequency_hz * t).sin();
        camera
            .render(&[marths_camera::validation::block(x)])?
            .save_png(&out.join(format!("frame_{k:06}.png")))?;
        truth.push(x);
    }
    // Read the files back: the trackers see exactly what OpenCV will see.
    let frames: Vec<Frame> = (0..n)
        .map(|k| {
            Frame::load_png(&out.join(format!("frame_{k:06}.png"))).map(|mut f| {
                f.rect.x = window.x;
                f.rect.y = window.y;
                f.full_width = cfg.width;
                f.full_height = cfg.height;
                f.index = k as u64;
                f
            })
        })
        .collect::<Result<_, _>>()?;
    let r = roi(&cfg);
    let mut results = serde_json::Map::new();
    for (name, mode) in [
        ("improved", TrackerMode::Improved),
        ("seed-lk", TrackerMode::SeedLk),
    ] {
        let mut best = f64::INFINITY;
        let mut xs = Vec::new();
        let mut iterations = 0usize;
        for _repeat in 0..3 {
            let mut tracker = Tracker::new(mode, r, calibration)?;
            if let Some(keep) = args.get(7) {
                tracker.keep = keep.parse()?;
            }
            if args.get(8).map(String::as_str) == Some("bilinear") {
                tracker.interpolation = marths_camera::lucas_kanade::Interpolation::Bilinear;
            }
            tracker.track(&frames[0])?;
            xs = vec![0.0];
            iterations = 0;
            let t0 = Instant::now();
            for f in &frames[1..] {
                let m = tracker.track(f)?;
                xs.push(m.x_m);
                iterations += m.iterations;
            }
            best = best.min(t0.elapsed().as_secs_f64() / (n - 1) as f64);
        }
        let rmse = (xs
            .iter()
            .zip(&truth)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt();
        println!(
            "{name:9} {:.4} ms/frame, RMSE {:.5} mm, {:.2} iterations/frame",
            best * 1e3,
            rmse * 1e3,
            iterations as f64 / (n - 1) as f64
        );
        results.insert(
            name.into(),
            serde_json::json!({"ms_per_frame": best * 1e3, "rmse_mm": rmse * 1e3, "x_m": xs}),
        );
    }
    let meta = serde_json::json!({
        "frames": n,
        "rate_hz": cfg.rate_hz,
        "sensor": [cfg.width, cfg.height],
        "window": [window.x, window.y, window.width, window.height],
        "roi_in_file": [r.x - window.x, r.y - window.y, r.width, r.height],
        "truth_x_m": truth,
        "intrinsics": calibration.intrinsics,
        "distance_m": calibration.distance_m,
        "adapter": camera.adapter(),
    });
    std::fs::write(out.join("meta.json"), serde_json::to_string(&meta)?)?;
    std::fs::write(out.join("ours.json"), serde_json::to_string(&results)?)?;
    Ok(())
}
