//! PNG plots of a run, four kinds ([`Kind`]): per actuator the tracking (target, measured,
//! estimated stroke), the tracking error (target - measured stroke, J2 in the title) and the
//! frequency response (crate::frequency_response); per node DOF (x27, theta21) the response
//! (numerical target, true node, camera, controller's estimate) and the errors camera - true
//! and estimate - true (each one's normalised RMSE, crate::indices, in the title). A series
//! whose column is missing, or all zeros (the camera of the state-space plant), is left out.
//! With plant.tracker = events, the event camera's figures ([`Kind::Events`]): the event rate
//! (event_rate.rs), the accumulated events at the peak of motion (event_image.rs) and the
//! tracker's error beside another tracker's (tracker_error.rs). Sweeps have their own plots
//! (sweep.rs).
//!
//! Text needs a TrueType font, found at run time: $MARTHS_FONT, else DejaVu Sans or Liberation
//! Sans from the usual Debian locations (`apt-get install fonts-dejavu-core`).

pub mod event_image;
pub mod event_rate;
pub mod frequency_panel;
pub mod palette;
pub mod step_times;
pub mod sweep;
pub mod time_panel;
pub mod tracker_error;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;

use marths_host::Recording;

use crate::indices;
use crate::vmarths::col;
use time_panel::Line;

const FONTS: [&str; 4] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
];

/// Register the plot font once; the error names the remedy.
pub fn font() -> Result<(), String> {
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

/// What a figure shows (the report groups them by kind).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Tracking,
    Error,
    Frequency,
    Node,
    /// The event camera's figures (plant.tracker = events).
    Events,
    Timing,
}

impl Kind {
    pub const ALL: [Kind; 6] = [
        Kind::Tracking,
        Kind::Error,
        Kind::Frequency,
        Kind::Node,
        Kind::Events,
        Kind::Timing,
    ];
    pub fn heading(self) -> &'static str {
        match self {
            Kind::Tracking => "Actuator tracking",
            Kind::Error => "Tracking and node errors",
            Kind::Frequency => "Frequency response (measured / target stroke)",
            Kind::Node => "Node response",
            Kind::Events => "Event camera (plant.tracker = events)",
            Kind::Timing => "Step times against the period (--realtime)",
        }
    }
}

/// One written figure.
#[derive(Clone, Debug)]
pub struct Figure {
    pub path: PathBuf,
    pub kind: Kind,
    pub title: String,
}

/// Draw a `width` x `height` figure with `paint` into an RGB buffer and write it to `path` as
/// a palette PNG (palette.rs), so that no image crate is needed to encode it.
pub fn draw_png(
    path: &Path,
    (width, height): (u32, u32),
    paint: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), String>,
) -> Result<(), String> {
    let mut rgb = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        paint(&root)?;
        root.present()
            .map_err(|e| format!("cannot draw the plot {}: {e}", path.display()))?;
    }
    palette::write(path, &rgb, width, height)
}

/// A column scaled to the plotted unit, None when missing or all zeros.
fn scaled(rec: &Recording, column: &str, label: &str, scale: f64) -> Option<Line> {
    let v = rec.column(column)?;
    v.iter().any(|x| *x != 0.0).then(|| Line {
        label: label.to_string(),
        values: v.iter().map(|x| x * scale).collect(),
    })
}

/// (a - b) * scale, None when a column is missing or `a` is all zeros (a signal not produced).
fn difference(rec: &Recording, a: &str, b: &str, label: &str, scale: f64) -> Option<Line> {
    let (x, y) = (rec.column(a)?, rec.column(b)?);
    x.iter().any(|v| *v != 0.0).then(|| Line {
        label: label.to_string(),
        values: x.iter().zip(&y).map(|(p, q)| (p - q) * scale).collect(),
    })
}

/// Percentage with two decimals, or "-" where it is not defined.
fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2} %")
    } else {
        "-".into()
    }
}

