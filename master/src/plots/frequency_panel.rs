//! One PNG of an actuator's frequency response (crate::frequency_response): amplitude ratio,
//! phase and equivalent time delay of measured over target stroke against frequency, across
//! the band where the target has energy, the dominant frequency marked.

use std::path::Path;

use plotters::prelude::*;

use super::draw_legend;

use super::time_panel::COLORS;
use crate::frequency_response::Response;

/// Draw `r` into `path` with `title` on top.
pub fn draw(r: &Response, path: &Path, title: &str) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    crate::plots::draw_png(path, (1200, 900), |root| {
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(title, ("sans-serif", 22))
            .map_err(|e| err(&e))?;
        let (lo, hi) = r.band;
        let (f0, f1) = (r.freq[lo], r.freq[hi].max(r.freq[lo] + 1e-9));
        let panels: [(&str, &[f64]); 3] = [
            ("amplitude ratio [-]", &r.amplitude),
            ("phase [deg]", &r.phase_deg),
            ("equivalent delay [ms]", &r.delay_ms),
        ];
        for (area, (ylabel, v)) in root.split_evenly((3, 1)).iter().zip(panels) {
            let band: Vec<(f64, f64)> = (lo..=hi)
                .map(|k| (r.freq[k], v[k]))
                .filter(|(_, y)| y.is_finite())
                .collect();
            let (ymin, ymax) = band
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, y)| {
                    (a.min(*y), b.max(*y))
                });
            if !(ymin.is_finite() && ymax.is_finite()) {
                continue;
            }
            let pad = ((ymax - ymin) * 0.08).max(1e-3 * ymax.abs().max(1e-9));
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(80)
                .build_cartesian_2d(f0..f1, (ymin - pad)..(ymax + pad))
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc("frequency [Hz]")
                .y_desc(ylabel)
                .label_style(("sans-serif", 15))
                .draw()
                .map_err(|e| err(&e))?;
            chart
                .draw_series(LineSeries::new(band, COLORS[2].stroke_width(2)))
                .map_err(|e| err(&e))?;
            let d = r.dominant;
            if v[d].is_finite() {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (r.freq[d], v[d]),
                        6,
                        COLORS[1].filled(),
                    )))
                    .map_err(|e| err(&e))?
                    .label(format!("dominant {:.2} Hz: {:.4}", r.freq[d], v[d]))
                    .legend(|(x, y)| Circle::new((x + 10, y), 5, COLORS[1].filled()));
                draw_legend(&mut chart, 15).map_err(|e| err(&e))?;
            }
        }
        Ok(())
    })?;
    Ok(())
}
