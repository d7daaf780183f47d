//! The structure FMU.
