//! FMU states of both FMI versions (FMI 2.0 section 2.1.8, FMI 3.0 section 2.2.6.4): a state is
//! a registered [`Snapshot`] of the instance (so a NULL, freed or foreign pointer is refused,
//! never dereferenced); getting into an existing state overwrites it; freeing NULL is a no-op;
//! the serialized form is the snapshot's bytes, whose size the host asks for first and must
//! pass back exactly; a deserialized state of another description (GUID, instantiationToken)
//! is refused.

use crate::c_args::{slice, slice_mut};
use crate::c_types::*;
use crate::guard::{status, with, with_allowed};
use crate::instance::Instance;
use crate::model::Model;
use crate::registry::{self, Kind};
use crate::snapshot::{decode_snapshot, encode_snapshot, Snapshot};
use crate::state_machine::Call;

/// A live snapshot pointer, or an error message.
unsafe fn snapshot_ref<'a>(p: Fmi2FmuState) -> Result<&'a Snapshot, &'static str> {
    if p.is_null() || !registry::contains(p as usize, Kind::State) {
        Err("the FMU state is NULL, freed or not made by this FMU")
    } else {
        // SAFETY: registered snapshot pointers are live Box<Snapshot>.
        Ok(unsafe { &*(p as *const Snapshot) })
    }
}

/// The serialized bytes of the state `p` (an error of `name`, logged, if it is not live).
///
/// # Safety
/// `p` is NULL or a pointer the host got from this layer (checked against the registry).
unsafe fn encoded<M: Model>(
    i: &Instance<M>,
    p: Fmi2FmuState,
    name: &str,
) -> Result<Vec<u8>, Fmi2Status> {
    // SAFETY: checked against the registry
    unsafe { snapshot_ref(p) }
        .map_err(String::from)
        .and_then(encode_snapshot)
        .map_err(|e| i.error(&format!("{name}: {e}")))
}

/// fmi2GetFMUstate / fmi3GetFMUState: allocate a snapshot, or overwrite the one `*state`
/// points to.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn get_fmu_state<M: Model>(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            if state.is_null() {
                return i.error(&format!("{name}: FMUstate is NULL"));
            }
            let snap = match i.snapshot(name) {
                Ok(s) => s,
                Err(s) => return s,
            };
            let old = *state;
            if !old.is_null() && registry::contains(old as usize, Kind::State) {
                *(old as *mut Snapshot) = snap;
            } else {
                let p = Box::into_raw(Box::new(snap));
                registry::insert(p as usize, Kind::State);
                *state = p as Fmi2FmuState;
            }
            FMI2_OK
        })
    }
}

/// fmi2SetFMUstate / fmi3SetFMUState.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn set_fmu_state<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| match snapshot_ref(state) {
            Ok(s) => {
                let s = s.clone();
                status(i.restore(&s, name))
            }
            Err(e) => i.error(&format!("{name}: {e}")),
        })
    }
}

/// fmi2FreeFMUstate / fmi3FreeFMUState.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn free_fmu_state<M: Model>(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with_allowed::<M>(c, Call::FreeFmuState, name, |i| {
            if state.is_null() {
                return i.error(&format!("{name}: FMUstate is NULL"));
            }
            let p = *state;
            if p.is_null() {
                return FMI2_OK; // freeing NULL is a no-op
            }
            if !registry::remove(p as usize, Kind::State) {
                return i.error(&format!(
                    "{name}: the FMU state was already freed or not made by this FMU"
                ));
            }
            drop(Box::from_raw(p as *mut Snapshot));
            *state = std::ptr::null_mut();
            FMI2_OK
        })
    }
}

/// fmi2SerializedFMUstateSize / fmi3SerializedFMUStateSize.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn serialized_size<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with_allowed::<M>(c, Call::SerializedFmuStateSize, name, |i| {
            if size.is_null() {
                return i.error(&format!("{name}: size is NULL"));
            }
            match encoded(i, state, name) {
                Ok(b) => {
                    *size = b.len();
                    FMI2_OK
                }
                Err(s) => s,
            }
        })
    }
}

/// fmi2SerializeFMUstate / fmi3SerializeFMUState into `size` bytes, the size
/// `size_function` answered.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules: `bytes` has `size` writable bytes.
pub unsafe fn serialize<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut u8,
    size: usize,
    name: &str,
    size_function: &str,
) -> Fmi2Status {
    unsafe {
        with_allowed::<M>(c, Call::SerializeFmuState, name, |i| {
            let b = match encoded(i, state, name) {
                Ok(b) => b,
                Err(s) => return s,
            };
            if b.len() != size {
                return i.error(&format!(
                    "{name}: size {size} differs from {size_function} {}",
                    b.len()
                ));
            }
            let Some(out) = slice_mut(bytes, size) else {
                return i.error(&format!("{name}: serializedState is NULL"));
            };
            out.copy_from_slice(&b);
            FMI2_OK
        })
    }
}

/// fmi2DeSerializeFMUstate / fmi3DeserializeFMUState: a new state from `size` bytes.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules: `bytes` has `size` bytes.
pub unsafe fn deserialize<M: Model>(
    c: Fmi2Component,
    bytes: *const u8,
    size: usize,
    state: *mut Fmi2FmuState,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with_allowed::<M>(c, Call::DeSerializeFmuState, name, |i| {
            let (Some(b), false) = (slice(bytes, size), state.is_null()) else {
                return i.error(&format!("{name}: serializedState or FMUstate is NULL"));
            };
            match decode_snapshot(b) {
                Ok(s) if s.guid != i.id() => i.foreign_state(name),
                Ok(s) => {
                    let p = Box::into_raw(Box::new(s));
                    registry::insert(p as usize, Kind::State);
                    *state = p as Fmi2FmuState;
                    FMI2_OK
                }
                Err(e) => i.error(&format!("{name}: {e}")),
            }
        })
    }
}

/// The six FMU-state symbols of either version's shim, named by the version (get, set, free,
/// serialized size, serialize, deserialize): the instance, status, state and byte types, then
/// the six names. The model type `M` is the enclosing shim's.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmu_states {
    ($inst:ty, $status:ty, $state:ty, $byte:ty;
     $get:ident, $set:ident, $free:ident, $size:ident, $serialize:ident, $deserialize:ident) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(c: $inst, s: *mut $state) -> $status {
            unsafe { $crate::fmu_state::get_fmu_state::<M>(c, s, stringify!($get)) }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $set(c: $inst, s: $state) -> $status {
            unsafe { $crate::fmu_state::set_fmu_state::<M>(c, s, stringify!($set)) }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $free(c: $inst, s: *mut $state) -> $status {
            unsafe { $crate::fmu_state::free_fmu_state::<M>(c, s, stringify!($free)) }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $size(c: $inst, s: $state, size: *mut usize) -> $status {
            unsafe { $crate::fmu_state::serialized_size::<M>(c, s, size, stringify!($size)) }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $serialize(
            c: $inst,
            s: $state,
            b: *mut $byte,
            n: usize,
        ) -> $status {
            let (name, size) = (stringify!($serialize), stringify!($size));
            unsafe { $crate::fmu_state::serialize::<M>(c, s, b.cast(), n, name, size) }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $deserialize(
            c: $inst,
            b: *const $byte,
            n: usize,
            s: *mut $state,
        ) -> $status {
            let name = stringify!($deserialize);
            unsafe { $crate::fmu_state::deserialize::<M>(c, b.cast(), n, s, name) }
        }
    };
}
