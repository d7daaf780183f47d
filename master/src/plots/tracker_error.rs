//! The camera tracker's error against the true node, beside another tracker's on the same
//! nominal trial (plots/tracker_displacement_error.png, plots/tracker_rotation_error.png of a
//! run with plant.tracker = events, or with --compare-tracker): x_camera - x_node [mm] and
//! theta_camera - theta_node [mrad] of this run's tracker and, when compared
//! (crate::tracker_comparison), of the other tracker's rerun of trial 0, with each one's
//! normalised RMSE (crate::indices::nrmse_pct) in the title.

use std::path::Path;

use marths_host::Recording;

use super::{difference, pct, time_panel, Figure, Kind};
use crate::indices;
use crate::vmarths::col;

/// A tracker's nominal trial: its name (the plant's `tracker`) and recording.
pub struct Run<'a> {
    pub tracker: &'a str,
    pub recording: &'a Recording,
}

/// Draw both DOFs' figures of `runs` (this run first) into `dir`; a run without a camera
/// signal is left out, and no figure is written when none has one.
pub fn draw(runs: &[Run], dir: &Path, kind: Kind) -> Result<Vec<Figure>, String> {
    let Some(time) = runs.first().and_then(|r| r.recording.column("time")) else {
        return Ok(Vec::new());
    };
    let dofs = [
        ("displacement", "x27", "x_camera - x_node [mm]"),
        ("rotation", "theta21", "theta_camera - theta_node [mrad]"),
    ];
    let mut out = Vec::new();
    for (k, (name, dof, unit)) in dofs.iter().enumerate() {
        let mut lines = Vec::new();
        let mut parts = Vec::new();
        for r in runs {
            let rec = r.recording;
            let Some(line) = difference(
                rec,
                col::CAMERA[k],
                col::TRUE_NODE[k],
                &format!("{} - true", r.tracker),
                1e3,
            ) else {
                continue;
            };
            if line.values.len() != time.len() {
                return Err(format!(
                    "tracker {}: its trial has {} samples, this run's {}: the runs must be equally long",
                    r.tracker,
                    line.values.len(),
                    time.len()
                ));
            }
            if let (Some(a), Some(b)) = (rec.column(col::TRUE_NODE[k]), rec.column(col::CAMERA[k]))
            {
                parts.push(format!(
                    "{} NRMSE {}",
                    r.tracker,
                    pct(indices::nrmse_pct(&a, &b))
                ));
            }
            lines.push(line);
        }
        let title = format!(
            "Tracker error, node {name} {dof} (camera - true): {}",
            parts.join(", ")
        );
        let path = dir.join(format!("tracker_{name}_error.png"));
        if time_panel::draw(&time, &lines, &path, &title, unit)? {
            out.push(Figure { path, kind, title });
        }
    }
    Ok(out)
}
