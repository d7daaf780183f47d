//! The event tracker on the camera's scene (issue 30, 3): the speckled coupler moves and turns,
//! the ray caster renders it at the adaptive times, the DVS model fires, and the event tracker
//! measures the motion at every 1/1024 s instant; against the true motion and beside the frame
//! tracker (`improved`) on the renders of the same instants. Then what the tracker's rules are
//! for (docs/MODEL.md "Event tracker"): the per-pixel threshold asymmetry estimate against a
//! tracker that takes every pixel's thresholds as nominal, and a reading that holds still when
//! no event comes.
use marths_camera::events::{
    sample_interval, DvsParams, DvsSensor, EventTracker, MotionModel, SamplingStats,
};
use marths_camera::{
    Calibration, CameraError, CameraParams, Frame, Material, PixelRect, RayCaster, SceneBox,
    Tracker, TrackerMode,
};
use nalgebra::{Point3, Vector3};

/// Sway: x(t) = 2 mm sin(2 pi 4 t), theta(t) = 3 mrad sin(2 pi 3 t).
fn sway(t: f64) -> (f64, f64) {
    let tau = std::f64::consts::TAU;
    (2e-3 * (tau * 4.0 * t).sin(), 3e-3 * (tau * 3.0 * t).sin())
}

fn coupler(x: f64, theta: f64) -> [SceneBox; 1] {
    [SceneBox::planar(
        Vector3::new(0.3, 0.15, 0.05),
        Point3::new(x, 0.0, -0.025),
        theta,
        Material::Speckle {
            dark: 0.1,
            bright: 0.95,
            offset: [0.0, 0.0],
        },
    )]
}

/// A sensor of `width` x `height` px (the seed camera at 0.375 m), the event window and the
/// tracker's ROI, centred.
struct Rig {
    width: u32,
    height: u32,
    window: PixelRect,
    roi: PixelRect,
}

impl Rig {
    /// The camera tests' rig: 640 x 480, a 160 x 160 px window about a 96 x 96 px ROI.
    fn square() -> Rig {
        Rig {
            width: 640,
            height: 480,
            window: PixelRect::centred(319.5, 239.5, 160, 160),
            roi: PixelRect::centred(319.5, 239.5, 96, 96),
        }
    }

    /// The plant's defaults: 320 x 240, ROI 128 x 32 px, the window 20 px wider on each side.
    fn plant() -> Rig {
        Rig {
            width: 320,
            height: 240,
            window: PixelRect::centred(159.5, 119.5, 168, 72),
            roi: PixelRect::centred(159.5, 119.5, 128, 32),
        }
    }
}

/// Per instant: the event tracker's and the frame tracker's (x [m], theta [rad]), the truth,
/// the events; and the run's totals.
struct Run {
    events_reading: Vec<(f64, f64)>,
    frames_reading: Vec<(f64, f64)>,
    truth: Vec<(f64, f64)>,
    events: Vec<usize>,
    stats: SamplingStats,
    /// Seconds spent rendering, in the DVS pixels (sampling less rendering), in the tracker.
    seconds: [f64; 3],
    /// Mean |grad ln(I + eps)| of the reference over the ROI [1/px].
    grad: f64,
}

impl Run {
    fn rms(&self, axis: usize) -> f64 {
        let pick = |r: &(f64, f64)| if axis == 0 { r.0 } else { r.1 };
        let sum: f64 = (self.events_reading.iter().zip(&self.truth))
            .map(|(e, t)| (pick(e) - pick(t)).powi(2))
            .sum();
        (sum / self.truth.len() as f64).sqrt()
    }

    /// The largest change of the event tracker's reading from one instant to the next.
    fn largest_jump(&self, axis: usize) -> f64 {
        let pick = |r: &(f64, f64)| if axis == 0 { r.0 } else { r.1 };
        (self.events_reading.windows(2))
            .map(|w| (pick(&w[1]) - pick(&w[0])).abs())
            .fold(0.0, f64::max)
    }
}

