//! The safe side of the layer: what an FMU crate implements ([`Model`]) and what it is given
//! ([`Values`], [`Context`]). No `unsafe` and no FMI C types appear here.
//!
//! Life cycle as the layer drives it (FMI 2.0 co-simulation; FMI 3.0 the same with
//! fmi3InstantiateCoSimulation, fmi3EnterInitializationMode carrying the experiment's times,
//! Step Mode, and a discarded step leaving the FMU in Step Mode); the layer owns it, so a model
//! exists only built and has no state of "not initialized yet":
//! - `fmi2Instantiate`: the layer fills [`Values`] with start values; there is no model yet.
//! - `fmi2Set*` while instantiated / in initialization mode writes parameters and inputs.
//! - The first `fmi2Get*` in initialization mode and `fmi2ExitInitializationMode` call
//!   [`Model::build`] (again, if something was set since): read the parameters, build the
//!   model, write the initial outputs. An `Err` here is the clear error at initialization.
//! - `fmi2DoStep(t, h)` -> [`Model::do_step`]: advance from `t` to `t + h`, write outputs.
//! - `fmi2GetFMUstate`/`fmi2SerializeFMUstate` -> [`Model::save_state`] (the layer stores the
//!   [`Values`] itself, the experiment's start and stop time, and that no model is built
//!   before initialization: FMI 2.0 allows the call in the instantiated state); restore ->
//!   [`Model::load_state`], also into a fresh instance.
//! - `fmi2Reset` drops the model.

use std::path::PathBuf;

use crate::handles::{Bin, Bool, Handle, Int, Real, Str};
use crate::variables::{Value, Var};

/// Static description of an FMU: what modelDescription.xml says about it.
#[derive(Clone, Debug)]
pub struct FmuSpec {
    /// `modelName` attribute.
    pub model_name: String,
    /// `modelIdentifier`: the binary's file name without extension.
    pub model_identifier: String,
    pub description: String,
    pub version: String,
    /// All variables; value references must be 0..n, each once.
    pub variables: Vec<Var>,
    /// `canHandleVariableCommunicationStepSize`.
    pub variable_step: bool,
    /// DefaultExperiment: start, stop, step (stepSize defaults to 1/1024).
    pub default_start: f64,
    pub default_stop: f64,
    pub default_step: f64,
    /// Largest communication step accepted by fmi2DoStep [s]; longer ones are an error.
    pub max_step: f64,
}

impl FmuSpec {
    /// A spec with the suite's defaults: version 0.1, variable step allowed,
    /// DefaultExperiment 0..10 s with stepSize 1/1024 s.
    pub fn new(model_identifier: &str, description: &str, variables: Vec<Var>) -> FmuSpec {
        FmuSpec {
            model_name: model_identifier.to_string(),
            model_identifier: model_identifier.to_string(),
            description: description.to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            variables,
            variable_step: true,
            default_start: 0.0,
            default_stop: 10.0,
            default_step: 1.0 / 1024.0,
            max_step: 3600.0,
        }
    }
}

/// How bad an error is: `Error` leaves the instance resettable, `Fatal` does not; `Discard`
/// (from `do_step` only) says the step cannot be taken as asked: fmi2Discard, the instance goes
/// to stepFailed (FMI 2.0: the host may read the outputs, terminate, reset or restore a state;
/// FMI 3.0: fmi3Discard, the FMU stays in Step Mode at the start of the step).
/// A `Discard` from any other call is an fmi2Error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    Error,
    Fatal,
    Discard,
}

/// An error a model returns; the layer logs `message` and returns fmi2Error / fmi2Fatal.
/// Messages name the cause and the remedy ("record file X: line 3 is not a number; ...").
#[derive(Clone, Debug, PartialEq)]
pub struct Error {
    pub severity: Severity,
    pub message: String,
}

