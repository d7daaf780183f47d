//! What the seed study reported for its controller with the virtual-realistic plant and the
//! camera, shown beside a run's values (as text: some are bounds or ranges).

/// The seed study's value of index J`j`, entry `entry` (the entry order of crate::indices),
/// where it reported one.
pub fn index(j: usize, entry: usize) -> Option<&'static str> {
    match (j, entry) {
        (1, 0 | 1) => Some("up to 19.5"),
        (2, 0) => Some("42.6"),
        (2, 1) => Some("32.3"),
        (7, 0 | 1) => Some("65 - 95"),
        _ => None,
    }
}

/// The camera tracker: normalised RMSE of displacement and rotation [%], delay [samples].
pub const TRACKER_DISP_NRMSE: &str = "1.24";
pub const TRACKER_ROT_NRMSE: &str = "1.10";
pub const TRACKER_DELAY: &str = "up to 32";
