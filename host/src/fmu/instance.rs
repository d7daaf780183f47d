//! One FMI 2.0 co-simulation instance with a safe API (FMI 2.0 sections 2.1 and 4.2).
//!
//! Every call checks the returned fmi2Status: fmi2OK and fmi2Warning succeed, anything else
//! is a [`CallError`] naming the instance, the call and the status, with the FMU's last log
//! messages. After fmi2Fatal the instance is not called again, not even fmi2FreeInstance,
//! as the standard requires. Otherwise dropping it calls fmi2Terminate (when initialised and
//! not yet terminated) and fmi2FreeInstance.

use std::ffi::{c_void, CString};
use std::sync::Arc;

use super::c_strings;
use super::ffi::{self, CallbackFunctions, Component};
use super::logger::{self, CallLogger, FmiCall, LogRecord, LogSink};
use super::Fmu;
use crate::error::Error;

/// The C signatures of the fmi2Get* and fmi2Set* functions of element type `T`.
type GetFn<T> = unsafe extern "C" fn(Component, *const u32, usize, *mut T) -> ffi::Status;
type SetFn<T> = unsafe extern "C" fn(Component, *const u32, usize, *const T) -> ffi::Status;

/// A failed FMI call (FMI 2.0 or 3.0: the status names follow the call's prefix).
#[derive(Clone, Debug)]
pub struct CallError {
    pub instance: String,
    pub call: &'static str,
    pub status: ffi::Status,
    /// What went wrong when the status does not say it (an FMI 3.0 fmi3DoStep that returned
    /// OK but asks for what this master does not do).
    pub reason: Option<String>,
    pub log: Vec<LogRecord>,
}

impl std::fmt::Display for CallError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let status = if self.call.starts_with("fmi3") {
            super::fmi3_ffi::status_name(self.status)
        } else {
            ffi::status_name(self.status)
        };
        match &self.reason {
            Some(r) => write!(f, "{} for instance {:?}: {r}", self.call, self.instance)?,
            None => write!(
                f,
                "{} returned {status} for instance {:?}",
                self.call, self.instance
            )?,
        }
        if self.log.is_empty() {
            write!(f, " (the FMU logged nothing)")
        } else {
            write!(f, "; the FMU logged:")?;
            for r in &self.log {
                write!(f, "\n    {r}")?;
            }
            Ok(())
        }
    }
}

impl std::error::Error for CallError {}

/// Where an instance is in the co-simulation state machine (as far as Drop needs), FMI 2.0
/// and FMI 3.0 alike.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Phase {
    Instantiated,
    Initialized,
    Terminated,
    Fatal,
}

// The statuses the rules below read have the same numbers in FMI 2.0 and FMI 3.0.
const _: () = assert!(
    ffi::OK == super::fmi3_ffi::OK
        && ffi::WARNING == super::fmi3_ffi::WARNING
        && ffi::FATAL == super::fmi3_ffi::FATAL
);

impl Phase {
    /// The outcome of `call` returning `status`: OK and Warning succeed; anything else is a
    /// [`CallError`] with the messages `sink` kept, and after Fatal the phase is Fatal.
    pub(super) fn outcome(
        &mut self,
        instance: &str,
        call: &'static str,
        status: ffi::Status,
        sink: &LogSink,
    ) -> Result<(), CallError> {
        if status == ffi::OK || status == ffi::WARNING {
            return Ok(());
        }
        if status == ffi::FATAL {
            *self = Phase::Fatal;
        }
        Err(CallError {
            instance: instance.to_string(),
            call,
            status,
            reason: None,
            log: sink.drain(),
        })
    }

    /// No call of any kind after Fatal: the error `call` gets then.
    pub(super) fn alive(self, instance: &str, call: &'static str) -> Result<(), CallError> {
        if self == Phase::Fatal {
            Err(CallError {
                instance: instance.to_string(),
                call,
                status: ffi::FATAL,
                reason: None,
                log: vec![],
            })
        } else {
            Ok(())
        }
    }
}

