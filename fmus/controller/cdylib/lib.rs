//! The controller FMU's binary: the export layer's C ABI ([`marths_fmi2::export_fmu!`]) over
//! [`model::Controller`]. Everything else lives in the model crate (`fmus/controller`).
marths_fmi2::export_fmu!(model::Controller);
