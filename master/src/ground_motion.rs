//! How long a ground-motion record lasts, so that `marths run` runs the whole record by
//! default (BENCHMARK.md "Ground motions": `time_s,accel_m_per_s2` CSV files, 5 s of zeros
//! at each end). Named records (`elcentro`, `kobe`, `morgan`) are looked up in the benchmark
//! data directory; a `.csv`/`.txt` path is read directly. For other formats the caller falls
//! back to the system's DefaultExperiment or asks for `--duration`.

use std::path::Path;

use marths_core::data::BenchmarkDir;

/// The benchmark's records: name, file under the data directory.
const RECORDS: [(&str, &str); 3] = [
    ("elcentro", "ground_motions/ElCentroAccelNoScaling.csv"),
    ("kobe", "ground_motions/KobeAccelNoScaling.csv"),
    ("morgan", "ground_motions/MorganAccelNoScaling.csv"),
];

/// The last time stamp of a record, or None if it cannot be told from the file.
pub fn duration(record: &str) -> Option<f64> {
    let key = record.trim();
    let path = match RECORDS.iter().find(|(n, _)| n.eq_ignore_ascii_case(key)) {
        Some((_, file)) => BenchmarkDir::locate(None).ok()?.file(file).ok()?,
        None => Path::new(key).to_path_buf(),
    };
    let ext = path.extension()?.to_string_lossy().to_ascii_lowercase();
    if ext != "csv" && ext != "txt" {
        return None;
    }
    let text = std::fs::read_to_string(&path).ok()?;
    text.lines()
        .rev()
        .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .find_map(|l| l.split(',').next()?.trim().parse::<f64>().ok())
}

#[cfg(test)]
mod tests {
    #[test]
    fn el_centro_lasts_41_18_s() {
        assert_eq!(super::duration("elcentro"), Some(41.18));
        assert_eq!(super::duration("ElCentro"), Some(41.18));
        assert_eq!(super::duration("nope.mat"), None);
    }
}
