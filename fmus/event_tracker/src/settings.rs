//! The parameters the event tracker is built from, read from the FMU's variables and checked:
//! the optics (`tracker::optics`), the DVS threshold `event_threshold` and refractory period
//! `event_refractory` the tracker assumes, its motion model and the `camera_rate` that times
//! the instants; and the tracker they build over a reference.

use marths_camera::events::{DvsParams, EventReference, EventTracker, MotionModel};
use marths_fmi::Values;
use serde::{Deserialize, Serialize};
use tracker::optics::Optics;

use crate::variables::{vr, OPTICS};

/// What the event tracker is built from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub optics: Optics,
    /// Cp = Cm [log intensity].
    pub threshold: f64,
    /// The pixels' refractory period T_ref [s].
    pub refractory_s: f64,
    pub camera_rate_hz: f64,
    /// The motion model (`event_acceleration`, `event_angular_acceleration`).
    pub motion: MotionModel,
}

impl Settings {
    /// Read and check the parameters; a message names the parameter.
    pub fn read(vars: &Values) -> Result<Settings, String> {
        let s = Settings {
            optics: Optics::read(vars, &OPTICS)?,
            threshold: vars.real(vr::EVENT_THRESHOLD),
            refractory_s: vars.real(vr::EVENT_REFRACTORY),
            camera_rate_hz: vars.real(vr::CAMERA_RATE),
            motion: MotionModel {
                acceleration: vars.real(vr::EVENT_ACCELERATION),
                angular_acceleration: vars.real(vr::EVENT_ANGULAR_ACCELERATION),
            },
        };
        s.motion.validate()?;
        s.dvs().validate().map_err(|e| {
            format!(
                "event_threshold = {}, event_refractory = {} s: {e}",
                s.threshold, s.refractory_s
            )
        })?;
        if !(s.camera_rate_hz.is_finite() && s.camera_rate_hz > 0.0) {
            return Err(format!(
                "camera_rate = {} Hz must be positive (the plant's camera_rate)",
                s.camera_rate_hz
            ));
        }
        Ok(s)
    }

    /// The DVS parameters the tracker assumes: Cp = Cm = `event_threshold`, T_ref =
    /// `event_refractory`, the rest the model's defaults (the plant's: the tracker reads the
    /// thresholds, their mismatch, the refractory period and the log offset eps).
    pub fn dvs(&self) -> DvsParams {
        DvsParams {
            threshold_on: self.threshold,
            threshold_off: self.threshold,
            refractory_s: self.refractory_s,
            ..DvsParams::default()
        }
    }

    /// The event tracker of `reference` at time 0 (the plant's: `EventTracker::new` over the
    /// reference's window, the ROI centred on the sensor); a message names the input or the
    /// parameters that do not fit it.
    pub fn tracker(&self, reference: &EventReference) -> Result<EventTracker, String> {
        let layout = &self.optics.layout;
        let (sensor, rect) = (reference.sensor, reference.rect);
        if sensor != layout.sensor {
            return Err(format!(
                "input event_reference: the reference comes from a {} x {} px sensor, but \
                 camera_width x camera_height = {} x {} px: set them (and the lens) to the \
                 camera's",
                sensor[0], sensor[1], layout.sensor[0], layout.sensor[1]
            ));
        }
        let roi = layout.roi();
        if !rect.contains(&roi) {
            return Err(format!(
                "input event_reference: its window {} x {} px at ({}, {}) does not hold the ROI \
                 {} x {} px at ({}, {}) (roi_width x roi_height centred on the sensor): set \
                 roi_width, roi_height to the camera's, or give the camera a wider event window",
                rect.width, rect.height, rect.x, rect.y, roi.width, roi.height, roi.x, roi.y
            ));
        }
        EventTracker::new(
            &self.dvs(),
            &reference.intensities,
            rect,
            roi,
            self.optics.calibration,
            self.motion,
            0,
        )
        .map_err(|e| format!("input event_reference: {e}"))
    }
}
