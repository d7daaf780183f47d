//! How long a ground-motion record lasts, so that `marths run` runs the whole record by
//! default: read with the same reader the structure FMU uses (marths_core::ground_motion:
//! benchmark names, CSV, MATLAB v5 .mat, PEER .AT2).

use marths_core::data::BenchmarkDir;
use marths_core::ground_motion::GroundMotion;

/// The last time stamp of a record, or None if it cannot be read.
pub fn duration(record: &str) -> Option<f64> {
    let dir = BenchmarkDir::locate(None).ok();
    GroundMotion::load(record, dir.as_ref())
        .ok()
        .map(|g| g.end_time())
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
