//! The actuated virtual bay at rest under held strokes: the rods hold the coupler where the
//! exact coupler transform says (`marths_core::transform`), each load cell carries its servo
//! spring's force, and the nodal force and moment the load cells deliver are the 5-DOF frame's
//! restoring forces `K T [x, theta]` (rows x27 and theta21, docs/MODEL.md "Force model").

use marths_core::force_model::{dof, FrameModel};
use marths_core::transform::{frame_to_actuators_mm, Frame};
use nalgebra::Vector2;
use plant::virtual_bay::{BayParams, VirtualBay};

const H: f64 = 1.0 / 1024.0;

fn hold(bay: &mut VirtualBay, cmd: [f64; 2], steps: usize) {
    for _ in 0..steps {
        bay.step(cmd, H).unwrap();
    }
}

#[test]
fn held_strokes_give_the_frame_forces_through_the_load_cells() {
    let params = BayParams::default();
    let mut bay = VirtualBay::new(&params).unwrap();
    hold(&mut bay, [0.0; 2], 512);
    let rest = *bay.state();
    let cmd = [3.2, 2.8]; // mm: sway and a counterclockwise turn (x_a1 > x_a2)
    hold(&mut bay, cmd, 1024);
    let s = *bay.state();
    let (x, theta) = (s.x_node - rest.x_node, s.theta_node - rest.theta_node);

    // 1. geometry: the strokes are the exact transform of the node motion (to 0.1 um: the pin
    //    joints are iterative constraints, they give by nanometres under 10 kN)
    let from_node = frame_to_actuators_mm(Frame {
        x: s.x_node,
        theta: s.theta_node,
    });
    for (i, (stroke, geometric)) in s.stroke_mm.iter().zip(from_node).enumerate() {
        assert!(
            (stroke - geometric).abs() < 1e-4,
            "stroke {i}: {stroke} mm vs transform {geometric} mm"
        );
    }

    // 2. each load cell carries its servo spring's force (the rod at rest)
    let k = params.servo.stiffness;
    for (i, (load, (c, stroke))) in s.load.iter().zip(cmd.iter().zip(s.stroke_mm)).enumerate() {
        let spring = k * (c - stroke) * 1e-3;
        assert!(
            (load - spring).abs() < 1e-3 * spring.abs().max(1.0),
            "load {i}: {load} N vs servo spring {spring} N"
        );
    }

    // 3. the nodal force and moment are the 5-DOF frame's (rotations free, condensed)
    let model = FrameModel::new(params.equivalent_frame()).unwrap();
    let kt = model.k * model.condensation();
    let f = kt * Vector2::new(x, theta);
    let (f27, m21) = (f[dof::X], f[dof::THETA_A]);
    let (df, dm) = (
        s.node_force - rest.node_force,
        s.node_moment - rest.node_moment,
    );
    println!(
        "held strokes {cmd:?} mm -> true {:.4?} mm, x {:.4} mm, theta {:.3e} rad\n  load cells \
         {:.1?} N; node force {df:.1} N vs 5-DOF {f27:.1} N ({:+.3} %), moment {dm:.2} N m vs \
         {m21:.2} N m ({:+.3} %)",
        s.stroke_mm,
        1e3 * x,
        theta,
        s.load,
        100.0 * (df / f27 - 1.0),
        100.0 * (dm / m21 - 1.0)
    );
    assert!((df / f27 - 1.0).abs() < 0.02, "node force {df} vs {f27}");
    assert!((dm / m21 - 1.0).abs() < 0.02, "node moment {dm} vs {m21}");
    // the strokes fall short of the commands by the servo springs' give
    assert!(s.stroke_mm[0] < cmd[0] && s.stroke_mm[0] > 0.95 * cmd[0]);
}
