//! The tracker FMU's variables, each declared once (`marths_fmi::variables!`): the table
//! modelDescription.xml is generated from, and the typed handles `vr::*` the model reads and
//! writes. The optics (sensor, ROI, lens, distance, lever) are declared by `crate::optics`,
//! whose defaults make the default plant with `tracker = external` and this FMU measure what
//! the plant's built-in tracker measures.

use crate::optics::{declare, OpticsVars};
pub use crate::optics::{DEFAULT_ROI_PX, DEFAULT_SENSOR, EXACT_LENS};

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
        CAMERA_WIDTH: Int = "camera_width".with(declare),
        CAMERA_HEIGHT: Int = "camera_height".with(declare),
        ROI_WIDTH: Int = "roi_width".with(declare),
        ROI_HEIGHT: Int = "roi_height".with(declare),
        FX: Real = "fx".with(declare),
        FY: Real = "fy".with(declare),
        CX: Real = "cx".with(declare),
        CY: Real = "cy".with(declare),
        K1: Real = "k1".with(declare),
        K2: Real = "k2".with(declare),
        K3: Real = "k3".with(declare),
        P1: Real = "p1".with(declare),
        P2: Real = "p2".with(declare),
        DISTANCE: Real = "distance".with(declare),
        LEVER_X: Real = "lever_x".with(declare),
        LEVER_Y: Real = "lever_y".with(declare),
        CALIBRATION: Str = "calibration".with(declare),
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

/// The optics variables' handles ([`crate::optics`]).
pub const OPTICS: OpticsVars = OpticsVars {
    sensor: [vr::CAMERA_WIDTH, vr::CAMERA_HEIGHT],
    roi: [vr::ROI_WIDTH, vr::ROI_HEIGHT],
    lens: [
        vr::FX,
        vr::FY,
        vr::CX,
        vr::CY,
        vr::K1,
        vr::K2,
        vr::K3,
        vr::P1,
        vr::P2,
    ],
    distance: vr::DISTANCE,
    lever: [vr::LEVER_X, vr::LEVER_Y],
    calibration: vr::CALIBRATION,
};
