//! The DVS model against analytic oracles (issue 30, acceptance: counts |dL| / C per pixel,
//! crossing times within the interpolation error, refractory period, threshold mismatch).

use super::*;
use crate::frame::PixelRect;

fn rect(w: u32, h: u32) -> PixelRect {
    PixelRect {
        x: 10,
        y: 20,
        width: w,
        height: h,
    }
}

fn exact(p: DvsParams) -> DvsParams {
    DvsParams {
        threshold_sigma: 0.0,
        refractory_s: 0.0,
        cutoff_hz: 0.0,
        ..p
    }
}

/// Linear intensity whose log is `l` (the inverse of L = ln(I + eps)).
fn intensity_of(l: f64, eps: f64) -> f32 {
    (l.exp() - eps) as f32
}

/// Edge of log contrast `dl` and width `w` px moving at `v` px/s along x: at pixel x the log
/// intensity ramps linearly in time from L_LO to L_LO + dl between t_s(x) = (x - X0 - w/2) / v
/// and t_s(x) + w / v, so its k-th ON event is at t_s(x) + k C / dl * w / v.
const L_LO: f64 = -2.5;
const X0: f64 = 2.0;

fn edge(x: f64, t: f64, dl: f64, w: f64, v: f64) -> f64 {
    L_LO + dl * ((x - X0 - v * t) / -w + 0.5).clamp(0.0, 1.0)
}

#[test]
fn a_moving_edge_gives_dl_over_c_events_at_the_crossing_times() {
    let p = exact(DvsParams::default());
    let (dl, w, v) = (1.3, 4.0, 2000.0); // 1.3 log units over 4 px at 2000 px/s
    let r = rect(24, 3);
    let eps = p.eps;
    let times = std::cell::RefCell::new(vec![0.0]);
    let scene = |t: f64, img: &mut Vec<f32>| -> Result<(), String> {
        times.borrow_mut().push(t);
        img.clear();
        for _ in 0..r.height {
            for i in 0..r.width {
                img.push(intensity_of(edge(i as f64, t, dl, w, v), eps));
            }
        }
        Ok(())
    };
    let mut first = Vec::new();
    scene(0.0, &mut first).unwrap();
    times.borrow_mut().pop();
    let mut sensor = DvsSensor::new(p, r, &first, 0.0).unwrap();
    let mut events = Vec::new();
    let mut stats = SamplingStats::default();
    let step = 1.0 / 1024.0;
    let mut render = scene;
    for k in 1..=12 {
        sample_interval(
            &mut sensor,
            k as f64 * step,
            2.0,
            1e-7,
            &mut render,
            &mut events,
            &mut stats,
        )
        .unwrap();
    }
    // The sampling bound held and refined: several renders per 1/1024 s step.
    assert!(stats.max_change <= 2.0 * 0.2 + 1e-12, "{stats:?}");
    assert_eq!(stats.over_bound, 0);
    assert!(stats.renders > 12, "{stats:?}");
    assert!(events.windows(2).all(|e| e[0].t_us <= e[1].t_us));
    let mut times = times.into_inner();
    times.sort_by(f64::total_cmp);
    // Every render became a sample: the sensor saw L at these times.
    assert_eq!(times.len() as u64, stats.samples + 1);
    let n_expected = (dl / 0.2).floor() as usize; // 6
                                                  // Pixels the edge has fully crossed by the end (t_s + w / v < 12 / 1024 s).
    let t_end = 12.0 * step;
    let mut checked = 0;
    let mut exact_ones = 0;
    for i in 0..r.width {
        let x = i as f64;
        let ts = (x - X0 - w / 2.0) / v;
        if ts < 0.0 || ts + w / v > t_end {
            continue;
        }
        for j in 0..r.height {
            let mine: Vec<&Event> = events
                .iter()
                .filter(|e| e.x == 10 + i as u16 && e.y == 20 + j as u16)
                .collect();
            assert!(
                mine.len().abs_diff(n_expected) <= 1,
                "pixel {i}: {} events, |dL|/C = {}",
                mine.len(),
                dl / 0.2
            );
            assert!(mine.iter().all(|e| e.on));
            for (k, e) in mine.iter().enumerate() {
                let tk = ts + (k + 1) as f64 * 0.2 / dl * w / v;
                // L is linear in time between the ramp's ends: the interpolation is exact (to the
                // microsecond rounding, 0.5 us, and f32 intensities) but in a render interval
                // holding a kink (ts or ts + w / v), where the error is within that interval.
                let b = times.partition_point(|&t| t < tk);
                let (ta, tb) = (times[b - 1], times[b]);
                let kink = |t: f64| ta < t && t < tb;
                let bound = if kink(ts) || kink(ts + w / v) {
                    (tb - ta) * 1e6
                } else {
                    0.5 + 0.05
                };
                assert!(
                    (e.t_us as f64 - tk * 1e6).abs() <= bound,
                    "pixel {i} event {k}: {} us, crossing at {} us, bound {bound} us",
                    e.t_us,
                    tk * 1e6
                );
                exact_ones += (bound < 1.0) as usize;
            }
            checked += 1;
        }
    }
    assert!(checked >= 30, "{checked} pixels checked");
    assert!(
        exact_ones > 2 * checked,
        "{exact_ones} events checked to the microsecond"
    );
}

