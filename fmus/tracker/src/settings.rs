//! The parameters the tracker is built from, read from the FMU's variables and checked: the
//! tracker `mode` and the optics (`crate::optics`: sensor, ROI, lens, distance, lever).

use marths_camera::{NodeTracker, TrackerMode};
use marths_fmi::Values;
use serde::{Deserialize, Serialize};

use crate::optics::Optics;
use crate::variables::{vr, OPTICS};

/// What the tracker is built from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub mode: TrackerMode,
    pub optics: Optics,
}

impl Settings {
    /// Read and check the parameters; a message names the parameter.
    pub fn read(vars: &Values) -> Result<Settings, String> {
        let mode = vars
            .string(vr::MODE)
            .parse::<TrackerMode>()
            .map_err(|e| e.to_string().replace("`tracker`", "`mode`"))?;
        let s = Settings {
            mode,
            optics: Optics::read(vars, &OPTICS)?,
        };
        s.node_tracker()?;
        Ok(s)
    }

    /// A fresh node tracker of these settings (no reference frame yet).
    pub fn node_tracker(&self) -> Result<NodeTracker, String> {
        let o = &self.optics;
        NodeTracker::new(self.mode, o.layout, o.calibration, o.lever)
    }
}
