//! The event tracker FMU of marths (docs/MODEL.md "Event tracker FMU"): the plant's built-in
//! event tracker (`tracker = events`) as its own FMI 3.0 FMU, fed the plant's Binary outputs
//! `events` and `event_reference` and its frame counter `frame`, so that another event tracker
//! can take its place in an SSP system without rebuilding the plant.
//!
//! Rules. The reference (`event_reference`, `marths_camera::events::EventReference`: the event
//! sensor's window and its linear intensities at rest) is taken at initialization when the host
//! passed it then, else at the first step that has it; a different one later is an error.
//! Camera instant `k` is at `t_k = k / camera_rate` (`marths_camera::events::instant_us`:
//! `round(1e6 k / camera_rate)` us); each step, when the input `frame` is the last instant
//! tracked plus one, the packet `events` (`marths_camera::events::decode_packet`) holds that
//! instant's events and is tracked once: `EventTracker::track(events, t_k)`, the same code and
//! inputs as the plant's, its measurement carried to the node over the lever
//! (`marths_camera::node_reading`). `frame` unchanged: nothing new (the outputs hold, a camera
//! slower than the steps, or inputs held by the host). Refused with an error naming the cause
//! and the remedy, the tracker left as it was: `frame` going back or jumping by more than one
//! (a packet of several instants cannot be split: steps of at most `1 / camera_rate`), events
//! before the reference, a packet whose length is not `4 + 13 n`, an event outside the
//! reference's window, times going back or beyond `t_k` (crate::checks), a reference of the
//! wrong size or of another sensor, or whose window does not hold the ROI. Parameters: the
//! threshold and the refractory period the tracker assumes (`event_threshold`,
//! `event_refractory`), its motion model (`event_acceleration`, `event_angular_acceleration`),
//! `camera_rate` and the frame tracker's optics (`tracker::optics`: sensor, ROI, lens,
//! distance, lever), all defaulting to the plant's default camera. Outputs: `x_camera` [m], `theta_camera` [rad], `events_used`.
//!
//! Why its own crate and not a `mode = events` of the tracker FMU: the two share the optics
//! and nothing else. The frame tracker reads `image`, tracks by `mode` and outputs the next
//! readout window `aoi_*` and the frame index; the event tracker reads `events`,
//! `event_reference` and `frame`, has a fixed window and outputs the events used. As modes of one
//! FMU, half of its variables would be dead in either mode and its FMU state would be one of
//! two kinds; as two crates each table says exactly what the FMU does, and the shared part, the
//! optics variables (declarations, defaults, reading and checks), lives once in
//! `tracker::optics`, which both tables use.
//!
//! FMU state: the settings, the reference's bytes, the last instant tracked and its reading,
//! and the tracker's memory (`marths_camera::events::EventTrackerMemory`: per window pixel the
//! counts, the thresholds' estimate and its sums, the refractory drift; the last motion and its
//! time, the motion model's filter); a restore (into a fresh instance too) builds the tracker
//! from the settings and the reference and gives it the memory, which makes it the saved
//! tracker bit for bit. Its size does not grow with the
//! instants tracked (about 557 kB for the plant's 168 x 72 px window).
//!
//! - variables.rs: the variable table ([`vr`]);
//! - settings.rs: the parameters, read and checked, and the tracker they build;
//! - checks.rs: what a packet must satisfy before the tracker sees it;
//! - fmu.rs: the model ([`EventTrackerFmu`]).

pub mod checks;
pub mod fmu;
pub mod settings;
pub mod variables;

pub use fmu::EventTrackerFmu;
pub use variables::vr;
