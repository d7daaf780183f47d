//! The FMI 2.0 co-simulation state machine (standard section 4.2.4) as bit masks of the states
//! in which each call is allowed, after the Reference FMUs' `fmi2Functions.c`, and the FMI 2.0
//! rules of the shared instance logic ([`FMI2`]): a discarded step leaves the instance in
//! stepFailed, stopTime does not bind, an FMU state carries the GUID, and the description has
//! no independent variable.

use crate::state_machine::{
    Call, State, ANY, CANCELED, COMPLETE, ERROR, FAILED, INIT, INST, IN_PROGRESS, TERMINATED,
};
use crate::version::Version;

/// The FMI 2.0 rules of the shared instance logic.
pub const FMI2: Version = Version {
    prefix: "fmi2",
    standard: "FMI 2.0",
    legal: Call::legal_in,
    state_name: State::name,
    after_discard: Some(State::StepFailed),
    stop_time_binds: false,
    id: |d| &d.guid,
    id_name: "GUID",
    time_vr: None,
};

impl Call {
    /// Bit mask of the states in which the call is legal.
    pub fn allowed(self) -> u32 {
        match self {
            Call::FreeInstance | Call::Reset => ANY & !IN_PROGRESS,
            Call::SetDebugLogging => ANY,
            Call::SetupExperiment | Call::EnterInitializationMode => INST,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => COMPLETE | FAILED,
            Call::Get | Call::GetDirectionalDerivative => {
                INIT | COMPLETE | FAILED | CANCELED | TERMINATED | ERROR
            }
            Call::Set | Call::SetRealInputDerivatives => INST | INIT | COMPLETE,
            Call::GetFmuState
            | Call::SetFmuState
            | Call::FreeFmuState
            | Call::SerializedFmuStateSize
            | Call::SerializeFmuState
            | Call::DeSerializeFmuState => ANY & !IN_PROGRESS,
            Call::GetRealOutputDerivatives => COMPLETE | FAILED | CANCELED | TERMINATED | ERROR,
            Call::DoStep => COMPLETE,
            Call::CancelStep => IN_PROGRESS,
            Call::GetStatus => COMPLETE | IN_PROGRESS | FAILED | TERMINATED,
        }
    }

    /// Whether the call is legal in `state`.
    pub fn legal_in(self, state: State) -> bool {
        self.allowed() & state as u32 != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_matches_the_standard_on_key_cases() {
        assert!(!Call::DoStep.legal_in(State::Instantiated));
        assert!(!Call::DoStep.legal_in(State::InitializationMode));
        assert!(Call::DoStep.legal_in(State::StepComplete));
        assert!(!Call::EnterInitializationMode.legal_in(State::InitializationMode));
        assert!(!Call::Get.legal_in(State::Instantiated));
        assert!(Call::Set.legal_in(State::Instantiated));
        assert!(!Call::Set.legal_in(State::Terminated));
        assert!(Call::FreeInstance.legal_in(State::Error));
        assert!(!Call::FreeInstance.legal_in(State::Fatal));
        assert!(!Call::Terminate.legal_in(State::Instantiated));
    }

    /// The standard's table of allowed calls (FMI 2.0.4 section 4.2.4, co-simulation),
    /// transcribed row by row, for every call in every state (fatal included): one column per
    /// state, in the order of [`State`], `x` allowed, `-` not.
    #[test]
    fn every_call_in_every_state_is_as_the_standard_says() {
        const STATES: [State; 9] = [
            State::Instantiated,
            State::InitializationMode,
            State::StepComplete,
            State::StepInProgress,
            State::StepFailed,
            State::StepCanceled,
            State::Terminated,
            State::Error,
            State::Fatal,
        ];
        // inst init complete inProgress failed canceled terminated error fatal
        let table: &[(Call, &str)] = &[
            (Call::FreeInstance, "xxx-xxxx-"),
            (Call::SetDebugLogging, "xxxxxxxx-"),
            (Call::SetupExperiment, "x--------"),
            (Call::EnterInitializationMode, "x--------"),
            (Call::ExitInitializationMode, "-x-------"),
            (Call::Terminate, "--x-x----"),
            (Call::Reset, "xxx-xxxx-"),
            (Call::Get, "-xx-xxxx-"),
            (Call::Set, "xxx------"),
            (Call::GetFmuState, "xxx-xxxx-"),
            (Call::SetFmuState, "xxx-xxxx-"),
            (Call::FreeFmuState, "xxx-xxxx-"),
            (Call::SerializedFmuStateSize, "xxx-xxxx-"),
            (Call::SerializeFmuState, "xxx-xxxx-"),
            (Call::DeSerializeFmuState, "xxx-xxxx-"),
            (Call::GetDirectionalDerivative, "-xx-xxxx-"),
            (Call::SetRealInputDerivatives, "xxx------"),
            (Call::GetRealOutputDerivatives, "--x-xxxx-"),
            (Call::DoStep, "--x------"),
            (Call::CancelStep, "---x-----"),
            (Call::GetStatus, "--xxx-x--"),
        ];
        for (call, row) in table {
            for (state, mark) in STATES.iter().zip(row.chars()) {
                assert_eq!(
                    call.legal_in(*state),
                    mark == 'x',
                    "{call:?} in {}",
                    state.name()
                );
            }
        }
    }
}
