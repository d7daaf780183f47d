//! The plant FMU: the experimental half of the hybrid test (BENCHMARK.md "Control plant",
//! "Substructuring", "The seed study's virtual-realistic experimental substructure").
//!
//! - [`state_space`]: `mode = state-space`, the benchmark's identified 2x2 plant with sensor
//!   noise, node motion through the exact coupler transform, the feedback force model;
//! - [`load_cells`]: actuator forces from the nodal force and moment (coupler statics);
//! - [`outputs`]: what the plant reports each step, in every mode;
//! - [`fmu`]: the FMI adapter ([`fmu::Plant`]).

pub mod fmu;
pub mod load_cells;
pub mod outputs;
pub mod state_space;
pub mod virtual_bay;

marths_fmi2::export_fmu!(fmu::Plant);
