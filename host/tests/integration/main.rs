//! The integration tests of this crate in one test binary (one link and one copy of the
//! dependencies' code for all of them): each file is a module. `cargo test -p CRATE --test
//! integration NAME` runs one.

mod fmi3_oscillator;
mod lag_fmu;
