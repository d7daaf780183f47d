//! The pipelined camera of the virtual plant (issue 16, `camera_pipeline = true`): the frames of
//! step n are drawn and tracked on a second thread and their reading is output at the end of
//! step n + 1. Under the same drive (open loop, so the physics is the same) its readings are
//! the inline camera's one step later, bit for bit (the master's tracker indices measure the
//! delay of a whole run: `delay_samples` 1); its FMU state holds the camera's memory after the
//! frames in flight and the reading in flight, so a restored instance goes on bit for bit as
//! the uninterrupted run.
//!
//! These need a graphics adapter (a GPU, or Mesa's lavapipe / llvmpipe, as
//! virtual_camera_loop.rs); XDG_RUNTIME_DIR is set to /tmp if unset.

use std::f64::consts::PI;

use marths_fmi2::{Model, Values};
use plant::fmu::{vr, Plant};

const H: f64 = 1.0 / 1024.0;

fn ready(pipelined: bool) -> (Plant, Values) {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", "/tmp");
    }
    let mut vars = Values::from_spec(&Plant::spec());
    vars.set_string(vr::MODE, "virtual");
    vars.set_boolean(vr::CAMERA_PIPELINE, pipelined);
    let mut p = Plant::new(None);
    p.setup(&mut vars, 0.0)
        .unwrap_or_else(|e| panic!("virtual plant with camera: {}", e.message));
    (p, vars)
}

/// The sway and turn of virtual_camera_loop.rs.
fn drive(k: usize) -> [f64; 2] {
    let t = k as f64 * H;
    let ramp = (t / 0.25).min(1.0);
    let sway = 6.0 * ramp * (2.0 * PI * 2.0 * t).sin();
    let turn = 3.0 * ramp * (2.0 * PI * 3.0 * t).sin();
    [sway + turn, sway - turn]
}

/// Steps `from..from + n`: per step [stroke1, x_node, theta_node, x_camera, theta_camera, frame].
fn steps(p: &mut Plant, v: &mut Values, from: usize, n: usize) -> Vec<[f64; 6]> {
    (from..from + n)
        .map(|k| {
            let u = drive(k);
            v.set_real(vr::U1, u[0]);
            v.set_real(vr::U2, u[1]);
            p.advance(v, k as f64 * H, H)
                .unwrap_or_else(|e| panic!("step {k}: {}", e.message));
            [
                v.real(vr::STROKE1),
                v.real(vr::X_NODE),
                v.real(vr::THETA_NODE),
                v.real(vr::X_CAMERA),
                v.real(vr::THETA_CAMERA),
                v.integer(vr::FRAME) as f64,
            ]
        })
        .collect()
}

#[test]
fn pipelined_readings_are_the_inline_ones_one_step_later() {
    let n = 400;
    let (mut a, mut va) = ready(false);
    let (mut b, mut vb) = ready(true);
    let inline = steps(&mut a, &mut va, 0, n);
    let piped = steps(&mut b, &mut vb, 0, n);
    assert_eq!(piped[0][3..], [0.0, 0.0, 0.0], "nothing read yet at step 0");
    for k in 0..n {
        assert_eq!(piped[k][..3], inline[k][..3], "step {k}: physics");
        if k > 0 {
            assert_eq!(piped[k][3..], inline[k - 1][3..], "step {k}: camera");
        }
    }
}

#[test]
fn a_saved_pipelined_state_holds_the_reading_in_flight() {
    let (mut a, mut va) = ready(true);
    steps(&mut a, &mut va, 0, 300);
    let saved = a.save_state().unwrap();
    // saving waited for the frame in flight without disturbing the run
    let vars_at_300 = va.clone();
    let first = steps(&mut a, &mut va, 300, 60);
    a.restore(&saved).unwrap();
    let mut vb = vars_at_300.clone();
    let again = steps(&mut a, &mut vb, 300, 60);
    let mut fresh = Plant::new(None);
    fresh.restore(&saved).unwrap();
    let mut vc = vars_at_300;
    let other = steps(&mut fresh, &mut vc, 300, 60);
    for (run, name) in [(&again, "same instance"), (&other, "fresh instance")] {
        // the reading in flight at the save is output at the next step, and the camera tracks
        // on from its saved memory: physics, readings and frame counter bit for bit
        assert_eq!(run[0], first[0], "{name}: first step after the restore");
        for (k, (r, f)) in run.iter().zip(&first).enumerate() {
            assert_eq!(r, f, "{name}, step {}", 300 + k);
        }
    }
}
