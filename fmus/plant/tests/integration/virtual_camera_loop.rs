//! The camera in the loop of the virtual plant FMU (docs/MODEL.md "Tracker"), short runs for CI: the bay is
//! driven as the closed loop drives it (a sway with a differential that turns the coupler),
//! every frame is rendered by marths-camera and tracked, and the camera outputs are compared
//! with the bay's true node motion:
//! - improved tracker at 1024 Hz: normalised RMSE (RMSE / (max - min) of the truth, the seed's
//!   Eq. 7) <= 0.2 % on displacement and on rotation, and the cross-correlation delay 0 samples
//!   (the reading is of the frame at the end of the same step); `seed-lk` printed beside it;
//! - `camera_rate` below 1024 Hz takes a frame every 1024 / rate samples and holds the reading;
//! - `frames_dir` saves one PNG per frame (the reference included).
//!
//! These need a graphics adapter (a GPU, or Mesa's lavapipe / llvmpipe: `apt-get install -y
//! mesa-vulkan-drivers libgl1-mesa-dri libegl1`); XDG_RUNTIME_DIR is set to /tmp if unset
//! (Mesa warns without one).

use crate::common;

use common::{drive, ready, steps, H};
use marths_fmi::{Model, Values};
use plant::fmu::{vr, Plant};

struct Run {
    x: Vec<f64>,
    theta: Vec<f64>,
    x_cam: Vec<f64>,
    theta_cam: Vec<f64>,
    frames: Vec<i32>,
}

fn run(p: &mut Plant, vars: &mut Values, steps: usize) -> Run {
    let mut r = Run {
        x: vec![],
        theta: vec![],
        x_cam: vec![],
        theta_cam: vec![],
        frames: vec![],
    };
    for k in 0..steps {
        let u = drive(k);
        vars.set_real(vr::U1, u[0]);
        vars.set_real(vr::U2, u[1]);
        p.advance(vars, k as f64 * H, H)
            .unwrap_or_else(|e| panic!("step {k}: {}", e.message));
        r.x.push(vars.real(vr::X_NODE));
        r.theta.push(vars.real(vr::THETA_NODE));
        r.x_cam.push(vars.real(vr::X_CAMERA));
        r.theta_cam.push(vars.real(vr::THETA_CAMERA));
        r.frames.push(vars.integer(vr::FRAME));
    }
    r
}

/// RMSE / (max - min) of the truth, in %.
fn nrmse_pct(truth: &[f64], measured: &[f64]) -> f64 {
    let n = truth.len() as f64;
    let e = truth
        .iter()
        .zip(measured)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        / n;
    let (lo, hi) = truth
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    100.0 * e.sqrt() / (hi - lo)
}

/// The lag r in -max..=max that maximises sum a[k] b[k + r].
fn delay(a: &[f64], b: &[f64], max: i64) -> i64 {
    let n = a.len() as i64;
    let corr = |r: i64| -> f64 {
        (0..n)
            .filter(|k| (0..n).contains(&(k + r)))
            .map(|k| a[k as usize] * b[(k + r) as usize])
            .sum()
    };
    (-max..=max)
        .max_by(|&r, &s| corr(r).total_cmp(&corr(s)))
        .unwrap()
}

