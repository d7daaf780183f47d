//! The plant FMU in `mode = virtual` without the camera: the FMU-level sine response
//! against the state-space mode, refused commands, the FMU state, and the parameter checks of
//! the camera (which need no graphics adapter: they fail before one is opened).
//!
//! Sine: 1 Hz, 10 mm command on both actuators for 3 s, noise off; normalised RMS
//! `rms(virtual - state-space) / rms(state-space)` over 1-3 s of the true strokes, the measured
//! strokes and the node displacement, each < 5 %, printed.

use std::f64::consts::PI;

use marths_fmi::{Model, Values};
use plant::fmu::{vr, Plant};

const H: f64 = 1.0 / 1024.0;

fn ready(mode: &str, noise: bool) -> (Plant, Values) {
    let mut vars = Values::from_spec(&Plant::spec());
    vars.set_string(vr::MODE, mode);
    vars.set_boolean(vr::NOISE, noise);
    vars.set_boolean(vr::CAMERA, false);
    let p = Plant::new(&mut vars, None, 0.0).unwrap();
    (p, vars)
}

fn nrms(a: &[f64], b: &[f64]) -> f64 {
    let e: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let r: f64 = b.iter().map(|y| y * y).sum();
    (e / r).sqrt()
}

#[test]
fn sine_response_matches_the_state_space_mode_within_5_percent() {
    let outs = [
        vr::STROKE1,
        vr::STROKE2,
        vr::STROKE1_MEAS,
        vr::STROKE2_MEAS,
        vr::X_NODE,
    ];
    let mut rec = [vec![vec![]; outs.len()], vec![vec![]; outs.len()]];
    for (m, mode) in ["virtual", "state-space"].iter().enumerate() {
        let (mut p, mut vars) = ready(mode, false);
        for k in 0..3 * 1024 {
            let u = 10.0 * (2.0 * PI * k as f64 * H).sin();
            vars.set_real(vr::U1, u);
            vars.set_real(vr::U2, u);
            p.advance(&mut vars, k as f64 * H, H).unwrap();
            if k >= 1024 {
                for (j, o) in outs.iter().enumerate() {
                    rec[m][j].push(vars.real(*o));
                }
            }
            assert_eq!(vars.integer(vr::FRAME), 0, "no camera: no frames");
            assert_eq!(vars.real(vr::X_CAMERA), 0.0);
        }
    }
    let e: Vec<f64> = (0..outs.len())
        .map(|j| nrms(&rec[0][j], &rec[1][j]))
        .collect();
    println!(
        "FMU, 1 Hz 10 mm sine, virtual vs state-space NRMS over 1-3 s: stroke1 {:.3} %, \
         stroke2 {:.3} %, stroke1_meas {:.3} %, stroke2_meas {:.3} %, x_node {:.3} %",
        100.0 * e[0],
        100.0 * e[1],
        100.0 * e[2],
        100.0 * e[3],
        100.0 * e[4]
    );
    for (j, v) in e.iter().enumerate() {
        assert!(*v < 0.05, "output {j}: {:.3} % >= 5 %", 100.0 * v);
    }
    // the modes are different models: the bay's compliance shows
    assert!(e[0] > 1e-4, "virtual identical to state-space: {}", e[0]);
}

#[test]
fn refused_commands_leave_the_virtual_plant_alone() {
    let (mut p, mut vars) = ready("virtual", true);
    vars.set_real(vr::U1, 3.0);
    for k in 0..8 {
        p.advance(&mut vars, k as f64 * H, H).unwrap();
    }
    let state = p.save_state().unwrap();
    let outputs = vars.clone();
    for bad in [60.0, -50.01, f64::NAN] {
        vars.set_real(vr::U2, bad);
        let e = p.advance(&mut vars, 8.0 * H, H).unwrap_err();
        assert!(e.message.contains("u2"), "{}", e.message);
        assert_eq!(p.save_state().unwrap(), state);
    }
    vars.set_real(vr::U2, outputs.real(vr::U2));
    assert_eq!(vars, outputs, "outputs untouched");
    // and it steps on
    p.advance(&mut vars, 8.0 * H, H).unwrap();
}

#[test]
fn saved_state_continues_bit_identically_in_a_fresh_instance() {
    let drive = |k: usize| 6.0 * (2.0 * PI * 2.0 * k as f64 * H).sin();
    let (mut a, mut va) = ready("virtual", true);
    for k in 0..200 {
        va.set_real(vr::U1, drive(k));
        a.advance(&mut va, k as f64 * H, H).unwrap();
    }
    let bytes = a.save_state().unwrap();
    let mut b = Plant::restore(&bytes, None).unwrap();
    assert!(Plant::restore(&bytes[..bytes.len() / 2], None).is_err());
    let mut vb = va.clone();
    for k in 200..400 {
        for (p, v) in [(&mut a, &mut va), (&mut b, &mut vb)] {
            v.set_real(vr::U1, drive(k));
            p.advance(v, k as f64 * H, H).unwrap();
        }
    }
    assert_eq!(va, vb);
    // several samples per communication step agree with single samples
    let (mut c, mut vc) = ready("virtual", true);
    let (mut d, mut vd) = ready("virtual", true);
    vc.set_real(vr::U1, 4.0);
    vd.set_real(vr::U1, 4.0);
    c.advance(&mut vc, 0.0, 8.0 * H).unwrap();
    for k in 0..8 {
        d.advance(&mut vd, k as f64 * H, H).unwrap();
    }
    assert_eq!(vc, vd);
    println!("virtual plant FMU state: {} bytes", bytes.len());
}

