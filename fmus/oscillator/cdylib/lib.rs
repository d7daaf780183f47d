//! The oscillator FMU's binary: the export layer's C ABI ([`marths_fmi::export_fmu!`]) over
//! [`model::Oscillator`]. Everything else lives in the model crate (`fmus/oscillator`).
marths_fmi::export_fmu!(model::Oscillator);
