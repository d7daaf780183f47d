//! The plant's sample clocks: the sensors at 1024 Hz and the camera at `camera_rate`, counted
//! from the experiment's start time; a communication step is cut into the segments between
//! their instants (`marths_core::sample_clock`).

use marths_core::identified_plant::SAMPLE_TIME;
use marths_core::sample_clock::{SampleClock, Segment, Segments};
use serde::{Deserialize, Serialize};

use super::Params;

/// Bit of the sensor clock and of the camera clock in a [`Segment`].
pub(super) const SENSORS: usize = 0;
pub(super) const CAMERA: usize = 1;

/// The plant's sample clocks from the experiment's start time: the sensors (load cells, the
/// stroke transducers and the force model) at 1024 Hz and the camera at `camera_rate`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct Clocks {
    start: f64,
    sensors: SampleClock,
    camera: Option<SampleClock>,
}

impl Clocks {
    pub(super) fn new(start: f64, p: &Params) -> std::result::Result<Clocks, String> {
        Ok(Clocks {
            start,
            sensors: SampleClock::new(1.0 / SAMPLE_TIME)?,
            camera: p
                .camera
                .as_ref()
                .map(|c| SampleClock::new(c.rate_hz))
                .transpose()?,
        })
    }

    /// The segments of the step from `time` by `step` [s] (the clocks advance).
    pub(super) fn segments(&mut self, time: f64, step: f64) -> Vec<Segment> {
        let (start, end) = (time - self.start, time + step - self.start);
        match &mut self.camera {
            Some(camera) => Segments::new(&mut [&mut self.sensors, camera], start, end).collect(),
            None => Segments::new(&mut [&mut self.sensors], start, end).collect(),
        }
    }
}
