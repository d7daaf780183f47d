//! The marths master: load FMI 2.0 co-simulation FMUs, connect them from an SSP 1.0 system,
//! step them at a fixed communication step, record, evaluate the v-maRTHS indices J1..J10
//! (BENCHMARK.md "Evaluation criteria"), plot, and run batches.

pub mod batch;
pub mod benchmark;
pub mod cosim;
pub mod deadline_report;
pub mod fmu;
pub mod frequency_response;
pub mod ground_motion;
pub mod html;
pub mod indices;
pub mod machine;
pub mod monotonic_clock;
pub mod pacing;
pub mod plots;
pub mod realtime_rights;
pub mod recording;
pub mod report;
pub mod seed_study;
pub mod ssp;
pub mod ssp_pack;
pub mod summary_page;
pub mod system;
pub mod welch;
mod xml;
