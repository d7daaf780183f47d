//! The names of the v-maRTHS system that `marths run`, the indices and the plots rely on:
//! its instances, the parameters the run options set, their values, and the results columns
//! (`INSTANCE.VARIABLE`) the indices and plots read (docs/MODEL.md#evaluation-indices).

/// The instances of the shipped systems.
pub mod instance {
    /// The numerical substructure (its node motion is the controller's target).
    pub const STRUCTURE: &str = "structure";
    pub const CONTROLLER: &str = "controller";
    /// The control plant (state space) or the virtual plant.
    pub const PLANT: &str = "plant";
    /// The whole structure alone, the reference of J7..J10 (optional).
    pub const REFERENCE: &str = "reference";
    /// A camera tracker FMU fed the plant's frames (optional; FMI 3.0 systems): when the
    /// system has it, the tracker indices read its outputs, [`super::col::TRACKER_CAMERA`].
    pub const TRACKER: &str = "tracker";
}

/// The parameters the run options set.
pub mod parameter {
    /// plant.mode: [`super::mode::STATE_SPACE`] or [`super::mode::VIRTUAL`].
    pub const MODE: &str = "mode";
    /// plant.camera: whether the virtual plant films the node (default true).
    pub const CAMERA: &str = "camera";
    /// plant.seed: the seed of the plant's random draws.
    pub const SEED: &str = "seed";
    /// plant.trial: 0 nominal, k > 0 the k-th uncertain plant.
    pub const TRIAL: &str = "trial";
    /// controller.feedback: [`super::feedback::ACTUATORS`] or [`super::feedback::CAMERA`].
    pub const FEEDBACK: &str = "feedback";
    /// structure.record and reference.record: the ground motion.
    pub const RECORD: &str = "record";
    /// structure.scale and reference.scale: the ground-motion scale factor.
    pub const SCALE: &str = "scale";
    /// tracker.calibration: where the tracker's intrinsics came from (a String the indices
    /// report).
    pub const CALIBRATION: &str = "calibration";
    /// plant.tracker: the camera's node tracker ([`super::tracker::EVENTS`]: the event camera).
    pub const TRACKER: &str = "tracker";
    /// plant.events_file: the file the event camera writes its events to (empty: none).
    pub const EVENTS_FILE: &str = "events_file";
}

/// The values of plant.tracker the master treats apart.
pub mod tracker {
    /// The event camera and its event tracker (docs/EVENT_CAMERA.md).
    pub const EVENTS: &str = "events";
}

/// The values of plant.mode.
pub mod mode {
    pub const STATE_SPACE: &str = "state-space";
    pub const VIRTUAL: &str = "virtual";
}

/// The values of controller.feedback.
pub mod feedback {
    pub const ACTUATORS: &str = "actuators";
    pub const CAMERA: &str = "camera";
}

/// The shipped systems (in crate::systems::dir()).
pub mod system_file {
    pub const STATE_SPACE: &str = "vmarths_state_space.ssd";
    pub const VIRTUAL: &str = "vmarths_virtual_camera.ssd";
    /// The same systems with the FMI 3.0 FMUs (the camera one with the separate tracker).
    pub const STATE_SPACE_FMI3: &str = "vmarths_state_space_fmi3.ssd";
    pub const VIRTUAL_FMI3: &str = "vmarths_virtual_camera_fmi3.ssd";
}

/// The columns the indices and plots read (names as in results.csv).
pub mod col {
    pub const TARGET: [&str; 2] = ["controller.stroke1_target", "controller.stroke2_target"];
    pub const MEAS: [&str; 2] = ["plant.stroke1_meas", "plant.stroke2_meas"];
    pub const EST: [&str; 2] = ["controller.stroke1_est", "controller.stroke2_est"];
    pub const NODE_EST: [&str; 2] = ["controller.x_est", "controller.theta_est"];
    pub const NODE_NUM: [&str; 2] = ["structure.x27", "structure.theta21"];
    pub const NODE_REF: [&str; 2] = ["reference.x27", "reference.theta21"];
    pub const UPPER_NUM: [&str; 4] = [
        "structure.x26",
        "structure.theta22",
        "structure.x13",
        "structure.theta3",
    ];
    pub const UPPER_REF: [&str; 4] = [
        "reference.x26",
        "reference.theta22",
        "reference.x13",
        "reference.theta3",
    ];
    pub const TRUE_NODE: [&str; 2] = ["plant.x_node", "plant.theta_node"];
    pub const CAMERA: [&str; 2] = ["plant.x_camera", "plant.theta_camera"];
    /// The tracked node motion of a separate tracker FMU (instance [`super::instance::TRACKER`]).
    pub const TRACKER_CAMERA: [&str; 2] = ["tracker.x_camera", "tracker.theta_camera"];
}