/// A live FMI 2.0 CS instance.
pub struct Instance {
    comp: Component,
    pub name: String,
    phase: Phase,
    // The FMU may keep pointers to these for its lifetime: boxed, freed after fmi2FreeInstance.
    _callbacks: Box<CallbackFunctions>,
    sink: Box<LogSink>,
    /// The FMU's function table (valid while `fmu` holds its library).
    functions: ffi::Functions,
    pub fmu: Arc<Fmu>,
    /// The FMI call logger ([`Self::set_call_logger`]).
    calls: Option<CallLogger>,
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    extern "C" {
        fn calloc(n: usize, size: usize) -> *mut c_void;
    }
    // SAFETY: plain C calloc.
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn free_memory(p: *mut c_void) {
    extern "C" {
        fn free(p: *mut c_void);
    }
    // SAFETY: plain C free; the FMU passes back what `allocate` gave it (or null).
    unsafe { free(p) }
}

/// A text for the FMU's C API that holds a NUL character (it would end the C string).
#[derive(Debug)]
pub(super) struct NulInName(pub(super) String);

/// The error of an instantiation that failed before or in the instantiate call.
pub(super) fn instantiate_error(name: &str, call: &str, message: impl Into<String>) -> Error {
    Error::Call {
        instance: name.to_string(),
        call: call.to_string(),
        time: None,
        message: message.into(),
    }
}

/// `s` as a C string; `what` names it in the error.
pub(super) fn cstring(s: &str, what: &str) -> Result<CString, NulInName> {
    CString::new(s).map_err(|_| NulInName(format!("{what} {s:?} contains a NUL character")))
}

impl Instance {
    /// fmi2Instantiate as co-simulation, passing the GUID of modelDescription.xml (the FMU
    /// refuses a mismatch) and the resources URI. `echo_log` prints the FMU's warnings and
    /// errors to stderr as they come; `debug_logging` asks the FMU for all its messages.
    pub fn new(
        fmu: Arc<Fmu>,
        name: &str,
        echo_log: bool,
        debug_logging: bool,
    ) -> Result<Instance, Error> {
        let Some((description, &functions)) = fmu.fmi2() else {
            return Err(instantiate_error(
                name,
                "fmi2Instantiate",
                format!(
                    "{} is an FMI {} FMU, not FMI 2.0; instantiate it with its own version's API",
                    fmu.source.display(),
                    fmu.info.fmi_version
                ),
            ));
        };
        let guid = description.guid.clone();
        let sink = Box::new(LogSink::new(name, echo_log));
        let callbacks = Box::new(CallbackFunctions {
            logger: logger::c_logger(),
            allocate_memory: Some(allocate),
            free_memory: Some(free_memory),
            step_finished: None,
            component_environment: &*sink as *const LogSink as *mut c_void,
        });
        let nul = |e: NulInName| instantiate_error(name, "fmi2Instantiate", e.0);
        let c_name = cstring(name, "instance name").map_err(nul)?;
        let c_guid = cstring(&guid, "GUID").map_err(nul)?;
        let c_uri = cstring(&fmu.resource_uri(), "resource location").map_err(nul)?;
        // SAFETY: all pointers are valid NUL-terminated strings / a live callbacks struct that
        // outlives the instance (boxed in it).
        let comp = unsafe {
            (functions.instantiate)(
                c_name.as_ptr(),
                ffi::FMI2_COSIMULATION,
                c_guid.as_ptr(),
                c_uri.as_ptr(),
                &*callbacks,
                ffi::FMI2_FALSE,
                if debug_logging {
                    ffi::FMI2_TRUE
                } else {
                    ffi::FMI2_FALSE
                },
            )
        };
        if comp.is_null() {
            let log: Vec<String> = sink.drain().iter().map(|r| format!("\n    {r}")).collect();
            return Err(instantiate_error(name, "fmi2Instantiate", format!(
                "fmi2Instantiate of {:?} from {} returned NULL: the FMU refused to start (a GUID {} that does not match its binary, or an error it logged){}",
                name,
                fmu.source.display(),
                guid,
                if log.is_empty() { " (it logged nothing)".to_string() } else { format!("; it logged:{}", log.concat()) }
            )));
        }
        Ok(Instance {
            comp,
            name: name.to_string(),
            phase: Phase::Instantiated,
            _callbacks: callbacks,
            sink,
            functions,
            fmu,
            calls: None,
        })
    }

