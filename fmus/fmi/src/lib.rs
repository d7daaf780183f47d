//! The one Co-Simulation export layer of the marths FMUs, FMI 2.0 and FMI 3.0 from the same
//! model.
//!
//! An FMU crate declares its variables once with [`variables!`] (typed handles and the
//! variable table), implements the safe [`Model`] trait (its physics, built at initialization)
//! and calls [`export_fmu!`] once; this crate holds every `unsafe` and `extern "C"` of the suite:
//! all fmi2* and fmi3* functions, the co-simulation state machines, logging, the panic guard and
//! FMU state (de)serialization, after the Modelica Association's Reference FMUs
//! (`fmi2Functions.c`, `fmi3Functions.c` over `cosimulation.c`).
//!
//! One version-independent core serves both versions, each concept in its module: the entry
//! guard ([`guard`], with the C arguments of [`c_args`]), the life cycle ([`life_cycle`]),
//! values ([`values`], their C representation in [`c_values`]), the step ([`stepping`]), FMU
//! states ([`fmu_state`], their content in [`snapshot`]) and the refusal of unsupported
//! functions ([`unsupported`]), over the safe instance logic ([`instance`]) and the variable
//! table ([`described`]). The thin
//! per-version shims [`fmi2`] and [`fmi3`] convert the C arguments of each version's symbols
//! and call the core; [`version`] says what differs in the shared instance logic.

pub mod c_args;
pub mod c_values;
pub mod declare;
pub mod describe;
pub mod described;
pub mod fmi2;
pub mod fmi3;
pub mod fmu_state;
pub mod guard;
pub mod handles;
pub mod initial_dependencies;
pub mod instance;
pub mod life_cycle;
pub mod logger;
pub mod model;
pub mod registry;
pub mod snapshot;
pub mod state;
pub mod state_machine;
pub mod stepping;
pub mod unsupported;
pub mod uri;
pub mod values;
pub mod variables;
pub mod version;

/// The C typedefs of the FMI 2.0 headers, shared with the master's loader.
pub use model_description::c_types;

pub use described::Described;
pub use handles::{Bin, Bool, Handle, Int, Real, Str};
pub use model::{Context, Error, FmuSpec, Model, Result, Severity, Values};
pub use variables::{Causality, Initial, Value, Var, VarType, Variability};

/// The [`Described`] of a model, shared by its live instances: built at the first
/// fmi2Instantiate, dropped with the last fmi2FreeInstance (so unloading the library leaks
/// nothing). An error is an inconsistent variable table, reported by fmi2Instantiate.
pub fn shared_description<M: Model>(
    cache: &'static std::sync::Mutex<std::sync::Weak<Described>>,
) -> std::result::Result<std::sync::Arc<Described>, String> {
    let mut weak = cache.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(d) = weak.upgrade() {
        return Ok(d);
    }
    let d = std::sync::Arc::new(Described::new(M::spec())?);
    *weak = std::sync::Arc::downgrade(&d);
    Ok(d)
}

/// After an instance is freed: once no instance holds the description, drop the cache's weak
/// reference too, which releases the Arc's allocation.
pub fn release_description(cache: &'static std::sync::Mutex<std::sync::Weak<Described>>) {
    let mut weak = cache.lock().unwrap_or_else(|e| e.into_inner());
    if weak.strong_count() == 0 {
        *weak = std::sync::Weak::new();
    }
}

/// A generated modelDescription.xml for the packager (`symbol`: marthsModelDescription,
/// marthsModelDescription3): `xml` of the description `served` keeps until the library is
/// unloaded, or NULL (the error on stderr) if the table is inconsistent.
pub fn served_description(
    described: fn() -> std::result::Result<std::sync::Arc<Described>, String>,
    symbol: &str,
    xml: fn(&Described) -> &std::ffi::CStr,
) -> *const std::ffi::c_char {
    type Served = std::result::Result<std::sync::Arc<Described>, String>;
    static SERVED: std::sync::OnceLock<Served> = std::sync::OnceLock::new();
    match std::panic::catch_unwind(|| SERVED.get_or_init(described)) {
        Ok(Ok(d)) => xml(d).as_ptr(),
        Ok(Err(e)) => {
            eprintln!("{symbol}: {e}");
            std::ptr::null()
        }
        Err(_) => std::ptr::null(),
    }
}

/// Emit the FMI 2.0 and the FMI 3.0 Co-Simulation C ABI (every fmi2* and fmi3* function of
/// the standards) for one [`Model`] type, plus `marthsModelDescription()` and
/// `marthsModelDescription3()`, which return the generated modelDescription.xml of each
/// version (the packager reads them from the built library). Instances of both versions share
/// one description of the model.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        mod __marths_fmu {
            #[allow(unused_imports)]
            use super::*;
            pub type M = $model;

            /// The description shared by the live instances of both FMI versions.
            pub static SHARED: std::sync::Mutex<std::sync::Weak<$crate::Described>> =
                std::sync::Mutex::new(std::sync::Weak::new());
            pub fn described() -> std::result::Result<std::sync::Arc<$crate::Described>, String> {
                $crate::shared_description::<M>(&SHARED)
            }
        }
        $crate::export_fmi2!();
        $crate::export_fmi3!();
    };
}
