//! Where each signal of J1..J10 comes from (docs/CONTROLLER_INTERFACE.md, "Outputs it may
//! have"), so that any controller is measured with the same yardstick.
//!
//! - Actuator targets (J1..J4): the exact frame -> actuator transform (marths_core::transform,
//!   in mm) of the target node motion that reached the controller's inputs: the structure's
//!   `x27`, `theta21` of the same row when the structure steps before the controller in a
//!   Gauss-Seidel step, of the row before otherwise (Jacobi, or the structure after the
//!   controller in the order); row 0 uses row 0. Never a controller output.
//! - Measured strokes (J1..J3): the plant's `stroke1_meas`, `stroke2_meas`.
//! - Estimated strokes (J4): the controller's `stroke1_est`, `stroke2_est` when it declares
//!   both, else the measured strokes.
//! - Estimated node motion (J5, J6, J7, J9): the controller's `x_est`, `theta_est` when it
//!   declares both, else the exact actuator -> frame transform of the measured strokes.
//! - Numerical and reference responses (J5..J10): the structure's and the reference's columns.

use marths_core::transform::{actuators_mm_to_frame, frame_to_actuators_mm, Frame};
use marths_host::{Recording, System};
use serde::Serialize;

use crate::controller_interface::{fmu_name, Aliases};
use crate::vmarths::{col, instance};

/// The source of each estimated signal, as indices.json names it.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Sources {
    /// Columns of the target node motion the controller received, and the row lag.
    pub target: [String; 2],
    pub target_lag: usize,
    /// Columns of the estimated strokes, or None: the measured strokes.
    pub stroke_est: Option<[String; 2]>,
    /// Columns of the estimated node motion, or None: the transform of the measured strokes.
    pub node_est: Option<[String; 2]>,
}

impl Default for Sources {
    /// The shipped systems' loop (Gauss-Seidel, structure before controller) with the built-in
    /// controller's estimates.
    fn default() -> Sources {
        Sources {
            target: col::NODE_NUM.map(String::from),
            target_lag: 0,
            stroke_est: Some(col::EST.map(String::from)),
            node_est: Some(col::NODE_EST.map(String::from)),
        }
    }
}

fn pair(cols: [&str; 2]) -> [String; 2] {
    cols.map(String::from)
}

impl Sources {
    /// The sources of a loaded system run with or without `jacobi`; `aliases` are the
    /// controller's.
    pub fn of(sys: &System, jacobi: bool, aliases: &Aliases) -> Sources {
        let ctrl = instance::CONTROLLER;
        let declared = |names: [&str; 2]| {
            let fmu = names.map(|n| fmu_name(aliases, n).to_string());
            fmu.iter()
                .all(|n| sys.has(ctrl, n))
                .then(|| fmu.map(|n| format!("{ctrl}.{n}")))
        };
        let pos = |name: &str| sys.order_names().iter().position(|n| *n == name);
        let before = matches!(
            (pos(instance::STRUCTURE), pos(ctrl)),
            (Some(s), Some(c)) if s < c
        );
        Sources {
            target: pair(col::NODE_NUM),
            target_lag: usize::from(jacobi || !before),
            stroke_est: declared(["stroke1_est", "stroke2_est"]),
            node_est: declared(["x_est", "theta_est"]),
        }
    }

    /// The sources for a results file alone: the columns it has, the Gauss-Seidel lag.
    pub fn of_columns(rec: &Recording) -> Sources {
        let has = |c: &[&str; 2]| c.iter().all(|n| rec.columns.iter().any(|x| x == n));
        Sources {
            stroke_est: has(&col::EST).then(|| pair(col::EST)),
            node_est: has(&col::NODE_EST).then(|| pair(col::NODE_EST)),
            ..Sources::default()
        }
    }

    /// Every column these sources read.
    pub fn columns(&self) -> Vec<&str> {
        let mut c: Vec<&str> = self.target.iter().map(String::as_str).collect();
        c.extend(col::MEAS);
        for p in [&self.stroke_est, &self.node_est].into_iter().flatten() {
            c.extend(p.iter().map(String::as_str));
        }
        c.extend(col::NODE_REF);
        c.extend(col::UPPER_NUM);
        c.extend(col::UPPER_REF);
        c
    }

    /// Whether a recording has every column J1..J10 read (a run of another system has none).
    pub fn is_benchmark(&self, rec: &Recording) -> bool {
        self.columns()
            .iter()
            .all(|c| rec.columns.iter().any(|x| x == c))
    }

