//! The FMI 3.0 Co-Simulation side of the layer, over the same version-independent core (the
//! entry guard, life cycle, values, stepping, FMU state) as the FMI 2.0 side:
//! - [`state_machine`]: the FMI 3.0 Co-Simulation state machine as masks over the shared
//!   states and calls ([`FMI3`](state_machine::FMI3), the version's rules);
//! - [`export`]: the `fmi3*` symbols [`export_fmu!`](crate::export_fmu) emits beside the `fmi2*`
//!   ones, each converting its C arguments and calling the core.
//!
//! The FMI 3.0 modelDescription.xml is [`crate::describe::fmi3`]'s.

pub mod export;
pub mod state_machine;

/// The C typedefs of the FMI 3.0 headers, shared with hosts.
pub use model_description::fmi3::c_types;