/// One PNG per recorded column of any FMU or system (`marths simulate --plots`): the column
/// against time, named `<column>.png`. An error when no column has a non-zero value (nothing
/// to plot), so that an empty folder never passes for plots.
pub fn write_columns(rec: &Recording, dir: &Path) -> Result<Vec<Figure>, String> {
    font()?;
    let time = rec.column("time").ok_or("results have no time column")?;
    let names: Vec<&String> = rec
        .columns
        .iter()
        .filter(|c| c.as_str() != "time")
        .collect();
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut out = Vec::new();
    for name in names {
        let Some(line) = scaled(rec, name, name, 1.0) else {
            continue;
        };
        let file: String = name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '.' || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let path = dir.join(format!("{file}.png"));
        if time_panel::draw(&time, &[line], &path, name, name)? {
            out.push(Figure {
                path,
                kind: Kind::Node,
                title: name.clone(),
            });
        }
    }
    if out.is_empty() {
        return Err(format!(
            "nothing to plot into {}: every recorded output is zero over the run",
            dir.display()
        ));
    }
    Ok(out)
}

/// The event camera's figures of a run with plant.tracker = events into `dir`: the rate of
/// `events` over the run of `duration_s` and their image at the peak of motion of the nominal
/// trial `rec` (module doc).
pub fn write_events(
    events: &[marths_camera::events::Event],
    rec: &Recording,
    duration_s: f64,
    dir: &Path,
) -> Result<Vec<Figure>, String> {
    font()?;
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    Ok([
        event_rate::draw(events, duration_s, dir)?,
        event_image::draw(events, rec, dir)?,
    ]
    .into_iter()
    .flatten()
    .collect())
}

/// Write the plots of a run sampled at `fs` into `dir`; returns the figures written.
pub fn write_all(rec: &Recording, dir: &Path, fs: f64) -> Result<Vec<Figure>, String> {
    font()?;
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let time = rec.column("time").ok_or("results have no time column")?;
    let mut out = Vec::new();
    let mut put = |kind: Kind, file: &str, title: String, ylabel: &str, lines: Vec<Line>| {
        let path = dir.join(file);
        if time_panel::draw(&time, &lines, &path, &title, ylabel)? {
            out.push(Figure { path, kind, title });
        }
        Ok::<(), String>(())
    };
    for k in 0..2 {
        let n = k + 1;
        let (t, m, e) = (col::TARGET[k], col::MEAS[k], col::EST[k]);
        let lines = [
            scaled(rec, t, "target", 1.0),
            scaled(rec, m, "measured", 1.0),
            scaled(rec, e, "estimated", 1.0),
        ];
        put(
            Kind::Tracking,
            &format!("actuator{n}_tracking.png"),
            format!("Actuator {n}: target vs measured vs estimated stroke"),
            "stroke [mm]",
            lines.into_iter().flatten().collect(),
        )?;
        if let (Some(a), Some(b)) = (rec.column(t), rec.column(m)) {
            let j2 = indices::normalized_error(&a, &b);
            put(
                Kind::Error,
                &format!("actuator{n}_error.png"),
                format!(
                    "Actuator {n} tracking error: target - measured (J2 = {})",
                    pct(j2)
                ),
                "error [um]",
                difference(rec, t, m, "target - measured", 1000.0)
                    .into_iter()
                    .collect(),
            )?;
        }
    }
    let dofs = [
        ("displacement", "x27", "displacement [mm]", "error [um]"),
        ("rotation", "theta21", "rotation [mrad]", "error [urad]"),
    ];
    for (k, (name, dof, unit, eunit)) in dofs.iter().enumerate() {
        let lines: Vec<Line> = [
            scaled(rec, col::NODE_NUM[k], "target (numerical)", 1000.0),
            scaled(rec, col::TRUE_NODE[k], "measured (true node)", 1000.0),
            scaled(rec, col::CAMERA[k], "camera", 1000.0),
            scaled(rec, col::NODE_EST[k], "transform / estimate", 1000.0),
        ]
        .into_iter()
        .flatten()
        .collect();
        // the title names the series this run has (no camera in a state-space run)
        let shown: Vec<&str> = lines
            .iter()
            .map(|l| l.label.split(' ').next().unwrap_or_default())
            .collect();
        put(
            Kind::Node,
            &format!("node_{name}.png"),
            format!("Node {name} {dof}: {}", shown.join(" vs ")),
            unit,
            lines,
        )?;
        let truth = rec.column(col::TRUE_NODE[k]);
        let nrmse = |c: &str| match (&truth, rec.column(c)) {
            (Some(a), Some(b)) if b.iter().any(|v| *v != 0.0) => Some(indices::nrmse_pct(a, &b)),
            _ => None,
        };
        let mut parts = Vec::new();
        let mut lines = Vec::new();
        for (c, what) in [(col::CAMERA[k], "camera"), (col::NODE_EST[k], "estimate")] {
            if let (Some(v), Some(l)) = (
                nrmse(c),
                difference(rec, c, col::TRUE_NODE[k], &format!("{what} - true"), 1e6),
            ) {
                parts.push(format!("{what} - true NRMSE {}", pct(v)));
                lines.push(l);
            }
        }
        put(
            Kind::Error,
            &format!("node_{name}_error.png"),
            format!("Node {name} {dof} error: {}", parts.join(", ")),
            eunit,
            lines,
        )?;
    }
    for k in 0..2 {
        let n = k + 1;
        let (Some(t), Some(m)) = (rec.column(col::TARGET[k]), rec.column(col::MEAS[k])) else {
            continue;
        };
        let Some(r) = crate::frequency_response::estimate(&t, &m, fs)? else {
            continue;
        };
        let i = r.indicator();
        let title = format!(
            "Actuator {n}: measured / target stroke; at {:.2} Hz: ratio {:.4}, {:.2} deg, delay {:.2} ms (J1 {:.2} ms)",
            i.dominant_hz,
            i.amplitude,
            i.phase_deg,
            i.delay_ms,
            indices::delay_ms(&t, &m, fs)
        );
        let path = dir.join(format!("actuator{n}_frequency.png"));
        frequency_panel::draw(&r, &path, &title)?;
        out.push(Figure {
            path,
            kind: Kind::Frequency,
            title,
        });
    }
    Ok(out)
}

