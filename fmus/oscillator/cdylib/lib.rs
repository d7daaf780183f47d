//! The oscillator FMU's binary: the export layer's C ABI ([`marths_fmi2::export_fmu!`]) over
//! [`model::Oscillator`]. Everything else lives in the model crate (`fmus/oscillator`).
marths_fmi2::export_fmu!(model::Oscillator);
