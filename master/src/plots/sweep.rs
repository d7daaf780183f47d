//! One PNG per swept key of a sweep: a grid of small panels, one per index column, each run a
//! point at (its value of the key, its index). Numeric keys get a numeric axis; other keys
//! (record names) one position per distinct value, in order of first appearance.

use std::path::Path;

use plotters::prelude::*;

use super::time_panel::COLORS;

/// Panels per row.
const COLUMNS: usize = 6;

/// Positions of the key's values on the x axis and the tick labels of categorical keys.
fn positions(values: &[String]) -> (Vec<f64>, Option<Vec<String>>) {
    if let Ok(x) = values
        .iter()
        .map(|v| v.parse::<f64>())
        .collect::<Result<Vec<_>, _>>()
    {
        if x.iter().all(|v| v.is_finite()) {
            return (x, None);
        }
    }
    let mut names: Vec<String> = Vec::new();
    let x = values
        .iter()
        .map(|v| {
            let i = names.iter().position(|n| n == v).unwrap_or_else(|| {
                names.push(v.clone());
                names.len() - 1
            });
            i as f64
        })
        .collect();
    (x, Some(names))
}

/// Draw `indices` (name, one value per run; NaN for a failed run) against `values` (the key's
/// value of each run) into `path`.
pub fn draw(
    path: &Path,
    key: &str,
    values: &[String],
    indices: &[(String, Vec<f64>)],
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    let rows = indices.len().div_ceil(COLUMNS).max(1);
    crate::plots::draw_png(path, (1500, 60 + 240 * rows as u32), |root| {
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(&format!("mean indices against {key}"), ("sans-serif", 22))
            .map_err(|e| err(&e))?;
        let (x, names) = positions(values);
        let (x0, x1) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        let xpad = ((x1 - x0) * 0.1).max(0.5);
        for (area, (name, y)) in root.split_evenly((rows, COLUMNS)).iter().zip(indices) {
            let pts: Vec<(f64, f64)> = x
                .iter()
                .zip(y)
                .filter(|(_, v)| v.is_finite())
                .map(|(a, b)| (*a, *b))
                .collect();
            let (lo, hi) = pts
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.1), b.max(p.1))
                });
            if !(lo.is_finite() && hi.is_finite()) {
                continue;
            }
            let pad = ((hi - lo) * 0.1).max(1e-9 + hi.abs() * 0.01);
            let mut chart = ChartBuilder::on(area)
                .caption(name, ("sans-serif", 16))
                .margin(6)
                .x_label_area_size(28)
                .y_label_area_size(60)
                .build_cartesian_2d((x0 - xpad)..(x1 + xpad), (lo - pad)..(hi + pad))
                .map_err(|e| err(&e))?;
            let label = |v: &f64| match &names {
                Some(n) if (v - v.round()).abs() < 1e-9 && *v >= 0.0 => {
                    n.get(v.round() as usize).cloned().unwrap_or_default()
                }
                Some(_) => String::new(),
                None => format!("{v}"),
            };
            chart
                .configure_mesh()
                .x_labels(names.as_ref().map_or(5, |n| n.len() * 4 + 1))
                .x_label_formatter(&label)
                .y_labels(4)
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(|e| err(&e))?;
            chart
                .draw_series(pts.iter().map(|p| Circle::new(*p, 4, COLORS[2].filled())))
                .map_err(|e| err(&e))?;
        }
        Ok(())
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_an_axis_and_names_are_categories() {
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        assert_eq!(
            positions(&s(&["1.5", "2", "1.5"])),
            (vec![1.5, 2.0, 1.5], None)
        );
        assert_eq!(
            positions(&s(&["kobe", "elcentro", "kobe"])),
            (vec![0.0, 1.0, 0.0], Some(s(&["kobe", "elcentro"])))
        );
    }

    #[test]
    fn draws_a_grid_of_panels() {
        if !crate::plots::tests::font_or_skip() {
            return;
        }
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("k.png");
        let v: Vec<String> = ["elcentro", "kobe"].iter().map(|x| x.to_string()).collect();
        let idx = vec![
            ("J1_1".to_string(), vec![1.0, 2.0]),
            ("J2_1".to_string(), vec![f64::NAN, 3.0]),
        ];
        draw(&p, "record", &v, &idx).unwrap();
        assert_eq!(&std::fs::read(&p).unwrap()[1..4], b"PNG");
    }
}
