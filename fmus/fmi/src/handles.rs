//! Typed handles of an FMU's variables: a [`Real`], [`Int`], [`Bool`], [`Str`] or [`Bin`] carries the
//! variable's value reference and name, so reading a variable as another type does not compile
//! (`Values::real` takes a `Real`) and a message about a variable takes its name from the
//! handle. [`variables!`](crate::variables) declares them; nothing else numbers variables.

use model_description::VarType;

/// What the layer needs of a handle: the base type, the value reference and the name.
pub trait Handle: Copy {
    /// The FMI 2.0 base type of the variables of this handle type.
    const TYPE: VarType;
    /// The value reference.
    fn vr(self) -> u32;
    /// The variable's name in modelDescription.xml.
    fn name(self) -> &'static str;
}

macro_rules! handle {
    ($(#[$doc:meta])* $handle:ident: $ty:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub struct $handle {
            vr: u32,
            name: &'static str,
        }

        impl $handle {
            /// The handle of value reference `vr` named `name` (for [`variables!`](crate::variables)).
            pub const fn new(vr: u32, name: &'static str) -> $handle {
                $handle { vr, name }
            }
            /// The value reference.
            pub const fn vr(self) -> u32 {
                self.vr
            }
            /// The variable's name.
            pub const fn name(self) -> &'static str {
                self.name
            }
        }

        impl Handle for $handle {
            const TYPE: VarType = VarType::$ty;
            fn vr(self) -> u32 {
                self.vr
            }
            fn name(self) -> &'static str {
                self.name
            }
        }
    };
}

handle!(
    /// A Real variable.
    Real: Real
);
handle!(
    /// An Integer variable.
    Int: Integer
);
handle!(
    /// A Boolean variable.
    Bool: Boolean
);
handle!(
    /// A String variable.
    Str: String
);
handle!(
    /// A Binary variable (FMI 3.0 only: an FMI 2.0 description leaves it out).
    Bin: Binary
);
