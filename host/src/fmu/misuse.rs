//! The FMI misuse sweep from this host, for any FMI 2.0 co-simulation FMU
//! on any platform the master runs on (the win64 binaries under Wine included).
//!
//! Rules checked, from the FMI 2.0.4 standard (section 4.2.4, the co-simulation state
//! machine), written out here for the host independently of any FMU's own tables:
//! - every state-dependent call is made, with good arguments, in every reachable state
//!   (instantiated, initializationMode, stepComplete, terminated, and error when a `fault`
//!   setting makes the first fmi2DoStep fail); where the table forbids it the answer must be
//!   fmi2Error with a logged message; where it allows it, fmi2OK, or fmi2Error with a message
//!   when the capability flags say the FMU does not provide that call;
//! - bad arguments in stepComplete (unknown and NULL value references, a NULL value array, an
//!   output set, wrong types, zero, negative, NaN, enormous steps and a step not at the
//!   current time, a NULL or foreign FMU state, junk serialized bytes, non-finite inputs) are
//!   refused with fmi2Error or fmi2Fatal and a logged message;
//! - after each case the instance still answers fmi2Reset with fmi2OK (unless it went fatal)
//!   and is freed.
//!
//! stepFailed, stepCanceled and stepInProgress need an FMU that discards or runs
//! asynchronously; the sweep reports them as not reached.

use std::ffi::c_char;
use std::ptr::{null, null_mut};
use std::sync::Arc;

use model_description::Causality;

use super::ffi::{self, Component, Status, ERROR, FATAL, OK};
use super::{Fmu, Instance, VarType, Variable};
use crate::error::Error;

const H: f64 = 1.0 / 1024.0;

/// The states of FMI 2.0 section 4.2.4 that the sweep reaches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
}

use State::{
    Error as Err_, InitializationMode as Init, Instantiated as Inst, StepComplete as Done,
    Terminated as Term,
};

impl State {
    fn name(self) -> &'static str {
        match self {
            Inst => "instantiated",
            Init => "initializationMode",
            Done => "stepComplete",
            Term => "terminated",
            Err_ => "error",
        }
    }
}

const ALIVE: &[State] = &[Inst, Init, Done, Term, Err_];
const GET: &[State] = &[Init, Done, Term, Err_];

/// Where each state-dependent call is allowed (FMI 2.0.4 table of section 4.2.4; columns of
/// states this sweep does not reach are left out).
const ALLOWED: &[(&str, &[State])] = &[
    ("fmi2SetDebugLogging", ALIVE),
    ("fmi2SetupExperiment", &[Inst]),
    ("fmi2EnterInitializationMode", &[Inst]),
    ("fmi2ExitInitializationMode", &[Init]),
    ("fmi2Terminate", &[Done]),
    ("fmi2GetReal", GET),
    ("fmi2GetInteger", GET),
    ("fmi2GetBoolean", GET),
    ("fmi2GetString", GET),
    ("fmi2SetReal", &[Inst, Init, Done]),
    ("fmi2GetFMUstate", ALIVE),
    ("fmi2GetDirectionalDerivative", GET),
    ("fmi2SetRealInputDerivatives", &[Inst, Init, Done]),
    ("fmi2GetRealOutputDerivatives", &[Done, Term, Err_]),
    ("fmi2DoStep", &[Done]),
    ("fmi2CancelStep", &[]),
    ("fmi2GetStatus", &[Done, Term]),
    ("fmi2GetRealStatus", &[Done, Term]),
];

/// One checked case.
pub struct Case {
    pub what: String,
    /// None: handled as the standard says; Some(why not).
    pub failure: Option<String>,
}

