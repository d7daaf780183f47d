//! The one FMI 2.0 Co-Simulation export layer of the marths FMUs.
//!
//! An FMU crate implements the safe [`Model`] trait (its variable table and its physics) and
//! calls [`export_fmu!`] once; this crate holds every `unsafe` and `extern "C"` of the suite:
//! all fmi2* functions, the co-simulation state machine, logging, the panic guard and FMU state
//! (de)serialization, after the Modelica Association's Reference FMUs.

pub mod logger;
pub mod model;
pub mod state;
pub mod variables;

pub use model::{Context, Error, FmuSpec, Model, Result, Severity, Values};
pub use variables::{Causality, Initial, Value, VarType, Var, Variability};
