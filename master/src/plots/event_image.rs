//! The accumulated-event image at the peak of motion (plots/event_image.png of a run with
//! plant.tracker = events): what the event camera saw while the node moved fastest.
//!
//! Rule: the peak of motion is the sample of the largest true node speed |d x_node / dt|
//! (plant.x_node, central differences); the window is the [`WINDOW_S`] around it, kept inside
//! the run. Each pixel sums its events of the window, +1 per ON, -1 per OFF: a positive sum is
//! drawn in the ON colour, a negative one in the OFF colour, zero (no events, or as many of
//! each) grey. The frame is the bounding box of all the run's events (the event tracker's
//! fixed window around the ROI), in sensor pixels, y down as on the sensor.

use std::path::Path;

use marths_camera::events::Event;
use marths_host::Recording;
use plotters::prelude::*;

use super::time_panel::COLORS;
use super::{Figure, Kind};
use crate::vmarths::col;

/// Length of the window [s].
pub const WINDOW_S: f64 = 0.01;

/// ON, OFF and no-event colours (ON and OFF as the rate plot's ON and OFF lines).
const ON: RGBColor = COLORS[1];
const OFF: RGBColor = COLORS[2];
const GREY: RGBColor = RGBColor(128, 128, 128);

/// The time [s] and speed [m/s] of the largest |d x_node / dt| of `rec`; None without the
/// true node column or with fewer than three samples.
pub fn peak_speed(rec: &Recording) -> Option<(f64, f64)> {
    let (t, x) = (rec.column("time")?, rec.column(col::TRUE_NODE[0])?);
    (1..t.len().saturating_sub(1))
        .map(|k| (t[k], ((x[k + 1] - x[k - 1]) / (t[k + 1] - t[k - 1])).abs()))
        .filter(|(_, v)| v.is_finite())
        .fold(None, |best: Option<(f64, f64)>, (tk, v)| match best {
            Some((_, b)) if b >= v => best,
            _ => Some((tk, v)),
        })
}

/// The window [a, b) [us] of [`WINDOW_S`] centred on `t_s`, inside [0, end_s].
pub fn window_us(t_s: f64, end_s: f64) -> (i64, i64) {
    let half = WINDOW_S / 2.0;
    let a = (t_s - half).min(end_s - WINDOW_S).max(0.0);
    let us = |s: f64| (s * 1e6).round() as i64;
    (us(a), us((a + WINDOW_S).min(end_s.max(WINDOW_S))))
}

/// The accumulated events of a window (module doc).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Accumulated {
    /// The frame's top-left pixel and size [px], on the sensor.
    pub x0: u16,
    pub y0: u16,
    pub width: u16,
    pub height: u16,
    /// Each pixel's ON - OFF count, row by row.
    pub sum: Vec<i32>,
}

/// The image of the window [a, b) [us] in the frame of all `events`; None when `events` is
/// empty.
pub fn accumulate(events: &[Event], (a, b): (i64, i64)) -> Option<Accumulated> {
    let x0 = events.iter().map(|e| e.x).min()?;
    let y0 = events.iter().map(|e| e.y).min()?;
    let w = events.iter().map(|e| e.x).max()? - x0 + 1;
    let h = events.iter().map(|e| e.y).max()? - y0 + 1;
    let mut sum = vec![0i32; w as usize * h as usize];
    for e in events.iter().filter(|e| e.t_us >= a && e.t_us < b) {
        sum[(e.y - y0) as usize * w as usize + (e.x - x0) as usize] += if e.on { 1 } else { -1 };
    }
    Some(Accumulated {
        x0,
        y0,
        width: w,
        height: h,
        sum,
    })
}