#[test]
fn improved_tracker_follows_the_node_within_0_2_percent_without_delay() {
    let steps = 768;
    let (mut p, mut vars) = ready("improved", |_| {});
    println!("camera adapter: {:?}", p.camera_adapter());
    let t0 = std::time::Instant::now();
    let r = run(&mut p, &mut vars, steps);
    let wall = t0.elapsed().as_secs_f64();
    assert_eq!(
        r.frames,
        (1..=steps as i32).collect::<Vec<_>>(),
        "one frame per sample"
    );
    let ex = nrmse_pct(&r.x, &r.x_cam);
    let et = nrmse_pct(&r.theta, &r.theta_cam);
    let (dx, dt) = (delay(&r.x, &r.x_cam, 16), delay(&r.theta, &r.theta_cam, 16));
    let range = |v: &[f64]| {
        v.iter().fold(f64::NEG_INFINITY, |m, &a| m.max(a))
            - v.iter().fold(f64::INFINITY, |m, &a| m.min(a))
    };
    println!(
        "improved, 320x240 at 1024 Hz, {steps} frames ({:.0} us per step in this build): node x \
         range {:.3} mm, NRMSE {ex:.4} %, delay {dx}; theta range {:.3e} rad, NRMSE {et:.4} %, \
         delay {dt}",
        wall / steps as f64 * 1e6,
        range(&r.x) * 1e3,
        range(&r.theta)
    );
    assert!(ex <= 0.2, "displacement NRMSE {ex} % > 0.2 %");
    assert!(et <= 0.2, "rotation NRMSE {et} % > 0.2 %");
    assert_eq!(
        (dx, dt),
        (0, 0),
        "camera delay against the true node motion"
    );

    let (mut s, mut vs) = ready("seed-lk", |_| {});
    let r = run(&mut s, &mut vs, steps);
    println!(
        "seed-lk, same drive: node x NRMSE {:.3} %, theta NRMSE {:.3} %",
        nrmse_pct(&r.x, &r.x_cam),
        nrmse_pct(&r.theta, &r.theta_cam)
    );
}

#[test]
fn lower_camera_rates_hold_the_reading_between_frames() {
    let (mut p, mut vars) = ready("improved", |v| v.set_real(vr::CAMERA_RATE, 256.0));
    let r = run(&mut p, &mut vars, 64);
    for (k, f) in r.frames.iter().enumerate() {
        assert_eq!(*f as usize, (k + 1) / 4, "sample {}", k + 1);
        if (k + 1) % 4 != 0 {
            let prev = if k == 0 { 0.0 } else { r.x_cam[k - 1] };
            assert_eq!(r.x_cam[k], prev, "held between frames at sample {}", k + 1);
        } else {
            // a fresh reading of this sample's pose
            assert!(
                (r.x_cam[k] - r.x[k]).abs() < 2e-5,
                "{} vs {}",
                r.x_cam[k],
                r.x[k]
            );
        }
    }
}

#[test]
fn frames_dir_gets_one_png_per_frame() {
    let dir = std::env::temp_dir().join(format!("marths_plant_frames_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_string_lossy().to_string();
    let (mut p, mut vars) = ready("improved", |v| v.set_string(vr::FRAMES_DIR, &d));
    run(&mut p, &mut vars, 5);
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    assert_eq!(
        names,
        (0..=5)
            .map(|k| format!("frame_{k:06}.png"))
            .collect::<Vec<_>>()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// FMU state with the camera on: after a restore the run goes on bit for bit, camera readings
/// included, in the same instance (whose camera has moved on) and in a fresh one (whose camera
/// is built anew): the state carries the camera's memory (its last image motions and the
/// tracker's), for both trackers.
#[test]
fn restored_states_go_on_exactly_as_the_uninterrupted_run() {
    // the pipelined camera (`camera_pipeline`) saves the camera's memory after the frames in flight and
    // the reading in flight: a restore goes on bit for bit there too
    for (tracker, pipelined) in [("improved", false), ("seed-lk", false), ("improved", true)] {
        let (mut a, mut va) = ready(tracker, |v| v.set_boolean(vr::CAMERA_PIPELINE, pipelined));
        let tracker = if pipelined {
            format!("{tracker}, pipelined")
        } else {
            tracker.to_string()
        };
        steps(&mut a, &mut va, 0, 400);
        let saved = a.save_state().unwrap();
        let (vars_at_400, first) = (va.clone(), steps(&mut a, &mut va, 400, 100));
        assert!(
            first
                .iter()
                .any(|r| r[common::CAMERA] != first[0][common::CAMERA]),
            "{tracker}: the camera reading moves"
        );
        let mut a = Plant::restore(&saved, Some(a)).unwrap();
        let mut vb = vars_at_400.clone();
        let again = steps(&mut a, &mut vb, 400, 100);
        let mut fresh = Plant::restore(&saved, None).unwrap();
        let mut vc = vars_at_400;
        let other = steps(&mut fresh, &mut vc, 400, 100);
        for (run, name) in [(&again, "same instance"), (&other, "fresh instance")] {
            for (k, (r, f)) in run.iter().zip(&first).enumerate() {
                assert_eq!(r, f, "{tracker}, {name}, step {}", 400 + k);
            }
        }
    }
}
