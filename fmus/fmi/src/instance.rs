//! One FMU instance and the safe half of every fmi2* and fmi3* call: the state machine,
//! argument checks, the set rules (which causality and variability may be set in which state:
//! the same in FMI 2.0 and 3.0), initialization on demand, stepping and taking and restoring
//! [`Snapshot`]s. What differs between the versions is the instance's [`Version`]; the core
//! entries (`life_cycle.rs`, `values.rs`, `stepping.rs`, `fmu_state.rs`) only convert pointers.
//! Each call names itself (`name`, e.g. `fmi3DoStep`) for its messages.

use std::ffi::CString;
use std::sync::Arc;

use crate::c_types::{Fmi2Status, FMI2_DISCARD, FMI2_ERROR, FMI2_FATAL, FMI2_OK};
use crate::described::{Described, Settable};
use crate::model::{Context, Error, Model, Severity, Values};
use crate::snapshot::Snapshot;
use crate::state_machine::{Call, State};
use crate::variables::{Causality, Value, VarType};
use crate::version::Version;

/// An instance as the layer holds it behind the fmi2Component pointer.
pub struct Instance<M: Model> {
    pub(crate) d: Arc<Described>,
    /// The FMI version whose functions made and drive this instance.
    pub(crate) version: &'static Version,
    /// The model, built at initialization (None before).
    pub(crate) model: Option<M>,
    pub(crate) values: Values,
    pub(crate) state: State,
    pub(crate) ctx: Context,
    /// Current communication point.
    pub(crate) time: f64,
    /// Parameters or inputs changed since the last `Model::build` (before stepping).
    pub(crate) needs_init: bool,
    /// Buffers behind the pointers fmi2GetString/fmi3GetString returned (valid until the next
    /// call).
    pub(crate) strings: Vec<CString>,
    /// Buffers behind the pointers fmi3GetBinary returned (valid until the next call).
    pub(crate) binaries: Vec<Vec<u8>>,
    /// stopTime of the experiment, where one was given.
    pub(crate) stop: Option<f64>,
    pub(crate) last_step: Fmi2Status,
}

/// Result of a checked call: Err carries the status to return (already logged).
pub type CallResult<T = ()> = std::result::Result<T, Fmi2Status>;

fn status_of(e: &Error) -> Fmi2Status {
    match e.severity {
        Severity::Error | Severity::Discard => FMI2_ERROR,
        Severity::Fatal => FMI2_FATAL,
    }
}

impl<M: Model> Instance<M> {
    /// An instance with the table's start values and no model yet.
    pub fn new(d: Arc<Described>, ctx: Context, version: &'static Version) -> Self {
        Instance {
            model: None,
            values: Values::from_spec(&d.spec),
            d,
            version,
            state: State::Instantiated,
            ctx,
            time: 0.0,
            needs_init: true,
            strings: Vec::new(),
            binaries: Vec::new(),
            stop: None,
            last_step: FMI2_OK,
        }
    }

