//! Virtual camera, calibration and trackers.
