//! The plant FMU's variables, each declared once (`marths_fmi::variables!`): the table
//! modelDescription.xml is generated from, and the typed handles `vr::*` the adapter reads and
//! writes.

use marths_fmi::Var;

use crate::camera_link;
use crate::state_space::STROKE_LIMIT_MM;

marths_fmi::variables! {
    /// The FMU's variables (the variable table is the one source of modelDescription.xml).
    pub mod vr {
        MODE: Str = "mode"
            .parameter()
            .start("state-space")
            .doc("plant representation: state-space (the benchmark's identified plant) | virtual (physics-engine bay)"),
        TRIAL: Int = "trial"
            .parameter()
            .start(0)
            .min(0.0)
            .doc("0 = nominal plant; n > 0 = the n-th uncertain plant drawn from seed"),
        SEED: Int = "seed"
            .parameter()
            .start(DEFAULT_SEED)
            .doc("seed of the uncertain-plant trials and of the sensor noise"),
        NOISE: Bool = "noise"
            .parameter()
            .start(true)
            .doc("band-limited white noise (std 0.0124 mm) on the measured strokes"),
        U1: Real = "u1".with(command).doc("command of actuator 1"),
        U2: Real = "u2".with(command).doc("command of actuator 2"),
        STROKE1_MEAS: Real = "stroke1_meas".output().unit("mm").doc("measured stroke of actuator 1 (with sensor noise)"),
        STROKE2_MEAS: Real = "stroke2_meas".output().unit("mm").doc("measured stroke of actuator 2 (with sensor noise)"),
        STROKE1: Real = "stroke1".output().unit("mm").doc("true stroke of actuator 1"),
        STROKE2: Real = "stroke2".output().unit("mm").doc("true stroke of actuator 2"),
        X_NODE: Real = "x_node".output().unit("m").doc("true horizontal displacement of the node (joint 7)"),
        THETA_NODE: Real = "theta_node".output().unit("rad").doc("true rotation of the node, counterclockwise"),
        F27: Real = "F27".output().unit("N").doc("feedback force of the bay on x27 (5-DOF model, true node motion)"),
        M21: Real = "M21".output().unit("N.m").doc("feedback moment on theta21 (interface joint 7), counterclockwise"),
        M29: Real = "M29".output().unit("N.m").doc("feedback moment on theta29 (joint 6), counterclockwise"),
        LOAD1: Real = "load1".output().unit("N").doc("load cell of actuator 1 (positive pushing the coupler to +x)"),
        LOAD2: Real = "load2".output().unit("N").doc("load cell of actuator 2 (positive pushing the coupler to +x)"),
        X_CAMERA: Real = "x_camera".output().unit("m").doc("camera estimate of the node displacement (0 in state-space mode)"),
        THETA_CAMERA: Real = "theta_camera".output().unit("rad").doc("camera estimate of the node rotation (0 in state-space mode)"),
        FRAME: Int = "frame".output().doc("camera frame counter (0 in state-space mode)"),
        CAMERA: Bool = "camera"
            .parameter()
            .start(true)
            .doc("virtual mode: render the bay and track the coupler every camera frame (x_camera, theta_camera, frame); needs a GPU or Mesa's software renderer; ignored in state-space mode"),
        CAMERA_WIDTH: Int = "camera_width"
            .parameter()
            .start(camera_link::DEFAULT_WIDTH as i32)
            .min(16.0)
            .doc("camera sensor width [px] (seed intrinsics, 0.406 mm per px on the coupler)"),
        CAMERA_HEIGHT: Int = "camera_height"
            .parameter()
            .start(camera_link::DEFAULT_HEIGHT as i32)
            .min(16.0)
            .doc("camera sensor height [px]"),
        CAMERA_RATE: Real = "camera_rate"
            .parameter()
            .start(camera_link::DEFAULT_RATE_HZ)
            .unit("Hz")
            .min(0.0)
            .max(1024.0)
            .doc("camera frames per second (at most the plant's 1024; held between frames)"),
        TRACKER: Str = "tracker"
            .parameter()
            .start("improved")
            .doc("node tracker: improved (drift-free inverse-compositional rigid alignment) | seed-lk (the seed study's frame-to-frame Lucas-Kanade) | external (FMI 3.0: output each frame as the Binary image, drawn in the window aoi_*, and track nothing: x_camera, theta_camera stay 0) | events (an event camera, the DVS pixel model on CPU ray-cast renders, and the event tracker; parameters event_*, events_file; docs/MODEL.md \"Event camera\")"),
        FRAMES_DIR: Str = "frames_dir"
            .parameter()
            .start("")
            .doc("directory for a PNG of every camera frame (the drawn window); empty: none"),
        ROI_WIDTH: Int = "roi_width"
            .parameter()
            .start(camera_link::DEFAULT_ROI_PX[0] as i32)
            .min(8.0)
            .doc("width of the region of interest on the coupler face [px], centred on the image"),
        ROI_HEIGHT: Int = "roi_height"
            .parameter()
            .start(camera_link::DEFAULT_ROI_PX[1] as i32)
            .min(8.0)
            .doc("height of the region of interest [px]"),
        CAMERA_PIPELINE: Bool = "camera_pipeline"
            .parameter()
            .start(false)
            .doc("virtual mode with the camera: draw and track each step's frames on a second thread while the master goes on, and output their reading one communication step later (one sample at 1024 Hz)"),
        AOI_X: Int = "aoi_x".with(aoi).doc("tracker = external: left column of the window to draw for the next frame [px]"),
        AOI_Y: Int = "aoi_y".with(aoi).doc("tracker = external: top row of the window to draw for the next frame [px]"),
        AOI_WIDTH: Int = "aoi_width".with(aoi).doc("tracker = external: width of the window to draw for the next frame [px]; 0: to the sensor's right edge"),
        AOI_HEIGHT: Int = "aoi_height".with(aoi).doc("tracker = external: height of the window to draw for the next frame [px]; 0: to the sensor's bottom edge"),
        IMAGE: Bin = "image"
            .output()
            .start(marths_camera::gray_frame::NO_FRAME.to_vec())
            .initially_from(&[AOI_X, AOI_Y, AOI_WIDTH, AOI_HEIGHT])
            .doc("tracker = external: the last camera frame, a 20-byte header (magic MGF1, frame index, sensor and window size and place) and 8-bit grey pixels (docs/MODEL.md \"Tracker\"); before the first frame and with another tracker the header alone, every field after the magic 0 (never zero bytes)"),
        MODE_ID: Int = "mode_id".parameter().number_of(MODE, &["state-space", "virtual"]),
        TRACKER_ID: Int = "tracker_id".parameter().number_of(TRACKER, &["improved", "seed-lk", "external", "events"]),
        EVENT_THRESHOLD: Real = "event_threshold"
            .parameter()
            .start(0.2)
            .min(0.01)
            .max(5.0)
            .doc("tracker = events: contrast threshold Cp = Cm of the DVS pixels [natural log of the intensity] (an event each time ln(I + 0.001) moves this far from the pixel's reference level; 0.2: about 22 % brighter or 18 % darker)"),
        EVENT_THRESHOLD_SIGMA: Real = "event_threshold_sigma"
            .parameter()
            .start(0.03)
            .min(0.0)
            .max(1.0)
            .doc("tracker = events: standard deviation of the per-pixel thresholds around event_threshold [log intensity] (fixed-pattern mismatch, seeded; 0: none)"),
        EVENT_REFRACTORY: Real = "event_refractory"
            .parameter()
            .start(100e-6)
            .unit("s")
            .min(0.0)
            .max(1.0)
            .doc("tracker = events: refractory period of a DVS pixel after each event (no events; its reference is taken at the end) [s]"),
        EVENT_ACCELERATION: Real = "event_acceleration"
            .parameter()
            .start(marths_camera::events::MotionModel::default().acceleration)
            .unit("m/s2")
            .min(0.0)
            .doc("tracker = events: the event tracker's motion model, the spread sigma_a of the node's acceleration along the face [m/s2] (constant-velocity Kalman filter, discrete white-noise acceleration; rule: about the largest acceleration of the node in the test, 0.5 a_max to a_max; docs/MODEL.md \"Event tracker\"); 0 with event_angular_acceleration 0: no motion model"),
        EVENT_ANGULAR_ACCELERATION: Real = "event_angular_acceleration"
            .parameter()
            .start(marths_camera::events::MotionModel::default().angular_acceleration)
            .unit("rad/s2")
            .min(0.0)
            .doc("tracker = events: the event tracker's motion model, the spread of the node's angular acceleration [rad/s2] (about its largest in the test); 0 with event_acceleration 0: no motion model"),
        EVENT_CUTOFF: Real = "event_cutoff"
            .parameter()
            .start(0.0)
            .unit("Hz")
            .min(0.0)
            .doc("tracker = events: 3 dB cutoff of the pixels' first-order photoreceptor low-pass on the log intensity [Hz]; 0: no filter"),
        EVENT_RENDER_RATE: Real = "event_render_rate"
            .parameter()
            .start(camera_link::DEFAULT_RATE_HZ)
            .unit("Hz")
            .min(0.0)
            .max(1e6)
            .doc("tracker = events: least rate of the renders the DVS pixels sample [Hz] (each camera interval is cut into ceil(event_render_rate / camera_rate) parts, each rendered at its end and refined where a pixel's log intensity moves by more than 2 thresholds between renders)"),
        EVENTS_FILE: Str = "events_file"
            .parameter()
            .start("")
            .doc("tracker = events: write the events to this file, by its extension *.aedat4 (iniVation AEDAT4, uncompressed, one packet per camera instant) or *.raw (Prophesee EVT 3.0); full-sensor coordinates, microseconds from the start, flushed when the instance is freed (docs/MODEL.md \"Event camera\"); empty: none"),
        EVENTS_ON: Int = "events_on".doc("tracker = events: ON events of the DVS since the start (0 with another tracker; a local variable, so not in a recording of the outputs)"),
        EVENTS: Bin = "events"
            .output()
            .start(vec![0u8; 4])
            .doc("tracker = events (FMI 3.0): the events of the step, little-endian: u32 count n, then per event u16 x [px], u16 y [px] (full sensor), i64 t [us from the start], u8 polarity (1 ON, 0 OFF), 4 + 13 n bytes (docs/MODEL.md \"Event camera\"); with another tracker, and before the first step, the count 0 alone"),
        EVENTS_OFF: Int = "events_off".doc("tracker = events: OFF events of the DVS since the start (0 with another tracker)"),
        EVENT_REFERENCE: Bin = "event_reference"
            .output()
            .start(marths_camera::events::NO_REFERENCE.to_vec())
            .doc("tracker = events (FMI 3.0): the event tracker's reference from initialization on, the linear intensities of the event sensor's window with the bay at rest, little-endian: a 16-byte header (magic MER1, u16 sensor width and height, u16 window x, y, width, height [px]) then f32 intensities row-major, 16 + 4 w h bytes (docs/MODEL.md \"Event tracker FMU\"); with another tracker the header alone, every field after the magic 0 (never zero bytes)"),
    }
}

/// The setters of the commands `u1`, `u2`: inputs in mm, at rest by default, within the
/// actuators' stroke.
fn command(v: Var) -> Var {
    v.input()
        .start(0.0)
        .unit("mm")
        .min(-STROKE_LIMIT_MM)
        .max(STROKE_LIMIT_MM)
}

/// The setters of the readout window `aoi_*` of `tracker = external`: Int32 inputs in px, the
/// whole sensor by default (0 at the origin, 0 = to the sensor's edge for the size).
fn aoi(v: Var) -> Var {
    v.input().start(0).min(0.0)
}

/// Default seed of the trials and the noise.
pub const DEFAULT_SEED: i32 = 1;
