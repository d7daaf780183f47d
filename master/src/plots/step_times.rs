//! plots/step_times.png of a paced run: the histogram of the per-step compute times of the
//! nominal trial (marths_host::deadline_report), on logarithmic axes (bins of equal ratio, 40 per
//! decade, from 0.1 us to past the larger of the period and the longest step), with the wall
//! period drawn as the deadline: a step right of it missed.

use std::path::Path;

use plotters::prelude::*;

use super::{draw_legend, Figure, Kind};
use marths_host::deadline_report::DeadlineReport;

/// Bins per decade of the histogram.
const PER_DECADE: f64 = 40.0;

/// Bin edges [us] and counts of `samples` (module doc).
pub fn histogram(samples: &[f32], period_us: f64) -> (Vec<f64>, Vec<u64>) {
    let lo = 0.1f64;
    let top = samples
        .iter()
        .map(|&x| x as f64)
        .fold(period_us, f64::max)
        .max(lo)
        * 1.5;
    let n = ((top / lo).log10() * PER_DECADE).ceil().max(1.0) as usize;
    let edges: Vec<f64> = (0..=n)
        .map(|i| lo * 10f64.powf(i as f64 / PER_DECADE))
        .collect();
    let mut counts = vec![0u64; n];
    for &x in samples {
        let x = (x as f64).max(lo);
        let i = ((x / lo).log10() * PER_DECADE).floor() as usize;
        counts[i.min(n - 1)] += 1;
    }
    (edges, counts)
}

/// Draw the histogram of `d` into `dir`/step_times.png.
pub fn draw(d: &DeadlineReport, dir: &Path) -> Result<Figure, String> {
    super::font()?;
    let path = dir.join("step_times.png");
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    let (edges, counts) = histogram(&d.compute_samples_us, d.period_us);
    let title = format!(
        "Trial {}: compute time per step, {} steps, {} missed the {:.1} us period (p99 {:.1} us, \
         max {:.1} us)",
        d.trial, d.steps, d.missed, d.period_us, d.compute_us.p99, d.compute_us.max
    );
    crate::plots::draw_png(&path, (1200, 600), |root| {
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let most = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
        let (x0, x1) = (edges[0], edges[edges.len() - 1]);
        let mut chart = ChartBuilder::on(root)
            .caption(&title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((x0..x1).log_scale(), (0.5..most * 2.0).log_scale())
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("compute time of a step [us]")
            .y_desc("steps")
            .label_style(("sans-serif", 16))
            .draw()
            .map_err(|e| err(&e))?;
        let blue = RGBColor(0, 114, 178);
        chart
            .draw_series(
                counts
                    .iter()
                    .enumerate()
                    .filter(|(_, &c)| c > 0)
                    .map(|(i, &c)| {
                        Rectangle::new([(edges[i], 0.5), (edges[i + 1], c as f64)], blue.filled())
                    }),
            )
            .map_err(|e| err(&e))?
            .label("steps")
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], blue.filled()));
        let red = RGBColor(220, 50, 32);
        chart
            .draw_series(LineSeries::new(
                [(d.period_us, 0.5), (d.period_us, most * 2.0)],
                red.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(format!("period (deadline) {:.4} us", d.period_us))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2)));
        draw_legend(&mut chart, 16).map_err(|e| err(&e))?;
        Ok(())
    })?;
    Ok(Figure {
        path: path.clone(),
        kind: Kind::Timing,
        title,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_step_is_in_one_bin_and_the_bins_reach_past_the_period() {
        let samples = [0.01f32, 2.0, 2.1, 500.0, 976.0, 3000.0];
        let (edges, counts) = histogram(&samples, 976.5625);
        assert_eq!(counts.iter().sum::<u64>(), samples.len() as u64);
        assert_eq!(edges.len(), counts.len() + 1);
        assert!(edges[edges.len() - 1] > 3000.0);
        let bin = |x: f64| {
            edges
                .windows(2)
                .position(|w| w[0] <= x && x < w[1])
                .unwrap()
        };
        assert_eq!(counts[bin(3000.0)], 1);
        assert_eq!(counts[0], 1); // the 0.01 us step is counted at 0.1 us
        let (edges, _) = histogram(&[1.0], 976.5625);
        assert!(edges[edges.len() - 1] > 976.5625);
    }
}
