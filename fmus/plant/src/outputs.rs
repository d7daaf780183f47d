//! What the plant reports each step, in both modes (the plant FMU's outputs of the interface
//! table; units as there: strokes in mm, node motion in m and rad counterclockwise, forces in
//! N and N m).

use marths_core::force_model::NodalForces;
use serde::{Deserialize, Serialize};

/// One step's outputs of the plant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PlantOutputs {
    /// Measured strokes [mm] (true + sensor noise).
    pub stroke_meas: [f64; 2],
    /// True strokes [mm].
    pub stroke: [f64; 2],
    /// True node motion: horizontal displacement [m] and rotation [rad].
    pub x_node: f64,
    pub theta_node: f64,
    /// Feedback forces of the bay on the true node motion.
    pub forces: NodalForces,
    /// Load-cell forces of actuators 1 and 2 [N].
    pub load: [f64; 2],
    /// Camera estimate of the node motion [m], [rad] (0 without a camera).
    pub x_camera: f64,
    pub theta_camera: f64,
    /// Camera frame counter (0 without a camera).
    pub frame: i32,
}

/// Measured strokes: the true strokes plus one sample of the sensor noise (docs/MODEL.md
/// "Control plant (state space)": band-limited white noise, 0.0124 mm std), or the true strokes when the
/// noise is switched off. Shared by the state-space and the virtual plant.
pub fn measured(
    noise: &mut Option<marths_core::noise::BandLimitedWhiteNoise>,
    stroke: [f64; 2],
) -> [f64; 2] {
    match noise {
        Some(n) => {
            let mut e = [0.0; 2];
            n.sample_into(&mut e);
            [stroke[0] + e[0], stroke[1] + e[1]]
        }
        None => stroke,
    }
}
