//! The plant FMU: the experimental half of the hybrid test (docs/MODEL.md "Control
//! plant (state space)", "Virtual plant").
//!
//! - [`state_space`]: `mode = state-space`, the benchmark's identified 2x2 plant with sensor
//!   noise, node motion through the exact coupler transform, the feedback force model;
//! - [`virtual_plant`]: `mode = virtual`, the identified servo dynamics driving the rapier bay
//!   ([`virtual_bay`]), sensor noise, the feedback force model on the bay's node motion;
//! - [`camera_link`]: the camera in the loop of the virtual mode (marths-camera's renderer and
//!   trackers on the bay's poses);
//! - [`load_cells`]: actuator forces from the nodal force and moment (coupler statics);
//! - [`outputs`]: what the plant reports each step, in every mode;
//! - [`fmu`]: the FMI adapter ([`fmu::Plant`]).

pub mod camera_link;
pub mod camera_pipeline;
pub mod fmu;
pub mod load_cells;
pub mod outputs;
pub mod state_space;
pub mod virtual_bay;
pub mod virtual_plant;
