//! What each column of a recording holds: the sidecar `results.json` beside a results CSV, so
//! that the file describes itself (units and descriptions per column) while the CSV stays the
//! plain table that pandas, numpy and fmpy users read.
//!
//! Rule: a column `INSTANCE.VARIABLE` (a system) or `VARIABLE` (an FMU alone) takes the unit,
//! description, type and causality that the FMU of that instance declares for the variable;
//! `time` is in s. A column no FMU declares has no unit.

use serde::Serialize;

use crate::error::Error;
use crate::recording::Recording;
use crate::system::System;

/// One column of a recording.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Column {
    pub name: String,
    /// The instance and the variable the column comes from (None for `time`).
    pub instance: Option<String>,
    pub variable: Option<String>,
    pub unit: Option<String>,
    pub description: Option<String>,
    /// Real, Integer or Boolean.
    #[serde(rename = "type")]
    pub ty: Option<String>,
}

/// The sidecar: the CSV file it describes, its row count and its columns in order.
#[derive(Clone, Debug, Serialize)]
pub struct Sidecar {
    pub csv: String,
    pub rows: usize,
    pub columns: Vec<Column>,
}

/// The columns of `rec`, recorded from `sys` (module doc).
pub fn describe(sys: &System, rec: &Recording) -> Vec<Column> {
    rec.columns
        .iter()
        .map(|name| {
            if name == "time" {
                return Column {
                    name: name.clone(),
                    instance: None,
                    variable: None,
                    unit: Some("s".into()),
                    description: Some("simulated time".into()),
                    ty: Some("Real".into()),
                };
            }
            let (comp, var) = match name.split_once('.') {
                Some((i, v)) if sys.components.iter().any(|c| c.name == i) => {
                    (sys.components.iter().find(|c| c.name == i), v)
                }
                _ => (sys.components.first(), name.as_str()),
            };
            let v = comp.and_then(|c| c.fmu.variable(var).ok());
            Column {
                name: name.clone(),
                instance: comp.map(|c| c.name.clone()),
                variable: Some(var.to_string()),
                unit: v.and_then(|v| v.unit.clone()),
                description: v.and_then(|v| v.description.clone()),
                ty: v.map(|v| v.ty.name().to_string()),
            }
        })
        .collect()
}

/// Write the sidecar of `csv` (results.csv -> results.json, out.csv -> out.json).
pub fn write_sidecar(sys: &System, rec: &Recording, csv: &std::path::Path) -> Result<(), Error> {
    let sidecar = Sidecar {
        csv: csv
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default(),
        rows: rec.rows(),
        columns: describe(sys, rec),
    };
    let path = csv.with_extension("json");
    let text = serde_json::to_string_pretty(&sidecar)
        .map_err(|e| Error::io(&path, format!("cannot encode {}: {e}", path.display())))?;
    std::fs::write(&path, text + "\n")
        .map_err(|e| Error::io(&path, format!("cannot write {}: {e}", path.display())))
}
