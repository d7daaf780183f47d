//! The FMI 2.0 co-simulation state machine (standard section 4.2.4), as bit masks of the states
//! in which each call is allowed, after the Reference FMUs' `fmi2Functions.c`. The states and
//! calls are shared with FMI 3.0, whose masks are in [`crate::fmi3::state_machine`].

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
};

/// States of a co-simulation slave (FMI 2.0's names; FMI 3.0 calls stepComplete Step Mode and
/// reaches neither stepInProgress, stepFailed nor stepCanceled).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u32)]
pub enum State {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepInProgress = 1 << 3,
    StepFailed = 1 << 4,
    StepCanceled = 1 << 5,
    Terminated = 1 << 6,
    Error = 1 << 7,
    Fatal = 1 << 8,
}

impl State {
    /// The standard's name of the state, for log messages.
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepInProgress => "stepInProgress",
            State::StepFailed => "stepFailed",
            State::StepCanceled => "stepCanceled",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
        }
    }
}

pub(crate) const INST: u32 = State::Instantiated as u32;
pub(crate) const INIT: u32 = State::InitializationMode as u32;
pub(crate) const COMPLETE: u32 = State::StepComplete as u32;
const IN_PROGRESS: u32 = State::StepInProgress as u32;
const FAILED: u32 = State::StepFailed as u32;
const CANCELED: u32 = State::StepCanceled as u32;
pub(crate) const TERMINATED: u32 = State::Terminated as u32;
pub(crate) const ERROR: u32 = State::Error as u32;

/// Every state but fatal.
const ANY: u32 = INST | INIT | COMPLETE | IN_PROGRESS | FAILED | CANCELED | TERMINATED | ERROR;

/// Calls that depend on the state, with the states in which the standard allows them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    FreeInstance,
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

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
