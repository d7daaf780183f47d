//! The integration tests of this crate in one test binary (one link and one copy of the
//! dependencies' code for all of them): each file is a module. `cargo test -p CRATE --test
//! integration NAME` runs one.

#[path = "../common/mod.rs"]
mod common;
mod modal_form;
mod oracle;
mod substructuring;