/// Draw the image of the peak of motion of `rec` from `events` into `dir/event_image.png`;
/// None when there is no event or no true node speed.
pub fn draw(events: &[Event], rec: &Recording, dir: &Path) -> Result<Option<Figure>, String> {
    let Some((t_peak, speed)) = peak_speed(rec) else {
        return Ok(None);
    };
    let end = rec
        .column("time")
        .and_then(|t| t.last().copied())
        .unwrap_or(t_peak);
    let window = window_us(t_peak, end);
    let Some(Accumulated {
        x0,
        y0,
        width: w,
        height: h,
        sum,
    }) = accumulate(events, window)
    else {
        return Ok(None);
    };
    let (on, off) = events
        .iter()
        .filter(|e| e.t_us >= window.0 && e.t_us < window.1)
        .fold(
            (0, 0),
            |(n, f), e| if e.on { (n + 1, f) } else { (n, f + 1) },
        );
    let title = format!(
        "Events of {:.3}-{:.3} s around the largest node speed ({:.1} mm/s at {:.3} s): {on} ON (red), {off} OFF (blue), none grey",
        window.0 as f64 * 1e-6,
        window.1 as f64 * 1e-6,
        speed * 1e3,
        t_peak
    );
    let path = dir.join("event_image.png");
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    // pixels drawn square: 1000 px across the plot, the height to match (within 300..1000)
    let plot_w = 1000.0;
    let plot_h = (plot_w * f64::from(h) / f64::from(w)).clamp(300.0, 1000.0);
    let size = (1200, plot_h as u32 + 140);
    super::draw_png(&path, size, |root| {
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (fx, fy) = (f64::from(x0), f64::from(y0));
        let mut chart = ChartBuilder::on(root)
            .caption(&title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(fx..fx + f64::from(w), fy + f64::from(h)..fy)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("sensor column x [px]")
            .y_desc("sensor row y [px]")
            .label_style(("sans-serif", 16))
            .draw()
            .map_err(|e| err(&e))?;
        let px = |i: usize| {
            let (x, y) = ((i % w as usize) as f64 + fx, (i / w as usize) as f64 + fy);
            [(x, y), (x + 1.0, y + 1.0)]
        };
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(fx, fy), (fx + f64::from(w), fy + f64::from(h))],
                GREY.filled(),
            )))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(
                sum.iter()
                    .enumerate()
                    .filter(|(_, s)| **s != 0)
                    .map(|(i, s)| Rectangle::new(px(i), if *s > 0 { ON } else { OFF }.filled())),
            )
            .map_err(|e| err(&e))?;
        Ok(())
    })?;
    Ok(Some(Figure {
        path,
        kind: Kind::Events,
        title,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_peak_is_the_fastest_sample_and_the_window_stays_in_the_run() {
        let mut rec = Recording {
            columns: vec!["time".into(), col::TRUE_NODE[0].into()],
            data: vec![],
        };
        // x = 0 until 1 s, then a ramp of 2 m/s from 1.0 to 1.1 s, then still
        for k in 0..=300 {
            let t = k as f64 / 100.0;
            let x = 2.0 * (t - 1.0).clamp(0.0, 0.1);
            rec.data.extend([t, x]);
        }
        let (t, v) = peak_speed(&rec).unwrap();
        assert!(
            (v - 2.0).abs() < 1e-9 && (1.0..=1.1).contains(&t),
            "{t} {v}"
        );
        assert_eq!(window_us(1.05, 3.0), (1_045_000, 1_055_000));
        assert_eq!(window_us(0.001, 3.0), (0, 10_000));
        assert_eq!(window_us(2.999, 3.0), (2_990_000, 3_000_000));
    }

    #[test]
    fn pixels_sum_on_minus_off_in_the_window_in_the_frame_of_all_events() {
        let ev = |t_us, x, y, on| Event { t_us, x, y, on };
        let events = [
            ev(0, 10, 20, true), // outside the window, but in the frame
            ev(100, 11, 20, true),
            ev(101, 11, 20, true),
            ev(102, 12, 21, false),
            ev(103, 13, 21, true),
            ev(104, 13, 21, false),
            ev(200, 13, 21, true), // at the window's end: outside
        ];
        let a = accumulate(&events, (100, 200)).unwrap();
        assert_eq!((a.x0, a.y0, a.width, a.height), (10, 20, 4, 2));
        assert_eq!(a.sum, [0, 2, 0, 0, 0, 0, -1, 0]);
        assert!(accumulate(&[], (0, 1)).is_none());
    }
}
