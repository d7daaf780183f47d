//! One FMI 3.0 co-simulation instance with a safe API (FMI 3.0 sections 2.3 and 4).
//!
//! As the FMI 2.0 [`Instance`](super::Instance): every call checks the returned fmi3Status
//! (fmi3OK and fmi3Warning succeed, anything else is a [`CallError`] with the FMU's last log
//! messages); after fmi3Fatal no call follows, not even fmi3FreeInstance; dropping the
//! instance calls fmi3Terminate (when initialised and not yet terminated) and
//! fmi3FreeInstance.
//!
//! The master has no event mode, no clocks and no intermediate update: it instantiates with
//! eventModeUsed = false, earlyReturnAllowed = false and no callback but the logger, and
//! fmi3DoStep answering eventHandlingNeeded = true or earlyReturn = true is an error. An
//! FMU that sets terminateSimulation = true ends the run: that, too, comes back as a
//! [`CallError`] whose reason says so. resourcePath is the unpacked `resources/` directory as
//! a plain path ending in a separator (FMI 3.0 section 2.3.1; not a URI as in FMI 2.0).

use std::ffi::c_void;
use std::sync::Arc;

use super::c_strings;
use super::fmi3_ffi::{self as ffi, Functions};
use super::instance::{cstring, instantiate_error, CallError, NulInName, Phase};
use super::logger::{self, CallLogger, FmiCall, LogRecord, LogSink};
use super::{Fmu, Value};
use crate::error::Error;

/// The C signatures of the scalar fmi3Get* and fmi3Set* functions of element type `T`.
type GetFn<T> =
    unsafe extern "C" fn(ffi::Instance, *const u32, usize, *mut T, usize) -> ffi::Status;
type SetFn<T> =
    unsafe extern "C" fn(ffi::Instance, *const u32, usize, *const T, usize) -> ffi::Status;

/// An FMU state taken with [`Instance3::get_fmu_state`]; give it back with
/// [`Instance3::free_fmu_state`] (the FMU owns its memory).
#[derive(Debug)]
pub struct FmuState(ffi::FmuState);

/// A live FMI 3.0 CS instance.
pub struct Instance3 {
    inst: ffi::Instance,
    pub name: String,
    phase: Phase,
    // The FMU keeps this pointer for its lifetime: boxed, freed after fmi3FreeInstance.
    sink: Box<LogSink>,
    functions: Functions,
    /// Start and stop time for fmi3EnterInitializationMode ([`Self::setup_experiment`]).
    experiment: (f64, Option<f64>),
    pub fmu: Arc<Fmu>,
    /// The FMI call logger ([`Self::set_call_logger`]).
    calls: Option<CallLogger>,
}

/// Up to 16 values on the stack, more on the heap (no allocation for the usual few).
enum Buf<T: Copy> {
    Small([T; 16], usize),
    Big(Vec<T>),
}

impl<T: Copy> Buf<T> {
    fn new(n: usize, zero: T) -> Buf<T> {
        if n <= 16 {
            Buf::Small([zero; 16], n)
        } else {
            Buf::Big(vec![zero; n])
        }
    }
    fn as_mut(&mut self) -> &mut [T] {
        match self {
            Buf::Small(a, n) => &mut a[..*n],
            Buf::Big(v) => v,
        }
    }
}

