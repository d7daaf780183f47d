//! The structure FMU's binary: the export layer's C ABI ([`marths_fmi::export_fmu!`]) over
//! [`model::Structure`]. Everything else lives in the model crate (`fmus/structure`).
marths_fmi::export_fmu!(model::Structure);