/// The RMS errors of two runs side by side, `a` / `b`: "x .. / .. um, theta .. / .. mrad".
fn rms_side_by_side(a: &Run, b: &Run) -> String {
    format!(
        "x {:.1} / {:.1} um, theta {:.3} / {:.3} mrad",
        a.rms(0) * 1e6,
        b.rms(0) * 1e6,
        a.rms(1) * 1e3,
        b.rms(1) * 1e3
    )
}

/// `steps` instants of 1/1024 s of the coupler moving by `motion`, sensed by `sensor`, tracked
/// by an event tracker that assumes `assumed` with the motion model `model` (and by the frame
/// tracker).
fn run(
    rig: &Rig,
    (sensor, assumed): (DvsParams, DvsParams),
    model: MotionModel,
    steps: usize,
    motion: impl Fn(f64) -> (f64, f64),
) -> Run {
    let params = CameraParams::seed(rig.width, rig.height, Point3::origin());
    let calibration = Calibration {
        intrinsics: params.intrinsics,
        distance_m: 0.375,
    };
    let scene = |t: f64| {
        let (x, theta) = motion(t);
        coupler(x, theta)
    };
    let caster = RayCaster::new(params, Some(rig.window)).expect("ray caster");
    let mut image = Vec::new();
    caster.render(&scene(0.0), &mut image).unwrap();
    let grad = mean_log_gradient(&image, rig.window, rig.roi, sensor.eps);
    let mut dvs = DvsSensor::new(sensor, rig.window, &image, 0.0).unwrap();
    let mut tracker =
        EventTracker::new(&assumed, &image, rig.window, rig.roi, calibration, model, 0)
            .expect("tracker");
    let mut frames = Tracker::new(TrackerMode::Improved, rig.roi, calibration).unwrap();
    let mut frame = Frame {
        rect: rig.window,
        full_width: rig.width,
        full_height: rig.height,
        pixels: Vec::new(),
        index: 0,
    };
    caster.render_u8(&scene(0.0), &mut frame.pixels).unwrap();
    frames.track(&frame).unwrap();
    let render_s = std::cell::Cell::new(0.0);
    let mut render = |t: f64, out: &mut Vec<f32>| -> Result<(), CameraError> {
        let start = std::time::Instant::now();
        let done = caster.render(&scene(t), out);
        render_s.set(render_s.get() + start.elapsed().as_secs_f64());
        done
    };
    let mut out = Run {
        events_reading: Vec::new(),
        frames_reading: Vec::new(),
        truth: Vec::new(),
        events: Vec::new(),
        stats: SamplingStats::default(),
        seconds: [0.0; 3],
        grad,
    };
    let (mut sampling_s, mut events) = (0.0, Vec::new());
    for k in 1..=steps {
        let t = k as f64 / 1024.0;
        events.clear();
        let start = std::time::Instant::now();
        sample_interval(
            &mut dvs,
            t,
            2.0,
            1e-6,
            &mut render,
            &mut events,
            &mut out.stats,
        )
        .map_err(|e: CameraError| e.to_string())
        .unwrap();
        sampling_s += start.elapsed().as_secs_f64();
        let start = std::time::Instant::now();
        let m = tracker
            .track(&events, (t * 1e6).round() as i64)
            .expect("event tracker");
        out.seconds[2] += start.elapsed().as_secs_f64();
        caster.render_u8(&scene(t), &mut frame.pixels).unwrap();
        frame.index = k as u64;
        let f = frames.track(&frame).expect("frame tracker");
        out.events_reading.push((m.x_m, m.theta_rad));
        out.frames_reading.push((f.x_m, f.theta_rad));
        out.truth.push(motion(t));
        out.events.push(events.len());
    }
    out.seconds[0] = render_s.get();
    out.seconds[1] = sampling_s - render_s.get();
    out
}

