//! Resuming a camera: what it carries from one frame to the next, the part of the plant's FMU
//! state that is the camera's (its GPU state is not saved; a camera built with the same
//! settings for the same bay at rest takes it up).

use marths_camera::NodeTrackerMemory;
use serde::{Deserialize, Serialize};

use super::{camera_error, CameraLink, CameraReading, CameraSettings, EventCameraMemory};
use crate::virtual_bay::BodyPose;

/// What the camera carries from one frame to the next (the part of the plant's FMU state that
/// is the camera's): the last reading and the built-in tracker's memory (its last two image
/// motions, the window's prediction, and the Lucas-Kanade tracker's; none with `tracker =
/// external` or `events`), or with `tracker = events` the event camera's
/// ([`EventCameraMemory`]: the DVS pixels, the event tracker, the last poses). Given to a camera
/// built with the same settings for the same bay at rest, it takes the next frames exactly as
/// the camera it came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraMemory {
    reading: CameraReading,
    tracker: Option<NodeTrackerMemory>,
    events: Option<EventCameraMemory>,
}

impl CameraLink {
    /// Whether this camera was built with `settings` for the bay at rest in `rest` (so that a
    /// [`CameraMemory`] of such a camera fits it).
    pub fn fits(&self, settings: &CameraSettings, rest: &[BodyPose]) -> bool {
        self.settings == *settings && self.rest == rest
    }

    /// What it carries to the next frame (see [`CameraMemory`]).
    pub fn memory(&self) -> CameraMemory {
        CameraMemory {
            reading: self.reading,
            tracker: self.node.as_ref().map(|n| n.memory()),
            events: self.events.as_ref().map(|e| e.memory()),
        }
    }

    /// Take up `memory` from a camera that [`CameraLink::fits`] the same settings and bay.
    pub fn set_memory(&mut self, memory: &CameraMemory) -> Result<(), String> {
        if self.events.is_some() != memory.events.is_some() {
            return Err(
                "virtual camera: the saved camera memory is of another tracker setting \
                 (events vs a frame tracker)"
                    .into(),
            );
        }
        match (&mut self.node, &memory.tracker) {
            (Some(node), Some(m)) => node.set_memory(m).map_err(camera_error)?,
            (None, None) => {}
            _ => {
                return Err(
                    "virtual camera: the saved camera memory is of another tracker setting \
                     (built-in vs external)"
                        .into(),
                )
            }
        }
        if let (Some(ev), Some(m)) = (self.events.as_mut(), &memory.events) {
            ev.set_memory(m, memory.reading.frame)?;
        }
        self.reading = memory.reading;
        Ok(())
    }
}
