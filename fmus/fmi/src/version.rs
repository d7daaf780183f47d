//! What differs between FMI 2.0 and FMI 3.0 in the safe half of a call ([`crate::instance`]):
//! the state machine (which call is legal in which state), the states' names, where a
//! discarded step leaves the instance, whether stopTime binds, and which identifier of the
//! description (GUID or instantiationToken) an FMU state carries, and whether the description
//! declares the independent variable `time`. Everything else (the set rules, value checks,
//! initialization on demand, stepping, snapshots) is the same code. Each version's rules are
//! a constant of its own state machine module (`fmi2::state_machine::FMI2`,
//! `fmi3::state_machine::FMI3`).

use crate::described::Described;
use crate::model::FmuSpec;
use crate::state_machine::{Call, State};

/// The rules of one FMI version.
pub struct Version {
    /// Prefix of the version's C functions (`fmi2`, `fmi3`): every entry point's name starts
    /// with it, and an instance is driven only by the functions of the version that made it.
    pub prefix: &'static str,
    /// The standard's name, for messages (`FMI 2.0`).
    pub standard: &'static str,
    /// Whether `call` is legal in `state`.
    pub legal: fn(Call, State) -> bool,
    /// The standard's name of a state.
    pub state_name: fn(State) -> &'static str,
    /// The state after a discarded step: FMI 2.0 stepFailed; FMI 3.0 None (the FMU stays in
    /// Step Mode, as before the call).
    pub after_discard: Option<State>,
    /// Whether a step past stopTime is an error (FMI 3.0: "the FMU has to return fmi3Error").
    pub stop_time_binds: bool,
    /// The identifier of the description an instance checks (GUID, instantiationToken).
    pub id: fn(&Described) -> &str,
    /// Its name in the standard (`GUID`, `instantiationToken`).
    pub id_name: &'static str,
    /// The value reference of the independent variable `time`, where the version's description
    /// declares it (FMI 3.0): get reads the current communication point, set refuses it.
    pub time_vr: Option<fn(&FmuSpec) -> u32>,
}

impl Version {
    /// Whether the entry point `name` belongs to this version.
    pub fn owns(&self, name: &str) -> bool {
        name.starts_with(self.prefix)
    }
}
