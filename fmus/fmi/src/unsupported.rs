//! The functions the capability flags (or the missing interface types and modes) declare
//! unsupported, in both FMI versions: an error with a message naming the flag. FMI 2.0 checks
//! the call's state first, as its state table lists these functions; FMI 3.0 refuses them in
//! every state (only a fatal instance answers fatal).

use crate::c_types::*;
use crate::guard::with;
use crate::instance::Instance;
use crate::model::Model;
use crate::state_machine::Call;

/// `name`, unsupported because `why`: after the state check of `call` where the version's
/// table has one (FMI 2.0), else after the fatal check only.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules.
pub unsafe fn unsupported<M: Model>(
    c: Fmi2Component,
    call: Option<Call>,
    name: &str,
    why: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            let checked = match call {
                Some(call) => i.allow(call, name),
                None => i.alive(name),
            };
            match checked {
                Ok(()) => not_supported(i, name, why),
                Err(s) => s,
            }
        })
    }
}

/// The refusal of a function the FMU does not provide, naming the capability that says so.
fn not_supported<M: Model>(i: &Instance<M>, name: &str, why: &str) -> Fmi2Status {
    i.error(&format!("{name} is not supported: {why}"))
}

/// The `extern "C"` symbols of unsupported functions, for either version's shim:
/// `name(argument types) [as Call] => why`, each answering an error with "`name` is not
/// supported: `why`" after the state check of `Call` where one is given (FMI 2.0), else after
/// the fatal check ([`unsupported`]). The instance and status types are the first two
/// arguments; the model type `M` is the enclosing shim's.
#[doc(hidden)]
#[macro_export]
macro_rules! __unsupported_calls {
    ($inst:ty, $status:ty; $($name:ident($($arg:ty),* $(,)?) $(as $call:ident)? => $why:expr;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(c: $inst, $(_: $arg),*) -> $status {
                let call: Option<$crate::state_machine::Call> =
                    None $(.or(Some($crate::state_machine::Call::$call)))?;
                unsafe { $crate::unsupported::unsupported::<M>(c, call, stringify!($name), $why) }
            }
        )*
    };
}
