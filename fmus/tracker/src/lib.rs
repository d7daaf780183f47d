//! The tracker FMU of marths (docs/MODEL.md "Tracker"): the plant's camera tracker as its own
//! FMU, fed the frames the plant outputs with `tracker = external` as the FMI 3.0 Binary
//! `image` (`marths_camera::gray_frame`), so another tracker can take its place in an SSP
//! system without rebuilding the plant.
//!
//! Each step the frame of `image` is tracked unless its index is the one tracked last (the
//! outputs hold: a camera slower than the steps); frame 0 is the reference (taken at
//! initialization when the host passed it then, else at the first step); a later frame before
//! any reference, an index that goes back, or a frame of another sensor size than
//! `camera_width` x `camera_height` is an error naming the cause. The tracker is the plant's
//! built-in one, the same code (`marths_camera::NodeTracker`): the ROI `roi_width` x
//! `roi_height` centred on the sensor, tracked by `mode` (improved | seed-lk), pixels to metres
//! through the lens `fx` ... `p2` and the `distance`, the ROI's face point carried to the node
//! over the lever (`lever_x`, `lever_y`). Outputs: `x_camera` [m], `theta_camera` [rad],
//! `frame` (the index of the last frame tracked) and `aoi_x`, `aoi_y`, `aoi_width`,
//! `aoi_height`, the window the plant should draw for the next frame (the ROI with its margin
//! where the tracker predicts it, `marths_camera::RoiLayout`), which the host wires to the
//! plant's inputs of the same names. `calibration` (String) says where the lens came from
//! (default the renderer's exact lens; `marths calibrate` writes an estimated one).
//!
//! FMU state: the settings, the reference frame's bytes, the last index and reading, and the
//! tracker's memory; a restore (into a fresh instance too) takes the reference again and goes
//! on exactly as the saved tracker would.
//!
//! - variables.rs: the variable table ([`vr`]);
//! - optics.rs: the sensor, ROI, lens, distance and lever, declared and read for every tracker
//!   FMU of the suite (this one and `fmus/event_tracker`);
//! - settings.rs: the parameters, read and checked;
//! - fmu.rs: the model ([`Tracker`]).

pub mod fmu;
pub mod optics;
pub mod settings;
pub mod variables;

pub use fmu::Tracker;
pub use variables::vr;
