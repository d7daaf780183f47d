//! The parameters the plant is built from, read from the FMU's variables and checked: `mode`
//! (state-space | virtual), `trial`, `seed`, `noise`, and the camera of the virtual mode.

use std::path::PathBuf;

use marths_camera::events::MotionModel;
use marths_camera::{PixelRect, TrackerMode};
use marths_fmi::Values;
use serde::{Deserialize, Serialize};

use super::vr;
use crate::camera_link::{CameraSettings, EventSettings};

/// The plant's representation, parameter `mode`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    StateSpace,
    Virtual,
}

impl Mode {
    /// Parse the `mode` parameter.
    pub fn parse(s: &str) -> std::result::Result<Mode, String> {
        match s {
            "state-space" => Ok(Mode::StateSpace),
            "virtual" => Ok(Mode::Virtual),
            other => Err(format!(
                "plant mode {other:?} is unknown; use \"state-space\" or \"virtual\""
            )),
        }
    }
}

/// Parameters the plant is built from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    pub mode: Mode,
    pub trial: u32,
    pub seed: u64,
    pub noise: bool,
    /// The camera of the virtual mode (None: no camera, or the state-space mode).
    pub camera: Option<CameraSettings>,
}

impl Params {
    /// Read and check the parameters.
    pub fn read(vars: &Values) -> std::result::Result<Params, String> {
        let mode = Mode::parse(vars.string(vr::MODE))?;
        let trial = vars.integer(vr::TRIAL);
        let trial = u32::try_from(trial)
            .map_err(|_| format!("trial = {trial} is negative; use 0 (nominal plant) or n > 0"))?;
        // every i32 is a distinct seed (negative ones too)
        let seed = u64::from(vars.integer(vr::SEED) as u32);
        let camera = if mode == Mode::Virtual && vars.boolean(vr::CAMERA) {
            Some(read_camera(vars)?)
        } else {
            None
        };
        Ok(Params {
            mode,
            trial,
            seed,
            noise: vars.boolean(vr::NOISE),
            camera,
        })
    }
}

/// The camera parameters (virtual mode with `camera` on).
fn read_camera(vars: &Values) -> std::result::Result<CameraSettings, String> {
    let px = |vr, name: &str| {
        let v = vars.integer(vr);
        u32::try_from(v).map_err(|_| format!("{name} = {v} px must be positive"))
    };
    let name = vars.string(vr::TRACKER);
    let (tracker, external) = match name {
        "external" | "events" => (TrackerMode::Improved, name == "external"),
        name => (
            name.parse::<TrackerMode>().map_err(|e| {
                format!(
                    "{e}, or `external` (a tracker FMU fed the Binary image), or `events` (the \
                     event camera and its tracker)"
                )
            })?,
            false,
        ),
    };
    let events_file = vars.string(vr::EVENTS_FILE);
    let events = if name == "events" {
        Some(EventSettings {
            threshold: vars.real(vr::EVENT_THRESHOLD),
            threshold_sigma: vars.real(vr::EVENT_THRESHOLD_SIGMA),
            refractory_s: vars.real(vr::EVENT_REFRACTORY),
            cutoff_hz: vars.real(vr::EVENT_CUTOFF),
            render_rate_hz: vars.real(vr::EVENT_RENDER_RATE),
            motion: MotionModel {
                acceleration: vars.real(vr::EVENT_ACCELERATION),
                angular_acceleration: vars.real(vr::EVENT_ANGULAR_ACCELERATION),
            },
            file: (!events_file.is_empty()).then(|| PathBuf::from(events_file)),
        })
    } else if !events_file.is_empty() {
        return Err(format!(
            "events_file = {events_file:?} needs tracker = events (the event camera); set \
             tracker = events or leave events_file empty"
        ));
    } else {
        None
    };
    let dir = vars.string(vr::FRAMES_DIR);
    let s = CameraSettings {
        width: px(vr::CAMERA_WIDTH, "camera_width")?,
        height: px(vr::CAMERA_HEIGHT, "camera_height")?,
        rate_hz: vars.real(vr::CAMERA_RATE),
        tracker,
        external,
        frames_dir: (!dir.is_empty()).then(|| PathBuf::from(dir)),
        roi_px: [
            px(vr::ROI_WIDTH, "roi_width")?,
            px(vr::ROI_HEIGHT, "roi_height")?,
        ],
        pipelined: vars.boolean(vr::CAMERA_PIPELINE),
        events,
    };
    s.validate()?;
    Ok(s)
}

/// The readout window of the next frame from the inputs `aoi_x`, `aoi_y`, `aoi_width`,
/// `aoi_height` (`tracker = external`; a size 0 reaches the sensor's edge), checked against the
/// `sensor` [px].
pub fn read_aoi(vars: &Values, sensor: [u32; 2]) -> std::result::Result<PixelRect, String> {
    let v = [vr::AOI_X, vr::AOI_Y, vr::AOI_WIDTH, vr::AOI_HEIGHT].map(|h| vars.integer(h));
    let [x, y, w, h] = v;
    let (sw, sh) = (sensor[0] as i64, sensor[1] as i64);
    let (x, y) = (x as i64, y as i64);
    let w = if w == 0 { sw - x } else { w as i64 };
    let h = if h == 0 { sh - y } else { h as i64 };
    if x < 0 || y < 0 || w <= 0 || h <= 0 || x + w > sw || y + h > sh {
        return Err(format!(
            "the readout window aoi_x, aoi_y, aoi_width, aoi_height = {}, {}, {}, {} px is empty \
             or outside the {sw} x {sh} px sensor (camera_width x camera_height): give a window \
             inside it (aoi_width, aoi_height 0 reach the sensor's edge)",
            v[0], v[1], v[2], v[3]
        ));
    }
    Ok(PixelRect {
        x: x as u32,
        y: y as u32,
        width: w as u32,
        height: h as u32,
    })
}
