//! One PNG of signals against time: the whole record on top, below it a 2 s zoom centred on
//! the sample where the largest |value| of any line occurs (where a tracking error peaks).

use std::path::Path;

use plotters::prelude::*;

use super::draw_legend;

/// One line of a panel: legend label and values in the plotted unit, one per time sample.
pub struct Line {
    pub label: String,
    pub values: Vec<f64>,
}

pub const COLORS: [RGBColor; 4] = [
    RGBColor(0, 0, 0),
    RGBColor(220, 50, 32),
    RGBColor(0, 114, 178),
    RGBColor(0, 158, 115),
];

/// Length of the zoom window [s].
const ZOOM_S: f64 = 2.0;

/// Sample of the largest finite |value| over all lines (0 when there is none).
fn peak(lines: &[Line]) -> usize {
    lines
        .iter()
        .flat_map(|l| l.values.iter().enumerate())
        .filter(|(_, x)| x.is_finite())
        .fold((0, -1.0f64), |(i, m), (j, x)| {
            if x.abs() > m {
                (j, x.abs())
            } else {
                (i, m)
            }
        })
        .0
}

/// The zoom window [a, b] of [`ZOOM_S`] seconds centred on the peak, kept inside the record.
pub fn zoom_window(time: &[f64], lines: &[Line]) -> (f64, f64) {
    let (t0, t1) = (time[0], time[time.len() - 1]);
    let lo = (time[peak(lines)] - ZOOM_S / 2.0).min(t1 - ZOOM_S).max(t0);
    (lo, (lo + ZOOM_S).min(t1))
}

/// Draw `lines` against `time` into `path`; false (nothing written) when there is no line or
/// fewer than two samples.
pub fn draw(
    time: &[f64],
    lines: &[Line],
    path: &Path,
    title: &str,
    ylabel: &str,
) -> Result<bool, String> {
    if lines.is_empty() || time.len() < 2 {
        return Ok(false);
    }
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    crate::plots::draw_png(path, (1200, 900), |root| {
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (top, bottom) = root.split_vertically(500);
        let (t0, t1) = (time[0], time[time.len() - 1]);
        let zoom = zoom_window(time, lines);
        for (area, (a, b), caption) in [
            (&top, (t0, t1), title.to_string()),
            (
                &bottom,
                zoom,
                format!(
                    "zoom {:.2}-{:.2} s (around the largest value)",
                    zoom.0, zoom.1
                ),
            ),
        ] {
            let idx: Vec<usize> = (0..time.len())
                .filter(|&k| time[k] >= a && time[k] <= b)
                .collect();
            let (lo, hi) = lines
                .iter()
                .flat_map(|l| idx.iter().map(move |&k| l.values[k]))
                .filter(|x| x.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                    (l.min(x), h.max(x))
                });
            if !(lo.is_finite() && hi.is_finite()) || b <= a {
                continue;
            }
            let pad = ((hi - lo) * 0.05).max(1e-12);
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 22))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(a..b, (lo - pad)..(hi + pad))
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc("time [s]")
                .y_desc(ylabel)
                .label_style(("sans-serif", 16))
                .draw()
                .map_err(|e| err(&e))?;
            for (k, l) in lines.iter().enumerate() {
                let c = COLORS[k % COLORS.len()];
                chart
                    .draw_series(LineSeries::new(
                        idx.iter().map(|&j| (time[j], l.values[j])),
                        c.stroke_width(1),
                    ))
                    .map_err(|e| err(&e))?
                    .label(l.label.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            draw_legend(&mut chart, 16).map_err(|e| err(&e))?;
        }
        Ok(())
    })?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_zoom_is_centred_on_the_largest_value_of_any_line() {
        let time: Vec<f64> = (0..1001).map(|k| k as f64 / 100.0).collect();
        let mut a = vec![0.0; 1001];
        let mut b = vec![0.0; 1001];
        a[200] = 1.0;
        b[700] = -3.0; // the peak: t = 7 s
        let lines = [
            Line {
                label: "a".into(),
                values: a,
            },
            Line {
                label: "b".into(),
                values: b,
            },
        ];
        assert_eq!(zoom_window(&time, &lines), (6.0, 8.0));
        // near the end the window stays inside the record
        let mut c = vec![0.0; 1001];
        c[995] = 1.0;
        let end = [Line {
            label: "c".into(),
            values: c,
        }];
        assert_eq!(zoom_window(&time, &end), (8.0, 10.0));
    }
}
