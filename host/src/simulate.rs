//! One entry point for a whole run, in the spirit of FMPy's `simulate_fmu(filename,
//! **options)`: [`simulate`] loads an FMU alone (columns named `VARIABLE`) or an SSP system
//! (`.ssd`/`.ssp`, columns `INSTANCE.VARIABLE`), applies the start values, and runs it with
//! the [`SimulateOptions`] (serde: a TOML or JSON table of the same names).
//!
//! Defaults: start time = the DefaultExperiment's startTime (of the FMU, or of the .ssd), else
//! 0; stop time = its stopTime, else start + 1 s; step = the FMU's stepSize, else 1/1024 s.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::cosim::{self, Naming, Outcome, Pace};
use crate::interlock::Limit;
use crate::pacing::OnOverrun;
use crate::realtime_rights::Request;
use crate::ssp;
use crate::system::System;

/// The communication step when neither the options nor the FMU give one [s].
pub const DEFAULT_STEP: f64 = 1.0 / 1024.0;

/// Options of [`simulate`]; every field may be left out.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimulateOptions {
    /// Start time [s].
    pub start_time: Option<f64>,
    /// Stop time [s].
    pub stop_time: Option<f64>,
    /// Communication step [s].
    pub step_size: Option<f64>,
    /// Parameter or input start values, applied in order: (`VARIABLE`, value as text) for an
    /// FMU, (`INSTANCE.VARIABLE`, value) for a system.
    pub start_values: Vec<(String, String)>,
    /// Jacobi coupling instead of Gauss-Seidel.
    pub jacobi: bool,
    /// Pace the steps to the wall clock (None: as fast as they go).
    pub realtime: Option<Realtime>,
    /// Interlocks on Real outputs, on top of the ranges the FMUs declare.
    pub limits: Vec<Limit>,
    /// Print the FMUs' warnings and errors to stderr as they come.
    pub echo_log: bool,
}

/// How a paced run is paced (crate::pacing, crate::realtime_rights).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Realtime {
    /// Real-time factor target: simulated / wall time.
    pub rtf: f64,
    pub on_overrun: OnOverrun,
    /// Spin this long before each deadline instead of sleeping to it [us]; None: the whole
    /// wait (the loop never sleeps; crate::cosim::paced resolves it).
    pub spin_us: Option<f64>,
    /// SCHED_FIFO priority of the loop thread.
    pub priority: Option<i32>,
    /// The CPU to pin the loop thread to.
    pub cpu: Option<usize>,
}

impl Default for Realtime {
    fn default() -> Realtime {
        Realtime {
            rtf: 1.0,
            on_overrun: OnOverrun::Continue,
            spin_us: None,
            priority: None,
            cpu: None,
        }
    }
}

impl Realtime {
    /// The engine's pacing of these options.
    pub fn pace(&self) -> Pace<'static> {
        Pace {
            rtf: self.rtf,
            on_overrun: self.on_overrun,
            spin_ns: self.spin_us.map(|us| (us * 1e3).round() as u64),
            rights: Request {
                priority: self.priority,
                cpu: self.cpu,
            },
            live: None,
        }
    }
}

/// Whether `path` names an SSP system (`.ssd` or `.ssp`) rather than an FMU.
fn is_system(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssd") || e.eq_ignore_ascii_case("ssp"))
}

/// Load `path` (an FMU or an SSP system), apply the start values and run it (module doc).
/// An error before the first step is `Err`; one while stepping is `Outcome::error`, with the
/// rows so far.
pub fn simulate(path: &Path, options: &SimulateOptions) -> Result<Outcome, String> {
    let system = is_system(path);
    let mut sys = if system {
        System::load(ssp::read(path)?)?
    } else {
        System::single(path)?
    };
    for (name, value) in &options.start_values {
        if system {
            sys.set_text(&format!("{name}={value}"))?;
        } else {
            sys.components[0]
                .set_text(name, value)
                .map_err(|e| format!("--set {name}={value}: {e}"))?;
        }
    }
    let step_default = if system {
        None
    } else {
        sys.components[0]
            .fmu
            .info
            .default_experiment
            .as_ref()
            .and_then(|d| d.step_size)
    };
    let start = options.start_time.or(sys.start_time).unwrap_or(0.0);
    let cfg = cosim::Config {
        start,
        stop: options.stop_time.or(sys.stop_time).unwrap_or(start + 1.0),
        step: options.step_size.or(step_default).unwrap_or(DEFAULT_STEP),
        jacobi: options.jacobi,
        pace: options.realtime.as_ref().map(Realtime::pace),
        naming: if system {
            Naming::Prefixed
        } else {
            Naming::Plain
        },
        echo_log: options.echo_log,
        progress: None,
        limits: &options.limits,
        step_timeout: None,
        on_hang: None,
    };
    cosim::run(&sys, &cfg)
}
