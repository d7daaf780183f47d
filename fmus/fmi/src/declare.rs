//! [`variables!`](crate::variables): an FMU declares each variable once, as a typed handle and
//! its row of the variable table, after the Reference FMUs' `config.h` enum of value references
//! and the `model.c` switch over it.

/// Declare an FMU's variables in one module: each entry `NAME: Type = "name".setter()...`
/// becomes the handle `NAME` (`Type` is [`Real`](crate::Real), [`Int`](crate::Int),
/// [`Bool`](crate::Bool) or [`Str`](crate::Str)) and the row `Var::of(NAME).setter()...` of
/// `variables()`, the table modelDescription.xml is generated from. Value references are
/// 0, 1, 2, ... in declaration order (an enum numbers them), so inserting a variable renumbers
/// the ones after it and nothing else changes. The setters are [`Var`](crate::Var)'s; the
/// module sees the items of the module it is declared in.
///
/// ```
/// marths_fmi::variables! {
///     /// The variables of a gain.
///     pub mod vr {
///         K: Real = "k".parameter().start(2.0).unit("1").doc("gain"),
///         U: Real = "u".input().start(0.0).doc("input"),
///         Y: Real = "y".output().doc("k u"),
///     }
/// }
/// assert_eq!((vr::K.vr(), vr::Y.vr(), vr::Y.name()), (0, 2, "y"));
/// assert_eq!(vr::variables()[1].name, "u");
/// ```
#[macro_export]
macro_rules! variables {
    (
        $(#[$doc:meta])*
        $vis:vis mod $module:ident {
            $(
                $(#[$meta:meta])*
                $id:ident : $ty:ident = $name:literal $(. $setter:ident ( $($arg:tt)* ))*
            ),* $(,)?
        }
    ) => {
        $(#[$doc])*
        $vis mod $module {
            #[allow(unused_imports)]
            use super::*;

            /// Value references in declaration order.
            #[allow(non_camel_case_types, clippy::upper_case_acronyms, dead_code)]
            #[repr(u32)]
            enum __ValueReference {
                $($id),*
            }

            $(
                $(#[$meta])*
                pub const $id: $crate::$ty = $crate::$ty::new(__ValueReference::$id as u32, $name);
            )*

            /// The variable table in value-reference order (the one source of
            /// modelDescription.xml).
            pub fn variables() -> ::std::vec::Vec<$crate::Var> {
                ::std::vec![$($crate::Var::of($id) $(. $setter ( $($arg)* ))*),*]
            }
        }
    };
}
