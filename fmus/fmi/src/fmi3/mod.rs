//! The FMI 3.0 Co-Simulation side of the layer, over the same [`Model`](crate::Model), variable
//! table, registry, panic guard, logger and FMU-state snapshots as the FMI 2.0 side:
//! - [`describe`]: the table -> FMI 3.0 modelDescription.xml (instantiationToken from the
//!   content);
//! - [`state_machine`]: the FMI 3.0 Co-Simulation state machine as masks over the shared
//!   states and calls ([`FMI3`](state_machine::FMI3), the version's rules);
//! - [`ffi`]: FMI 3.0's own C functions (instantiation, Float64 with `time`, Binary, fmi3DoStep,
//!   refusals);
//! - [`export`]: the `fmi3*` symbols [`export_fmu!`](crate::export_fmu) emits beside the `fmi2*`
//!   ones.

pub mod describe;
pub mod export;
pub mod ffi;
pub mod state_machine;

/// The C typedefs of the FMI 3.0 headers, shared with hosts.
pub use model_description::fmi3::c_types;
