//! `tracker = events` in the virtual plant FMU (docs/MODEL.md "Event camera"; issue 30): the bay
//! driven as the closed loop drives it (common::drive: a sway growing to 6 mm and a turn), the
//! coupler ray-cast at the adaptive render times, the DVS pixels fire, and the event tracker's
//! x_camera, theta_camera are compared with the bay's true node motion at every 1/1024 s step.
//!
//! The bound is the event tracker's documented resolution (docs/MODEL.md "Event tracker",
//! docs/EVENT_CAMERA.md): a DVS sees a displacement once it moves a pixel's log intensity by a
//! threshold, C / |grad L| px with |grad L| = 0.19 / px the speckle's mean log gradient, so at
//! the default C = 0.2 one threshold is 1.07 px = 0.43 mm on the face (0.406 mm per px). The RMS
//! error in x must stay within that (reading nothing would miss by the motion's RMS, checked to
//! be several times larger).
//!
//! Also: the events are counted (events_on, events_off); an FMU state saved while the bay moves
//! restores (into a fresh instance and into the one that saved it) to a plant that steps on bit
//! for bit as the saved one, event counts and packets included; with events_file it is refused
//! by that name; and events_file without tracker = events is an error.

use crate::common;

use common::{drive, driven, ready, H};
use marths_fmi::Model;
use plant::fmu::{vr, Plant};

/// One threshold of motion at C = 0.2 [m] (module doc: 0.2 / 0.19 px x 0.406 mm / px).
const RESOLUTION_M: f64 = 0.2 / 0.19 * 0.406e-3;

#[test]
fn the_event_tracker_follows_the_node_within_one_threshold() {
    let steps = 384; // 0.375 s: the sway's ramp and half a period at 6 mm
    let (mut p, mut vars) = ready("events", |_| {});
    let (mut e2, mut m2, mut range) = (0.0, 0.0, [f64::INFINITY, f64::NEG_INFINITY]);
    let (mut et2, mut t2) = (0.0, 0.0);
    let t0 = std::time::Instant::now();
    for k in 0..steps {
        let u = drive(k);
        vars.set_real(vr::U1, u[0]);
        vars.set_real(vr::U2, u[1]);
        p.advance(&mut vars, k as f64 * H, H)
            .unwrap_or_else(|e| panic!("step {k}: {}", e.message));
        let (x, xc) = (vars.real(vr::X_NODE), vars.real(vr::X_CAMERA));
        let (th, thc) = (vars.real(vr::THETA_NODE), vars.real(vr::THETA_CAMERA));
        assert_eq!(
            vars.integer(vr::FRAME),
            k as i32 + 1,
            "one reading per step"
        );
        e2 += (x - xc).powi(2);
        m2 += x * x;
        et2 += (th - thc).powi(2);
        t2 += th * th;
        range = [range[0].min(x), range[1].max(x)];
    }
    let wall = t0.elapsed().as_secs_f64();
    let n = steps as f64;
    let (rms_e, rms_x) = ((e2 / n).sqrt(), (m2 / n).sqrt());
    let (on, off) = (vars.integer(vr::EVENTS_ON), vars.integer(vr::EVENTS_OFF));
    println!(
        "events: {on} ON + {off} OFF in {:.3} s ({:.0} /s), {:.2} ms per step; x range {:.3} mm, \
         RMS x {:.3} mm, RMS error {:.1} um (bound {:.1} um), NRMSE {:.3} %; theta RMS {:.2e} rad, \
         RMS error {:.2e} rad",
        n * H,
        (on + off) as f64 / (n * H),
        1e3 * wall / n,
        (range[1] - range[0]) * 1e3,
        rms_x * 1e3,
        rms_e * 1e6,
        RESOLUTION_M * 1e6,
        100.0 * rms_e / (range[1] - range[0]),
        (t2 / n).sqrt(),
        (et2 / n).sqrt()
    );
    assert!(
        on > 1000 && off > 1000,
        "the moving speckle fires: {on} ON, {off} OFF"
    );
    assert!(
        rms_x > 3.0 * RESOLUTION_M,
        "the bound is not vacuous: RMS motion {rms_x} m"
    );
    assert!(
        rms_e <= RESOLUTION_M,
        "x RMS error {rms_e} m > one threshold of motion {RESOLUTION_M} m"
    );
}