/// What the sweep reports as it goes (a crash of the FMU inside a case then shows which).
pub enum Progress<'a> {
    Starting(&'a str),
    Done(&'a Case),
    /// The case needs a variable type the FMU does not have.
    Skipped,
}

/// The sweep's outcome.
pub struct Report {
    pub cases: Vec<Case>,
    /// States the sweep could not reach, with the reason.
    pub not_reached: Vec<String>,
}

impl Report {
    pub fn failures(&self) -> impl Iterator<Item = &Case> {
        self.cases.iter().filter(|c| c.failure.is_some())
    }
}

/// The first variable of this type (and causality, if given).
fn first(fmu: &Fmu, ty: VarType, c: Option<Causality>) -> Option<&Variable> {
    fmu.variables
        .iter()
        .find(|v| v.ty == ty && c.is_none_or(|c| v.causality == c))
}

/// The sweep of `fmu`; `fault` is a Real setting (name, value) that makes fmi2DoStep fail, to
/// reach the error state.
pub fn check(
    fmu: Arc<Fmu>,
    fault: Option<(&str, f64)>,
    progress: &mut dyn FnMut(Progress),
) -> Result<Report, Error> {
    if fmu.fmi2().is_none() {
        return Err(Error::fmu(
            &fmu.source,
            format!(
                "{} is an FMI {} FMU; the misuse sweep covers the FMI 2.0 co-simulation state machine only: check the FMU's FMI 2.0 build instead",
                fmu.source.display(),
                fmu.info.fmi_version
            ),
        ));
    }
    let fault = match fault {
        Some((name, v)) => Some((fmu.variable(name)?.value_reference, v)),
        None => None,
    };
    let mut report = Report {
        cases: vec![],
        not_reached: vec![],
    };
    let mut states = vec![Inst, Init, Done, Term];
    if fault.is_some() {
        states.push(Err_);
    } else {
        report.not_reached.push(
            "error (give a fault: a Real setting (VARIABLE, VALUE) that makes fmi2DoStep fail)"
                .into(),
        );
    }
    report
        .not_reached
        .push("stepFailed, stepCanceled, stepInProgress (need an FMU that discards or runs asynchronously)".into());
    for &state in &states {
        for &(call, allowed) in ALLOWED {
            let Some(mut inst) = into_state(&fmu, state, fault, &mut report)? else {
                break;
            };
            let what = format!("{call} in {}", state.name());
            progress(Progress::Starting(&what));
            let Some(status) = state_call(&inst, call) else {
                progress(Progress::Skipped);
                continue;
            };
            let log = inst.take_log();
            let failure = if !allowed.contains(&state) {
                (status != ERROR || log.is_empty()).then(|| {
                    format!(
                        "forbidden, so fmi2Error with a message is due; got {} ({} messages)",
                        ffi::status_name(status),
                        log.len()
                    )
                })
            } else if unsupported(&fmu, call) {
                (status != ERROR || log.is_empty()).then(|| {
                    format!("the capability flags say it is not provided, so fmi2Error with a message is due; got {}", ffi::status_name(status))
                })
            } else {
                (status != OK).then(|| {
                    format!(
                        "legal with good arguments, so fmi2OK is due; got {}: {}",
                        ffi::status_name(status),
                        last(&log)
                    )
                })
            };
            finish(&mut inst, status, what, failure, &mut report);
            progress(Progress::Done(
                report.cases.last().expect("a case was just pushed"),
            ));
        }
    }
    bad_arguments(&fmu, &mut report, progress)?;
    Ok(report)
}

fn last(log: &[super::logger::LogRecord]) -> String {
    log.last()
        .map(|r| r.text.clone())
        .unwrap_or_else(|| "nothing logged".into())
}

/// After a case: fmi2Reset must still answer fmi2OK (unless the case went fatal).
fn finish(
    inst: &mut Instance,
    status: Status,
    what: String,
    failure: Option<String>,
    report: &mut Report,
) {
    let failure = if status == FATAL {
        inst.lost();
        failure
    } else {
        // SAFETY: live component of this instance.
        let r = unsafe { (inst.functions().reset)(inst.component()) };
        if r == FATAL {
            inst.lost();
        }
        failure.or_else(|| {
            (r != OK).then(|| {
                format!(
                    "then fmi2Reset returned {}: {}",
                    ffi::status_name(r),
                    last(&inst.take_log())
                )
            })
        })
    };
    report.cases.push(Case { what, failure });
}

/// Which legal calls the capability flags declare unsupported.
fn unsupported(fmu: &Fmu, call: &str) -> bool {
    let Some(cs) = fmu.fmi2().and_then(|(md, _)| md.co_simulation.as_ref()) else {
        return false;
    };
    match call {
        "fmi2GetDirectionalDerivative" => !cs.provides_directional_derivative,
        "fmi2SetRealInputDerivatives" => !cs.can_interpolate_inputs,
        "fmi2GetRealOutputDerivatives" => cs.max_output_derivative_order < 1,
        "fmi2GetFMUstate" => !cs.can_get_and_set_fmu_state,
        _ => false,
    }
}

/// A fresh instance brought into `state`; None (and a failure recorded) when the legal calls
/// that lead there fail.
fn into_state(
    fmu: &Arc<Fmu>,
    state: State,
    fault: Option<(u32, f64)>,
    report: &mut Report,
) -> Result<Option<Instance>, Error> {
    let inst = Instance::new(fmu.clone(), "misuse", false, false)?;
    let c = inst.component();
    let f = inst.functions();
    let mut path: Vec<&str> = vec![];
    if state == Err_ {
        path.push("fmi2SetReal (the fault)");
    }
    if state != Inst {
        path.extend(["fmi2SetupExperiment", "fmi2EnterInitializationMode"]);
    }
    if !matches!(state, Inst | Init) {
        path.push("fmi2ExitInitializationMode");
    }
    if state == Term {
        path.push("fmi2Terminate");
    }
    for call in path {
        let r = if call == "fmi2SetReal (the fault)" {
            let (vr, v) = fault.expect("the error state needs a fault");
            // SAFETY: live component, one value reference and one value.
            unsafe { (f.set_real)(c, &vr, 1, &v) }
        } else {
            state_call(&inst, call).expect("the path's calls need no variable")
        };
        if r != OK {
            report.cases.push(Case {
                what: format!("reaching {}: {call}", state.name()),
                failure: Some(format!(
                    "legal, got {}: {}",
                    ffi::status_name(r),
                    last(&inst.take_log())
                )),
            });
            return Ok(None);
        }
    }
    if state == Err_ {
        // SAFETY: live component.
        let r = unsafe { (f.do_step)(c, 0.0, H, ffi::FMI2_TRUE) };
        if r != ERROR {
            report.cases.push(Case {
                what: "reaching error: fmi2DoStep with the fault".into(),
                failure: Some(format!(
                    "the fault should make it fail with fmi2Error; got {}",
                    ffi::status_name(r)
                )),
            });
            return Ok(None);
        }
    }
    inst.take_log();
    Ok(Some(inst))
}

/// The call with good arguments; None when the FMU has no variable of the type it needs.
fn state_call(inst: &Instance, call: &str) -> Option<Status> {
    let fmu = &inst.fmu;
    let f = inst.functions();
    let c = inst.component();
    let real = first(fmu, VarType::Real, None)
        .map(|v| v.value_reference)
        .unwrap_or(0);
    let mut x = [0.0f64];
    let mut n = [0i32];
    // SAFETY: every call gets a live component and arrays of the length it is told.
    unsafe {
        Some(match call {
            "fmi2SetDebugLogging" => (f.set_debug_logging)(c, 0, 0, null()),
            "fmi2SetupExperiment" => (f.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2EnterInitializationMode" => (f.enter_initialization_mode)(c),
            "fmi2ExitInitializationMode" => (f.exit_initialization_mode)(c),
            "fmi2Terminate" => (f.terminate)(c),
            "fmi2CancelStep" => (f.cancel_step)(c),
            "fmi2GetReal" => (f.get_real)(c, &real, 1, x.as_mut_ptr()),
            "fmi2GetInteger" => (f.get_integer)(
                c,
                &first(fmu, VarType::Integer, None)?.value_reference,
                1,
                n.as_mut_ptr(),
            ),
            "fmi2GetBoolean" => (f.get_boolean)(
                c,
                &first(fmu, VarType::Boolean, None)?.value_reference,
                1,
                n.as_mut_ptr(),
            ),
            "fmi2GetString" => {
                let mut s: [*const c_char; 1] = [null()];
                (f.get_string)(
                    c,
                    &first(fmu, VarType::String, None)?.value_reference,
                    1,
                    s.as_mut_ptr(),
                )
            }
            "fmi2SetReal" => (f.set_real)(
                c,
                &first(fmu, VarType::Real, Some(Causality::Input))?.value_reference,
                1,
                x.as_ptr(),
            ),
            "fmi2GetFMUstate" => {
                let mut s: ffi::FmuState = null_mut();
                let r = (f.get_fmu_state)(c, &mut s);
                if r == OK {
                    (f.free_fmu_state)(c, &mut s);
                }
                r
            }
            "fmi2GetDirectionalDerivative" => (f.get_directional_derivative)(
                c,
                &real,
                1,
                &real,
                1,
                [1.0].as_ptr(),
                x.as_mut_ptr(),
            ),
            "fmi2SetRealInputDerivatives" => {
                (f.set_real_input_derivatives)(c, &real, 1, [1].as_ptr(), x.as_ptr())
            }
            "fmi2GetRealOutputDerivatives" => {
                (f.get_real_output_derivatives)(c, &real, 1, [1].as_ptr(), x.as_mut_ptr())
            }
            "fmi2DoStep" => (f.do_step)(c, 0.0, H, ffi::FMI2_TRUE),
            "fmi2GetStatus" => {
                let mut s: Status = 0;
                (f.get_status)(c, 0, &mut s)
            }
            "fmi2GetRealStatus" => (f.get_real_status)(c, 2, x.as_mut_ptr()),
            other => unreachable!("no call {other} in the table"),
        })
    }
}

/// The bad-argument cases, each on a fresh instance in stepComplete.
fn bad_arguments(
    fmu: &Arc<Fmu>,
    report: &mut Report,
    progress: &mut dyn FnMut(Progress),
) -> Result<(), Error> {
    let real_out = first(fmu, VarType::Real, Some(Causality::Output)).map(|v| v.value_reference);
    let real_in = first(fmu, VarType::Real, Some(Causality::Input)).map(|v| v.value_reference);
    type Bad = Box<dyn Fn(&ffi::Functions, Component) -> Status>;
    // SAFETY (all closures): a live component; the pointers are either valid for the length
    // given or the NULL the case is about.
    let mut cases: Vec<(String, Bad)> = vec![
        (
            "unknown value reference in fmi2GetReal".into(),
            Box::new(|f, c| unsafe { (f.get_real)(c, &99_999, 1, [0.0].as_mut_ptr()) }),
        ),
        (
            "unknown value reference in fmi2SetReal".into(),
            Box::new(|f, c| unsafe { (f.set_real)(c, &99_999, 1, [0.0].as_ptr()) }),
        ),
        (
            "NULL value references".into(),
            Box::new(|f, c| unsafe { (f.get_real)(c, null(), 1, [0.0].as_mut_ptr()) }),
        ),
        (
            "zero step".into(),
            Box::new(|f, c| unsafe { (f.do_step)(c, 0.0, 0.0, 1) }),
        ),
        (
            "negative step".into(),
            Box::new(|f, c| unsafe { (f.do_step)(c, 0.0, -H, 1) }),
        ),
        (
            "NaN step".into(),
            Box::new(|f, c| unsafe { (f.do_step)(c, 0.0, f64::NAN, 1) }),
        ),
        (
            "enormous step".into(),
            Box::new(|f, c| unsafe { (f.do_step)(c, 0.0, 1e300, 1) }),
        ),
        (
            "step not at the current time".into(),
            Box::new(|f, c| unsafe { (f.do_step)(c, 1.0, H, 1) }),
        ),
        (
            "NULL FMU state pointer".into(),
            Box::new(|f, c| unsafe { (f.get_fmu_state)(c, null_mut()) }),
        ),
        (
            "junk serialized FMU state".into(),
            Box::new(|f, c| unsafe {
                let mut s: ffi::FmuState = null_mut();
                (f.deserialize_fmu_state)(c, b"junk".as_ptr().cast(), 4, &mut s)
            }),
        ),
        (
            "the instance passed as its own FMU state".into(),
            Box::new(|f, c| unsafe { (f.set_fmu_state)(c, c) }),
        ),
    ];
    if let Some(vr) = real_out {
        cases.push((
            "NULL value array".into(),
            Box::new(move |f, c| unsafe { (f.get_real)(c, &vr, 1, null_mut()) }),
        ));
        cases.push((
            "an output set".into(),
            Box::new(move |f, c| unsafe { (f.set_real)(c, &vr, 1, [1.0].as_ptr()) }),
        ));
        cases.push((
            "a Real read as Integer".into(),
            Box::new(move |f, c| unsafe { (f.get_integer)(c, &vr, 1, [0].as_mut_ptr()) }),
        ));
    }
    if let Some(vr) = real_in {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            cases.push((
                format!("input {bad}"),
                Box::new(move |f, c| unsafe { (f.set_real)(c, &vr, 1, [bad].as_ptr()) }),
            ));
        }
    }
    for (what, call) in cases {
        let Some(mut inst) = into_state(fmu, Done, None, report)? else {
            continue;
        };
        let what = format!("bad argument: {what}");
        progress(Progress::Starting(&what));
        let status = call(inst.functions(), inst.component());
        let log = inst.take_log();
        let failure = (!(status == ERROR || status == FATAL) || log.is_empty()).then(|| {
            format!(
                "fmi2Error or fmi2Fatal with a message is due; got {} ({} messages)",
                ffi::status_name(status),
                log.len()
            )
        });
        finish(&mut inst, status, what, failure, report);
        progress(Progress::Done(
            report.cases.last().expect("a case was just pushed"),
        ));
    }
    Ok(())
}