    fn check(&mut self, call: &'static str, status: ffi::Status) -> Result<(), CallError> {
        if let Some(log) = &self.calls {
            log(&FmiCall {
                instance: &self.name,
                call,
                status: ffi::status_name(status),
            });
        }
        self.phase.outcome(&self.name, call, status, &self.sink)
    }

    /// Report every checked FMI call of this instance to `logger` from now on (None: stop).
    pub fn set_call_logger(&mut self, logger: Option<CallLogger>) {
        self.calls = logger;
    }

    /// Messages the FMU logged since the last error (oldest first).
    pub fn log(&self) -> Vec<LogRecord> {
        self.sink.recent()
    }

    /// The messages logged so far, taken out of the sink (for hosts that call the raw API).
    pub(crate) fn take_log(&self) -> Vec<LogRecord> {
        self.sink.drain()
    }

    /// The fmi2Component, for calls this wrapper does not offer (the misuse check makes calls
    /// in states the safe API never reaches). The caller keeps the phase with [`Self::lost`].
    pub(crate) fn component(&self) -> Component {
        self.comp
    }

    /// The function table, for raw calls (the misuse check).
    pub(crate) fn functions(&self) -> &ffi::Functions {
        &self.functions
    }

    /// The FMU answered fmi2Fatal to a raw call: no call of any kind follows, not even
    /// fmi2FreeInstance.
    pub(crate) fn lost(&mut self) {
        self.phase = Phase::Fatal;
    }

    fn alive(&self, call: &'static str) -> Result<(), CallError> {
        self.phase.alive(&self.name, call)
    }

    /// fmi2SetupExperiment(tolerance undefined, start, stop if given).
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        self.alive("fmi2SetupExperiment")?;
        // SAFETY: live component.
        let s = unsafe {
            (self.functions.setup_experiment)(
                self.comp,
                ffi::FMI2_FALSE,
                0.0,
                start,
                if stop.is_some() {
                    ffi::FMI2_TRUE
                } else {
                    ffi::FMI2_FALSE
                },
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        self.alive("fmi2EnterInitializationMode")?;
        // SAFETY: live component.
        let s = unsafe { (self.functions.enter_initialization_mode)(self.comp) };
        self.check("fmi2EnterInitializationMode", s)
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        self.alive("fmi2ExitInitializationMode")?;
        // SAFETY: live component.
        let s = unsafe { (self.functions.exit_initialization_mode)(self.comp) };
        self.check("fmi2ExitInitializationMode", s)?;
        self.phase = Phase::Initialized;
        Ok(())
    }

    /// fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        self.alive("fmi2DoStep")?;
        // SAFETY: live component.
        let s = unsafe { (self.functions.do_step)(self.comp, t, h, ffi::FMI2_TRUE) };
        self.check("fmi2DoStep", s)
    }

    pub fn terminate(&mut self) -> Result<(), CallError> {
        self.alive("fmi2Terminate")?;
        // SAFETY: live component.
        let s = unsafe { (self.functions.terminate)(self.comp) };
        self.phase = Phase::Terminated;
        self.check("fmi2Terminate", s)
    }

