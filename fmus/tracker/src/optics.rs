//! The camera a tracker FMU measures with, declared and read in one place for the suite's
//! tracker FMUs (this crate's frame tracker and `fmus/event_tracker`): the sensor
//! (`camera_width` x `camera_height`), the ROI (`roi_width` x `roi_height`, centred on the
//! sensor), the lens (`fx`, `fy`, `cx`, `cy`, `k1`, `k2`, `k3`, `p1`, `p2`: OpenCV's
//! Brown-Conrady model), the `distance` to the tracked face, the lever (`lever_x`, `lever_y`:
//! the face point seen at the ROI's centre at rest, from the node) and `calibration` (where the
//! lens came from; reported, not used).
//!
//! The defaults are the plant's default camera, so that a tracker FMU left at them measures
//! what the plant's built-in tracker measures: the renderer's exact lens for a 320 x 240 px
//! sensor (seed focal lengths and radial distortion, the principal point at the sensor's
//! centre `((W - 1) / 2, (H - 1) / 2)`), the seed distance and the lever of the default bay.
//!
//! Each FMU's table declares the variables by name with [`declare`] (`"fx".with(declare)`)
//! and lists its handles in an [`OpticsVars`]; [`Optics::read`] reads and checks them.

use marths_camera::camera::{AIM_OFFSET_M, SEED_DISTANCE_M};
use marths_camera::intrinsics::{SEED_FX, SEED_FY, SEED_K1, SEED_K2};
use marths_camera::{Calibration, Intrinsics, RoiLayout};
use marths_fmi::{Int, Real, Str, Values, Var};
use serde::{Deserialize, Serialize};

/// Default sensor size [px] (the plant's default camera).
pub const DEFAULT_SENSOR: [u32; 2] = [320, 240];
/// Default ROI width and height [px] (the plant's default).
pub const DEFAULT_ROI_PX: [u32; 2] = [128, 32];
/// Where the default intrinsics come from (parameter `calibration`).
pub const EXACT_LENS: &str = "renderer lens (exact)";

/// The declaration of the optics variable `v` by its name (module doc): causality, start,
/// unit, bounds and description. Panics on another name (a table's programming error, which
/// every FMU's `spec()` test meets).
pub fn declare(v: Var) -> Var {
    let [w, h] = DEFAULT_SENSOR.map(|s| s as f64);
    let px = |v: Var, start: u32| v.parameter().min(1.0).start(start as i32);
    let real = |v: Var, start: f64| v.parameter().start(start);
    match v.name.as_str() {
        "camera_width" => px(v, DEFAULT_SENSOR[0]).doc("sensor width of the camera [px]"),
        "camera_height" => px(v, DEFAULT_SENSOR[1]).doc("sensor height [px]"),
        "roi_width" => px(v, DEFAULT_ROI_PX[0])
            .doc("width of the region of interest, centred on the sensor [px]"),
        "roi_height" => px(v, DEFAULT_ROI_PX[1]).doc("height of the region of interest [px]"),
        "fx" => real(v, SEED_FX).unit("px").doc("focal length along x"),
        "fy" => real(v, SEED_FY).unit("px").doc("focal length along y"),
        "cx" => real(v, (w - 1.0) / 2.0)
            .unit("px")
            .doc("principal point x (the centre of pixel (0, 0) is 0)"),
        "cy" => real(v, (h - 1.0) / 2.0).unit("px").doc("principal point y"),
        "k1" => real(v, SEED_K1).doc("radial distortion r^2 (OpenCV's Brown-Conrady model)"),
        "k2" => real(v, SEED_K2).doc("radial distortion r^4"),
        "k3" => real(v, 0.0).doc("radial distortion r^6"),
        "p1" => real(v, 0.0).doc("tangential distortion p1"),
        "p2" => real(v, 0.0).doc("tangential distortion p2"),
        "distance" => real(v, SEED_DISTANCE_M)
            .unit("m")
            .min(0.0)
            .doc("distance from the camera to the tracked face along the optical axis"),
        "lever_x" => real(v, AIM_OFFSET_M).unit("m").doc(
            "the tracked face point (seen at the ROI's centre at rest) from the node, horizontal",
        ),
        "lever_y" => real(v, 0.0)
            .unit("m")
            .doc("the tracked face point from the node, vertical"),
        "calibration" => v.parameter().start(EXACT_LENS).doc(
            "where the intrinsics come from (e.g. marths calibrate's .ssv); reported, not used",
        ),
        other => panic!("{other} is not an optics variable (tracker::optics::declare)"),
    }
}

/// The handles of one FMU's optics variables (declared with [`declare`]).
#[derive(Clone, Copy, Debug)]
pub struct OpticsVars {
    /// `camera_width`, `camera_height`.
    pub sensor: [Int; 2],
    /// `roi_width`, `roi_height`.
    pub roi: [Int; 2],
    /// `fx`, `fy`, `cx`, `cy`, `k1`, `k2`, `k3`, `p1`, `p2`.
    pub lens: [Real; 9],
    pub distance: Real,
    /// `lever_x`, `lever_y`.
    pub lever: [Real; 2],
    pub calibration: Str,
}

/// The optics as read: sensor and ROI, the calibration pixels become metres with, the lever.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Optics {
    pub layout: RoiLayout,
    pub calibration: Calibration,
    /// The tracked face point from the node at rest [m].
    pub lever: [f64; 2],
}

impl Optics {
    /// Read and check the variables of `h`; a message names the parameter (a size that is not
    /// positive, a lens that `Intrinsics::validate` refuses, a distance that is not positive, an
    /// ROI that does not fit the sensor, a lever that is not finite).
    pub fn read(vars: &Values, h: &OpticsVars) -> Result<Optics, String> {
        let px = |h: Int| {
            let v = vars.integer(h);
            u32::try_from(v).map_err(|_| format!("{} = {v} px must be positive", h.name()))
        };
        let layout = RoiLayout {
            sensor: [px(h.sensor[0])?, px(h.sensor[1])?],
            roi_px: [px(h.roi[0])?, px(h.roi[1])?],
        };
        layout.validate()?;
        let [fx, fy, cx, cy, k1, k2, k3, p1, p2] = h.lens.map(|r| vars.real(r));
        let intrinsics = Intrinsics {
            fx,
            fy,
            cx,
            cy,
            k1,
            k2,
            k3,
            p1,
            p2,
        };
        intrinsics
            .validate()
            .map_err(|e| format!("lens parameters fx, fy, cx, cy, k1, k2, k3, p1, p2: {e}"))?;
        let distance_m = vars.real(h.distance);
        if !(distance_m.is_finite() && distance_m > 0.0) {
            return Err(format!(
                "distance = {distance_m} m must be positive (the camera to the tracked face)"
            ));
        }
        let lever = h.lever.map(|r| vars.real(r));
        if !lever.iter().all(|v| v.is_finite()) {
            return Err(format!(
                "lever_x, lever_y = {lever:?} m must be finite (the tracked face point from the \
                 node at rest)"
            ));
        }
        Ok(Optics {
            layout,
            calibration: Calibration {
                intrinsics,
                distance_m,
            },
            lever,
        })
    }
}
