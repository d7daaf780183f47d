//! Coupler geometry: frame (node) motion <-> actuator strokes, docs/transform.md (the
//! coupler and the two actuators).
//!
//! Two horizontal actuators act on a rigid coupler bolted at joint 7, at `xv` = 0.2667 m from the
//! node horizontally and `yv_i` = -/+0.127 m vertically (254 mm apart). With
//! `dv = sqrt(xv^2 + yv^2)` and `alpha_i = atan(yv_i / xv)` (the benchmark prints
//! dv = 0.29539 m, alpha = -/+25.4633 deg):
//!
//! - frame to actuator (exact): `x_ai = x + dv (cos(theta + alpha_i) - cos alpha_i)`;
//! - actuator to frame (exact inverse): `theta = asin((x_a1 - x_a2) / (2 dv sin alpha2))`,
//!   `x = x_a1 - dv (cos(alpha1 + theta) - cos alpha1)`;
//! - small-angle (first-order) version: `x_ai = x - yv_i theta`, i.e.
//!   `x_a1 = x + 0.127 theta`, `x_a2 = x - 0.127 theta`, and its inverse
//!   `x = (x_a1 + x_a2) / 2`, `theta = (x_a1 - x_a2) / (2 * 0.127)`.
//!
//! `x` and the strokes are in m, `theta` in rad, counterclockwise (the benchmark passes
//! `theta = -U21` of SAP2000). The `_mm` helpers take and give strokes in mm, as the
//! actuators and the control plant use them. docs/transform.md shows what the small-angle
//! version costs over +/-50 mm and +/-0.05 rad.

use crate::portable_math::{asin, atan2, cos, hypot, sin};

/// Horizontal distance from the node (joint 7) to the actuator attachment points [m].
pub const XV: f64 = 0.2667;
/// Vertical offsets of actuator 1 and actuator 2 from the node [m] (254 mm apart).
pub const YV: [f64; 2] = [-0.127, 0.127];

/// Lever arm `dv = sqrt(xv^2 + yv^2)` [m] (the benchmark prints 0.29539).
pub fn dv() -> f64 {
    hypot(XV, YV[1])
}

/// Angles `alpha_i = atan(yv_i / xv)` of the two lever arms [rad] (the benchmark prints
/// -/+25.4633 deg).
pub fn alpha() -> [f64; 2] {
    [atan2(YV[0], XV), atan2(YV[1], XV)]
}

/// `dv`, `alpha_i` and their cosines and sine, computed once (the same values as [`dv`] and
/// [`alpha`]: the transforms run every step and need no trigonometry of constants).
struct Geometry {
    dv: f64,
    alpha: [f64; 2],
    cos_alpha: [f64; 2],
    /// `2 dv sin alpha2`, the stroke difference of a quarter turn.
    span: f64,
}

static GEOMETRY: std::sync::LazyLock<Geometry> = std::sync::LazyLock::new(|| {
    let (dv, alpha) = (dv(), alpha());
    Geometry {
        dv,
        alpha,
        cos_alpha: alpha.map(cos),
        span: 2.0 * dv * sin(alpha[1]),
    }
});

/// Node motion: horizontal displacement `x` [m] and counterclockwise rotation `theta` [rad].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub x: f64,
    pub theta: f64,
}

/// Why an actuator pair has no frame pose: the stroke difference asks for |sin theta| > 1.
#[derive(Clone, Debug, PartialEq)]
pub struct TransformError(pub String);

impl std::fmt::Display for TransformError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for TransformError {}

/// Exact frame -> actuator strokes [m].
pub fn frame_to_actuators(frame: Frame) -> [f64; 2] {
    let g = &*GEOMETRY;
    [0, 1].map(|i| frame.x + g.dv * (cos(frame.theta + g.alpha[i]) - g.cos_alpha[i]))
}

/// Exact actuator strokes [m] -> frame. Errors when the strokes differ by more than the coupler
/// can rotate (`|x_a1 - x_a2| > 2 dv sin alpha2` = 254 mm) or are not finite.
pub fn actuators_to_frame(strokes: [f64; 2]) -> Result<Frame, TransformError> {
    if !strokes.iter().all(|s| s.is_finite()) {
        return Err(TransformError(format!(
            "actuator strokes {strokes:?} m are not finite; check the stroke inputs"
        )));
    }
    let g = &*GEOMETRY;
    let s = (strokes[0] - strokes[1]) / g.span;
    if s.abs() > 1.0 {
        return Err(TransformError(format!(
            "actuator strokes {strokes:?} m differ by more than the coupler allows \
             ({:.3} m); check the stroke units (m expected here, mm in the _mm helpers)",
            g.span
        )));
    }
    let theta = asin(s);
    let x = strokes[0] - g.dv * (cos(g.alpha[0] + theta) - g.cos_alpha[0]);
    Ok(Frame { x, theta })
}

/// Small-angle (first-order) frame -> actuator strokes [m]: `x_ai = x - yv_i theta`.
pub fn frame_to_actuators_linear(frame: Frame) -> [f64; 2] {
    [0, 1].map(|i| frame.x - YV[i] * frame.theta)
}

