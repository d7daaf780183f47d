//! Benchmark models shared by the marths FMUs and the master: FMI-free, plain Rust.
//! Each module implements one part of the v-maRTHS benchmark and states its equations in its
//! own doc comment.

pub mod criteria;
pub mod data;
pub mod force_model;
pub mod ground_motion;
pub mod hold_simulator;
pub mod identified_plant;
pub mod lti;
pub mod mat5;
pub mod noise;
pub mod portable_math;
pub mod sample_clock;
pub mod transform;
pub mod vector;
