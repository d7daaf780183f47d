//! The event tracker FMU's binary: the export layer's C ABI ([`marths_fmi::export_fmu!`]) over
//! [`model::EventTrackerFmu`]. Everything else lives in the model crate (`fmus/event_tracker`).
marths_fmi::export_fmu!(model::EventTrackerFmu);
