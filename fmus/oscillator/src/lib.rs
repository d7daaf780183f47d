//! The oscillator FMU.
