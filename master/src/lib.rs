//! The marths application on the marths-host library: run the v-maRTHS benchmark
//! (benchmark, over run_options), evaluate the indices J1..J10
//! (docs/MODEL.md#evaluation-indices) and the frequency-domain indicator, plot, write the
//! report, and run batches. The names of the v-maRTHS system are in vmarths; the command line
//! is the binary's (src/cli).

pub mod alias_map;
pub mod batch;
pub mod benchmark;
pub mod calibrate;
pub mod component_swap;
pub mod components;
pub mod controller_interface;
pub mod csv_field;
pub mod event_stream;
pub mod fmu_info;
pub mod frequency_response;
pub mod ground_motion;
pub mod host_errors;
pub mod html;
pub mod index_columns;
pub mod index_sources;
pub mod index_validity;
pub mod indices;
pub mod indices_file;
pub mod leaderboard;
pub mod machine;
pub mod misuse_report;
pub mod numbered;
pub mod plant_parameters;
pub mod plots;
pub mod progress;
pub mod report;
pub mod run_options;
pub mod run_report;
pub mod run_settings;
pub mod seed_study;
pub mod simulate_fmu;
pub mod stdout;
pub mod summary_page;
pub mod system_json;
pub mod systems;
pub mod table;
pub mod tracker_comparison;
pub mod vmarths;
pub mod welch;
