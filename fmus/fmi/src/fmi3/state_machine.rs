//! The FMI 3.0 Co-Simulation state machine (standard sections 2.3 and 4.2) for an FMU without
//! Event Mode, Configuration Mode or intermediate update (`hasEventMode`,
//! `providesIntermediateUpdate` false, no structural parameters), as bit masks over the states
//! and calls the FMI 2.0 side shares ([`crate::state_machine`]).
//!
//! Reachable states: Instantiated, Initialization Mode, Step Mode (the shared stepComplete),
//! Terminated; an error of the model leaves the instance in the error state, which FMI 3.0
//! counts as Terminated (the super state FMU State Setable: "if any function returns
//! fmi3Error, the FMU enters state Terminated") and which allows what Terminated allows; after
//! fmi3Fatal only fmi3FreeInstance. The rules: fmi3SetDebugLogging, fmi3Reset and the FMU-state
//! functions in every state of FMU State Setable; fmi3EnterInitializationMode in Instantiated;
//! fmi3ExitInitializationMode in Initialization Mode (to Step Mode); fmi3DoStep and
//! fmi3Terminate (super state Initialized) in Step Mode; fmi3Get* in Initialization Mode, Step
//! Mode and Terminated; fmi3Set* in Instantiated, Initialization Mode and Step Mode (which
//! variables: the set rules of `instance.rs`). A call refused by these masks returns fmi3Error
//! and leaves the state as it was, as the Reference FMUs do.

use crate::state_machine::{Call, State, COMPLETE, ERROR, INIT, INST, TERMINATED};
use crate::version::Version;

/// The FMI 3.0 rules of the shared instance logic.
pub const FMI3: Version = Version {
    prefix: "fmi3",
    standard: "FMI 3.0",
    legal,
    state_name: name,
    after_discard: None,
    stop_time_binds: true,
    id: |d| &d.token,
    id_name: "instantiationToken",
    time_vr: Some(crate::describe::fmi3::time_vr),
};

/// Every state of FMU State Setable that the FMU reaches.
const SETABLE: u32 = INST | INIT | COMPLETE | TERMINATED | ERROR;

/// Bit mask of the states in which `call` is legal in FMI 3.0 (0 for FMI 2.0's own calls).
pub fn allowed(call: Call) -> u32 {
    match call {
        Call::FreeInstance | Call::SetDebugLogging | Call::Reset => SETABLE,
        Call::EnterInitializationMode => INST,
        Call::ExitInitializationMode => INIT,
        Call::Terminate | Call::DoStep => COMPLETE,
        Call::Get => INIT | COMPLETE | TERMINATED | ERROR,
        Call::Set => INST | INIT | COMPLETE,
        Call::GetFmuState
        | Call::SetFmuState
        | Call::FreeFmuState
        | Call::SerializedFmuStateSize
        | Call::SerializeFmuState
        | Call::DeSerializeFmuState => SETABLE,
        Call::SetupExperiment
        | Call::GetDirectionalDerivative
        | Call::SetRealInputDerivatives
        | Call::GetRealOutputDerivatives
        | Call::CancelStep
        | Call::GetStatus => 0,
    }
}

/// Whether `call` is legal in `state` in FMI 3.0.
pub fn legal(call: Call, state: State) -> bool {
    allowed(call) & state as u32 != 0
}

/// The FMI 3.0 name of a state.
pub fn name(state: State) -> &'static str {
    match state {
        State::Instantiated => "Instantiated",
        State::InitializationMode => "Initialization Mode",
        State::StepComplete => "Step Mode",
        State::Terminated => "Terminated",
        State::Error => "Terminated (after an error)",
        State::Fatal => "fatal",
        // FMI 2.0's asynchronous and failed-step states: not reached through FMI 3.0
        other => other.name(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The states an FMI 3.0 instance of this layer reaches, in the columns of the table.
    const STATES: [State; 6] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    /// The allowed calls of the FMI 3.0 standard's state descriptions (section 2.3 "Allowed
    /// Function Calls" of each common state, section 4.2 for Step Mode), transcribed: one
    /// column per state of [`STATES`], `x` allowed, `-` not.
    #[test]
    fn every_call_in_every_state_is_as_the_standard_says() {
        // inst init step terminated error fatal
        let table: &[(Call, &str)] = &[
            (Call::SetDebugLogging, "xxxxx-"),
            (Call::EnterInitializationMode, "x-----"),
            (Call::ExitInitializationMode, "-x----"),
            (Call::Terminate, "--x---"),
            (Call::Reset, "xxxxx-"),
            (Call::Get, "-xxxx-"),
            (Call::Set, "xxx---"),
            (Call::GetFmuState, "xxxxx-"),
            (Call::SetFmuState, "xxxxx-"),
            (Call::FreeFmuState, "xxxxx-"),
            (Call::SerializedFmuStateSize, "xxxxx-"),
            (Call::SerializeFmuState, "xxxxx-"),
            (Call::DeSerializeFmuState, "xxxxx-"),
            (Call::DoStep, "--x---"),
            (Call::SetupExperiment, "------"),
            (Call::GetStatus, "------"),
        ];
        for (call, row) in table {
            for (state, mark) in STATES.iter().zip(row.chars()) {
                assert_eq!(
                    legal(*call, *state),
                    mark == 'x',
                    "{call:?} in {}",
                    name(*state)
                );
            }
        }
    }

    #[test]
    fn states_have_the_fmi3_names() {
        assert_eq!(name(State::StepComplete), "Step Mode");
        assert_eq!(name(State::InitializationMode), "Initialization Mode");
        assert_eq!(FMI3.prefix, "fmi3");
        assert!(FMI3.owns("fmi3DoStep") && !FMI3.owns("fmi2DoStep"));
    }
}
