//! The virtual bay against the state-space mode under a 1 Hz, 10 mm sine command on both
//! actuators (docs/MODEL.md "Control plant (state space)",
//! "Virtual plant").
//!
//! The two modes share the servo-hydraulic dynamics: the identified plant turns `u` into the
//! strokes (the state-space mode's true strokes, `plant::state_space`, noise off); in the
//! virtual mode those strokes drive the bay's rods, which reach them only as far as the frame's
//! compliance and inertia let them. What differs is therefore the bay: the comparison is on the
//! true strokes (what the LVDTs and the controller see) and on the node's displacement (the
//! state-space node from the exact actuator -> frame transform, the bay's from its coupler),
//! normalised RMS `rms(virtual - state-space) / rms(state-space)` after the first second.
//! The rotation is printed too: its state-space value is the small stroke difference of the
//! cross-coupled plant, where the servo springs' give (against the joint's stiff rotation) is
//! a large share.

use std::f64::consts::PI;

use marths_core::data::BenchmarkDir;
use marths_core::identified_plant::IdentifiedPlant;
use plant::state_space::StateSpacePlant;
use plant::virtual_bay::{BayParams, VirtualBay};

const H: f64 = 1.0 / 1024.0;

fn nrms(a: &[f64], b: &[f64]) -> f64 {
    let e: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let r: f64 = b.iter().map(|y| y * y).sum();
    (e / r).sqrt()
}

#[test]
fn sine_response_follows_the_state_space_mode() {
    let nominal = IdentifiedPlant::load(&BenchmarkDir::locate(None).unwrap()).unwrap();
    let mut ss = StateSpacePlant::new(&nominal, 0, 1, false).unwrap();
    let mut bay = VirtualBay::new(&BayParams::default()).unwrap();
    let n = 3 * 1024;
    let skip = 1024;
    let (mut s_ss, mut s_v) = ([vec![], vec![]], [vec![], vec![]]);
    let (mut x_ss, mut x_v, mut t_ss, mut t_v) = (vec![], vec![], vec![], vec![]);
    for k in 0..n {
        let u = 10.0 * (2.0 * PI * k as f64 * H).sin();
        let o = *ss.step([u, u]).unwrap();
        let b = bay.step(o.stroke, H).unwrap();
        if k >= skip {
            for i in 0..2 {
                s_ss[i].push(o.stroke[i]);
                s_v[i].push(b.stroke_mm[i]);
            }
            x_ss.push(o.x_node);
            x_v.push(b.x_node);
            t_ss.push(o.theta_node);
            t_v.push(b.theta_node);
        }
    }
    let e = [nrms(&s_v[0], &s_ss[0]), nrms(&s_v[1], &s_ss[1])];
    let ex = nrms(&x_v, &x_ss);
    let et = nrms(&t_v, &t_ss);
    let amp = s_ss[0].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    println!(
        "1 Hz, 10 mm sine on both actuators (state-space stroke 1 amplitude {amp:.2} mm), \
         virtual vs state-space, normalised RMS over 1-3 s:\n  stroke 1 {:.3} %, stroke 2 {:.3} \
         %, node x {:.3} %, node theta {:.1} %",
        100.0 * e[0],
        100.0 * e[1],
        100.0 * ex,
        100.0 * et
    );
    for (name, v) in [("stroke 1", e[0]), ("stroke 2", e[1]), ("node x", ex)] {
        assert!(v < 0.05, "{name}: {:.3} % >= 5 %", 100.0 * v);
    }
    // the bay does differ: its strokes fall short by the servo springs' give
    assert!(e[0] > 1e-4, "suspiciously identical: {}", e[0]);
}
