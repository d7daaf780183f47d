//! The controller FMU of marths: the tracking controller of the hybrid test
//! (the v-maRTHS benchmark's coupler and two actuators, its identified control plant and the
//! seed study's controller; `fmus/controller/README.md` states the laws). The numerical cores are FMI-free modules; [`fmu`] adapts them to FMI 2.0.
//!
//! - [`dare`]: discrete algebraic Riccati equation (structure-preserving doubling);
//! - [`balance`]: balanced realisation (Gramians, square-root method);
//! - [`kalman`]: steady-state Kalman estimator of the strokes;
//! - [`pi`]: the seed's MIMO PI with anti-windup (mode `seed-pi`);
//! - [`improved`], [`predict`]: model-following feedforward + LQI feedback (mode `improved`);
//! - [`tracking`]: the whole law, one sample at a time; [`voltage`]: command voltages.
//!
//! The coupler transforms live in `marths_core::transform` (the plant and master use them too).

pub mod balance;
pub mod dare;
pub mod fmu;
pub mod improved;
pub mod kalman;
pub mod pi;
pub mod predict;
pub mod tracking;
pub mod voltage;

pub use fmu::Controller;