impl Instance3 {
    /// fmi3InstantiateCoSimulation with the instantiationToken of modelDescription.xml (the
    /// FMU refuses a mismatch) and the resources directory. `echo_log` prints the FMU's
    /// warnings and errors to stderr as they come; `debug_logging` asks for all its messages.
    pub fn new(
        fmu: Arc<Fmu>,
        name: &str,
        echo_log: bool,
        debug_logging: bool,
    ) -> Result<Instance3, Error> {
        let Some(functions) = fmu.fmi3_functions() else {
            return Err(instantiate_error(
                name,
                "fmi3InstantiateCoSimulation",
                format!(
                    "{} is an FMI {} FMU, not FMI 3.0; instantiate it with its own version's API",
                    fmu.source.display(),
                    fmu.info.fmi_version
                ),
            ));
        };
        let sink = Box::new(LogSink::new(name, echo_log));
        let nul = |e: NulInName| instantiate_error(name, "fmi3InstantiateCoSimulation", e.0);
        let c_name = cstring(name, "instance name").map_err(nul)?;
        let c_token = cstring(&fmu.info.token, "instantiationToken").map_err(nul)?;
        let c_path = cstring(&fmu.resource_path(), "resource path").map_err(nul)?;
        // SAFETY: valid NUL-terminated strings; the sink outlives the instance (boxed in it);
        // no required intermediate variables (a null array of length 0).
        let inst = unsafe {
            (functions.instantiate_co_simulation)(
                c_name.as_ptr(),
                c_token.as_ptr(),
                c_path.as_ptr(),
                false,
                debug_logging,
                false,
                false,
                std::ptr::null(),
                0,
                &*sink as *const LogSink as *mut c_void,
                Some(logger::fmi3_logger),
                None,
            )
        };
        if inst.is_null() {
            let log: Vec<String> = sink.drain().iter().map(|r| format!("\n    {r}")).collect();
            return Err(instantiate_error(name, "fmi3InstantiateCoSimulation", format!(
                "fmi3InstantiateCoSimulation of {:?} from {} returned NULL: the FMU refused to start (an instantiationToken {} that does not match its binary, or an error it logged){}",
                name,
                fmu.source.display(),
                fmu.info.token,
                if log.is_empty() { " (it logged nothing)".to_string() } else { format!("; it logged:{}", log.concat()) }
            )));
        }
        Ok(Instance3 {
            inst,
            name: name.to_string(),
            phase: Phase::Instantiated,
            sink,
            functions,
            experiment: (0.0, None),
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

    fn alive(&self, call: &'static str) -> Result<(), CallError> {
        self.phase.alive(&self.name, call)
    }

    /// Messages the FMU logged since the last error (oldest first).
    pub fn log(&self) -> Vec<LogRecord> {
        self.sink.recent()
    }

    /// Keep the start and stop time for fmi3EnterInitializationMode (FMI 3.0 has no
    /// fmi3SetupExperiment).
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) {
        self.experiment = (start, stop);
    }

    /// fmi3EnterInitializationMode(tolerance undefined, start, stop if given).
    pub fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        self.alive("fmi3EnterInitializationMode")?;
        let (start, stop) = self.experiment;
        // SAFETY: live instance.
        let s = unsafe {
            (self.functions.enter_initialization_mode)(
                self.inst,
                false,
                0.0,
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi3EnterInitializationMode", s)
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        self.alive("fmi3ExitInitializationMode")?;
        // SAFETY: live instance.
        let s = unsafe { (self.functions.exit_initialization_mode)(self.inst) };
        self.check("fmi3ExitInitializationMode", s)?;
        self.phase = Phase::Initialized;
        Ok(())
    }

    /// fmi3DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true); see the module doc for
    /// eventHandlingNeeded, terminateSimulation and earlyReturn.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        const CALL: &str = "fmi3DoStep";
        self.alive(CALL)?;
        let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, t);
        let flag = |b: &mut u8| (b as *mut u8).cast::<bool>();
        // SAFETY: live instance; the flags are written through valid pointers to bytes (C
        // bool is one byte), read as bytes, so a value other than 0 or 1 is no undefined
        // behaviour.
        let s = unsafe {
            (self.functions.do_step)(
                self.inst,
                t,
                h,
                true,
                flag(&mut event),
                flag(&mut terminate),
                flag(&mut early),
                &mut last,
            )
        };
        self.check(CALL, s)?;
        let (event, terminate, early) = (event != 0, terminate != 0, early != 0);
        let reason = if terminate {
            Some(format!(
                "the FMU asks to end the simulation (terminateSimulation = true) after the step from t = {t} s; the run ends here"
            ))
        } else if event {
            Some(format!(
                "the FMU asks for event handling (eventHandlingNeeded = true) in the step from t = {t} s, but this master has no event mode (it instantiates with eventModeUsed = false); run the FMU in a host with event mode"
            ))
        } else if early {
            Some(format!(
                "the FMU returned early (earlyReturn = true, lastSuccessfulTime = {last} s) from the step t = {t} s + {h} s although the master instantiated it with earlyReturnAllowed = false; the FMU breaks FMI 3.0 section 4.2.1"
            ))
        } else {
            None
        };
        match reason {
            Some(r) => Err(CallError {
                instance: self.name.clone(),
                call: CALL,
                status: s,
                reason: Some(r),
                log: self.sink.drain(),
            }),
            None => Ok(()),
        }
    }

    pub fn terminate(&mut self) -> Result<(), CallError> {
        self.alive("fmi3Terminate")?;
        // SAFETY: live instance.
        let s = unsafe { (self.functions.terminate)(self.inst) };
        self.phase = Phase::Terminated;
        self.check("fmi3Terminate", s)
    }

    /// fmi3Reset: back to the state after instantiation.
    pub fn reset(&mut self) -> Result<(), CallError> {
        self.alive("fmi3Reset")?;
        // SAFETY: live instance.
        let s = unsafe { (self.functions.reset)(self.inst) };
        self.check("fmi3Reset", s)?;
        self.phase = Phase::Instantiated;
        Ok(())
    }

    /// fmi3Get{Float64,Int32,...} `f` (named `call`) of `vrs` into `out`.
    fn get_values<T>(
        &mut self,
        call: &'static str,
        f: GetFn<T>,
        vrs: &[u32],
        out: &mut [T],
    ) -> Result<(), CallError> {
        assert_eq!(vrs.len(), out.len());
        self.alive(call)?;
        // SAFETY: both slices have vrs.len() elements of the type `f` reads and writes.
        let s = unsafe {
            f(
                self.inst,
                vrs.as_ptr(),
                vrs.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        self.check(call, s)
    }

    /// fmi3Set{Float64,Int32,Boolean} `f` (named `call`) of `vrs` to `values`.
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
        let s = unsafe {
            f(
                self.inst,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        };
        self.check(call, s)
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), CallError> {
        self.get_values("fmi3GetFloat64", self.functions.get_float64, vrs, out)
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        self.set_values("fmi3SetFloat64", self.functions.set_float64, vrs, values)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), CallError> {
        self.get_values("fmi3GetInt32", self.functions.get_int32, vrs, out)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), CallError> {
        self.set_values("fmi3SetInt32", self.functions.set_int32, vrs, values)
    }

    /// fmi3GetBoolean; the FMU's C bools are read as bytes (any non-zero byte is true).
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), out.len());
        self.alive("fmi3GetBoolean")?;
        let mut raw = Buf::new(vrs.len(), 0u8);
        let raw = raw.as_mut();
        // SAFETY: the byte buffer has vrs.len() elements, one byte per C bool; it is not read
        // as Rust bool, so a byte other than 0 or 1 is no undefined behaviour.
        let s = unsafe {
            (self.functions.get_boolean)(
                self.inst,
                vrs.as_ptr(),
                vrs.len(),
                raw.as_mut_ptr().cast::<bool>(),
                raw.len(),
            )
        };
        self.check("fmi3GetBoolean", s)?;
        for (o, r) in out.iter_mut().zip(raw.iter()) {
            *o = *r != 0;
        }
        Ok(())
    }

