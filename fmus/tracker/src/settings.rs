//! The parameters the tracker is built from, read from the FMU's variables and checked: the
//! tracker `mode`, the sensor and ROI (`camera_width`, `camera_height`, `roi_width`,
//! `roi_height`), the lens (`fx`, `fy`, `cx`, `cy`, `k1`, `k2`, `k3`, `p1`, `p2`), the
//! `distance` to the face and the lever (`lever_x`, `lever_y`).

use marths_camera::{Calibration, Intrinsics, NodeTracker, RoiLayout, TrackerMode};
use marths_fmi::{Int, Values};
use serde::{Deserialize, Serialize};

use crate::variables::vr;

/// What the tracker is built from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub mode: TrackerMode,
    pub layout: RoiLayout,
    pub calibration: Calibration,
    /// The tracked face point from the node at rest [m].
    pub lever: [f64; 2],
}

impl Settings {
    /// Read and check the parameters; a message names the parameter.
    pub fn read(vars: &Values) -> Result<Settings, String> {
        let mode = vars
            .string(vr::MODE)
            .parse::<TrackerMode>()
            .map_err(|e| e.to_string().replace("`tracker`", "`mode`"))?;
        let px = |h: Int| {
            let v = vars.integer(h);
            u32::try_from(v).map_err(|_| format!("{} = {v} px must be positive", h.name()))
        };
        let layout = RoiLayout {
            sensor: [px(vr::CAMERA_WIDTH)?, px(vr::CAMERA_HEIGHT)?],
            roi_px: [px(vr::ROI_WIDTH)?, px(vr::ROI_HEIGHT)?],
        };
        let intrinsics = Intrinsics {
            fx: vars.real(vr::FX),
            fy: vars.real(vr::FY),
            cx: vars.real(vr::CX),
            cy: vars.real(vr::CY),
            k1: vars.real(vr::K1),
            k2: vars.real(vr::K2),
            k3: vars.real(vr::K3),
            p1: vars.real(vr::P1),
            p2: vars.real(vr::P2),
        };
        intrinsics
            .validate()
            .map_err(|e| format!("lens parameters fx, fy, cx, cy, k1, k2, k3, p1, p2: {e}"))?;
        let distance_m = vars.real(vr::DISTANCE);
        if !(distance_m.is_finite() && distance_m > 0.0) {
            return Err(format!(
                "distance = {distance_m} m must be positive (the camera to the tracked face)"
            ));
        }
        let s = Settings {
            mode,
            layout,
            calibration: Calibration {
                intrinsics,
                distance_m,
            },
            lever: [vars.real(vr::LEVER_X), vars.real(vr::LEVER_Y)],
        };
        s.node_tracker()?;
        Ok(s)
    }

    /// A fresh node tracker of these settings (no reference frame yet).
    pub fn node_tracker(&self) -> Result<NodeTracker, String> {
        NodeTracker::new(self.mode, self.layout, self.calibration, self.lever)
    }
}
