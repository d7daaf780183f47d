//! The tracker FMU in the loop with the virtual plant's `tracker = external` (docs/MODEL.md
//! "Tracker"), both models in-process as a host would step them: each 1/1024 s step the plant
//! draws the frame in the window `aoi_*` the tracker asked for after the previous frame, its
//! `image` goes to the tracker, and at initialization the tracker's first window goes to the
//! plant and the plant's reference frame to the tracker. Against the plant's built-in tracker
//! under the same commands (the same frames through the same code): equal to 1e-12, improved and
//! seed-lk; whole-sensor frames (the window inputs left at their start values) and a lens from
//! the virtual checkerboard calibration instead of the renderer's: within the tracker goals
//! (normalised RMSE <= 0.2 % on x and theta against the bay's true node motion).
//!
//! These need a graphics adapter (a GPU, or Mesa's lavapipe / llvmpipe), like the plant's
//! camera-loop tests.

#[path = "../../plant/tests/common/mod.rs"]
mod common;

use common::{drive, ready, H};
use marths_camera::calibration::virtual_calibration_seed;
use marths_camera::Intrinsics;
use marths_fmi::{Context, Model, Values};
use plant::fmu::vr as pv;
use tracker::{vr as tv, Tracker};

/// Steps of each run: the drive's ramp (0.25 s) and half a second of its full swing (as the
/// plant's camera-loop test).
const STEPS: usize = 768;

/// Per step: the true node x, theta and the tracked x, theta.
struct Run {
    truth: Vec<[f64; 2]>,
    camera: Vec<[f64; 2]>,
}

/// The plant with its built-in tracker `mode`.
fn built_in(mode: &str) -> Run {
    let (mut p, mut v) = ready(mode, |_| {});
    let mut r = Run {
        truth: vec![],
        camera: vec![],
    };
    for k in 0..STEPS {
        let u = drive(k);
        v.set_real(pv::U1, u[0]);
        v.set_real(pv::U2, u[1]);
        p.advance(&mut v, k as f64 * H, H)
            .unwrap_or_else(|e| panic!("built-in, step {k}: {}", e.message));
        r.truth.push([v.real(pv::X_NODE), v.real(pv::THETA_NODE)]);
        r.camera
            .push([v.real(pv::X_CAMERA), v.real(pv::THETA_CAMERA)]);
    }
    r
}

const AOI: [(marths_fmi::Int, marths_fmi::Int); 4] = [
    (tv::AOI_X, pv::AOI_X),
    (tv::AOI_Y, pv::AOI_Y),
    (tv::AOI_WIDTH, pv::AOI_WIDTH),
    (tv::AOI_HEIGHT, pv::AOI_HEIGHT),
];

/// The external plant and the tracker FMU (`set` on the tracker's parameters); `wire_aoi`:
/// the tracker's window goes to the plant (else the plant draws the whole sensor).
fn external(set: impl Fn(&mut Values), wire_aoi: bool) -> Run {
    let ctx = Context::new("tracker", None);
    let mut tv_ = Values::from_spec(&Tracker::spec());
    set(&mut tv_);
    // initialization, in the order plant then tracker: the tracker's first window to the
    // plant, the plant's reference frame to the tracker
    Tracker::build(&mut tv_, &ctx).unwrap_or_else(|e| panic!("tracker: {e}"));
    let (mut p, mut pv_) = ready("external", |v| {
        if wire_aoi {
            for (from, to) in AOI {
                v.set_integer(to, tv_.integer(from));
            }
        }
    });
    tv_.set_binary(tv::IMAGE, pv_.binary(pv::IMAGE));
    let mut t = Tracker::build(&mut tv_, &ctx).unwrap_or_else(|e| panic!("tracker: {e}"));
    let mut r = Run {
        truth: vec![],
        camera: vec![],
    };
    for k in 0..STEPS {
        let u = drive(k);
        pv_.set_real(pv::U1, u[0]);
        pv_.set_real(pv::U2, u[1]);
        if wire_aoi {
            for (from, to) in AOI {
                pv_.set_integer(to, tv_.integer(from));
            }
        }
        p.advance(&mut pv_, k as f64 * H, H)
            .unwrap_or_else(|e| panic!("external plant, step {k}: {}", e.message));
        assert_eq!(
            (pv_.real(pv::X_CAMERA), pv_.real(pv::THETA_CAMERA)),
            (0.0, 0.0),
            "the external plant tracks nothing"
        );
        assert_eq!(pv_.integer(pv::FRAME), k as i32 + 1, "frames still count");
        tv_.set_binary(tv::IMAGE, pv_.binary(pv::IMAGE));
        t.do_step(&mut tv_, k as f64 * H, H, &ctx)
            .unwrap_or_else(|e| panic!("tracker, step {k}: {e}"));
        assert_eq!(tv_.integer(tv::FRAME), k as i32 + 1);
        r.truth
            .push([pv_.real(pv::X_NODE), pv_.real(pv::THETA_NODE)]);
        r.camera
            .push([tv_.real(tv::X_CAMERA), tv_.real(tv::THETA_CAMERA)]);
    }
    r
}

