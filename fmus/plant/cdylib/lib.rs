//! The plant FMU's binary: the export layer's C ABI ([`marths_fmi::export_fmu!`]) over
//! [`model::fmu::Plant`]. Everything else lives in the model crate (`fmus/plant`).
marths_fmi::export_fmu!(model::fmu::Plant);
