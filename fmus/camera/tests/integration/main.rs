//! The integration tests of this crate in one test binary (one link and one copy of the
//! dependencies' code for all of them): each file is a module. `cargo test -p CRATE --test
//! integration NAME` runs one.
//!
//! no_adapter.rs and display_terminated.rs stay binaries of their own: each sets a process-wide
//! environment variable or ends the display under the other tests.

mod calibration;
mod event_tracker;
mod raycast;
mod renderer;
mod validation;
