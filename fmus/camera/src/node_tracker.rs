//! The tracker of the node from frame to frame, as the plant's built-in tracker and the tracker
//! FMU both run it (docs/MODEL.md "Tracker"): the window to draw for the next frame
//! ([`RoiLayout::window`] of the predicted motion), the tracked frame's image motion and the
//! node's displacement and rotation from it.
//!
//! The tracker ([`Tracker`]) measures the displacement `x_c` of the face point `c` under the
//! ROI's centre and the turn `theta` of the ROI. The plate is rigid, so with `d` the lever from
//! the node to that point at rest (metres on the face, `lever_x`, `lever_y`) the node moved by
//!
//! `x_node = x_c - [(R(theta) - I) d].x = x_c + (1 - cos theta) d_x + sin theta d_y`
//!
//! ([`node_reading`]). Carrying the ROI's image motion to the node's pixel instead would misread
//! x by the lens's change of scale between the two pixels.

use serde::{Deserialize, Serialize};

use crate::error::CameraError;
use crate::frame::{Frame, PixelRect};
use crate::lucas_kanade::RigidMotion;
use crate::roi_layout::{predicted_motion, RoiLayout, WINDOW_MARGIN_PX};
use crate::tracker::{Calibration, Measurement, Tracker, TrackerMemory, TrackerMode};

/// The node's displacement [m] and rotation [rad] from the tracker's measurement `m` of the
/// face point at `lever` [m] from the node at rest (module doc).
pub fn node_reading(m: &Measurement, lever: [f64; 2]) -> (f64, f64) {
    let (s, c) = m.theta_rad.sin_cos();
    let [dx, dy] = lever;
    (m.x_m + (1.0 - c) * dx + s * dy, m.theta_rad)
}

/// A tracker of the node through the ROI of a layout (module doc).
pub struct NodeTracker {
    layout: RoiLayout,
    tracker: Tracker,
    /// Image motion of the ROI in the last two frames (the window's prediction).
    motion: [RigidMotion; 2],
    lever: [f64; 2],
}

/// What a [`NodeTracker`] carries from one frame to the next (the part of an FMU state that is
/// the tracker's): given to a node tracker built alike that has seen the same reference frame,
/// it tracks the next frames exactly as the one it came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodeTrackerMemory {
    motion: [RigidMotion; 2],
    tracker: TrackerMemory,
}

impl NodeTracker {
    /// A tracker in `mode` of the ROI of `layout` (checked), pixels to metres through
    /// `calibration`, the tracked face point at `lever` [m] from the node at rest.
    pub fn new(
        mode: TrackerMode,
        layout: RoiLayout,
        calibration: Calibration,
        lever: [f64; 2],
    ) -> Result<NodeTracker, String> {
        layout.validate()?;
        if !lever.iter().all(|v| v.is_finite()) {
            return Err(format!(
                "lever_x, lever_y = {lever:?} m must be finite (the tracked face point from the \
                 node at rest)"
            ));
        }
        let tracker = Tracker::new(mode, layout.roi(), calibration).map_err(|e| e.to_string())?;
        Ok(NodeTracker {
            layout,
            tracker,
            motion: [RigidMotion::default(); 2],
            lever,
        })
    }

    /// The layout it tracks in.
    pub fn layout(&self) -> &RoiLayout {
        &self.layout
    }

    /// The window to draw for the next frame (module doc).
    pub fn next_window(&self) -> PixelRect {
        self.layout
            .window(&predicted_motion(self.tracker.mode(), self.motion))
    }

    /// Track `frame` (the first one is the reference): the node's displacement [m] and
    /// rotation [rad]. A lost track is the tracker's error followed by its likely causes and
    /// the remedy.
    pub fn track(&mut self, frame: &Frame) -> Result<(f64, f64), String> {
        let m = self.tracker.track(frame).map_err(|e| {
            format!(
                "{e} (the ROI left the picture or the speckled face, or the coupler turned more \
                 than the drawn window's {WINDOW_MARGIN_PX} px margin holds, about {:.3} rad: \
                 reduce the motion or roi_width)",
                self.layout.largest_turn_rad()
            )
        })?;
        self.motion = [self.motion[1], m.motion];
        Ok(node_reading(&m, self.lever))
    }

    /// What it carries to the next frame (see [`NodeTrackerMemory`]).
    pub fn memory(&self) -> NodeTrackerMemory {
        NodeTrackerMemory {
            motion: self.motion,
            tracker: self.tracker.memory(),
        }
    }

    /// Take up `memory` of a node tracker built alike that saw the same reference frame.
    pub fn set_memory(&mut self, memory: &NodeTrackerMemory) -> Result<(), CameraError> {
        self.tracker.set_memory(&memory.tracker)?;
        self.motion = memory.motion;
        Ok(())
    }
}
