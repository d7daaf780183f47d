//! The bare virtual bay against the 5-DOF frame model with the coupler's mass
//! (`marths_core::force_model`, docs/MODEL.md "Force model"): static lateral stiffness at
//! x27 and first natural frequency within 2 %. Run with `--nocapture` for the figures.

use std::f64::consts::PI;

use marths_core::force_model::FrameModel;
use nalgebra::{Matrix2, Vector2};
use plant::virtual_bay::{BayParams, Supports, VirtualBay};

const H: f64 = 1.0 / 1024.0;

fn run(bay: &mut VirtualBay, steps: usize) {
    for _ in 0..steps {
        bay.step([0.0; 2], H).unwrap();
    }
}

/// Static stiffness: settle under gravity, push joint 7 with `force`, settle again.
fn static_stiffness(bay: &mut VirtualBay, force: f64) -> (f64, f64) {
    run(bay, 512);
    let x0 = bay.state().x_node;
    bay.set_node_load(force, 0.0).unwrap();
    run(bay, 1024);
    let x1 = bay.state().x_node;
    (force / (x1 - x0), x0)
}

/// Frequency and damping of a free vibration `x[k]` about 0 sampled at `H`: damped frequency
/// from the zero crossings (linear interpolation, the first half cycle skipped), damping ratio
/// from the logarithmic decrement of successive peaks of |x|. Returns (f_n, f_d, zeta).
fn free_vibration(x: &[f64]) -> (f64, f64, f64) {
    let mut crossings = Vec::new();
    for k in 1..x.len() {
        if (x[k - 1] > 0.0) != (x[k] > 0.0) {
            crossings.push((k - 1) as f64 + x[k - 1] / (x[k - 1] - x[k]));
        }
    }
    assert!(
        crossings.len() >= 10,
        "too few zero crossings: {}",
        crossings.len()
    );
    let (a, b) = (crossings[1], crossings[9]);
    let f_d = 4.0 / ((b - a) * H);
    // peaks of |x| between crossings
    let peaks: Vec<f64> = crossings[1..10]
        .windows(2)
        .map(|w| {
            let (i, j) = (w[0].ceil() as usize, w[1].floor() as usize);
            x[i..=j].iter().fold(0.0f64, |m, v| m.max(v.abs()))
        })
        .collect();
    let n = peaks.len() - 1;
    let delta = (peaks[0] / peaks[n]).ln() / n as f64; // per half cycle
    let zeta = delta / (PI * PI + delta * delta).sqrt();
    (f_d / (1.0 - zeta * zeta).sqrt(), f_d, zeta)
}

#[test]
fn pinned_bay_matches_the_5dof_frame_with_its_coupler() {
    let params = BayParams::bare_frame();
    let model = FrameModel::new(params.equivalent_frame()).unwrap();
    let (k_ref, f_ref) = (model.lateral_stiffness(), model.frequencies_hz()[0]);

    let mut bay = VirtualBay::new(&params).unwrap();
    let (k, x_rest) = static_stiffness(&mut bay, 1000.0);
    let k_err = k / k_ref - 1.0;

    // release: free vibration about the rest position under gravity
    bay.set_node_load(0.0, 0.0).unwrap();
    let x: Vec<f64> = (0..256)
        .map(|_| bay.step([0.0; 2], H).unwrap().x_node - x_rest)
        .collect();
    let (f_n, f_d, zeta) = free_vibration(&x);
    let f_err = f_n / f_ref - 1.0;
    println!(
        "virtual bay (pinned, coupler {:.3} kg, {:.4} kg m^2 about joint 7):\n  static lateral \
         stiffness {k:.6e} N/m vs 5-DOF {k_ref:.6e} N/m: {:+.3} %\n  first natural frequency \
         {f_n:.3} Hz (damped {f_d:.3} Hz, zeta {:.2} %) vs 5-DOF {f_ref:.3} Hz: {:+.3} %",
        params.coupler.mass(),
        params.coupler.inertia_about_node(),
        100.0 * k_err,
        100.0 * zeta,
        100.0 * f_err
    );
    assert!(
        k_err.abs() < 0.02,
        "stiffness off by {:.3} %",
        100.0 * k_err
    );
    assert!(
        f_err.abs() < 0.02,
        "frequency off by {:.3} %",
        100.0 * f_err
    );
    // the rest under gravity is the coupler's weight moment, micrometres
    assert!(x_rest.abs() < 1e-5, "rest x {x_rest} m");
}

#[test]
fn fixed_bases_match_the_5dof_frame_with_its_bases_restrained() {
    let params = BayParams {
        supports: Supports::Fixed,
        ..BayParams::bare_frame()
    };
    let k5 = FrameModel::new(params.equivalent_frame()).unwrap().k;
    // base rotations restrained: condense the two top rotations of [x, theta_a, theta_b]
    let krr = Matrix2::new(k5[(1, 1)], k5[(1, 2)], k5[(2, 1)], k5[(2, 2)]);
    let krx = Vector2::new(k5[(1, 0)], k5[(2, 0)]);
    let k_ref = k5[(0, 0)] - krx.dot(&krr.lu().solve(&krx).unwrap());
    let mut bay = VirtualBay::new(&params).unwrap();
    let (k, _) = static_stiffness(&mut bay, 1000.0);
    let err = k / k_ref - 1.0;
    println!(
        "virtual bay (fixed bases): {k:.6e} N/m vs 5-DOF {k_ref:.6e} N/m: {:+.3} %",
        100.0 * err
    );
    assert!(err.abs() < 0.02, "stiffness off by {:.3} %", 100.0 * err);
}
