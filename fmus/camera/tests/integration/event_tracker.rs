//! The event tracker on the camera's scene (issue 30, 3): the speckled coupler moves and turns
//! sinusoidally, the ray caster renders it at the adaptive times, the DVS model fires, and the
//! event tracker measures the motion at every 1/1024 s instant; against the true motion and
//! beside the frame tracker (`improved`) on the renders of the same instants.
use marths_camera::events::{sample_interval, DvsParams, DvsSensor, EventTracker, SamplingStats};
use marths_camera::{
    Calibration, CameraError, CameraParams, Material, PixelRect, RayCaster, SceneBox, Tracker,
    TrackerMode,
};
use nalgebra::{Point3, Vector3};

/// Truth: x(t) = 2 mm sin(2 pi 4 t), theta(t) = 3 mrad sin(2 pi 3 t).
fn truth(t: f64) -> (f64, f64) {
    let tau = std::f64::consts::TAU;
    (2e-3 * (tau * 4.0 * t).sin(), 3e-3 * (tau * 3.0 * t).sin())
}

fn coupler(t: f64) -> [SceneBox; 1] {
    let (x, theta) = truth(t);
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

#[test]
fn the_event_tracker_follows_the_coupler_at_every_1024_hz_instant() {
    let window = PixelRect::centred(319.5, 239.5, 160, 160);
    let roi = PixelRect::centred(319.5, 239.5, 96, 96);
    let params = CameraParams::seed(640, 480, Point3::origin());
    let calibration = Calibration {
        intrinsics: params.intrinsics,
        distance_m: 0.375,
    };
    let caster = RayCaster::new(params, Some(window)).expect("ray caster");
    let dvs = DvsParams::default();
    let mut image = Vec::new();
    caster.render(&coupler(0.0), &mut image).unwrap();
    let mut sensor = DvsSensor::new(dvs, window, &image, 0.0).unwrap();
    let mut tracker =
        EventTracker::new(&dvs, &image, window, roi, calibration, 0).expect("tracker");
    let mut frames = Tracker::new(TrackerMode::Improved, roi, calibration).unwrap();
    let mut frame = marths_camera::Frame {
        rect: window,
        full_width: 640,
        full_height: 480,
        pixels: Vec::new(),
        index: 0,
    };
    let render_u8 = |t: f64, f: &mut marths_camera::Frame| {
        caster.render_u8(&coupler(t), &mut f.pixels).unwrap();
    };
    render_u8(0.0, &mut frame);
    frames.track(&frame).unwrap();
    let render_s = std::cell::Cell::new(0.0);
    let mut render = |t: f64, out: &mut Vec<f32>| -> Result<(), CameraError> {
        let start = std::time::Instant::now();
        let done = caster.render(&coupler(t), out);
        render_s.set(render_s.get() + start.elapsed().as_secs_f64());
        done
    };
    let (mut sampling_s, mut tracking_s) = (0.0, 0.0);
    let (mut stats, mut events) = (SamplingStats::default(), Vec::new());
    let steps = 256; // a quarter second: one period of the 4 Hz motion
    let (mut e_ev, mut e_fr, mut peak) = ([0.0f64; 2], [0.0f64; 2], [0.0f64; 2]);
    let mut total = 0usize;
    for k in 1..=steps {
        let t = k as f64 / 1024.0;
        events.clear();
        let start = std::time::Instant::now();
        sample_interval(
            &mut sensor,
            t,
            2.0,
            1e-6,
            &mut render,
            &mut events,
            &mut stats,
        )
        .map_err(|e: CameraError| e.to_string())
        .unwrap();
        sampling_s += start.elapsed().as_secs_f64();
        total += events.len();
        let start = std::time::Instant::now();
        let m = tracker
            .track(&events, (t * 1e6).round() as i64)
            .expect("event tracker");
        tracking_s += start.elapsed().as_secs_f64();
        render_u8(t, &mut frame);
        frame.index = k;
        let f = frames.track(&frame).expect("frame tracker");
        let (x, theta) = truth(t);
        for (a, (est, tru)) in [(m.x_m, x), (m.theta_rad, theta)].iter().enumerate() {
            e_ev[a] += (est - tru).powi(2);
            peak[a] = peak[a].max(tru.abs());
        }
        e_fr[0] += (f.x_m - x).powi(2);
        e_fr[1] += (f.theta_rad - theta).powi(2);
    }
    let render_s = render_s.get();
    println!(
        "per 1/1024 s step: renders {:.3} ms, DVS pixels {:.3} ms, event tracker {:.3} ms",
        1e3 * render_s / steps as f64,
        1e3 * (sampling_s - render_s) / steps as f64,
        1e3 * tracking_s / steps as f64
    );
    let rms = |s: f64| (s / steps as f64).sqrt();
    let nrmse = |s: f64, a: usize| rms(s) / (2.0 * peak[a]); // over the range of the truth
    println!(
        "events {total} ({:.0}/s), renders {} for {steps} steps; NRMSE x: events {:.4} %, frames {:.4} %; theta: events {:.4} %, frames {:.4} %",
        total as f64 / (steps as f64 / 1024.0),
        stats.renders,
        100.0 * nrmse(e_ev[0], 0),
        100.0 * nrmse(e_fr[0], 0),
        100.0 * nrmse(e_ev[1], 1),
        100.0 * nrmse(e_fr[1], 1),
    );
    assert!(total > 1000, "the moving speckle fires: {total} events");
    assert_eq!(stats.over_bound, 0);
    // A DVS sees a displacement once it moves a pixel's log intensity by a threshold: about
    // C / |grad L| px, with |grad L| the mean log gradient of the reference over the ROI. The
    // event tracker's RMS error in x stays within that resolution (0 for the motion would
    // miss it by the motion's RMS, 1.41 mm, several times over).
    let grad = mean_log_gradient(&image, window, roi, dvs.eps);
    let mm_per_px = 0.375 / 923.365;
    let resolution_m = dvs.threshold_on / grad * mm_per_px;
    println!(
        "mean |grad ln I| {grad:.3} /px: one threshold is {:.3} px = {:.1} um; RMS error x {:.1} um, theta {:.3} mrad",
        dvs.threshold_on / grad,
        resolution_m * 1e6,
        rms(e_ev[0]) * 1e6,
        rms(e_ev[1]) * 1e3
    );
    assert!(
        rms(e_ev[0]) <= resolution_m,
        "x RMS error {} m",
        rms(e_ev[0])
    );
    assert!(
        resolution_m < 1.41e-3 / 2.0,
        "the bound {resolution_m} m is not vacuous"
    );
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