    /// The standard's name of the current state.
    pub fn state_name(&self) -> &'static str {
        (self.version.state_name)(self.state)
    }

    /// Status of the last fmi2DoStep (fmi2GetStatus, fmi2DoStepStatus).
    pub fn last_step_status(&self) -> Fmi2Status {
        self.last_step
    }
    /// The last communication point (fmi2GetRealStatus, fmi2LastSuccessfulTime).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Whether fmi2Terminate was called (fmi2GetBooleanStatus, fmi2Terminated).
    pub fn is_terminated(&self) -> bool {
        self.state == State::Terminated
    }

    /// Log an error and return fmi2Error (the instance stays in its state).
    pub fn error(&self, message: &str) -> Fmi2Status {
        self.ctx.logger.log_error(&self.ctx.instance_name, message);
        FMI2_ERROR
    }

    /// Log a model error; a fatal one moves the instance to the fatal state.
    fn model_error(&mut self, call: &str, e: &Error) -> Fmi2Status {
        let msg = format!("{call}: {}", e.message);
        if e.severity == Severity::Fatal {
            self.state = State::Fatal;
            self.ctx.logger.log_fatal(&self.ctx.instance_name, &msg);
        } else {
            self.ctx.logger.log_error(&self.ctx.instance_name, &msg);
        }
        status_of(e)
    }

    /// Refuse every call but freeing after a fatal error (fmi2Fatal / fmi3Fatal, logged).
    pub fn alive(&self, name: &str) -> CallResult {
        if self.state == State::Fatal {
            self.ctx.logger.log_fatal(
                &self.ctx.instance_name,
                &format!("{name}: the instance is in the fatal state; free it"),
            );
            return Err(FMI2_FATAL);
        }
        Ok(())
    }

    /// Check that `call` is legal in the current state; log which call in which state if not.
    pub fn allow(&self, call: Call, name: &str) -> CallResult {
        self.alive(name)?;
        if (self.version.legal)(call, self.state) {
            self.ctx
                .logger
                .log_ok(&self.ctx.instance_name, "logCalls", name);
            Ok(())
        } else {
            Err(self.error(&format!(
                "{name} is not allowed in state {} ({} co-simulation state machine)",
                self.state_name(),
                self.version.standard
            )))
        }
    }

    /// Look up a value reference of the expected type (logged if it is not one).
    fn check_var(&self, vr: u32, ty: VarType, name: &str) -> CallResult {
        lookup(&self.d, vr, ty, name)
            .map(|_| ())
            .map_err(|m| self.error(&m))
    }

    /// Build the model if parameters changed since it was last built.
    fn ensure_initialized(&mut self, name: &str) -> CallResult {
        if self.needs_init && matches!(self.state, State::InitializationMode) {
            match M::build(&mut self.values, &self.ctx) {
                Ok(m) => self.model = Some(m),
                Err(e) => return Err(self.model_error(name, &e)),
            }
            self.needs_init = false;
        }
        Ok(())
    }

    /// fmi2Get{Real,Integer,Boolean,String}: check that the call is legal and that every
    /// reference in `vrs` is a variable of type `ty`, initialize if needed, and return the
    /// values for the caller to read `vrs` from (no copy, no allocation).
    pub fn get(&mut self, vrs: &[u32], ty: VarType, name: &str) -> CallResult<&Values> {
        self.allow(Call::Get, name)?;
        for &vr in vrs {
            self.check_var(vr, ty, name)?;
        }
        self.ensure_initialized(name)?;
        Ok(&self.values)
    }

    /// fmi2Set*: check every value first (type, causality/variability vs state, finiteness,
    /// bounds), then apply all of them, so a refused call changes nothing. `value(k)` is the
    /// k-th value given (None if the host passed a NULL or non-UTF-8 string); it is called
    /// twice per value, to check and to apply, so the numeric paths allocate nothing.
    pub fn set(
        &mut self,
        vrs: &[u32],
        value: impl Fn(usize) -> Option<Value>,
        name: &str,
    ) -> CallResult {
        self.allow(Call::Set, name)?;
        for (k, &vr) in vrs.iter().enumerate() {
            let Some(value) = value(k) else {
                return Err(self.error(&format!("{name}: value {k} is NULL or not UTF-8")));
            };
            self.check_settable(vr, &value, name)?;
        }
        for (k, &vr) in vrs.iter().enumerate() {
            let value = value(k).expect("checked above");
            // a String parameter and its number (Var::number_of) are set together
            if matches!(value, Value::Integer(_) | Value::String(_)) {
                if let Some((other, v)) = self.d.partner_value(vr, &value) {
                    self.values.put(other, v);
                }
            }
            self.values.put(vr, value);
        }
        if matches!(self.state, State::Instantiated | State::InitializationMode) {
            self.needs_init = true;
        }
        Ok(())
    }

    /// The set rules for one value: the variable exists with the value's type, its
    /// causality/variability may be set in the current state, and a number is finite and
    /// within the declared [min, max].
    fn check_settable(&self, vr: u32, value: &Value, name: &str) -> CallResult {
        let a = lookup(&self.d, vr, value.var_type(), name).map_err(|m| self.error(&m))?;
        // the full variable only words a refusal
        let var = || self.d.var(vr).expect("looked up");
        let in_state = match a.settable {
            Settable::Always => true,
            Settable::BeforeInit => {
                matches!(self.state, State::Instantiated | State::InitializationMode)
            }
            Settable::Never => false,
        };
        if !in_state {
            let v = var();
            let why = match v.causality {
                Causality::Parameter => {
                    "a fixed parameter can only be set before initialization ends"
                }
                Causality::Output => "it is an output, computed by the FMU",
                Causality::CalculatedParameter => "it is a calculated parameter",
                _ => "it is not an input or a parameter",
            };
            return Err(self.error(&format!(
                "{name}: cannot set {:?} (value reference {vr}) in state {}: {why}",
                v.name,
                self.state_name()
            )));
        }
        let x = match value {
            Value::Real(x) => *x,
            Value::Integer(i) => f64::from(*i),
            Value::Binary(b) => {
                let v = var();
                return match v.max_size {
                    Some(max) if b.len() > max => Err(self.error(&format!(
                        "{name}: {} bytes for {:?} (value reference {vr}) exceed its maxSize of {max}",
                        b.len(),
                        v.name
                    ))),
                    _ => Ok(()),
                };
            }
            _ => return Ok(()),
        };
        if !x.is_finite() {
            return Err(self.error(&format!(
                "{name}: {x} for {:?} rejected: values must be finite numbers",
                var().name
            )));
        }
        if x < a.min || x > a.max {
            return Err(self.error(&format!(
                "{name}: {x} for {:?} is outside [{}, {}]",
                var().name,
                a.min,
                a.max
            )));
        }
        Ok(())
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        self.allow(Call::SetupExperiment, "fmi2SetupExperiment")?;
        self.set_experiment(start, stop, "fmi2SetupExperiment")
    }

    /// The experiment's start and stop time (fmi2SetupExperiment, fmi3EnterInitializationMode).
    fn set_experiment(&mut self, start: f64, stop: Option<f64>, name: &str) -> CallResult {
        if !start.is_finite() || stop.is_some_and(|s| !s.is_finite() || s < start) {
            return Err(self.error(&format!(
                "{name}: startTime {start} / stopTime {stop:?} must be finite with stop >= start"
            )));
        }
        self.time = start;
        self.ctx.start_time = start;
        self.stop = stop;
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization(&mut self, name: &str) -> CallResult {
        self.allow(Call::EnterInitializationMode, name)?;
        self.state = State::InitializationMode;
        self.needs_init = true;
        Ok(())
    }

    /// fmi3EnterInitializationMode: the experiment's times and initialization in one call.
    pub fn enter_initialization_at(
        &mut self,
        start: f64,
        stop: Option<f64>,
        name: &str,
    ) -> CallResult {
        self.allow(Call::EnterInitializationMode, name)?;
        self.set_experiment(start, stop, name)?;
        self.enter_initialization(name)
    }

    /// fmi2ExitInitializationMode: the model is initialized with the final parameters.
    pub fn exit_initialization(&mut self, name: &str) -> CallResult {
        self.allow(Call::ExitInitializationMode, name)?;
        self.ensure_initialized(name)?;
        self.state = State::StepComplete;
        Ok(())
    }

    /// fmi2DoStep / fmi3DoStep from `t` by `h`.
    pub fn do_step(&mut self, t: f64, h: f64, name: &str) -> CallResult {
        self.allow(Call::DoStep, name)?;
        let max = self.d.spec.max_step;
        if !h.is_finite() || h <= 0.0 || h > max || t + h <= t {
            return Err(self.error(&format!(
                "{name}: communicationStepSize {h} must be positive, finite, at most {max} s \
                 and large enough to advance time {t}"
            )));
        }
        if !t.is_finite() || (t - self.time).abs() > 1e-9 * (1.0 + self.time.abs()) {
            return Err(self.error(&format!(
                "{name}: currentCommunicationPoint {t} is not the last communication point \
                 {}; steps must follow each other (or restore an FMU state first)",
                self.time
            )));
        }
        if let Some(stop) = self.stop.filter(|_| self.version.stop_time_binds) {
            if t + h > stop + 1e-9 * (1.0 + stop.abs()) {
                return Err(self.error(&format!(
                    "{name}: the step from {t} s by {h} s passes stopTime {stop} s of \
                     EnterInitializationMode; stop at stopTime or pass a later one"
                )));
            }
        }
        let Some(model) = self.model.as_mut() else {
            // the state machine allows a step only after initialization built the model
            return Err(self.error(&format!(
                "{name}: no model is built (internal error of the FMI layer); reset the instance"
            )));
        };
        match model.do_step(&mut self.values, t, h, &self.ctx) {
            Ok(()) => {
                self.time = t + h;
                self.last_step = FMI2_OK;
                Ok(())
            }
            Err(e) if e.severity == Severity::Discard => {
                self.ctx.logger.log_discard(
                    &self.ctx.instance_name,
                    &format!("{name} at t = {t} s: {}", e.message),
                );
                if let Some(s) = self.version.after_discard {
                    self.state = s;
                }
                self.last_step = FMI2_DISCARD;
                Err(FMI2_DISCARD)
            }
            Err(e) => {
                let s = self.model_error(&format!("{name} at t = {t} s"), &e);
                if self.state != State::Fatal {
                    self.state = State::Error;
                }
                self.last_step = s;
                Err(s)
            }
        }
    }

    /// fmi2Terminate / fmi3Terminate.
    pub fn terminate(&mut self, name: &str) -> CallResult {
        self.allow(Call::Terminate, name)?;
        self.state = State::Terminated;
        Ok(())
    }

    /// fmi2Reset / fmi3Reset: no model and the start values, as after instantiation.
    pub fn reset(&mut self, name: &str) -> CallResult {
        self.allow(Call::Reset, name)?;
        self.model = None;
        self.values = Values::from_spec(&self.d.spec);
        self.state = State::Instantiated;
        self.time = 0.0;
        self.ctx.start_time = 0.0;
        self.stop = None;
        self.needs_init = true;
        Ok(())
    }

    /// The identifier of the description that snapshots of this instance carry.
    pub fn id(&self) -> &str {
        (self.version.id)(&self.d)
    }

    /// Why a snapshot of another FMU (or FMI version) is refused.
    pub fn foreign_state(&self, name: &str) -> Fmi2Status {
        self.error(&format!(
            "{name}: the state belongs to another FMU ({} differs)",
            self.version.id_name
        ))
    }

    /// fmi2GetFMUstate / fmi3GetFMUState: a snapshot of everything that changes.
    pub fn snapshot(&self, name: &str) -> CallResult<Snapshot> {
        self.allow(Call::GetFmuState, name)?;
        let model = self
            .model
            .as_ref()
            .map(M::save_state)
            .transpose()
            .map_err(|e| self.error(&format!("{name}: {e}")))?;
        Ok(Snapshot {
            guid: self.id().to_string(),
            state: self.state,
            time: self.time,
            start_time: self.ctx.start_time,
            stop: self.stop,
            needs_init: self.needs_init,
            values: self.values.clone(),
            model,
        })
    }

    /// fmi2SetFMUstate / fmi3SetFMUState: restore a snapshot of this FMU (also one made by
    /// another instance).
    pub fn restore(&mut self, s: &Snapshot, name: &str) -> CallResult {
        self.allow(Call::SetFmuState, name)?;
        if s.guid != self.id() {
            return Err(self.foreign_state(name));
        }
        self.model = match &s.model {
            Some(bytes) => match M::load_state(bytes, self.model.take(), &self.ctx) {
                Ok(m) => Some(m),
                Err(e) => return Err(self.model_error(name, &e)),
            },
            None => None,
        };
        self.values = s.values.clone();
        self.state = s.state;
        self.time = s.time;
        self.ctx.start_time = s.start_time;
        self.stop = s.stop;
        self.needs_init = s.needs_init;
        Ok(())
    }
}

/// The variable `vr` if it exists and has type `ty`, else the message saying why not.
/// The access record of `vr` if it is a variable of type `ty`, else the error naming why.
#[inline]
fn lookup<'a>(
    d: &'a Described,
    vr: u32,
    ty: VarType,
    name: &str,
) -> Result<&'a crate::described::Access, String> {
    match d.access(vr) {
        Some(a) if a.ty == ty => Ok(a),
        _ => Err(not_a_variable_of(d, vr, ty, name)),
    }
}

/// Why `vr` is not a variable of type `ty` (the full variable is read only here).
#[cold]
fn not_a_variable_of(d: &Described, vr: u32, ty: VarType, name: &str) -> String {
    match d.var(vr) {
        Some(v) => format!(
            "{name}: value reference {vr} ({:?}) is {:?}, not {ty:?}",
            v.name, v.ty
        ),
        None => format!("{name}: unknown value reference {vr}"),
    }
}