    /// fmi2Get{Real,Integer,Boolean} `f` (named `call`) of `vrs` into `out`.
    fn get_values<T>(
        &mut self,
        call: &'static str,
        f: GetFn<T>,
        vrs: &[u32],
        out: &mut [T],
    ) -> Result<(), CallError> {
        assert_eq!(vrs.len(), out.len());
        self.alive(call)?;
        // SAFETY: both slices have vrs.len() elements of the type `f` writes.
        let s = unsafe { f(self.comp, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check(call, s)
    }

    /// fmi2Set{Real,Integer,Boolean} `f` (named `call`) of `vrs` to `values`.
    fn set_values<T>(
        &mut self,
        call: &'static str,
        f: SetFn<T>,
        vrs: &[u32],
        values: &[T],
    ) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        self.alive(call)?;
        // SAFETY: both slices have vrs.len() elements of the type `f` reads.
        let s = unsafe { f(self.comp, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check(call, s)
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), CallError> {
        self.get_values("fmi2GetReal", self.functions.get_real, vrs, out)
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        self.set_values("fmi2SetReal", self.functions.set_real, vrs, values)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), CallError> {
        self.get_values("fmi2GetInteger", self.functions.get_integer, vrs, out)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), CallError> {
        self.set_values("fmi2SetInteger", self.functions.set_integer, vrs, values)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), out.len());
        let mut small = [ffi::FMI2_FALSE; 16];
        let mut big = Vec::new();
        let raw: &mut [ffi::Boolean] = if vrs.len() <= 16 {
            &mut small[..vrs.len()]
        } else {
            big.resize(vrs.len(), ffi::FMI2_FALSE);
            &mut big
        };
        self.get_values("fmi2GetBoolean", self.functions.get_boolean, vrs, raw)?;
        for (o, r) in out.iter_mut().zip(raw.iter()) {
            *o = *r != ffi::FMI2_FALSE;
        }
        Ok(())
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        let mut small = [ffi::FMI2_FALSE; 16];
        let big: Vec<ffi::Boolean>;
        let raw: &[ffi::Boolean] = if values.len() <= 16 {
            for (r, &b) in small.iter_mut().zip(values) {
                *r = if b { ffi::FMI2_TRUE } else { ffi::FMI2_FALSE };
            }
            &small[..values.len()]
        } else {
            big = values
                .iter()
                .map(|&b| if b { ffi::FMI2_TRUE } else { ffi::FMI2_FALSE })
                .collect();
            &big
        };
        self.set_values("fmi2SetBoolean", self.functions.set_boolean, vrs, raw)
    }

    /// fmi2GetString; the FMU's strings are copied before the next call can invalidate them.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, CallError> {
        self.alive("fmi2GetString")?;
        let mut raw: Vec<ffi::FmiString> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: both buffers have vrs.len() elements.
        let s = unsafe {
            (self.functions.get_string)(self.comp, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr())
        };
        self.check("fmi2GetString", s)?;
        // SAFETY: the FMU returned NUL-terminated strings (or NULL), valid until its next call.
        Ok(unsafe { c_strings::read(&raw) })
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        self.alive("fmi2SetString")?;
        let owned = c_strings::owned(values);
        let ptrs = c_strings::pointers(&owned);
        // SAFETY: both buffers have vrs.len() elements; the strings live through the call.
        let s = unsafe {
            (self.functions.set_string)(self.comp, vrs.as_ptr(), vrs.len(), ptrs.as_ptr())
        };
        self.check("fmi2SetString", s)
    }

    /// Set one value of any type.
    pub fn set_value(&mut self, vr: u32, v: &super::Value) -> Result<(), CallError> {
        use super::Value;
        match v {
            Value::Real(x) => self.set_real(&[vr], &[*x]),
            Value::Integer(i) => self.set_integer(&[vr], &[*i]),
            Value::Boolean(b) => self.set_boolean(&[vr], &[*b]),
            Value::String(s) => self.set_string(&[vr], &[s.as_str()]),
            Value::Binary(_) => Err(self.no_binary(vr)),
        }
    }

    /// The error of a Binary value for `vr`: FMI 2.0 has no Binary type.
    pub(super) fn no_binary(&self, vr: u32) -> CallError {
        CallError {
            instance: self.name.clone(),
            call: "fmi2Set*",
            status: model_description::c_types::FMI2_ERROR,
            reason: None,
            log: vec![super::logger::LogRecord {
                status: model_description::c_types::FMI2_ERROR,
                category: "marths".into(),
                text: format!(
                    "value reference {vr} was given a Binary value, which FMI 2.0 has no type for; use the FMU's FMI 3.0 version"
                ),
            }],
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.phase == Phase::Fatal {
            return; // FMI 2.0: no call of any kind after fmi2Fatal
        }
        // SAFETY: live component, freed exactly once.
        unsafe {
            if self.phase == Phase::Initialized {
                (self.functions.terminate)(self.comp);
            }
            (self.functions.free_instance)(self.comp);
        }
    }
}