/// Small-angle (first-order) actuator strokes [m] -> frame, the inverse of
/// [`frame_to_actuators_linear`].
pub fn actuators_to_frame_linear(strokes: [f64; 2]) -> Frame {
    Frame {
        x: 0.5 * (strokes[0] + strokes[1]),
        theta: (strokes[0] - strokes[1]) / (YV[1] - YV[0]),
    }
}

/// Exact frame -> actuator strokes in mm.
pub fn frame_to_actuators_mm(frame: Frame) -> [f64; 2] {
    frame_to_actuators(frame).map(|s| s * 1e3)
}

/// Exact actuator strokes in mm -> frame (x in m, theta in rad).
pub fn actuators_mm_to_frame(strokes_mm: [f64; 2]) -> Result<Frame, TransformError> {
    actuators_to_frame(strokes_mm.map(|s| s * 1e-3))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_matches_the_published_numbers() {
        assert!((dv() - 0.29539).abs() < 1e-5, "dv = {}", dv());
        let a = alpha().map(f64::to_degrees);
        assert!(
            (a[0] + 25.4633).abs() < 1e-4 && (a[1] - 25.4633).abs() < 1e-4,
            "{a:?}"
        );
        // dv sin(alpha_i) is the vertical offset itself
        assert!((dv() * alpha()[1].sin() - 0.127).abs() < 1e-15);
    }

    #[test]
    fn round_trip_within_1e_12_over_the_stroke_and_rotation_range() {
        let n = 101;
        let mut worst = (0.0f64, 0.0f64);
        for i in 0..n {
            for j in 0..n {
                let x = -0.05 + 0.1 * i as f64 / (n - 1) as f64;
                let theta = -0.05 + 0.1 * j as f64 / (n - 1) as f64;
                let back = actuators_to_frame(frame_to_actuators(Frame { x, theta })).unwrap();
                worst.0 = worst.0.max((back.x - x).abs());
                worst.1 = worst.1.max((back.theta - theta).abs());
                // and the other way round: strokes -> frame -> strokes
                let s = frame_to_actuators(Frame { x, theta });
                let s2 = frame_to_actuators(actuators_to_frame(s).unwrap());
                assert!((s2[0] - s[0]).abs() < 1e-12 && (s2[1] - s[1]).abs() < 1e-12);
            }
        }
        assert!(
            worst.0 < 1e-12 && worst.1 < 1e-12,
            "worst round-trip error {worst:?}"
        );
    }

    #[test]
    fn exact_transform_agrees_with_an_independent_rigid_body_construction() {
        // Rotate the attachment point (xv, yv_i) about the node by theta (counterclockwise)
        // and translate by x: its horizontal motion is the stroke.
        for &(x, theta) in &[(0.01, 0.03), (-0.04, -0.05), (0.0, 0.02)] {
            let s = frame_to_actuators(Frame { x, theta });
            for i in 0..2 {
                let (c, sn) = (f64::cos(theta), f64::sin(theta));
                let moved = x + c * XV - sn * YV[i];
                assert!(
                    (s[i] - (moved - XV)).abs() < 1e-15,
                    "actuator {i}: {} vs {}",
                    s[i],
                    moved - XV
                );
            }
        }
    }

    #[test]
    fn linear_version_is_the_first_order_expansion() {
        let f = Frame {
            x: 0.003,
            theta: 1e-6,
        };
        let (e, l) = (frame_to_actuators(f), frame_to_actuators_linear(f));
        assert!((e[0] - l[0]).abs() < 1e-12 && (e[1] - l[1]).abs() < 1e-12);
        let back = actuators_to_frame_linear(l);
        assert!((back.x - f.x).abs() < 1e-15 && (back.theta - f.theta).abs() < 1e-15);
        // the next terms of the series: -xv theta^2 / 2 + yv_i theta^3 / 6 (+ O(theta^4))
        let t = 0.05f64;
        let (e, l) = (
            frame_to_actuators(Frame { x: 0.0, theta: t }),
            frame_to_actuators_linear(Frame { x: 0.0, theta: t }),
        );
        for i in 0..2 {
            let series = -XV * t * t / 2.0 + YV[i] * t.powi(3) / 6.0;
            assert!(((e[i] - l[i]) - series).abs() < 1e-7, "actuator {i}");
        }
    }

    #[test]
    fn mm_helpers_and_errors() {
        let f = Frame {
            x: 0.02,
            theta: -0.01,
        };
        let mm = frame_to_actuators_mm(f);
        let m = frame_to_actuators(f);
        assert!((mm[0] - 1e3 * m[0]).abs() < 1e-12);
        let back = actuators_mm_to_frame(mm).unwrap();
        assert!((back.x - f.x).abs() < 1e-12 && (back.theta - f.theta).abs() < 1e-12);
        let e = actuators_to_frame([0.2, -0.2]).unwrap_err();
        assert!(e.0.contains("coupler"), "{e}");
        assert!(actuators_to_frame([f64::NAN, 0.0])
            .unwrap_err()
            .0
            .contains("not finite"));
    }
}