/// The seed camera's metres per pixel at 0.375 m (focal length 923.365 px).
const M_PER_PX: f64 = 0.375 / 923.365;

#[test]
fn the_event_tracker_follows_the_coupler_at_every_1024_hz_instant() {
    let dvs = DvsParams::default();
    let steps = 256; // a quarter second: one period of the 4 Hz motion
    let r = run(
        &Rig::square(),
        (dvs, dvs),
        MotionModel::default(),
        steps,
        sway,
    );
    let per_step = |s: f64| 1e3 * s / steps as f64;
    println!(
        "per 1/1024 s step: renders {:.3} ms, DVS pixels {:.3} ms, event tracker {:.3} ms",
        per_step(r.seconds[0]),
        per_step(r.seconds[1]),
        per_step(r.seconds[2])
    );
    let total: usize = r.events.iter().sum();
    let frames_rms = |axis: usize| {
        let pick = |v: &(f64, f64)| if axis == 0 { v.0 } else { v.1 };
        let sum: f64 = (r.frames_reading.iter().zip(&r.truth))
            .map(|(f, t)| (pick(f) - pick(t)).powi(2))
            .sum();
        (sum / steps as f64).sqrt()
    };
    // NRMSE over the truth's range: 4 mm in x, 6 mrad in theta
    let range = [4e-3, 6e-3];
    println!(
        "events {total} ({:.0}/s), renders {} for {steps} steps; NRMSE x: events {:.4} %, frames {:.4} %; theta: events {:.4} %, frames {:.4} %",
        total as f64 / (steps as f64 / 1024.0),
        r.stats.renders,
        100.0 * r.rms(0) / range[0],
        100.0 * frames_rms(0) / range[0],
        100.0 * r.rms(1) / range[1],
        100.0 * frames_rms(1) / range[1],
    );
    assert!(total > 1000, "the moving speckle fires: {total} events");
    assert_eq!(r.stats.over_bound, 0);
    // A DVS sees a displacement once it moves a pixel's log intensity by a threshold: about
    // C / |grad L| px, with |grad L| the mean log gradient of the reference over the ROI. The
    // event tracker's RMS error in x stays within a tenth of that resolution (0 for the motion
    // would miss it by the motion's RMS, 1.41 mm).
    let resolution_m = dvs.threshold_on / r.grad * M_PER_PX;
    println!(
        "mean |grad ln I| {:.3} /px: one threshold is {:.3} px = {:.1} um; RMS error x {:.1} um, theta {:.3} mrad",
        r.grad,
        dvs.threshold_on / r.grad,
        resolution_m * 1e6,
        r.rms(0) * 1e6,
        r.rms(1) * 1e3
    );
    assert!(
        r.rms(0) <= 0.1 * resolution_m,
        "x RMS error {} m against a tenth of one threshold's motion, {} m",
        r.rms(0),
        0.1 * resolution_m
    );
    // a turn of theta moves the ROI's corners by theta times its half diagonal
    let half_diagonal = 0.5 * 96f64.hypot(96.0);
    assert!(
        r.rms(1) * half_diagonal <= 0.1 * dvs.threshold_on / r.grad,
        "theta RMS error {} rad",
        r.rms(1)
    );
}

