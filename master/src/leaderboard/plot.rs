//! The leaderboard's figure: J2 of each actuator per record per entry, one panel per
//! actuator, a group of bars per record and one bar per entry (in rank order, the colours of
//! the other marths figures, then plotters' palette) with its value above it; a failed run
//! has no bar.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::plots::time_panel::COLORS;

/// One entry's bars: its name and J2 [%] per actuator per record (NaN: none).
pub struct Bars {
    pub name: String,
    pub j2: [Vec<f64>; 2],
}

/// The colour of entry `k`.
fn colour(k: usize) -> RGBAColor {
    match COLORS.get(k) {
        Some(c) => c.to_rgba(),
        None => Palette99::pick(k - COLORS.len()).to_rgba(),
    }
}

/// Draw the bars of `entries` over `records` into `path`.
pub fn draw(path: &Path, records: &[String], entries: &[Bars]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    crate::plots::draw_png(path, (1400, 560), |root| {
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(
                "J2 (normalised tracking error) per record",
                ("sans-serif", 22),
            )
            .map_err(|e| err(&e))?;
        let n = records.len() as f64;
        let width = 0.8 / entries.len().max(1) as f64;
        for (act, area) in root.split_evenly((1, 2)).iter().enumerate() {
            let hi = entries
                .iter()
                .flat_map(|e| e.j2[act].iter().copied())
                .filter(|x| x.is_finite())
                .fold(0.0f64, f64::max);
            let mut chart = ChartBuilder::on(area)
                .caption(format!("actuator {}", act + 1), ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(32)
                .y_label_area_size(64)
                .build_cartesian_2d(-0.5..(n - 0.5), 0.0..(hi * 1.25).max(1e-9))
                .map_err(|e| err(&e))?;
            let label = |x: &f64| {
                let i = x.round();
                match (x - i).abs() < 1e-6 && i >= 0.0 {
                    true => records.get(i as usize).cloned().unwrap_or_default(),
                    false => String::new(),
                }
            };
            chart
                .configure_mesh()
                .disable_x_mesh()
                .light_line_style(WHITE)
                .x_labels(records.len() * 4 + 1)
                .x_label_formatter(&label)
                .y_desc("J2 [%]")
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(|e| err(&e))?;
            for (k, e) in entries.iter().enumerate() {
                let c = colour(k);
                // (left edge, value) of each bar
                let bars: Vec<(f64, f64)> = e.j2[act]
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| v.is_finite())
                    .map(|(r, v)| (r as f64 - 0.4 + k as f64 * width, *v))
                    .collect();
                chart
                    .draw_series(
                        bars.iter()
                            .map(|&(x, v)| Rectangle::new([(x, 0.0), (x + width, v)], c.filled())),
                    )
                    .map_err(|e| err(&e))?
                    .label(e.name.as_str())
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 15, y + 5)], c.filled())
                    });
                // each bar's value above it: a small bar beside a tall one stays readable
                let above =
                    TextStyle::from(("sans-serif", 12)).pos(Pos::new(HPos::Center, VPos::Bottom));
                chart
                    .draw_series(bars.iter().map(|&(x, v)| {
                        Text::new(format!("{v:.2}"), (x + width / 2.0, v), above.clone())
                    }))
                    .map_err(|e| err(&e))?;
            }
            crate::plots::draw_legend(&mut chart, 14).map_err(|e| err(&e))?;
        }
        Ok(())
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_a_bar_per_entry_and_record_and_leaves_out_failed_runs() {
        if !crate::plots::tests::font_or_skip() {
            return;
        }
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("j2.png");
        let records = ["elcentro".to_string(), "kobe".to_string()];
        let entries: Vec<Bars> = (0..6)
            .map(|k| Bars {
                name: format!("e{k}"),
                j2: [vec![1.0 + k as f64, f64::NAN], vec![2.0, 3.0]],
            })
            .collect();
        draw(&p, &records, &entries).unwrap();
        assert_eq!(&std::fs::read(&p).unwrap()[1..4], b"PNG");
        assert_eq!(colour(0), COLORS[0].to_rgba());
        assert_ne!(colour(4), colour(5));
    }
}
