//! The tracker FMU's binary: the export layer's C ABI ([`marths_fmi::export_fmu!`]) over
//! [`model::Tracker`]. Everything else lives in the model crate (`fmus/tracker`).
marths_fmi::export_fmu!(model::Tracker);
