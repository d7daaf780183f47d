//! Event camera (DVS) model driven by the renders of the virtual camera (docs/MODEL.md "Event
//! camera"; issue 30).
//!
//! - [`DvsParams`]: the pixel's contrast thresholds Cp/Cm [log units], their per-pixel
//!   mismatch sigma_C, the refractory period [s], the photoreceptor's first-order cutoff [Hz],
//!   shot-noise and leak rates [Hz], the log offset eps, the seed.
//! - [`DvsSensor`] (pixel.rs): the per-pixel state (filtered log intensity, reference level,
//!   threshold, end of the refractory period) and the events between two intensity samples,
//!   time-stamped by linear interpolation between them as ESIM does (Rebecq et al., CoRL 2018,
//!   `uzh-rpg/rpg_esim`); [`DvsSensorMemory`] (sensor_memory.rs): what it carries from one
//!   sample to the next, a value to save and restore.
//! - [`sample_interval`] (sampling.rs): renders at the times a bisection picks so that no pixel's
//!   log intensity moves by more than `max_thresholds_per_render` thresholds between two
//!   renders (ESIM's adaptive sampling, as a refinement rather than a prediction).
//!
//! - [`EventTracker`] (tracker.rs): the node's displacement and rotation from the events since
//!   the last instant, registered against the reference render of the speckle;
//!   [`EventTrackerMemory`] (tracker_memory.rs): what it has learnt, a value to save and
//!   restore.
//! - [`MotionModel`] (motion_filter.rs): the tracker's constant-velocity Kalman filter, whose
//!   prediction is each instant's prior, and its acceleration spreads.
//! - [`encode_packet`], [`decode_packet`] (packet.rs): a step's events as the FMI 3.0 Binary
//!   `events`, and the time of a camera instant in it ([`instant_us`]).
//! - [`EventReference`] (reference.rs): the tracker's reference as the FMI 3.0 Binary
//!   `event_reference`.
//!
//! - [`Evt3Writer`] (evt3.rs): the events as a Prophesee EVT 3.0 file.
//! - [`read_evt3`] (evt3_reader.rs): an EVT 3.0 file read back (the master's event figures).
//! - [`Aedat4Writer`] (aedat4.rs): the events as an iniVation AEDAT4 file (read back by the
//!   PyPI decoder `aedat` in tests/python/test_event_file.py).
//!
//! Events carry microsecond timestamps (as AEDAT4 and EVT 3.0 do) and full-sensor pixel
//! coordinates.

mod aedat4;
mod evt3;
mod evt3_reader;
mod motion_filter;
mod packet;
mod pixel;
mod reference;
mod sampling;
mod sensor_memory;
mod sink;
#[cfg(test)]
mod tests;
mod tracker;
mod tracker_memory;

pub use aedat4::Aedat4Writer;
pub use evt3::Evt3Writer;
pub use evt3_reader::{read_evt3, Evt3Stream};
pub use motion_filter::MotionModel;
pub use packet::{
    decode_packet, encode_packet, instant_us, PACKET_EVENT_BYTES, PACKET_HEADER_BYTES,
};
pub use pixel::DvsSensor;
pub use reference::{
    is_no_reference, EventReference, NO_REFERENCE, REFERENCE_HEADER_LEN, REFERENCE_MAGIC,
};
pub use sampling::{sample_interval, SamplingStats};
pub use sensor_memory::DvsSensorMemory;
pub use tracker::EventTracker;
pub use tracker_memory::EventTrackerMemory;

use serde::{Deserialize, Serialize};

/// One event: pixel (x, y) of the full sensor, time [us], polarity (true: ON, log intensity up).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Event {
    /// Time [us] from the start of the run.
    pub t_us: i64,
    /// Column [px], full sensor.
    pub x: u16,
    /// Row [px], full sensor.
    pub y: u16,
    /// ON (true) or OFF (false).
    pub on: bool,
}

/// A failure of the event camera's sampling (a bad sample or bound), its cause in words.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EventError(pub String);

impl std::fmt::Display for EventError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl From<EventError> for String {
    fn from(e: EventError) -> String {
        e.0
    }
}

impl From<EventError> for crate::error::CameraError {
    fn from(e: EventError) -> Self {
        crate::error::CameraError::Parameter {
            name: "event camera",
            cause: e.0,
        }
    }
}