/// Steps `from..from + n` under [`drive`]: every output after each step.
fn run(p: &mut Plant, v: &mut marths_fmi::Values, from: usize, n: usize) -> Vec<Vec<String>> {
    driven(p, v, from, n, |v| {
        vec![
            format!("{:?}", v.real(vr::X_CAMERA).to_bits()),
            format!("{:?}", v.real(vr::THETA_CAMERA).to_bits()),
            format!("{}", v.integer(vr::EVENTS_ON)),
            format!("{}", v.integer(vr::EVENTS_OFF)),
            format!("{}", v.integer(vr::FRAME)),
            format!("{:?}", v.real(vr::X_NODE).to_bits()),
            format!("{v:?}"),
        ]
    })
}

#[test]
fn an_fmu_state_saved_while_the_bay_moves_restores_to_the_same_event_camera() {
    // four renders an instant at least: the ones between the instants interpolate from the
    // poses at the last instant, which the state must then hold
    let (saved, n) = (96, 48);
    let (mut p, mut vars) = ready("events", |v| v.set_real(vr::EVENT_RENDER_RATE, 4096.0));
    run(&mut p, &mut vars, 0, saved);
    let (on, off) = (vars.integer(vr::EVENTS_ON), vars.integer(vr::EVENTS_OFF));
    assert!(on > 100 && off > 100, "the bay moved: {on} ON, {off} OFF");
    assert!(
        vars.real(vr::X_CAMERA).abs() > 1e-5,
        "{}",
        vars.real(vr::X_CAMERA)
    );
    let bytes = p.save_state().unwrap();
    println!("FMU state with tracker = events: {} bytes", bytes.len());
    let at_save = vars.clone();
    let on_ = run(&mut p, &mut vars, saved, n);
    let moved = |rows: &[Vec<String>]| rows.windows(2).filter(|w| w[0][2] != w[1][2]).count();
    assert!(moved(&on_) > n / 2, "events keep coming after the save");
    // into a fresh instance (a camera built for the saved parameters)
    let mut fresh = Plant::restore(&bytes, None).unwrap();
    let mut vf = at_save.clone();
    assert_eq!(run(&mut fresh, &mut vf, saved, n), on_, "fresh instance");
    // into the instance that saved it (its camera kept), after it stepped on
    let mut kept = Plant::restore(&bytes, Some(p)).unwrap();
    let mut vk = at_save.clone();
    assert_eq!(
        run(&mut kept, &mut vk, saved, n),
        on_,
        "the saving instance"
    );
    assert_eq!(kept.save_state().unwrap(), fresh.save_state().unwrap());
}

#[test]
fn an_fmu_state_with_events_file_is_refused_by_that_name() {
    let path = std::env::temp_dir().join(format!("marths_plant_state_{}.raw", std::process::id()));
    let (mut p, mut vars) = ready("events", |v| {
        v.set_string(vr::EVENTS_FILE, path.to_str().unwrap())
    });
    run(&mut p, &mut vars, 0, 4);
    let e = p.save_state().unwrap_err();
    drop(p);
    let _ = std::fs::remove_file(&path);
    assert_eq!(
        e.message,
        format!(
            "FMU state with events_file = {} is not supported: the events already written to \
             the file cannot be rewound; leave events_file empty to use FMU states (tracker = \
             events saves its pixels and tracker then)",
            path.display()
        )
    );
}

#[test]
fn events_file_needs_the_event_tracker() {
    let mut vars = marths_fmi::Values::from_spec(&Plant::spec());
    vars.set_string(vr::MODE, "virtual");
    vars.set_string(vr::EVENTS_FILE, "/tmp/never.raw");
    let Err(e) = Plant::new(&mut vars, None, 0.0) else {
        panic!("refused")
    };
    assert!(e.message.contains("tracker = events"), "{}", e.message);
    let mut vars = marths_fmi::Values::from_spec(&Plant::spec());
    vars.set_string(vr::MODE, "virtual");
    vars.set_string(vr::TRACKER, "events");
    vars.set_real(vr::EVENT_THRESHOLD, 0.0);
    let Err(e) = Plant::new(&mut vars, None, 0.0) else {
        panic!("refused")
    };
    assert!(e.message.contains("event_threshold"), "{}", e.message);
}