impl Error {
    /// An fmi2Error with this message.
    pub fn new(message: impl Into<String>) -> Error {
        Error {
            severity: Severity::Error,
            message: message.into(),
        }
    }
    /// An fmi2Discard from `do_step` with this message (the step was not taken).
    pub fn discard(message: impl Into<String>) -> Error {
        Error {
            severity: Severity::Discard,
            message: message.into(),
        }
    }
    /// An fmi2Fatal with this message (the instance cannot be used again).
    pub fn fatal(message: impl Into<String>) -> Error {
        Error {
            severity: Severity::Fatal,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}
impl std::error::Error for Error {}
impl From<String> for Error {
    fn from(m: String) -> Error {
        Error::new(m)
    }
}
impl From<&str> for Error {
    fn from(m: &str) -> Error {
        Error::new(m)
    }
}

/// Result of a model call.
pub type Result<T> = std::result::Result<T, Error>;

/// Current values of all variables, indexed by value reference and read and written through
/// the typed handles of [`variables!`](crate::variables). The table the values come from is
/// declared with the same handles, so a typed accessor finds its type; a handle of another FMU
/// is a programming error of the model (a panic, which the layer's guard turns into fmi2Error).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Values {
    values: Vec<Value>,
}

impl Values {
    /// Start values of a table (zero of the type where none is given).
    pub fn from_spec(spec: &FmuSpec) -> Values {
        let mut values = vec![Value::Real(0.0); spec.variables.len()];
        for v in &spec.variables {
            values[v.vr as usize] = v.start.clone().unwrap_or_else(|| Value::zero(v.ty));
        }
        Values { values }
    }
    /// The raw value of `vr` (any type), or None if there is no such variable.
    pub fn get(&self, vr: u32) -> Option<&Value> {
        self.values.get(vr as usize)
    }
    /// Replace the raw value of `vr`; the caller (the layer) has checked type and causality.
    pub fn put(&mut self, vr: u32, v: Value) {
        self.values[vr as usize] = v;
    }
    #[cold]
    fn wrong_type<H: Handle>(&self, h: H) -> ! {
        let have = self.values.get(h.vr() as usize).map(Value::var_type);
        panic!(
            "variable {:?} (value reference {}) is {have:?} in this table, not {:?}: a handle of another FMU",
            h.name(),
            h.vr(),
            H::TYPE
        )
    }
    /// The Real value of `h`.
    pub fn real(&self, h: Real) -> f64 {
        match self.values.get(h.vr() as usize) {
            Some(Value::Real(x)) => *x,
            _ => self.wrong_type(h),
        }
    }
    /// The Integer value of `h`.
    pub fn integer(&self, h: Int) -> i32 {
        match self.values.get(h.vr() as usize) {
            Some(Value::Integer(x)) => *x,
            _ => self.wrong_type(h),
        }
    }
    /// The Boolean value of `h`.
    pub fn boolean(&self, h: Bool) -> bool {
        match self.values.get(h.vr() as usize) {
            Some(Value::Boolean(x)) => *x,
            _ => self.wrong_type(h),
        }
    }
    /// The String value of `h`.
    pub fn string(&self, h: Str) -> &str {
        match self.values.get(h.vr() as usize) {
            Some(Value::String(x)) => x,
            _ => self.wrong_type(h),
        }
    }
    /// The Binary value of `h` (FMI 3.0; empty until the host or the model writes one).
    pub fn binary(&self, h: Bin) -> &[u8] {
        match self.values.get(h.vr() as usize) {
            Some(Value::Binary(x)) => x,
            _ => self.wrong_type(h),
        }
    }
    fn write<H: Handle>(&mut self, h: H, v: Value) {
        match self.values.get_mut(h.vr() as usize) {
            Some(slot) if slot.var_type() == H::TYPE => *slot = v,
            _ => self.wrong_type(h),
        }
    }
    /// Write a Real (outputs and locals are written by the model this way).
    pub fn set_real(&mut self, h: Real, x: f64) {
        self.write(h, Value::Real(x));
    }
    /// Write an Integer.
    pub fn set_integer(&mut self, h: Int, x: i32) {
        self.write(h, Value::Integer(x));
    }
    /// Write a Boolean.
    pub fn set_boolean(&mut self, h: Bool, x: bool) {
        self.write(h, Value::Boolean(x));
    }
    /// Write a String.
    pub fn set_string(&mut self, h: Str, x: &str) {
        self.write(h, Value::String(x.to_string()));
    }
    /// Write a Binary, reusing the stored buffer (a camera frame each step allocates nothing).
    pub fn set_binary(&mut self, h: Bin, x: &[u8]) {
        match self.values.get_mut(h.vr() as usize) {
            Some(Value::Binary(slot)) => {
                slot.clear();
                slot.extend_from_slice(x);
            }
            _ => self.wrong_type(h),
        }
    }
    /// Check that the inputs `inputs` are finite numbers; the error names the first that is
    /// not (a connected FMU produced it).
    pub fn finite(&self, inputs: &[Real]) -> Result<()> {
        for &h in inputs {
            let v = self.real(h);
            if !v.is_finite() {
                return Err(Error::new(format!(
                    "input {} = {v} is not a finite number; check the FMU connected to it",
                    h.name()
                )));
            }
        }
        Ok(())
    }
}

/// What a model may use of its environment: instance name, resources directory, experiment
/// start time, and the host's logger.
pub struct Context {
    pub instance_name: String,
    /// `resources/` of the unpacked FMU, from fmuResourceLocation (None if the host gave none).
    pub resource_dir: Option<PathBuf>,
    /// tStart of fmi2SetupExperiment (0 if it was not called).
    pub start_time: f64,
    pub(crate) logger: crate::logger::Logger,
}

impl Context {
    /// A context without a host logger (messages are dropped): for tests and for using a model
    /// as a library outside an FMI host.
    pub fn new(instance_name: &str, resource_dir: Option<PathBuf>) -> Context {
        Context {
            instance_name: instance_name.to_string(),
            resource_dir,
            start_time: 0.0,
            logger: crate::logger::Logger::default(),
        }
    }