/// RMSE / (max - min) of the truth, in %, of component `c`.
fn nrmse_pct(r: &Run, c: usize) -> f64 {
    let n = r.truth.len() as f64;
    let e = r
        .truth
        .iter()
        .zip(&r.camera)
        .map(|(a, b)| (a[c] - b[c]).powi(2))
        .sum::<f64>()
        / n;
    let (lo, hi) = r
        .truth
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v[c]), h.max(v[c]))
        });
    100.0 * e.sqrt() / (hi - lo)
}

fn assert_same(mode: &str) {
    let a = built_in(mode);
    let b = external(|v| v.set_string(tv::MODE, mode), true);
    let worst = a
        .camera
        .iter()
        .zip(&b.camera)
        .map(|(x, y)| (x[0] - y[0]).abs().max((x[1] - y[1]).abs()))
        .fold(0.0, f64::max);
    let moved = a.truth.iter().map(|t| t[0].abs()).fold(0.0, f64::max);
    println!(
        "{mode}: tracker FMU vs built-in over {STEPS} frames: largest difference {worst:e} \
         (node x up to {:.3} mm; NRMSE x {:.4} %, theta {:.4} %)",
        moved * 1e3,
        nrmse_pct(&b, 0),
        nrmse_pct(&b, 1)
    );
    assert!(moved > 1e-3, "the node moved ({moved} m)");
    assert!(worst <= 1e-12, "{mode}: {worst}");
    assert_eq!(a.truth, b.truth, "the same bay under the same commands");
}

#[test]
fn tracker_fmu_equals_the_built_in_improved_tracker() {
    assert_same("improved");
}

#[test]
fn tracker_fmu_equals_the_built_in_seed_lk_tracker() {
    assert_same("seed-lk");
}

fn assert_within_goals(what: &str, r: &Run) {
    let (ex, et) = (nrmse_pct(r, 0), nrmse_pct(r, 1));
    println!("{what}: NRMSE x {ex:.4} %, theta {et:.4} %");
    assert!(
        ex <= 0.2 && et <= 0.2,
        "{what}: NRMSE x {ex} %, theta {et} %"
    );
}

#[test]
fn whole_sensor_frames_are_tracked_within_the_goals() {
    assert_within_goals("whole-sensor frames", &external(|_| {}, false));
}

#[test]
fn calibrated_intrinsics_track_within_the_goals() {
    // the lab's way: the checkerboard calibration of this camera, not the renderer's lens
    let cal = virtual_calibration_seed(320, 240).expect("calibrates");
    let k: Intrinsics = cal.intrinsics;
    println!("calibrated lens: {k:?}");
    assert_ne!(
        k,
        Intrinsics::seed(320, 240),
        "an estimate, not the exact lens"
    );
    let r = external(
        |v| {
            for (h, x) in [
                (tv::FX, k.fx),
                (tv::FY, k.fy),
                (tv::CX, k.cx),
                (tv::CY, k.cy),
                (tv::K1, k.k1),
                (tv::K2, k.k2),
                (tv::K3, k.k3),
                (tv::P1, k.p1),
                (tv::P2, k.p2),
            ] {
                v.set_real(h, x);
            }
        },
        true,
    );
    assert_within_goals(
        &format!(
            "calibrated lens (RMS reprojection {:.3} px)",
            cal.rms_error_px
        ),
        &r,
    );
}