#[test]
fn timestamps_of_a_curved_log_intensity_are_within_the_interpolation_error() {
    // One pixel, linear intensity I(t) = I0 + a t: L = ln(I + eps) is concave, so linear
    // interpolation between renders dt apart misplaces a crossing by at most
    // dt^2 / 8 max|L''| / min|L'| (the level error over the slope).
    let p = exact(DvsParams::default());
    let (i0, a) = (0.05, 40.0); // 0.05 -> 0.55 in 12.5 ms
    let dt = 250e-6;
    let r = rect(1, 1);
    let mut sensor = DvsSensor::new(p, r, &[i0 as f32], 0.0).unwrap();
    let mut events = Vec::new();
    let n = 50;
    for k in 1..=n {
        let t = k as f64 * dt;
        sensor.step(&[(i0 + a * t) as f32], t, &mut events).unwrap();
    }
    let l0 = (i0 + p.eps).ln();
    let l_end = (i0 + a * n as f64 * dt + p.eps).ln();
    assert_eq!(events.len(), ((l_end - l0) / 0.2).floor() as usize);
    for (k, e) in events.iter().enumerate() {
        let level = l0 + 0.2 * (k + 1) as f64;
        let tk = (level.exp() - p.eps - i0) / a;
        // L' = a / (I + eps), L'' = -a^2 / (I + eps)^2 over the render interval holding tk
        let ia = i0 + a * (tk - dt) + p.eps;
        let ib = i0 + a * (tk + dt) + p.eps;
        let bound = dt * dt / 8.0 * (a / ia).powi(2) / (a / ib) + 0.5e-6 + 1e-7; // f32 intensity
        assert!(
            (e.t_us as f64 * 1e-6 - tk).abs() <= bound,
            "event {k}: {} us vs {} us (bound {} us)",
            e.t_us,
            tk * 1e6,
            bound * 1e6
        );
    }
    // ... and the bound is not vacuous: it is well below the render interval.
    assert!(dt * dt / 8.0 * a / (i0 + p.eps) < dt / 4.0);
}

fn ramp_events(
    p: DvsParams,
    slope: f64,
    duration: f64,
    dt: f64,
    pixels: u32,
) -> (DvsSensor, Vec<Event>) {
    let r = rect(pixels, 1);
    let n = pixels as usize;
    let l0 = -1.5;
    let img = |t: f64| vec![intensity_of(l0 + slope * t, p.eps); n];
    let mut sensor = DvsSensor::new(p, r, &img(0.0), 0.0).unwrap();
    let mut events = Vec::new();
    let steps = (duration / dt).round() as usize;
    for k in 1..=steps {
        let t = k as f64 * dt;
        sensor.step(&img(t), t, &mut events).unwrap();
    }
    (sensor, events)
}