    /// Log an informational message (category `logInfo`), shown if debug logging is on.
    pub fn log_info(&self, message: &str) {
        self.logger.log_ok(&self.instance_name, "logInfo", message);
    }
    /// Log a warning (fmi2Warning, category `logWarning`); always passed to the host.
    pub fn log_warning(&self, message: &str) {
        self.logger
            .log_warning(&self.instance_name, "logWarning", message);
    }
}

/// What an FMU crate implements once; `export_fmu!(Type)` emits the FMI 2.0 and FMI 3.0 C ABI
/// for it.
/// `Self` is the model as built from its parameters: the layer holds none before
/// initialization and one after, so a model never sees a call out of order.
pub trait Model: Sized + Send + 'static {
    /// The variable table and identity of the FMU (called once; the layer caches it).
    fn spec() -> FmuSpec;
    /// Read the parameters (and inputs) from `vars`, build the model, write its initial
    /// outputs. Called at the end of initialization (and before outputs are read during it;
    /// again if something was set since).
    fn build(vars: &mut Values, ctx: &Context) -> Result<Self>;
    /// Advance from communication point `time` by `step` (> 0) and write the outputs.
    fn do_step(&mut self, vars: &mut Values, time: f64, step: f64, ctx: &Context) -> Result<()>;
    /// The model's internal state as bytes without pointers ([`crate::state::encode`]).
    fn save_state(&self) -> Result<Vec<u8>>;
    /// The model of bytes from `save_state` (possibly of another instance of the same FMU).
    /// `previous` is this instance's model before the restore, if one was built: resources
    /// that are not part of the state (a GPU device) may be taken from it.
    fn load_state(bytes: &[u8], previous: Option<Self>, ctx: &Context) -> Result<Self>;
}
