//! marths-host: a generic FMI 2.0 and 3.0 co-simulation host. It loads co-simulation FMUs of
//! either version ([`fmu`]), reads an SSP 1.0 system ([`ssp`]) into a checked graph with its
//! execution order ([`system`]), steps it at a fixed communication step ([`cosim`]), records
//! every output ([`recording`]), stops at diverged outputs ([`divergence`]) and interlocks
//! ([`interlock`]), and paces a run to the wall clock ([`pacing`], [`monotonic_clock`],
//! [`realtime_rights`], [`deadline_report`]).
//!
//! [`simulate()`] runs an FMU or a system in one call, as FMPy's `simulate_fmu` does, with
//! [`SimulateOptions`]: start and stop time, step (default: the FMU's DefaultExperiment),
//! start values, the outputs to record and the output interval, a step callback (progress,
//! early stop), an FMI call logger, a wall-time timeout, interlocks, real-time pacing. A
//! host that changes parameters between runs loads a [`System`] once and calls
//! [`cosim::run`]. Every fallible call returns [`Error`]: match on its variant for the kind,
//! read its fields for the instance, variable, FMI call and time.
//!
//! # Example
//!
//! Run a system of three first-order lags (two in a feedback loop, one fed forward; the C FMU
//! and the .ssd of `tests/c_fmu`), record one output every 0.1 s, count the FMI calls and stop
//! at t = 0.5 s:
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # // build the C test FMU (tests/c_fmu/build.sh: cc and the project's .venv with fmpy)
//! # let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
//! # let dir = tempfile::tempdir()?;
//! # let built = std::process::Command::new(root.join("tests/c_fmu/build.sh"))
//! #     .arg(dir.path())
//! #     .status()?;
//! # assert!(built.success(), "tests/c_fmu/build.sh failed");
//! # std::fs::copy(root.join("tests/c_fmu/lag_loop.ssd"), dir.path().join("lag_loop.ssd"))?;
//! # let ssd = dir.path().join("lag_loop.ssd");
//! use std::ops::ControlFlow;
//! use std::sync::atomic::{AtomicUsize, Ordering};
//! use std::sync::Arc;
//!
//! use marths_host::{simulate, Error, SimulateOptions};
//!
//! let calls = Arc::new(AtomicUsize::new(0));
//! let counted = calls.clone();
//! let options = SimulateOptions {
//!     stop_time: Some(1.0),
//!     start_values: vec![("a.k".into(), "1.5".into())],
//!     output: Some(vec!["a.y".into(), "c.y".into()]),
//!     output_interval: Some(0.1),
//!     ..SimulateOptions::default()
//! }
//! .with_step_finished(|s| {
//!     if s.time >= 0.5 {
//!         ControlFlow::Break(())
//!     } else {
//!         ControlFlow::Continue(())
//!     }
//! })
//! .with_fmi_call_logger(move |_call| {
//!     counted.fetch_add(1, Ordering::Relaxed);
//! });
//! let outcome = simulate(&ssd, &options)?;
//! assert!(outcome.error.is_none() && outcome.stopped_early);
//! assert_eq!(outcome.step, 0.01); // the FMU's DefaultExperiment stepSize
//! assert_eq!(outcome.recording.columns, ["time", "a.y", "c.y"]);
//! assert_eq!(outcome.recording.column("time").unwrap().len(), 6); // t = 0, 0.1, ..., 0.5
//! assert!(calls.load(Ordering::Relaxed) > 3 * 50); // at least a doStep per instance and step
//!
//! // an error says what it is about in its fields
//! let bad = SimulateOptions {
//!     start_values: vec![("a.nope".into(), "1".into())],
//!     ..SimulateOptions::default()
//! };
//! match simulate(&ssd, &bad) {
//!     Err(Error::StartValue { instance, variable, .. }) => {
//!         assert_eq!((instance.as_deref(), variable.as_deref()), (Some("a"), Some("nope")));
//!     }
//!     other => panic!("expected a StartValue error, got {:?}", other.err()),
//! }
//! # Ok(())
//! # }
//! ```

pub mod cosim;
pub mod deadline_report;
pub mod divergence;
mod error;
pub mod execution_order;
pub mod fmu;
pub mod interlock;
pub mod monotonic_clock;
pub mod pacing;
pub mod realtime_rights;
pub mod recording;
pub mod recording_columns;
pub mod simulate;
pub mod spin_policy;
pub mod ssp;
pub mod ssp_pack;
pub mod system;
mod xml;

pub use cosim::Outcome;
pub use error::{Error, Result};
pub use interlock::Limit;
pub use recording::Recording;
pub use simulate::{simulate, FmiCallLogger, Realtime, SimulateOptions, StepFinished};
pub use system::System;
