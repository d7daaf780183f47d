//! What the camera-in-the-loop tests share: a virtual plant with its camera, the drive of the
//! closed loop, and a recorder of the outputs step by step. Each test crate that includes it
//! uses a part of it, so the rest is dead code there.
#![allow(dead_code)]

use std::f64::consts::PI;

use marths_fmi::{Model, Values};
use plant::fmu::{vr, Plant};

pub const H: f64 = 1.0 / 1024.0;

/// The virtual plant with its camera and `tracker`, `set` applied to the parameters first;
/// XDG_RUNTIME_DIR is set to /tmp if unset (Mesa warns without one).
pub fn ready(tracker: &str, set: impl Fn(&mut Values)) -> (Plant, Values) {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", "/tmp");
    }
    let mut vars = Values::from_spec(&Plant::spec());
    vars.set_string(vr::MODE, "virtual");
    vars.set_string(vr::TRACKER, tracker);
    set(&mut vars);
    let p = Plant::new(&mut vars, None, 0.0)
        .unwrap_or_else(|e| panic!("virtual plant with camera: {}", e.message));
    (p, vars)
}

/// Sway at 2 Hz growing to 6 mm and a 3 Hz differential of 3 mm (the coupler turns): about the
/// node motion of the El Centro x0.8 loop (x +/-5 mm, theta +/-0.015 rad).
pub fn drive(k: usize) -> [f64; 2] {
    let t = k as f64 * H;
    let ramp = (t / 0.25).min(1.0);
    let sway = 6.0 * ramp * (2.0 * PI * 2.0 * t).sin();
    let turn = 3.0 * ramp * (2.0 * PI * 3.0 * t).sin();
    [sway + turn, sway - turn]
}

/// Index of the first camera output in a row of [`steps`].
pub const CAMERA: usize = 5;

/// Steps `from..from + n` under [`drive`]: per step [stroke1, stroke2, x_node, theta_node, F27,
/// x_camera, theta_camera, frame] (the physics before [`CAMERA`], the camera from it).
pub fn steps(p: &mut Plant, v: &mut Values, from: usize, n: usize) -> Vec<Vec<f64>> {
    driven(p, v, from, n, |v| {
        [
            vr::STROKE1,
            vr::STROKE2,
            vr::X_NODE,
            vr::THETA_NODE,
            vr::F27,
            vr::X_CAMERA,
            vr::THETA_CAMERA,
        ]
        .iter()
        .map(|&r| v.real(r))
        .chain([v.integer(vr::FRAME) as f64])
        .collect()
    })
}

/// Steps `from..from + n` under [`drive`]: `row` of the variables after each step.
pub fn driven<T>(
    p: &mut Plant,
    v: &mut Values,
    from: usize,
    n: usize,
    row: impl Fn(&Values) -> T,
) -> Vec<T> {
    (from..from + n)
        .map(|k| {
            let u = drive(k);
            v.set_real(vr::U1, u[0]);
            v.set_real(vr::U2, u[1]);
            p.advance(v, k as f64 * H, H)
                .unwrap_or_else(|e| panic!("step {k}: {}", e.message));
            row(v)
        })
        .collect()
}