#[test]
fn camera_parameters_are_checked_by_name() {
    let err = |f: &dyn Fn(&mut Values)| {
        let mut vars = Values::from_spec(&Plant::spec());
        vars.set_string(vr::MODE, "virtual");
        f(&mut vars);
        Plant::new(&mut vars, None, 0.0).err().unwrap().message
    };
    let e = err(&|v| v.set_string(vr::TRACKER, "klt"));
    assert!(e.contains("tracker") && e.contains("seed-lk"), "{e}");
    let e = err(&|v| v.set_real(vr::CAMERA_RATE, 0.0));
    assert!(e.contains("camera_rate"), "{e}");
    let e = err(&|v| v.set_integer(vr::CAMERA_WIDTH, -320));
    assert!(e.contains("camera_width"), "{e}");
    let e = err(&|v| v.set_integer(vr::ROI_WIDTH, 400));
    assert!(e.contains("roi_width"), "{e}");
    let e = err(&|v| v.set_integer(vr::ROI_HEIGHT, 0));
    assert!(e.contains("roi_height"), "{e}");
    // the state-space mode has no camera: its parameters are not read there
    let mut vars = Values::from_spec(&Plant::spec());
    vars.set_string(vr::TRACKER, "klt");
    assert!(Plant::new(&mut vars, None, 0.0).is_ok());
}

/// A 1 ms host step on the 1024 Hz sensor clock: once the clock's tolerance (1 ns + 1 ppm of
/// the elapsed time) exceeds the 7.8 us by which some instants follow a step's end (from
/// t = 7.833 s), those instants execute at that end and the next hold is a little longer than
/// a sample; the bay takes it, and goes on as it did before the snapping began. The drive,
/// 3 mm at 1 Hz on actuator 1 with 1 ms steps, repeats every 1000 steps, and so do the 1024
/// sensor instants of each second: after 6 s (100 time constants of the identified plant's
/// slowest pole, 16.65 rad/s) the response is periodic, so the last second (with the snapped
/// instants) is the second before it (without) to within what moving the instants by the
/// tolerance (at most 8 us) can change: the stroke's motion in that time, 2 pi f A 8 us. A
/// hold dropped or taken twice at the snapped instants breaks the period by the motion of a
/// sample (about 1e-2 mm; `is_finite`, the check before, passed that). And the stroke does
/// move: at least half the identified plant's response to the same drive (the state-space
/// mode, same steps; the bay's give takes some of it), so a frozen plant does not pass.
#[test]
fn a_1ms_host_step_runs_past_the_point_where_instants_snap_to_step_ends() {
    let mut strokes = vec![];
    for mode in ["virtual", "state-space"] {
        let (mut p, mut vars) = ready(mode, true);
        let mut s = Vec::with_capacity(8000);
        for k in 0..8000 {
            let t = k as f64 * 1e-3;
            vars.set_real(vr::U1, 3.0 * (2.0 * PI * t).sin());
            p.advance(&mut vars, t, 1e-3)
                .unwrap_or_else(|e| panic!("{mode}, t = {t} s: {}", e.message));
            s.push(vars.real(vr::STROKE1));
        }
        strokes.push(s);
    }
    let amplitude = |s: &[f64]| s[7000..].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (v, a, a_ss) = (&strokes[0], amplitude(&strokes[0]), amplitude(&strokes[1]));
    // the period: the last second (snapped instants from 7.833 s) against the one before
    let change = |from: usize| {
        (from..8000)
            .map(|k| (v[k] - v[k - 1000]).abs())
            .fold(0.0, f64::max)
    };
    let (period, snapped) = (change(7000), change(7834));
    let bound = 2.0 * PI * 1.0 * a * 8e-6;
    println!(
        "1 ms steps, 3 mm 1 Hz on actuator 1: stroke1 amplitude {a:.4} mm over 7-8 s \
         (state-space {a_ss:.4} mm), largest change from the second before {period:.3e} mm \
         ({snapped:.3e} mm after 7.834 s; bound {bound:.3e} mm)"
    );
    assert!(
        period < bound,
        "the response's period broke: {period:e} mm (after 7.834 s {snapped:e}) > {bound:e} mm"
    );
    assert!(
        a > 0.5 * a_ss,
        "stroke1 amplitude {a} mm against the identified plant's {a_ss} mm"
    );
}