/// With mismatched thresholds (sigma_C = 0.03) a pixel that swings back and forth fires ON and
/// OFF in turn, and a tracker that takes every pixel's thresholds as nominal misplaces its level
/// by `n_on (Cp_x - Cp) - n_off (Cm_x - Cm)`, growing with every swing: over four swings of the
/// plant's default view the tracker that estimates each pixel's asymmetry errs by less than
/// half as much in x, and its error stays within a tenth of one threshold's motion.
#[test]
fn the_per_pixel_threshold_estimate_keeps_the_levels_of_swinging_pixels() {
    let sensor = DvsParams::default();
    assert!(sensor.threshold_sigma > 0.0);
    let nominal = DvsParams {
        threshold_sigma: 0.0,
        ..sensor
    };
    let steps = 1024; // four periods of the 4 Hz sway
    let model = MotionModel::default();
    let estimated = run(&Rig::plant(), (sensor, sensor), model, steps, sway);
    let taken = run(&Rig::plant(), (sensor, nominal), model, steps, sway);
    let resolution_m = sensor.threshold_on / estimated.grad * M_PER_PX;
    println!(
        "RMS error, thresholds estimated / taken as nominal: {}; one threshold {:.1} um",
        rms_side_by_side(&estimated, &taken),
        resolution_m * 1e6
    );
    assert!(
        estimated.rms(0) <= 0.1 * resolution_m,
        "x RMS error {} m",
        estimated.rms(0)
    );
    assert!(
        2.0 * estimated.rms(0) < taken.rms(0),
        "the estimate is what keeps the levels: {} m against {} m",
        estimated.rms(0),
        taken.rms(0)
    );
}

/// A pixel in its refractory period is held in reset, so its reference follows the log
/// intensity and is `L(t_e + T_ref)` when the period ends, not the `L(t_e)` the counts give:
/// each event moves it on by `L' T_ref` the way the pixel went, which a tracker that counts
/// thresholds alone misses. Over four swings of the plant's default view, with a 300 us
/// refractory period (three times the default, so that the drift is large) and no mismatch
/// (so that the thresholds are exact), the tracker that follows each pixel's refractory drift
/// along its registered motion errs by at most half as much in x as one that assumes no
/// refractory period.
#[test]
fn the_refractory_drift_keeps_the_levels_of_fast_pixels() {
    let sensor = DvsParams {
        threshold_sigma: 0.0,
        refractory_s: 300e-6,
        ..DvsParams::default()
    };
    let none = DvsParams {
        refractory_s: 0.0,
        ..sensor
    };
    let steps = 1024;
    let model = MotionModel::default();
    let followed = run(&Rig::plant(), (sensor, sensor), model, steps, sway);
    let missed = run(&Rig::plant(), (sensor, none), model, steps, sway);
    println!(
        "RMS error, refractory drift followed / missed: {}",
        rms_side_by_side(&followed, &missed)
    );
    assert!(
        2.0 * followed.rms(0) <= missed.rms(0),
        "x RMS error {} m with the drift followed against {} m without",
        followed.rms(0),
        missed.rms(0)
    );
}

/// The coupler sways for a quarter second and stops: the events stop, and the reading holds
/// still where the last events put it, within a tenth of one threshold's motion of the rest
/// pose (re-registering on the dead zones alone would move it by about a third of one).
#[test]
fn the_reading_holds_still_when_no_event_comes() {
    let dvs = DvsParams {
        shot_noise_hz: 0.0,
        leak_hz: 0.0,
        ..DvsParams::default()
    };
    let moving = 256;
    let steps = moving + 128;
    let motion = |t: f64| sway(t.min(moving as f64 / 1024.0));
    let r = run(
        &Rig::plant(),
        (dvs, dvs),
        MotionModel::default(),
        steps,
        motion,
    );
    // the first instants after the stop still hold the events of the last render interval
    let quiet: Vec<usize> = (moving + 8..steps).collect();
    assert!(
        quiet.iter().all(|&k| r.events[k] == 0),
        "no event after the stop: {:?}",
        &r.events[moving..steps]
    );
    let last = r.events_reading[steps - 1];
    let (x_moves, theta_moves) = quiet[quiet.len() / 2..]
        .iter()
        .map(|&k| r.events_reading[k])
        .fold((0.0f64, 0.0f64), |(a, b), (x, th)| {
            (a.max((x - last.0).abs()), b.max((th - last.1).abs()))
        });
    println!(
        "after the stop: the last 60 quiet instants' reading within {:.3} um and {:.4} mrad of the last; error at rest x {:.1} um, theta {:.3} mrad",
        x_moves * 1e6,
        theta_moves * 1e3,
        (last.0 - r.truth[steps - 1].0) * 1e6,
        (last.1 - r.truth[steps - 1].1) * 1e3
    );
    assert!(
        x_moves < 1e-7 && theta_moves < 1e-6,
        "the reading moves with no event"
    );
    let resolution_m = dvs.threshold_on / r.grad * M_PER_PX;
    assert!(
        (last.0 - r.truth[steps - 1].0).abs() <= 0.1 * resolution_m,
        "x at rest {} m off",
        last.0 - r.truth[steps - 1].0
    );
}

