//! PNG plots of a run (the seed study's figures 14-17): actuator tracking (target, measured,
//! estimated stroke of each actuator) and the node's displacement and rotation (numerical
//! target, true node motion, camera, controller's estimate from the transform/Kalman filter).
//! A series whose column is missing, or all zeros (the camera of the state-space plant), is
//! left out.
//!
//! Text needs a TrueType font, found at run time: $MARTHS_FONT, else DejaVu Sans or Liberation
//! Sans from the usual Debian locations (`apt-get install fonts-dejavu-core`).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;

use crate::cosim::Recording;

const FONTS: [&str; 4] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
];

fn font() -> Result<(), String> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let mut c: Vec<PathBuf> = std::env::var_os("MARTHS_FONT").map(PathBuf::from).into_iter().collect();
        c.extend(FONTS.iter().map(PathBuf::from));
        let path = c.iter().find(|p| p.is_file()).ok_or_else(|| {
            "no TrueType font found for the plot labels: apt-get install fonts-dejavu-core, or set MARTHS_FONT to a .ttf file".to_string()
        })?;
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read font {}: {e}", path.display()))?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| format!("{} is not a usable TrueType font", path.display()))
    })
    .clone()
}

/// One line of a panel: column, legend label, scale factor to the plotted unit.
struct Series {
    column: &'static str,
    label: &'static str,
    scale: f64,
}

const fn s(column: &'static str, label: &'static str, scale: f64) -> Series {
    Series {
        column,
        label,
        scale,
    }
}

const COLORS: [RGBColor; 4] = [
    RGBColor(0, 0, 0),
    RGBColor(220, 50, 32),
    RGBColor(0, 114, 178),
    RGBColor(0, 158, 115),
];

fn panel(
    rec: &Recording,
    path: &Path,
    title: &str,
    ylabel: &str,
    series: &[Series],
) -> Result<bool, String> {
    let time = rec.column("time").ok_or("results have no time column")?;
    let lines: Vec<(&Series, Vec<f64>)> = series
        .iter()
        .filter_map(|s| {
            rec.column(s.column)
                .map(|v| (s, v.iter().map(|x| x * s.scale).collect::<Vec<f64>>()))
        })
        .filter(|(_, v)| v.iter().any(|x| *x != 0.0))
        .collect();
    if lines.is_empty() || time.len() < 2 {
        return Ok(false);
    }
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    let root = BitMapBackend::new(path, (1200, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (top, bottom) = root.split_vertically(500);
    // zoom: 2 s around the peak of the first series
    let peak = lines[0]
        .1
        .iter()
        .enumerate()
        .fold(
            (0, 0.0f64),
            |(i, m), (j, x)| if x.abs() > m { (j, x.abs()) } else { (i, m) },
        )
        .0;
    let (t0, t1) = (time[0], time[time.len() - 1]);
    let zlo = (time[peak] - 1.0).max(t0);
    let zoom = (zlo, (zlo + 2.0).min(t1));
    for (area, (a, b), caption) in [
        (&top, (t0, t1), title.to_string()),
        (&bottom, zoom, format!("zoom {:.1}-{:.1} s", zoom.0, zoom.1)),
    ] {
        let idx: Vec<usize> = (0..time.len())
            .filter(|&k| time[k] >= a && time[k] <= b)
            .collect();
        let (lo, hi) = lines
            .iter()
            .flat_map(|(_, v)| idx.iter().map(move |&k| v[k]))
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
        for (k, (s, v)) in lines.iter().enumerate() {
            let c = COLORS[k % COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    idx.iter().map(|&j| (time[j], v[j])),
                    c.stroke_width(1),
                ))
                .map_err(|e| err(&e))?
                .label(s.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(true)
}

/// Write the plots of a run into `dir`; returns the files written.
pub fn write_all(rec: &Recording, dir: &Path) -> Result<Vec<PathBuf>, String> {
    font()?;
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let figures: [(&str, &str, &str, Vec<Series>); 4] = [
        (
            "actuator1_tracking.png",
            "Actuator 1: target vs measured vs estimated stroke",
            "stroke [mm]",
            vec![
                s("controller.stroke1_target", "target", 1.0),
                s("plant.stroke1_meas", "measured", 1.0),
                s("controller.stroke1_est", "estimated", 1.0),
            ],
        ),
        (
            "actuator2_tracking.png",
            "Actuator 2: target vs measured vs estimated stroke",
            "stroke [mm]",
            vec![
                s("controller.stroke2_target", "target", 1.0),
                s("plant.stroke2_meas", "measured", 1.0),
                s("controller.stroke2_est", "estimated", 1.0),
            ],
        ),
        (
            "node_displacement.png",
            "Node displacement x27: target vs measured vs camera vs transform",
            "displacement [mm]",
            vec![
                s("structure.x27", "target (numerical)", 1000.0),
                s("plant.x_node", "measured (true node)", 1000.0),
                s("plant.x_camera", "camera", 1000.0),
                s("controller.x_est", "transform / estimate", 1000.0),
            ],
        ),
        (
            "node_rotation.png",
            "Node rotation theta21: target vs measured vs camera vs transform",
            "rotation [mrad]",
            vec![
                s("structure.theta21", "target (numerical)", 1000.0),
                s("plant.theta_node", "measured (true node)", 1000.0),
                s("plant.theta_camera", "camera", 1000.0),
                s("controller.theta_est", "transform / estimate", 1000.0),
            ],
        ),
    ];
    let mut written = Vec::new();
    for (file, title, ylabel, series) in &figures {
        let p = dir.join(file);
        if panel(rec, &p, title, ylabel, series)? {
            written.push(p);
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_png_of_the_columns_that_exist() {
        let mut rec = Recording {
            columns: vec![
                "time".into(),
                "controller.stroke1_target".into(),
                "plant.stroke1_meas".into(),
            ],
            data: vec![],
        };
        for k in 0..200 {
            let t = k as f64 / 100.0;
            rec.data.extend([t, t.sin(), 0.9 * t.sin()]);
        }
        let d = tempfile::tempdir().unwrap();
        match write_all(&rec, d.path()) {
            Ok(files) => {
                assert_eq!(files.len(), 1);
                let bytes = std::fs::read(&files[0]).unwrap();
                assert_eq!(&bytes[1..4], b"PNG");
            }
            Err(e) => assert!(e.contains("fonts-dejavu-core"), "{e}"),
        }
    }
}