    /// Lines for the report: which signal each index group read.
    pub fn describe(&self) -> Vec<String> {
        let lag = if self.target_lag == 0 {
            "same row".to_string()
        } else {
            format!("{} row(s) earlier", self.target_lag)
        };
        vec![
            format!(
                "J1-J4 targets: exact transform of {} / {} ({lag})",
                self.target[0], self.target[1]
            ),
            match &self.stroke_est {
                Some(c) => format!("J4 estimates: {} / {}", c[0], c[1]),
                None => format!(
                    "J4 estimates: none declared; the measured strokes {} / {}",
                    col::MEAS[0],
                    col::MEAS[1]
                ),
            },
            match &self.node_est {
                Some(c) => format!("J5-J7, J9 node estimate: {} / {}", c[0], c[1]),
                None => "J5-J7, J9 node estimate: none declared; the exact transform of the measured strokes".to_string(),
            },
        ]
    }
}

/// The signals J1..J10 read, resolved from a recording.
pub struct Signals {
    pub target: [Vec<f64>; 2],
    pub meas: [Vec<f64>; 2],
    pub stroke_est: [Vec<f64>; 2],
    pub node_est: [Vec<f64>; 2],
    pub node_num: [Vec<f64>; 2],
    pub node_ref: [Vec<f64>; 2],
    pub upper_num: [Vec<f64>; 4],
    pub upper_ref: [Vec<f64>; 4],
}

fn get(rec: &Recording, name: &str) -> Result<Vec<f64>, String> {
    rec.column(name)
        .ok_or_else(|| format!("results have no column {name}"))
}

fn columns<const N: usize>(rec: &Recording, names: &[&str; N]) -> Result<[Vec<f64>; N], String> {
    let v: Vec<Vec<f64>> = names
        .iter()
        .map(|n| get(rec, n))
        .collect::<Result<_, _>>()?;
    Ok(v.try_into().expect("N columns"))
}

fn strs(c: &[String; 2]) -> [&str; 2] {
    [c[0].as_str(), c[1].as_str()]
}

/// Split per-row pairs into two columns.
fn unzip(rows: impl Iterator<Item = [f64; 2]>) -> [Vec<f64>; 2] {
    let (a, b): (Vec<f64>, Vec<f64>) = rows.map(|[a, b]| (a, b)).unzip();
    [a, b]
}

impl Signals {
    /// Resolve `sources` in `rec`. The error names the missing column; a measured stroke pair
    /// no coupler pose can give is an error naming the row.
    pub fn of(rec: &Recording, sources: &Sources) -> Result<Signals, String> {
        let node = columns(rec, &strs(&sources.target))?;
        let lag = sources.target_lag;
        let target = unzip((0..node[0].len()).map(|k| {
            let j = k.saturating_sub(lag);
            frame_to_actuators_mm(Frame {
                x: node[0][j],
                theta: node[1][j],
            })
        }));
        let meas = columns(rec, &col::MEAS)?;
        let stroke_est = match &sources.stroke_est {
            Some(c) => columns(rec, &strs(c))?,
            None => meas.clone(),
        };
        let node_est = match &sources.node_est {
            Some(c) => columns(rec, &strs(c))?,
            None => {
                let mut rows = Vec::with_capacity(meas[0].len());
                for (k, (s1, s2)) in meas[0].iter().zip(&meas[1]).enumerate() {
                    let f = actuators_mm_to_frame([*s1, *s2])
                        .map_err(|e| format!("row {k}: measured strokes give no node pose: {e}"))?;
                    rows.push([f.x, f.theta]);
                }
                unzip(rows.into_iter())
            }
        };
        Ok(Signals {
            target,
            meas,
            stroke_est,
            node_est,
            node_num: columns(rec, &col::NODE_NUM)?,
            node_ref: columns(rec, &col::NODE_REF)?,
            upper_num: columns(rec, &col::UPPER_NUM)?,
            upper_ref: columns(rec, &col::UPPER_REF)?,
        })
    }

    /// `rec` with the evaluated targets and estimates under the names the plots read
    /// (crate::vmarths::col: TARGET, EST, NODE_EST), so the pages show the signals the indices
    /// used, whatever the controller declares. For the pages only: results.csv keeps what the
    /// FMUs gave.
    pub fn page_view(&self, rec: &Recording) -> Result<Recording, String> {
        let mut out = rec.clone();
        for (names, values) in [
            (col::TARGET, &self.target),
            (col::EST, &self.stroke_est),
            (col::NODE_EST, &self.node_est),
        ] {
            for (name, v) in names.iter().zip(values) {
                out.set_column(name, v)?;
            }
        }
        Ok(out)
    }
}
