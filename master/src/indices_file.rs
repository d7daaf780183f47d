//! `marths indices CSV`: J1..J10, the frequency-domain indicator and the tracker indices of a
//! results CSV, as JSON. The tracker's columns are those of the separate tracker FMU when it
//! tracked anything, else the plant's own camera ones, else there are no tracker indices.

use std::path::Path;

use marths_host::Recording;

use crate::index_sources::{Signals, Sources};
use crate::vmarths::col;

/// The tracker columns of `rec` that hold a signal (module doc); None without a tracker.
pub fn tracker_columns(rec: &Recording) -> Option<&'static [&'static str; 2]> {
    let signal = |cols: &[&str; 2]| {
        rec.column(cols[0])
            .is_some_and(|c| c.iter().any(|x| *x != 0.0))
    };
    [&col::TRACKER_CAMERA, &col::CAMERA]
        .into_iter()
        .find(|cols| signal(cols))
}

/// The indices of the results CSV `csv` sampled at `fs` [Hz] as pretty-printed JSON (a
/// newline at the end).
pub fn json(csv: &Path, fs: f64) -> Result<String, String> {
    let rec = Recording::read_csv(csv)?;
    let sources = Sources::of_columns(&rec);
    let signals = Signals::of(&rec, &sources)?;
    let j = crate::indices::evaluate(&signals, fs);
    let tracker = tracker_columns(&rec)
        .map(|cols| crate::indices::tracker(&rec, fs, cols))
        .transpose()?;
    let frequency = crate::frequency_response::evaluate(&signals, fs)?;
    let json = serde_json::json!({ "indices": j, "frequency": frequency, "tracker": tracker });
    Ok(serde_json::to_string_pretty(&json).map_err(|e| e.to_string())? + "\n")
}
