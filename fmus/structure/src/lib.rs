//! The structure FMU of marths: the v-maRTHS reference structure and numerical substructure
//! under a ground motion (the models and their equations: fmus/structure/README.md and the
//! module docs of [`reference`], [`substructure`] and [`newmark`]). The numerical cores are
//! FMI-free modules; [`fmu`] adapts them to FMI 2.0.

pub mod bay;
pub mod fmu;
pub mod integrator;
/// The ground-motion readers live in marths-core (the master reads records too).
pub use marths_core::ground_motion;
pub use marths_core::mat5;
pub mod modal;
pub mod modal_newmark;
pub mod newmark;
pub mod reference;
pub mod simulation;
pub mod substructure;

pub use fmu::Structure;
