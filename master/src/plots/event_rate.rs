//! The event camera's event rate against time (plots/event_rate.png of a run with
//! plant.tracker = events): ON, OFF and both, in events per second over [`BIN_S`] bins, drawn
//! by time_panel.rs (the whole run, and a 2 s zoom around the highest rate).
//!
//! Rule: bin k holds the events with k * BIN_S <= t < (k + 1) * BIN_S, t from the start of
//! the run; its rate is its count / BIN_S, plotted at the bin's centre; the bins cover the run
//! to its end (an event at or after the end goes into the last bin).

use std::path::Path;

use marths_camera::events::Event;

use super::time_panel::{self, Line};
use super::{Figure, Kind};

/// Width of a bin [s].
pub const BIN_S: f64 = 0.01;

/// The rates of `events` over a run of `duration_s` (module doc): bin centres [s] and the
/// ON, OFF rates [events/s].
pub fn rates(events: &[Event], duration_s: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let bins = ((duration_s / BIN_S).ceil() as usize).max(1);
    let (mut on, mut off) = (vec![0.0; bins], vec![0.0; bins]);
    for e in events {
        let k = ((e.t_us.max(0) as f64 * 1e-6 / BIN_S) as usize).min(bins - 1);
        if e.on {
            on[k] += 1.0 / BIN_S;
        } else {
            off[k] += 1.0 / BIN_S;
        }
    }
    let time = (0..bins).map(|k| (k as f64 + 0.5) * BIN_S).collect();
    (time, on, off)
}

/// Draw the rate plot into `dir/event_rate.png`.
pub fn draw(events: &[Event], duration_s: f64, dir: &Path) -> Result<Option<Figure>, String> {
    let (time, on, off) = rates(events, duration_s);
    let k = 1e-3; // plotted in thousands of events per second
    let line = |label: &str, v: Vec<f64>| Line {
        label: label.into(),
        values: v.into_iter().map(|r| r * k).collect(),
    };
    let all = on.iter().zip(&off).map(|(a, b)| a + b).collect();
    let mean = events.len() as f64 / duration_s;
    let title = format!(
        "Event rate in {:.0} ms bins: ON + OFF, ON, OFF (mean {:.0} events/s)",
        BIN_S * 1e3,
        mean
    );
    let path = dir.join("event_rate.png");
    let lines = [line("ON + OFF", all), line("ON", on), line("OFF", off)];
    Ok(
        time_panel::draw(&time, &lines, &path, &title, "rate [10^3 events/s]")?.then_some(Figure {
            path,
            kind: Kind::Events,
            title,
        }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_fall_into_their_bins_as_rates() {
        let ev = |t_us, on| Event {
            t_us,
            x: 0,
            y: 0,
            on,
        };
        // bins of 10 ms over 30 ms: [0, 10), [10, 20), [20, 30]
        let events = [
            ev(0, true),
            ev(9_999, true),
            ev(10_000, false),
            ev(29_999, true),
            ev(31_000, false), // after the end: the last bin
        ];
        let (time, on, off) = rates(&events, 0.03);
        assert_eq!(time.len(), 3);
        assert!((time[1] - 0.015).abs() < 1e-12);
        assert_eq!(on, [200.0, 0.0, 100.0]);
        assert_eq!(off, [0.0, 100.0, 100.0]);
    }
}
