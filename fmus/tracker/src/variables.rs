//! The tracker FMU's variables, each declared once (`marths_fmi::variables!`): the table
//! modelDescription.xml is generated from, and the typed handles `vr::*` the model reads and
//! writes. The defaults make the default plant with `tracker = external` and this FMU measure
//! what the plant's built-in tracker measures: the renderer's exact lens for a 320 x 240 px
//! sensor, the seed distance and the lever of the default bay and camera.

use marths_camera::camera::{AIM_OFFSET_M, SEED_DISTANCE_M};
use marths_camera::intrinsics::{SEED_FX, SEED_FY, SEED_K1, SEED_K2};
use marths_fmi::Var;

/// Default sensor size [px] (the plant's default camera).
pub const DEFAULT_SENSOR: [u32; 2] = [320, 240];
/// Default ROI width and height [px] (the plant's default).
pub const DEFAULT_ROI_PX: [u32; 2] = [128, 32];
/// Where the default intrinsics come from (parameter `calibration`).
pub const EXACT_LENS: &str = "renderer lens (exact)";

marths_fmi::variables! {
    /// The FMU's variables (the variable table is the one source of modelDescription.xml).
    pub mod vr {
        IMAGE: Bin = "image"
            .input()
            .start(Vec::new())
            .doc("the camera frame (docs/MODEL.md \"Tracker\": a 20-byte header, magic MGF1, frame index, sensor and window size and place, then 8-bit grey pixels); frame 0 is the reference; empty: no frame yet"),
        MODE: Str = "mode"
            .parameter()
            .start("improved")
            .doc("tracker: improved (drift-free inverse-compositional rigid alignment) | seed-lk (the seed study's frame-to-frame Lucas-Kanade)"),
        CAMERA_WIDTH: Int = "camera_width".with(px).start(DEFAULT_SENSOR[0] as i32).doc("sensor width of the camera the frames come from [px]"),
        CAMERA_HEIGHT: Int = "camera_height".with(px).start(DEFAULT_SENSOR[1] as i32).doc("sensor height [px]"),
        ROI_WIDTH: Int = "roi_width".with(px).start(DEFAULT_ROI_PX[0] as i32).doc("width of the region of interest, centred on the sensor [px]"),
        ROI_HEIGHT: Int = "roi_height".with(px).start(DEFAULT_ROI_PX[1] as i32).doc("height of the region of interest [px]"),
        FX: Real = "fx".parameter().start(SEED_FX).unit("px").doc("focal length along x"),
        FY: Real = "fy".parameter().start(SEED_FY).unit("px").doc("focal length along y"),
        CX: Real = "cx".parameter().start((DEFAULT_SENSOR[0] as f64 - 1.0) / 2.0).unit("px").doc("principal point x (the centre of pixel (0, 0) is 0)"),
        CY: Real = "cy".parameter().start((DEFAULT_SENSOR[1] as f64 - 1.0) / 2.0).unit("px").doc("principal point y"),
        K1: Real = "k1".parameter().start(SEED_K1).doc("radial distortion r^2 (OpenCV's Brown-Conrady model)"),
        K2: Real = "k2".parameter().start(SEED_K2).doc("radial distortion r^4"),
        K3: Real = "k3".parameter().start(0.0).doc("radial distortion r^6"),
        P1: Real = "p1".parameter().start(0.0).doc("tangential distortion p1"),
        P2: Real = "p2".parameter().start(0.0).doc("tangential distortion p2"),
        DISTANCE: Real = "distance".parameter().start(SEED_DISTANCE_M).unit("m").min(0.0).doc("distance from the camera to the tracked face along the optical axis"),
        LEVER_X: Real = "lever_x".parameter().start(AIM_OFFSET_M).unit("m").doc("the tracked face point (seen at the ROI's centre at rest) from the node, horizontal"),
        LEVER_Y: Real = "lever_y".parameter().start(0.0).unit("m").doc("the tracked face point from the node, vertical"),
        CALIBRATION: Str = "calibration".parameter().start(EXACT_LENS).doc("where the intrinsics come from (e.g. marths calibrate's .ssv); reported, not used"),
        X_CAMERA: Real = "x_camera".output().unit("m").doc("tracked node displacement since the reference frame"),
        THETA_CAMERA: Real = "theta_camera".output().unit("rad").doc("tracked node rotation since the reference frame, counterclockwise"),
        FRAME: Int = "frame".output().doc("index of the last frame tracked (0: the reference, or none yet)"),
        AOI_X: Int = "aoi_x".output().doc("left column of the window to draw for the next frame [px]"),
        AOI_Y: Int = "aoi_y".output().doc("top row of the window to draw for the next frame [px]"),
        AOI_WIDTH: Int = "aoi_width".output().doc("width of the window to draw for the next frame [px]"),
        AOI_HEIGHT: Int = "aoi_height".output().doc("height of the window to draw for the next frame [px]"),
        MODE_ID: Int = "mode_id".parameter().number_of(MODE, &["improved", "seed-lk"]),
    }
}

/// The setters of a size in pixels (Int32 parameters, positive).
fn px(v: Var) -> Var {
    v.parameter().min(1.0)
}
