//! Adaptive render times (ESIM's adaptive sampling, as a refinement): between the sensor's last
//! sample and `t1` the scene is rendered at `t1`; while some pixel's log intensity moved by more
//! than `max_thresholds` x min(Cp, Cm) since the last accepted sample, the interval is halved
//! and the midpoint rendered first, down to `min_dt` [s]. So where the scene moves fast the
//! renders come densely, and no pixel crosses more than `max_thresholds` thresholds between two
//! renders (the linear interpolation of the timestamps is then within the bound the tests
//! check); a still scene costs one render per call.

use serde::{Deserialize, Serialize};

use super::{DvsSensor, Event, EventError};

/// What the sampling did (summed over calls).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SamplingStats {
    /// Renders asked for.
    pub renders: u64,
    /// Samples given to the sensor.
    pub samples: u64,
    /// Largest log-intensity change of an accepted sample.
    pub max_change: f64,
    /// Samples accepted at `min_dt` above the bound.
    pub over_bound: u64,
}

/// Render the scene with `render(t, pixels)` (linear intensity 0..1 over the sensor's window)
/// at adaptively chosen times in (sensor time, `t1`] and feed the sensor, appending the events
/// to `out` in time order.
pub fn sample_interval<E>(
    sensor: &mut DvsSensor,
    t1: f64,
    max_thresholds: f64,
    min_dt: f64,
    render: &mut impl FnMut(f64, &mut Vec<f32>) -> Result<(), E>,
    out: &mut Vec<Event>,
    stats: &mut SamplingStats,
) -> Result<(), E>
where
    E: From<EventError>,
{
    if !(max_thresholds.is_finite() && max_thresholds > 0.0 && min_dt > 0.0) {
        return Err(E::from(EventError(format!(
            "event sampling needs a positive bound in thresholds and a positive shortest interval, got {max_thresholds} and {min_dt} s"
        ))));
    }
    let p = sensor.params();
    let bound = max_thresholds * p.threshold_on.min(p.threshold_off);
    // Pending samples, the earliest on top.
    let mut pending: Vec<(f64, Vec<f32>)> = Vec::new();
    let mut spare: Vec<Vec<f32>> = Vec::new();
    let mut image = Vec::new();
    render(t1, &mut image)?;
    stats.renders += 1;
    pending.push((t1, image));
    while let Some((tb, img)) = pending.last() {
        let tb = *tb;
        let change = sensor.max_log_change(img);
        let t0 = sensor.time();
        if change <= bound || tb - t0 <= min_dt {
            let (tb, img) = pending.pop().expect("a pending sample");
            sensor
                .step(&img, tb, out)
                .map_err(|e| E::from(EventError(e)))?;
            stats.samples += 1;
            stats.max_change = stats.max_change.max(change);
            if change > bound {
                stats.over_bound += 1;
            }
            spare.push(img);
        } else {
            let tm = 0.5 * (t0 + tb);
            let mut mid = spare.pop().unwrap_or_default();
            render(tm, &mut mid)?;
            stats.renders += 1;
            pending.push((tm, mid));
        }
    }
    Ok(())
}
