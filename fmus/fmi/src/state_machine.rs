//! The states of a co-simulation instance and the state-dependent calls, shared by both FMI
//! versions, and the masks of states their tables are written in. Which call is legal in which
//! state is each version's table: FMI 2.0's in [`crate::fmi2::state_machine`], FMI 3.0's in
//! [`crate::fmi3::state_machine`].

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
pub(crate) const IN_PROGRESS: u32 = State::StepInProgress as u32;
pub(crate) const FAILED: u32 = State::StepFailed as u32;
pub(crate) const CANCELED: u32 = State::StepCanceled as u32;
pub(crate) const TERMINATED: u32 = State::Terminated as u32;
pub(crate) const ERROR: u32 = State::Error as u32;

/// Every state but fatal.
pub(crate) const ANY: u32 =
    INST | INIT | COMPLETE | IN_PROGRESS | FAILED | CANCELED | TERMINATED | ERROR;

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