    /// fmi3SetBoolean (Rust bool is C bool).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), CallError> {
        self.set_values("fmi3SetBoolean", self.functions.set_boolean, vrs, values)
    }

    /// fmi3GetString; the FMU's strings are copied before the next call can invalidate them.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, CallError> {
        self.alive("fmi3GetString")?;
        let mut raw: Vec<ffi::FmiString> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: both buffers have vrs.len() elements.
        let s = unsafe {
            (self.functions.get_string)(
                self.inst,
                vrs.as_ptr(),
                vrs.len(),
                raw.as_mut_ptr(),
                raw.len(),
            )
        };
        self.check("fmi3GetString", s)?;
        // SAFETY: the FMU returned NUL-terminated strings (or NULL), valid until its next call.
        Ok(unsafe { c_strings::read(&raw) })
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        self.alive("fmi3SetString")?;
        let owned = c_strings::owned(values);
        let ptrs = c_strings::pointers(&owned);
        // SAFETY: both buffers have vrs.len() elements; the strings live through the call.
        let s = unsafe {
            (self.functions.set_string)(
                self.inst,
                vrs.as_ptr(),
                vrs.len(),
                ptrs.as_ptr(),
                ptrs.len(),
            )
        };
        self.check("fmi3SetString", s)
    }

    /// fmi3GetBinary into `out` (one buffer per value reference, reused: cleared and filled,
    /// so a buffer that is large enough is not reallocated). The FMU's bytes are copied out
    /// at once: they are valid only until its next call.
    pub fn get_binary(&mut self, vrs: &[u32], out: &mut [Vec<u8>]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), out.len());
        self.alive("fmi3GetBinary")?;
        let mut sizes = Buf::new(vrs.len(), 0usize);
        let mut ptrs = Buf::new(vrs.len(), std::ptr::null::<u8>());
        let (sizes, ptrs) = (sizes.as_mut(), ptrs.as_mut());
        // SAFETY: the size and pointer arrays have vrs.len() elements.
        let s = unsafe {
            (self.functions.get_binary)(
                self.inst,
                vrs.as_ptr(),
                vrs.len(),
                sizes.as_mut_ptr(),
                ptrs.as_mut_ptr(),
                ptrs.len(),
            )
        };
        self.check("fmi3GetBinary", s)?;
        for ((o, &n), &p) in out.iter_mut().zip(sizes.iter()).zip(ptrs.iter()) {
            o.clear();
            if !p.is_null() && n > 0 {
                // SAFETY: the FMU returns `n` readable bytes at `p`, valid until its next call.
                o.extend_from_slice(unsafe { std::slice::from_raw_parts(p, n) });
            }
        }
        Ok(())
    }

    pub fn set_binary(&mut self, vrs: &[u32], values: &[&[u8]]) -> Result<(), CallError> {
        assert_eq!(vrs.len(), values.len());
        self.alive("fmi3SetBinary")?;
        let mut sizes = Buf::new(vrs.len(), 0usize);
        let mut ptrs = Buf::new(vrs.len(), std::ptr::null::<u8>());
        let (sizes, ptrs) = (sizes.as_mut(), ptrs.as_mut());
        for ((s, p), v) in sizes.iter_mut().zip(ptrs.iter_mut()).zip(values) {
            *s = v.len();
            *p = v.as_ptr();
        }
        // SAFETY: the arrays have vrs.len() elements; the bytes live through the call.
        let s = unsafe {
            (self.functions.set_binary)(
                self.inst,
                vrs.as_ptr(),
                vrs.len(),
                sizes.as_ptr(),
                ptrs.as_ptr(),
                ptrs.len(),
            )
        };
        self.check("fmi3SetBinary", s)
    }

    /// Set one value of any type.
    pub fn set_value(&mut self, vr: u32, v: &Value) -> Result<(), CallError> {
        match v {
            Value::Real(x) => self.set_real(&[vr], &[*x]),
            Value::Integer(i) => self.set_integer(&[vr], &[*i]),
            Value::Boolean(b) => self.set_boolean(&[vr], &[*b]),
            Value::String(s) => self.set_string(&[vr], &[s.as_str()]),
            Value::Binary(b) => self.set_binary(&[vr], &[b.as_slice()]),
        }
    }

    /// fmi3GetFMUState: a new state the FMU allocates.
    pub fn get_fmu_state(&mut self) -> Result<FmuState, CallError> {
        self.alive("fmi3GetFMUState")?;
        let mut state: ffi::FmuState = std::ptr::null_mut();
        // SAFETY: live instance; a null state asks the FMU for a new one.
        let s = unsafe { (self.functions.get_fmu_state)(self.inst, &mut state) };
        self.check("fmi3GetFMUState", s)?;
        Ok(FmuState(state))
    }

    /// fmi3SetFMUState: the instance continues from `state`.
    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<(), CallError> {
        self.alive("fmi3SetFMUState")?;
        // SAFETY: live instance; a state this instance's FMU made.
        let s = unsafe { (self.functions.set_fmu_state)(self.inst, state.0) };
        self.check("fmi3SetFMUState", s)
    }

    /// fmi3FreeFMUState.
    pub fn free_fmu_state(&mut self, mut state: FmuState) -> Result<(), CallError> {
        self.alive("fmi3FreeFMUState")?;
        // SAFETY: live instance; the state is freed once (it is consumed).
        let s = unsafe { (self.functions.free_fmu_state)(self.inst, &mut state.0) };
        self.check("fmi3FreeFMUState", s)
    }

    /// fmi3SerializedFMUStateSize and fmi3SerializeFMUState: the state as bytes.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>, CallError> {
        self.alive("fmi3SerializeFMUState")?;
        let mut n = 0usize;
        // SAFETY: live instance, a state of this FMU.
        let s = unsafe { (self.functions.serialized_fmu_state_size)(self.inst, state.0, &mut n) };
        self.check("fmi3SerializedFMUStateSize", s)?;
        let mut bytes = vec![0u8; n];
        // SAFETY: the buffer has the n bytes the FMU asked for.
        let s = unsafe {
            (self.functions.serialize_fmu_state)(self.inst, state.0, bytes.as_mut_ptr(), n)
        };
        self.check("fmi3SerializeFMUState", s)?;
        Ok(bytes)
    }

    /// fmi3DeserializeFMUState: a new state from bytes [`Self::serialize_fmu_state`] gave.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState, CallError> {
        self.alive("fmi3DeserializeFMUState")?;
        let mut state: ffi::FmuState = std::ptr::null_mut();
        // SAFETY: live instance; the bytes live through the call.
        let s = unsafe {
            (self.functions.deserialize_fmu_state)(
                self.inst,
                bytes.as_ptr(),
                bytes.len(),
                &mut state,
            )
        };
        self.check("fmi3DeserializeFMUState", s)?;
        Ok(FmuState(state))
    }
}

impl Drop for Instance3 {
    fn drop(&mut self) {
        if self.phase == Phase::Fatal {
            return; // FMI 3.0: no call of any kind after fmi3Fatal
        }
        // SAFETY: live instance, freed exactly once.
        unsafe {
            if self.phase == Phase::Initialized {
                (self.functions.terminate)(self.inst);
            }
            (self.functions.free_instance)(self.inst);
        }
    }
}
