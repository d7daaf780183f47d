//! Elementary functions that give the same bits on every platform.
//!
//! `f64::sin`, `cos`, `atan2`, ... call the platform's C library (glibc on Linux, mingw-w64's
//! on Windows, Apple's on macOS), and those round differently in the last bit; in a feedback
//! loop such a bit grows into a visible difference between the same FMU on two machines. The
//! models' run-time paths use these instead: the `libm` crate, a Rust port of musl's libm, the
//! same code (and so the same results) on linux64, win64 and aarch64-linux. Square roots need
//! nothing: IEEE 754 rounds them exactly everywhere.

/// sin(x), x in radians.
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// cos(x), x in radians.
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// (sin(x), cos(x)).
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// sqrt(x^2 + y^2) without overflow or underflow on the way.
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

/// asin(x) [rad], in [-pi/2, pi/2].
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// The angle of the point (x, y) [rad], in (-pi, pi].
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    #[test]
    fn known_values() {
        assert_eq!(sin(0.0), 0.0);
        assert_eq!(cos(0.0), 1.0);
        assert_eq!(sin(FRAC_PI_2), 1.0);
        assert!((sin(PI / 6.0) - 0.5).abs() <= f64::EPSILON);
        assert_eq!(atan2(1.0, 1.0), FRAC_PI_4);
        assert_eq!(atan2(0.0, -1.0), PI);
        let (s, c) = sin_cos(0.3);
        assert_eq!((s, c), (sin(0.3), cos(0.3)));
        // within an ulp of the platform's (which may round the other way)
        for x in [0.1, 1.0, 2.5, -3.0, 1e-8] {
            assert!(
                (sin(x) - x.sin()).abs() <= x.sin().abs() * f64::EPSILON,
                "{x}"
            );
            assert!(
                (cos(x) - x.cos()).abs() <= x.cos().abs() * f64::EPSILON,
                "{x}"
            );
        }
    }
}