/// Parameters of the DVS pixel model, with their units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DvsParams {
    /// ON contrast threshold Cp [log intensity, natural log] (0.2: about 22 % brighter).
    pub threshold_on: f64,
    /// OFF contrast threshold Cm [log intensity].
    pub threshold_off: f64,
    /// Standard deviation of the per-pixel thresholds around Cp and Cm [log intensity]
    /// (fixed pattern, drawn once from `seed`; thresholds below `MIN_THRESHOLD` are clamped).
    pub threshold_sigma: f64,
    /// Refractory period [s]: after an event the pixel is held in reset this long (no events;
    /// its reference level follows the log intensity and is taken at the end of the period).
    pub refractory_s: f64,
    /// 3 dB cutoff of the first-order photoreceptor/source-follower low-pass on the log
    /// intensity [Hz]; 0: no filter (infinite bandwidth).
    pub cutoff_hz: f64,
    /// Offset in `L = ln(I + eps)`, I the linear intensity in 0..1 (keeps dark pixels finite).
    pub eps: f64,
    /// Shot-noise event rate per pixel [Hz] (each a random polarity at a uniform time; it resets
    /// the pixel's reference to the level of that moment as a real event does).
    pub shot_noise_hz: f64,
    /// Leak event rate per pixel [Hz]: the reference level drifts down by
    /// `leak_hz * Cp` per second, so a static pixel fires ON events at `leak_hz`.
    pub leak_hz: f64,
    /// Seed of the threshold mismatch and the noise.
    pub seed: u64,
}

/// Smallest per-pixel threshold a mismatch draw is clamped to [log intensity].
pub const MIN_THRESHOLD: f64 = 0.01;

impl Default for DvsParams {
    fn default() -> Self {
        Self {
            threshold_on: 0.2,
            threshold_off: 0.2,
            threshold_sigma: 0.03,
            refractory_s: 100e-6,
            cutoff_hz: 0.0,
            eps: 1e-3,
            shot_noise_hz: 0.0,
            leak_hz: 0.0,
            seed: 20240607,
        }
    }
}

impl DvsParams {
    /// Checks every parameter; the error names it, the value and the accepted range.
    pub fn validate(&self) -> Result<(), String> {
        let check = |name: &str, v: f64, ok: bool, range: &str| {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(format!(
                    "event camera parameter `{name}` = {v}: must be {range}"
                ))
            }
        };
        check(
            "threshold_on",
            self.threshold_on,
            self.threshold_on >= MIN_THRESHOLD && self.threshold_on <= 5.0,
            "in 0.01..5 log units (0.2 is a typical DVS)",
        )?;
        check(
            "threshold_off",
            self.threshold_off,
            self.threshold_off >= MIN_THRESHOLD && self.threshold_off <= 5.0,
            "in 0.01..5 log units",
        )?;
        check(
            "threshold_sigma",
            self.threshold_sigma,
            (0.0..=1.0).contains(&self.threshold_sigma),
            "in 0..1 log units (0: no mismatch)",
        )?;
        check(
            "refractory",
            self.refractory_s,
            (0.0..=1.0).contains(&self.refractory_s),
            "in 0..1 s (0: none)",
        )?;
        check(
            "cutoff",
            self.cutoff_hz,
            self.cutoff_hz >= 0.0,
            ">= 0 Hz (0: no photoreceptor filter)",
        )?;
        check(
            "eps",
            self.eps,
            self.eps > 0.0 && self.eps <= 1.0,
            "in (0, 1] (offset of ln(I + eps), I in 0..1)",
        )?;
        check(
            "shot_noise",
            self.shot_noise_hz,
            (0.0..=1e4).contains(&self.shot_noise_hz),
            "in 0..1e4 Hz per pixel (0: none)",
        )?;
        check(
            "leak",
            self.leak_hz,
            (0.0..=1e4).contains(&self.leak_hz),
            "in 0..1e4 Hz per pixel (0: none)",
        )
    }
}

/// splitmix64 step (the speckle's generator): a well-mixed 64-bit stream.
pub(crate) fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Uniform in [0, 1).
pub(crate) fn uniform(state: &mut u64) -> f64 {
    (splitmix64(state) >> 11) as f64 / (1u64 << 53) as f64
}

/// Standard normal (Box-Muller).
pub(crate) fn normal(state: &mut u64) -> f64 {
    let u1 = 1.0 - uniform(state);
    let u2 = uniform(state);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
