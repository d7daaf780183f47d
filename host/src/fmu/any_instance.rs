//! A co-simulation instance of either FMI version, so that one engine (crate::cosim) runs
//! FMI 2.0 and FMI 3.0 FMUs, mixed in one system. Each call goes to the version's own
//! wrapper ([`Instance`], [`Instance3`]); where the versions differ:
//! - FMI 2.0 fmi2SetupExperiment takes start and stop time, FMI 3.0 takes them in
//!   fmi3EnterInitializationMode: [`AnyInstance::setup_experiment`] calls the former or keeps
//!   them for the latter;
//! - Binary exists in FMI 3.0 only: an FMI 2.0 instance refuses Binary get/set (its view has
//!   no Binary variable, so a system never asks).

use std::sync::Arc;

use super::instance::CallError;
use super::logger::LogRecord;
use super::{Fmu, Instance, Instance3, Value};

/// An instance of an FMI 2.0 or an FMI 3.0 co-simulation FMU.
pub enum AnyInstance {
    Fmi2(Instance),
    Fmi3(Instance3),
}

/// Forward a call to the instance of either version.
macro_rules! both {
    ($self:ident, $i:ident => $e:expr) => {
        match $self {
            AnyInstance::Fmi2($i) => $e,
            AnyInstance::Fmi3($i) => $e,
        }
    };
}

impl AnyInstance {
    /// Instantiate `fmu` as co-simulation with its version's API (see [`Instance::new`]).
    pub fn new(
        fmu: Arc<Fmu>,
        name: &str,
        echo_log: bool,
        debug_logging: bool,
    ) -> Result<AnyInstance, crate::Error> {
        Ok(if fmu.is_fmi3() {
            AnyInstance::Fmi3(Instance3::new(fmu, name, echo_log, debug_logging)?)
        } else {
            AnyInstance::Fmi2(Instance::new(fmu, name, echo_log, debug_logging)?)
        })
    }

    /// Report every checked FMI call of this instance to `logger` (None: stop).
    pub fn set_call_logger(&mut self, logger: Option<super::logger::CallLogger>) {
        both!(self, i => i.set_call_logger(logger))
    }

    /// Whether this is an FMI 3.0 instance.
    pub fn is_fmi3(&self) -> bool {
        matches!(self, AnyInstance::Fmi3(_))
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        both!(self, i => &i.name)
    }

    /// The FMU it was instantiated from.
    pub fn fmu(&self) -> &Arc<Fmu> {
        both!(self, i => &i.fmu)
    }

    /// Messages the FMU logged since the last error (oldest first).
    pub fn log(&self) -> Vec<LogRecord> {
        both!(self, i => i.log())
    }

    /// Start and stop time of the experiment (module doc).
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        match self {
            AnyInstance::Fmi2(i) => i.setup_experiment(start, stop),
            AnyInstance::Fmi3(i) => {
                i.setup_experiment(start, stop);
                Ok(())
            }
        }
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        both!(self, i => i.enter_initialization_mode())
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        both!(self, i => i.exit_initialization_mode())
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        both!(self, i => i.do_step(t, h))
    }

    pub fn terminate(&mut self) -> Result<(), CallError> {
        both!(self, i => i.terminate())
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), CallError> {
        both!(self, i => i.get_real(vrs, out))
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        both!(self, i => i.set_real(vrs, values))
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), CallError> {
        both!(self, i => i.get_integer(vrs, out))
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), CallError> {
        both!(self, i => i.set_integer(vrs, values))
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), CallError> {
        both!(self, i => i.get_boolean(vrs, out))
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), CallError> {
        both!(self, i => i.set_boolean(vrs, values))
    }

    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, CallError> {
        both!(self, i => i.get_string(vrs))
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), CallError> {
        both!(self, i => i.set_string(vrs, values))
    }

    /// fmi3GetBinary (module doc: an FMI 2.0 instance refuses).
    pub fn get_binary(&mut self, vrs: &[u32], out: &mut [Vec<u8>]) -> Result<(), CallError> {
        match self {
            AnyInstance::Fmi2(i) => Err(i.no_binary(vrs.first().copied().unwrap_or_default())),
            AnyInstance::Fmi3(i) => i.get_binary(vrs, out),
        }
    }

    /// fmi3SetBinary (module doc: an FMI 2.0 instance refuses).
    pub fn set_binary(&mut self, vrs: &[u32], values: &[&[u8]]) -> Result<(), CallError> {
        match self {
            AnyInstance::Fmi2(i) => Err(i.no_binary(vrs.first().copied().unwrap_or_default())),
            AnyInstance::Fmi3(i) => i.set_binary(vrs, values),
        }
    }

    /// Set one value of any type.
    pub fn set_value(&mut self, vr: u32, v: &Value) -> Result<(), CallError> {
        both!(self, i => i.set_value(vr, v))
    }
}
