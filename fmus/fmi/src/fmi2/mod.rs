//! The FMI 2.0 Co-Simulation side of the layer, over the version-independent core (the entry
//! guard, life cycle, values, stepping, FMU state):
//! - [`state_machine`]: the FMI 2.0 state table and the version's rules
//!   ([`FMI2`](state_machine::FMI2));
//! - [`export`]: the `fmi2*` symbols [`export_fmu!`](crate::export_fmu) emits, each converting
//!   its C arguments and calling the core.
//!
//! The FMI 2.0 modelDescription.xml is [`crate::describe::fmi2`]'s.

pub mod export;
pub mod state_machine;