/// The legend of every marths figure: plotters' default place (upper right), a white box at
/// 80 % opacity with a black border, sans-serif labels of `size` px.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    size: u32,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", size))
        .draw()
        .map_err(|e| e.to_string())
}

/// Whether the environment says this is CI (CI set and not empty, as the Python suite reads
/// it): there a missing prerequisite is a failure, not a skip.
#[cfg(test)]
pub(crate) fn under_ci() -> bool {
    std::env::var_os("CI").is_some_and(|v| !v.is_empty())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A font is a prerequisite: under CI its absence fails the test; elsewhere the test says
    /// why it drew nothing.
    pub(crate) fn font_or_skip() -> bool {
        match font() {
            Ok(()) => true,
            Err(e) if under_ci() => panic!("CI must draw the plots: {e}"),
            Err(e) => {
                assert!(e.contains("fonts-dejavu-core"), "{e}");
                eprintln!("not drawn: {e}");
                false
            }
        }
    }

    #[test]
    fn writes_a_png_of_the_columns_that_exist() {
        if !font_or_skip() {
            return;
        }
        let mut rec = Recording {
            columns: vec![
                "time".into(),
                "controller.stroke1_target".into(),
                "plant.stroke1_meas".into(),
            ],
            data: vec![],
        };
        for k in 0..2000 {
            let t = k as f64 / 100.0;
            rec.data.extend([t, t.sin(), 0.9 * t.sin()]);
        }
        let d = tempfile::tempdir().unwrap();
        let figures = write_all(&rec, d.path(), 100.0).unwrap();
        let kinds: Vec<Kind> = figures.iter().map(|f| f.kind).collect();
        assert_eq!(kinds, [Kind::Tracking, Kind::Error, Kind::Frequency]);
        for f in &figures {
            let bytes = std::fs::read(&f.path).unwrap();
            assert_eq!(&bytes[1..4], b"PNG");
        }
        assert!(
            figures[1].title.contains("J2 = 10.00 %"),
            "{}",
            figures[1].title
        );
        assert!(
            figures[2].title.contains("ratio 0.9000"),
            "{}",
            figures[2].title
        );
    }
}