#[test]
fn the_refractory_period_spaces_events_by_t_ref_plus_c_over_slope() {
    // L(t) = L0 + s t with s = 100 /s and C = 0.2: an event every C / s = 2 ms; held in reset
    // for T = 1 ms after each, the pixel takes its reference at the end and fires C / s later:
    // every T + C / s = 3 ms.
    let slope = 100.0;
    let p = DvsParams {
        refractory_s: 1e-3,
        ..exact(DvsParams::default())
    };
    let (_, with) = ramp_events(p, slope, 0.031, 1e-3, 1);
    let (_, without) = ramp_events(exact(p), slope, 0.031, 1e-3, 1);
    let gaps = |e: &[Event]| -> Vec<i64> { e.windows(2).map(|w| w[1].t_us - w[0].t_us).collect() };
    assert_eq!(without.len(), 15); // 3.1 log units / 0.2
    assert!(
        gaps(&without).iter().all(|&g| (g - 2000).abs() <= 1),
        "{:?}",
        gaps(&without)
    );
    assert_eq!(with[0].t_us, 2000);
    assert!(
        gaps(&with).iter().all(|&g| (g - 3000).abs() <= 1),
        "{:?}",
        gaps(&with)
    );
    assert_eq!(with.len(), 10); // 2, 5, ..., 29 ms
}

#[test]
fn threshold_mismatch_gives_each_pixel_its_own_count() {
    // A uniform rise of 2.1 log units: pixel i fires floor(2.1 / Cp_i) events; with sigma_C =
    // 0.04 the counts spread over several values (with no mismatch all would be 10).
    let p = DvsParams {
        threshold_sigma: 0.04,
        ..exact(DvsParams::default())
    };
    let (sensor, events) = ramp_events(p, 2.1, 1.0, 1.0 / 256.0, 400);
    let mut counts = vec![0usize; 400];
    events.iter().for_each(|e| counts[(e.x - 10) as usize] += 1);
    let mut thresholds = Vec::new();
    for (i, &c) in counts.iter().enumerate() {
        let (cp, _) = sensor.thresholds(i);
        thresholds.push(cp);
        assert_eq!(c, (2.1 / cp - 1e-9).floor() as usize, "pixel {i}, Cp {cp}");
    }
    let mean = thresholds.iter().sum::<f64>() / 400.0;
    let std = (thresholds.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / 399.0).sqrt();
    // 400 draws: the sample std is within 4 standard errors (sigma / sqrt(2 n) = 3.5 %)
    assert!(
        (std - 0.04).abs() < 4.0 * 0.04 / (800f64).sqrt(),
        "std {std}"
    );
    assert!((mean - 0.2).abs() < 4.0 * 0.04 / 20.0, "mean {mean}");
    let distinct: std::collections::BTreeSet<usize> = counts.iter().copied().collect();
    assert!(distinct.len() >= 4, "{distinct:?}");
    // The same seed gives the same pattern; another seed another one.
    let again = DvsSensor::new(p, rect(400, 1), &[0.5; 400], 0.0).unwrap();
    let other = DvsSensor::new(DvsParams { seed: 7, ..p }, rect(400, 1), &[0.5; 400], 0.0).unwrap();
    assert_eq!(again.thresholds(17), sensor.thresholds(17));
    assert_ne!(other.thresholds(17), sensor.thresholds(17));
    // OFF events use Cm_i when the light falls.
    let (sensor, events) = ramp_events(p, -2.1, 1.0, 1.0 / 256.0, 50);
    assert!(events.iter().all(|e| !e.on));
    for i in 0..50 {
        let c = events.iter().filter(|e| e.x == 10 + i as u16).count();
        assert_eq!(c, (2.1 / sensor.thresholds(i).1 - 1e-9).floor() as usize);
    }
}

