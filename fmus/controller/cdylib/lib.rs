//! The controller FMU's binary: the export layer's C ABI ([`marths_fmi::export_fmu!`]) over
//! [`model::Controller`]. Everything else lives in the model crate (`fmus/controller`).
marths_fmi::export_fmu!(model::Controller);
