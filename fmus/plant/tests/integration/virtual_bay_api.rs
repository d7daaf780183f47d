//! The virtual bay's contract: bad inputs are refused with a message and change nothing, the
//! saved state (bytes or a clone) steps on exactly like the original, and the renderer gets a
//! pose for every body.

use std::collections::HashSet;
use std::f64::consts::PI;

use plant::virtual_bay::{BayParams, BayState, BodyKind, VirtualBay};

const H: f64 = 1.0 / 1024.0;

fn drive(k: usize) -> [f64; 2] {
    let t = k as f64 * H;
    let s = 8.0 * (2.0 * PI * 2.0 * t).sin();
    [s + 0.5 * (2.0 * PI * 5.0 * t).sin(), s]
}

fn run(bay: &mut VirtualBay, from: usize, steps: usize) -> Vec<BayState> {
    (from..from + steps)
        .map(|k| bay.step(drive(k), H).unwrap())
        .collect()
}

#[test]
fn bad_inputs_are_refused_and_change_nothing() {
    let mut bay = VirtualBay::new(&BayParams::default()).unwrap();
    run(&mut bay, 0, 64);
    let mut twin = bay.clone();
    let cases: [([f64; 2], f64, &str); 6] = [
        ([f64::NAN, 0.0], H, "actuator 1"),
        ([0.0, 50.5], H, "actuator 2"),
        ([-60.0, 0.0], H, "+/-50"),
        ([0.0, 0.0], 0.0, "step h"),
        ([0.0, 0.0], f64::INFINITY, "step h"),
        ([0.0, 0.0], 0.02, "step h"),
    ];
    for (cmd, h, expect) in cases {
        let e = bay.step(cmd, h).unwrap_err();
        assert!(e.contains(expect), "{cmd:?}, {h}: {e}");
    }
    assert!(bay
        .set_node_load(f64::NAN, 0.0)
        .unwrap_err()
        .contains("finite"));
    // the refused calls left no trace: both step on identically
    assert_eq!(run(&mut bay, 64, 32), run(&mut twin, 64, 32));

    let mut bare = VirtualBay::new(&BayParams::bare_frame()).unwrap();
    let e = bare.step([1.0, 0.0], H).unwrap_err();
    assert!(e.contains("no actuators"), "{e}");
    bare.step([0.0, 0.0], H).unwrap();

    let bad = BayParams {
        column_segments: 1,
        ..BayParams::default()
    };
    assert!(VirtualBay::new(&bad)
        .unwrap_err()
        .contains("column_segments"));
}

#[test]
fn saved_state_steps_on_bit_identically() {
    let mut bay = VirtualBay::new(&BayParams::default()).unwrap();
    run(&mut bay, 0, 300);
    let bytes = bay.to_bytes().unwrap();
    let mut restored = VirtualBay::from_bytes(&bytes).unwrap();
    let mut cloned = bay.clone();
    assert_eq!(restored.state(), bay.state());
    let a = run(&mut bay, 300, 200);
    let b = run(&mut restored, 300, 200);
    let c = run(&mut cloned, 300, 200);
    assert_eq!(a, b, "restored from bytes");
    assert_eq!(a, c, "cloned");
    println!("virtual bay state: {} bytes", bytes.len());
    let e = VirtualBay::from_bytes(&bytes[..bytes.len() / 2]).unwrap_err();
    assert!(e.contains("virtual bay state"), "{e}");
}

#[test]
fn every_body_has_a_pose() {
    let params = BayParams::default();
    let mut bay = VirtualBay::new(&params).unwrap();
    let poses = bay.body_poses();
    let count = |k: BodyKind| poses.iter().filter(|p| p.kind == k).count();
    assert_eq!(count(BodyKind::ColumnSegment), 2 * params.column_segments);
    assert_eq!(count(BodyKind::BeamSegment), params.beam_segments);
    assert_eq!(count(BodyKind::Coupler), 1);
    assert_eq!(count(BodyKind::ActuatorRod), 2);
    let names: HashSet<_> = poses.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names.len(), poses.len(), "names are unique");

    // push the rods out and check the drawn boxes follow the sensors
    for _ in 0..512 {
        bay.step([5.0, 5.0], H).unwrap();
    }
    let s = *bay.state();
    let poses = bay.body_poses();
    let coupler = poses.iter().find(|p| p.kind == BodyKind::Coupler).unwrap();
    let (w, _) = params.coupler.size();
    let (sin, cos) = s.theta_node.sin_cos();
    let node = [params.frame.lb + s.x_node, params.frame.lc];
    // the plate's centre sits w/2 along the coupler's axis from joint 7 (whose height drops by
    // the columns' tilt, L (1 - cos phi), about 20 um here)
    assert!((coupler.translation[0] - (node[0] + cos * w / 2.0)).abs() < 1e-9);
    assert!((coupler.translation[1] - (node[1] + sin * w / 2.0)).abs() < 1e-4);
    assert_eq!(coupler.angle, s.theta_node);
    let q = coupler.quaternion;
    assert!((2.0 * q[2].atan2(q[3]) - s.theta_node).abs() < 1e-12);
    let rod = poses.iter().find(|p| p.name == "rod_1").unwrap();
    // rod 1 box starts at its pin, 0.2667 m right of and 0.127 m below joint 7 at rest
    let pin_x0 = params.frame.lb + 0.2667;
    let left_end = rod.translation[0] - rod.half_extents[0];
    assert!((left_end - (pin_x0 + 1e-3 * s.stroke_mm[0])).abs() < 1e-9);
    assert!((rod.translation[1] - (params.frame.lc - 0.127)).abs() < 1e-9);
}