/// The motion model (docs/MODEL.md "Event tracker") against none (each instant registered
/// alone) on a free vibration dying out, as the bay's after the shaking: 3 mm at 3 Hz and 4
/// mrad at 2.5 Hz, decaying as exp(-2 t), from dense events to sparse ones; sigma_a by its
/// rule, the largest accelerations (1.07 m/s^2, 0.99 rad/s^2), as the default is the
/// benchmark's. Without the model an instant of a few events is fitted exactly, and the
/// rotation, the weakest-seen motion, swings on them; the prediction carries the motion
/// between such instants: the rotation's largest change from one instant to the next is under
/// a quarter of its change without the model, and the RMS errors of both axes are lower.
#[test]
fn the_motion_model_carries_the_reading_between_sparse_events() {
    let dvs = DvsParams::default();
    let steps = 1024;
    let tau = std::f64::consts::TAU;
    let decay = |t: f64| {
        let e = (-2.0 * t).exp();
        (
            3e-3 * e * (tau * 3.0 * t).sin(),
            4e-3 * e * (tau * 2.5 * t).sin(),
        )
    };
    let model = MotionModel {
        acceleration: 3e-3 * (tau * 3.0).powi(2),
        angular_acceleration: 4e-3 * (tau * 2.5).powi(2),
    };
    let with = run(&Rig::plant(), (dvs, dvs), model, steps, decay);
    let without = run(&Rig::plant(), (dvs, dvs), MotionModel::OFF, steps, decay);
    let events: usize = with.events.iter().sum();
    let late: usize = with.events[768..].iter().sum();
    println!(
        "{events} events, {late} in the last quarter second; RMS error with / without the motion model: {}",
        rms_side_by_side(&with, &without)
    );
    println!(
        "largest change from one instant to the next, with / without: x {:.1} / {:.1} um, theta {:.3} / {:.3} mrad",
        with.largest_jump(0) * 1e6,
        without.largest_jump(0) * 1e6,
        with.largest_jump(1) * 1e3,
        without.largest_jump(1) * 1e3,
    );
    assert!(
        4.0 * with.largest_jump(1) < without.largest_jump(1),
        "theta's largest jump {} rad with the motion model against {} rad without",
        with.largest_jump(1),
        without.largest_jump(1)
    );
    for (axis, name) in [(0, "x"), (1, "theta")] {
        assert!(
            with.rms(axis) < without.rms(axis),
            "{name} RMS error {} with the motion model against {} without",
            with.rms(axis),
            without.rms(axis)
        );
    }
}

/// Mean magnitude of the central-difference gradient of ln(I + eps) over the ROI [1/px].
fn mean_log_gradient(image: &[f32], window: PixelRect, roi: PixelRect, eps: f64) -> f64 {
    let w = window.width as usize;
    let l = |x: u32, y: u32| {
        (image[((y - window.y) as usize) * w + (x - window.x) as usize] as f64 + eps).ln()
    };
    let mut sum = 0.0;
    let mut n = 0.0;
    for y in roi.y..roi.y + roi.height {
        for x in roi.x..roi.x + roi.width {
            let gx = 0.5 * (l(x + 1, y) - l(x - 1, y));
            let gy = 0.5 * (l(x, y + 1) - l(x, y - 1));
            sum += (gx * gx + gy * gy).sqrt();
            n += 1.0;
        }
    }
    sum / n
}
