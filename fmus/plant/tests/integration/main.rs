//! The integration tests of this crate in one test binary (one link and one copy of the
//! dependencies' code for all of them): each file is a module. `cargo test -p CRATE --test
//! integration NAME` runs one.
//!
//! virtual_camera_no_adapter.rs stays a binary of its own: it sets a process-wide environment
//! variable.

#[path = "../common/mod.rs"]
mod common;
mod virtual_bay_actuators;
mod virtual_bay_api;
mod virtual_bay_frame;
mod virtual_bay_sine;
mod virtual_camera_events;
mod virtual_camera_external;
mod virtual_camera_loop;
mod virtual_camera_pipeline;
mod virtual_plant_fmu;
