//! The communication step of both FMI versions: DoStep from `t` by `h` (the instance checks the
//! state, the time and the step, [`Instance::do_step`]), FMI 3.0's step outputs (no event
//! handling, no termination, no early return: lastSuccessfulTime is t + h after a step, t after
//! a discarded one), and FMI 2.0's status inquiries about the last step (fmi2DoStep is
//! synchronous, so a step is never pending).

use crate::c_types::*;
use crate::guard::{status, with, with_allowed};
use crate::instance::Instance;
use crate::model::Model;
use crate::state_machine::Call;

/// fmi2DoStep (and the step of fmi3DoStep).
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn do_step<M: Model>(c: Fmi2Component, t: f64, h: f64, name: &str) -> Fmi2Status {
    unsafe { with::<M>(c, name, |i| status(i.do_step(t, h, name))) }
}

/// fmi3DoStep from `t` by `h` with its four outputs: eventHandlingNeeded, terminateSimulation
/// and earlyReturn false, lastSuccessfulTime the instance's time after the call.
///
/// # Safety
/// FMI 3.0 pointer rules: the four outputs point to writable values.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step_reporting<M: Model>(
    c: Fmi2Component,
    t: f64,
    h: f64,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            if event_handling_needed.is_null()
                || terminate_simulation.is_null()
                || early_return.is_null()
                || last_successful_time.is_null()
            {
                return i.error(&format!(
                    "{name}: eventHandlingNeeded, terminateSimulation, earlyReturn and \
                     lastSuccessfulTime must not be NULL"
                ));
            }
            let s = status(i.do_step(t, h, name));
            *event_handling_needed = false;
            *terminate_simulation = false;
            *early_return = false;
            *last_successful_time = i.time;
            s
        })
    }
}

/// fmi2GetStatus and the typed variants: `kind` answered by `answer` for what the standard
/// defines, fmi2Discard for the rest.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_status<M: Model, T>(
    c: Fmi2Component,
    name: &str,
    kind: Fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance<M>, Fmi2StatusKind) -> Option<T>,
) -> Fmi2Status {
    unsafe {
        with_allowed::<M>(c, Call::GetStatus, name, |i| {
            if value.is_null() {
                return i.error(&format!("{name}: value is NULL"));
            }
            match answer(i, kind) {
                Some(v) => {
                    *value = v;
                    FMI2_OK
                }
                None => {
                    let msg = format!("{name}: status kind {kind} is not defined for this call (fmi2DoStep never returns fmi2Pending)");
                    i.ctx.logger.log_error(&i.ctx.instance_name, &msg);
                    FMI2_DISCARD
                }
            }
        })
    }
}
