//! The event tracker FMU beside the virtual plant's `tracker = events` (docs/MODEL.md "Event
//! tracker FMU"), both models in-process as a host steps them: at initialization the plant's
//! `event_reference` goes to the tracker, and after each plant step its `events` and `frame`
//! go to the tracker, which then steps. The plant's built-in event tracker reads the same
//! events with the same code, so the FMU's x_camera, theta_camera must equal the plant's
//! bit for bit at every step, at 1/1024 s steps (one camera instant each) and at 1/2048 s
//! (an instant every other step; the tracker holds in between). The control: a tracker that
//! assumes another threshold, or another refractory period, than the plant's camera reads
//! otherwise at most instants.
//!
//! These need a graphics adapter (a GPU, or Mesa's lavapipe / llvmpipe), like the plant's
//! camera-loop tests (the plant opens its wgpu camera even with `tracker = events`).

#[path = "../../plant/tests/common/mod.rs"]
mod common;

use common::{drive, ready, H};
use event_tracker::{vr as ev, EventTrackerFmu};
use marths_fmi::{Context, Model, Values};
use plant::fmu::vr as pv;

/// Run `instants` camera instants at `per` steps each (`set` on the tracker's parameters);
/// per instant, the plant's and the FMU's (x_camera, theta_camera) and the events of the
/// instant. Panics where the two differ in a step that holds no instant.
fn side_by_side(
    instants: usize,
    per: usize,
    set: impl Fn(&mut Values),
) -> Vec<([f64; 2], [f64; 2], usize)> {
    let ctx = Context::new("event_tracker", None);
    let (mut p, mut pv_) = ready("events", |_| {});
    let mut tv = Values::from_spec(&EventTrackerFmu::spec());
    set(&mut tv);
    tv.set_binary(ev::EVENT_REFERENCE, pv_.binary(pv::EVENT_REFERENCE));
    let mut t = EventTrackerFmu::build(&mut tv, &ctx).unwrap_or_else(|e| panic!("tracker: {e}"));
    let h = H / per as f64;
    let mut out = Vec::new();
    let mut used = 0;
    for k in 0..instants * per {
        // the drive of the 1/1024 s loop, held over the substeps
        let u = drive(k / per);
        pv_.set_real(pv::U1, u[0]);
        pv_.set_real(pv::U2, u[1]);
        let time = k as f64 * h;
        p.advance(&mut pv_, time, h)
            .unwrap_or_else(|e| panic!("plant, step {k}: {}", e.message));
        tv.set_binary(ev::EVENTS, pv_.binary(pv::EVENTS));
        tv.set_integer(ev::FRAME, pv_.integer(pv::FRAME));
        tv.set_binary(ev::EVENT_REFERENCE, pv_.binary(pv::EVENT_REFERENCE));
        t.do_step(&mut tv, time, h, &ctx)
            .unwrap_or_else(|e| panic!("event tracker, step {k}: {e}"));
        let plant = [pv_.real(pv::X_CAMERA), pv_.real(pv::THETA_CAMERA)];
        let fmu = [tv.real(ev::X_CAMERA), tv.real(ev::THETA_CAMERA)];
        let n = (pv_.binary(pv::EVENTS).len() - 4) / 13;
        if (k + 1) % per == 0 {
            out.push((plant, fmu, n));
        } else {
            assert_eq!(n, 0, "step {k} holds no camera instant and no events");
        }
        used += n;
        assert_eq!(tv.integer(ev::EVENTS_USED) as usize, used, "step {k}");
    }
    out
}

#[test]
fn the_event_tracker_fmu_reads_what_the_plants_event_tracker_reads() {
    for (instants, per) in [(384, 1), (384, 2)] {
        let r = side_by_side(instants, per, |_| {});
        for (k, (plant, fmu, _)) in r.iter().enumerate() {
            assert_eq!(fmu, plant, "instant {}", k + 1);
        }
        let moved = r.iter().filter(|(p, _, _)| p[0] != 0.0).count();
        let events: usize = r.iter().map(|(_, _, n)| n).sum();
        let largest = r.iter().map(|(p, _, _)| p[0].abs()).fold(0.0, f64::max);
        println!(
            "{instants} instants at 1/{} s steps: {events} events, {moved} readings not 0, \
             largest |x_camera| {:.3} mm; FMU = plant at every step",
            1024 * per,
            largest * 1e3
        );
        // the comparison is not vacuous: the node moved and the trackers saw it
        assert!(events > 1000, "{events} events");
        assert!(moved > instants / 2, "{moved} of {instants} readings moved");
    }
}

#[test]
fn a_tracker_that_assumes_another_threshold_reads_otherwise() {
    // the control of the test above: the comparison sees a wrong parameter
    let r = side_by_side(128, 1, |v| v.set_real(ev::EVENT_THRESHOLD, 0.25));
    let differ = r.iter().filter(|(p, f, _)| p != f).count();
    assert!(differ > 64, "{differ} of 128 instants differ");
}

#[test]
fn a_tracker_that_assumes_no_refractory_period_reads_otherwise() {
    // the plant's camera has its 100 us: the tracker's refractory drift is in the reading
    let r = side_by_side(128, 1, |v| v.set_real(ev::EVENT_REFRACTORY, 0.0));
    let differ = r.iter().filter(|(p, f, _)| p != f).count();
    assert!(differ > 64, "{differ} of 128 instants differ");
}