#[test]
fn the_photoreceptor_filter_delays_a_step_as_a_first_order_lag() {
    // Log step of 1.0 over one render of d = 10 us at t = 0; with tau = 1 / (2 pi f_c) the
    // filtered level after the ramp is dL (1 - tau / d (e^(d / tau) - 1) e^(-t / tau)), so the
    // k-th event (level k C) is at t_k = tau ln(tau / d (e^(d / tau) - 1) / (1 - k C / dL)).
    let fc = 200.0;
    let tau = 1.0 / (std::f64::consts::TAU * fc);
    let p = DvsParams {
        cutoff_hz: fc,
        ..exact(DvsParams::default())
    };
    let d = 10e-6;
    let (l0, dl) = (-2.0, 1.0);
    let mut sensor = DvsSensor::new(p, rect(1, 1), &[intensity_of(l0, p.eps)], 0.0).unwrap();
    let mut events = Vec::new();
    let high = [intensity_of(l0 + dl, p.eps)];
    sensor.step(&high, d, &mut events).unwrap();
    let dt = 20e-6;
    for k in 1..=500 {
        sensor.step(&high, d + k as f64 * dt, &mut events).unwrap();
    }
    assert_eq!(events.len(), 4, "{events:?}"); // levels 0.2 .. 0.8 of 1.0; 1.0 is never reached
    for (k, e) in events.iter().enumerate() {
        let frac = 0.2 * (k + 1) as f64 / dl;
        let tk = tau * (tau / d * ((d / tau).exp() - 1.0) / (1.0 - frac)).ln();
        // Lf is interpolated linearly between renders dt apart: error dt^2 / 8 |Lf''| / |Lf'|
        // = dt^2 / (8 tau)
        let bound = dt * dt / (8.0 * tau) + 0.5e-6 + 1e-7;
        assert!(
            (e.t_us as f64 * 1e-6 - tk).abs() <= bound,
            "event {k}: {} us vs {} us",
            e.t_us,
            tk * 1e6
        );
    }
    assert!(events[0].t_us > 100, "the lag is visible: {events:?}");
}

#[test]
fn leak_events_fire_on_at_the_leak_rate_in_a_still_scene() {
    let p = DvsParams {
        leak_hz: 10.0,
        threshold_sigma: 0.05,
        ..exact(DvsParams::default())
    };
    let (_, events) = ramp_events(p, 0.0, 1.0, 1.0 / 1024.0, 20);
    assert!(events.iter().all(|e| e.on));
    for i in 0..20 {
        let c = events.iter().filter(|e| e.x == 10 + i as u16).count();
        assert!(
            c.abs_diff(10) <= 1,
            "pixel {i}: {c} leak events in 1 s at 10 Hz"
        );
    }
}

#[test]
fn shot_noise_fires_at_its_rate_with_both_polarities() {
    let p = DvsParams {
        shot_noise_hz: 5.0,
        ..exact(DvsParams::default())
    };
    let (sensor, events) = ramp_events(p, 0.0, 1.0, 1.0 / 1024.0, 4096);
    // 4096 pixels x 5 Hz x 1 s = 20480 expected; Poisson std 143
    let n = events.len() as f64;
    assert!((n - 20480.0).abs() < 5.0 * 143.0, "{n} noise events");
    let on = events.iter().filter(|e| e.on).count() as f64;
    assert!((on / n - 0.5).abs() < 0.02, "ON fraction {}", on / n);
    assert_eq!(sensor.counts(), (on as u64, (n - on) as u64));
}

#[test]
fn bad_parameters_and_samples_are_errors_naming_the_cause() {
    let bad = |p: DvsParams| DvsSensor::new(p, rect(2, 2), &[0.5; 4], 0.0).err().unwrap();
    let d = DvsParams::default();
    assert!(bad(DvsParams {
        threshold_on: 0.0,
        ..d
    })
    .contains("threshold_on"));
    assert!(bad(DvsParams {
        threshold_sigma: -1.0,
        ..d
    })
    .contains("threshold_sigma"));
    assert!(bad(DvsParams {
        refractory_s: f64::NAN,
        ..d
    })
    .contains("refractory"));
    assert!(bad(DvsParams { eps: 0.0, ..d }).contains("eps"));
    assert!(DvsSensor::new(d, rect(2, 2), &[0.5; 3], 0.0)
        .err()
        .unwrap()
        .contains("holds 3 pixels"));
    let mut s = DvsSensor::new(d, rect(2, 2), &[0.5; 4], 1.0).unwrap();
    assert!(s
        .step(&[0.5; 4], 1.0, &mut Vec::new())
        .unwrap_err()
        .contains("does not follow"));
}
