//! marths-host: a generic FMI 2.0 and 3.0 co-simulation host. It loads co-simulation FMUs of
//! either version (fmu), reads an SSP 1.0 system (ssp) into a checked graph with its
//! execution order (system), steps it at a fixed communication step (cosim), records every
//! output (recording), stops at diverged outputs (divergence) and interlocks (interlock), and
//! paces a run to the wall clock (pacing, monotonic_clock, realtime_rights, deadline_report).
//!
//! [`simulate`] runs an FMU or a system with [`SimulateOptions`] in one call; a host that
//! changes parameters between runs loads a [`System`] once and calls [`cosim::run`].

pub mod cosim;
pub mod deadline_report;
pub mod divergence;
pub mod execution_order;
pub mod fmu;
pub mod interlock;
pub mod monotonic_clock;
pub mod pacing;
pub mod realtime_rights;
pub mod recording;
pub mod recording_columns;
pub mod simulate;
pub mod spin_policy;
pub mod ssp;
pub mod ssp_pack;
pub mod system;
mod xml;

pub use cosim::Outcome;
pub use interlock::Limit;
pub use recording::Recording;
pub use simulate::{simulate, Realtime, SimulateOptions};
pub use system::System;
