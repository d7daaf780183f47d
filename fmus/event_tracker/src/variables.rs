//! The event tracker FMU's variables, each declared once (`marths_fmi::variables!`): the table
//! modelDescription.xml is generated from, and the typed handles `vr::*` the model reads and
//! writes. The optics (sensor, ROI, lens, distance, lever) are the frame tracker FMU's
//! (`tracker::optics`), and `event_threshold`, `event_acceleration`,
//! `event_angular_acceleration`, `camera_rate` default to the plant's, so that
//! the default plant with `tracker = events` and this FMU at its defaults measure alike.

use marths_camera::events::{DvsParams, MotionModel, NO_REFERENCE};
use tracker::optics::{declare, OpticsVars};

/// The camera rate of the plant's default camera [Hz].
pub const DEFAULT_CAMERA_RATE_HZ: f64 = 1024.0;

marths_fmi::variables! {
    /// The FMU's variables (the variable table is the one source of modelDescription.xml).
    pub mod vr {
        EVENTS: Bin = "events"
            .input()
            .start(vec![0u8; 4])
            .doc("the events of the camera instant `frame` (the plant's output events, docs/MODEL.md \"Event camera\"): u32 count n, then per event u16 x [px], u16 y [px] (full sensor), i64 t [us from the start], u8 polarity (1 ON, 0 OFF), 4 + 13 n bytes, little-endian"),
        EVENT_REFERENCE: Bin = "event_reference"
            .input()
            .start(NO_REFERENCE.to_vec())
            .doc("the tracker's reference (the plant's output event_reference, docs/MODEL.md \"Event tracker FMU\"): a 16-byte header (magic MER1, u16 sensor width and height, u16 window x, y, width, height [px]) then f32 linear intensities of the window at rest, row-major; taken at initialization, or at the first step that has it; the header alone: none yet"),
        FRAME: Int = "frame"
            .input()
            .start(0)
            .doc("the camera instant whose events `events` holds (the plant's output frame; instant k is at k / camera_rate s): tracked once, when it moves on by one; 0: none yet"),
        EVENT_THRESHOLD: Real = "event_threshold"
            .parameter()
            .start(DvsParams::default().threshold_on)
            .min(0.01)
            .max(5.0)
            .doc("contrast threshold Cp = Cm of the camera's DVS pixels that the tracker assumes [natural log of the intensity] (the plant's event_threshold)"),
        EVENT_REFRACTORY: Real = "event_refractory"
            .parameter()
            .start(DvsParams::default().refractory_s)
            .unit("s")
            .min(0.0)
            .max(1.0)
            .doc("refractory period of the camera's DVS pixels that the tracker assumes [s] (the plant's event_refractory): a pixel's reference follows its log intensity for that long after each event"),
        EVENT_ACCELERATION: Real = "event_acceleration"
            .parameter()
            .start(MotionModel::default().acceleration)
            .unit("m/s2")
            .min(0.0)
            .doc("the tracker's motion model, the spread of the node's acceleration along the face [m/s2] (the plant's event_acceleration; docs/MODEL.md \"Event tracker\"); 0 with event_angular_acceleration 0: none"),
        EVENT_ANGULAR_ACCELERATION: Real = "event_angular_acceleration"
            .parameter()
            .start(MotionModel::default().angular_acceleration)
            .unit("rad/s2")
            .min(0.0)
            .doc("the tracker's motion model, the spread of the node's angular acceleration [rad/s2] (the plant's event_angular_acceleration); 0 with event_acceleration 0: none"),
        CAMERA_RATE: Real = "camera_rate"
            .parameter()
            .start(DEFAULT_CAMERA_RATE_HZ)
            .unit("Hz")
            .min(0.0)
            .doc("camera instants per second (the plant's camera_rate): instant k, the input frame, is at k / camera_rate s"),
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
        X_CAMERA: Real = "x_camera".output().unit("m").doc("tracked node displacement since the reference (held between camera instants)"),
        THETA_CAMERA: Real = "theta_camera".output().unit("rad").doc("tracked node rotation since the reference, counterclockwise"),
        EVENTS_USED: Int = "events_used".output().doc("events the tracker has been given since the start, over the instants tracked"),
    }
}

/// The optics variables' handles (`tracker::optics`).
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
