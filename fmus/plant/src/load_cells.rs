//! Load cells of the two actuators: the forces the actuators apply to the coupler, from the
//! nodal force and moment they must deliver at joint 7 (docs/transform.md: the
//! coupler and the two actuators).
//!
//! Statics (virtual work on the exact coupler geometry of `marths_core::transform`): the
//! actuators act horizontally at the lever arms `dv`, angles `alpha_i`; with the node rotated
//! by `theta` (counterclockwise) attachment `i` sits at height `y_i = dv sin(theta + alpha_i)`
//! above the node, and `d x_ai / d theta = -y_i`. Forces `f_i` (positive pushing the coupler
//! towards +x) deliver
//!
//! `F = f1 + f2`,  `M = -(y1 f1 + y2 f2)`,
//!
//! so `f1 = (M + y2 F) / (y2 - y1)`, `f2 = -(M + y1 F) / (y2 - y1)`. At `theta = 0`:
//! `f1,2 = F/2 +/- M / 0.254 m`. Only F27 and M21 pass through the coupler; M29 (joint 6) has no
//! actuator and is not seen by these load cells.

use marths_core::portable_math::sin;
use marths_core::transform::{alpha, dv};

/// Actuator (load-cell) forces [N] delivering the nodal force `f` [N] and moment `m` [N m]
/// (counterclockwise) at node rotation `theta` [rad].
pub fn actuator_forces(f: f64, m: f64, theta: f64) -> [f64; 2] {
    let (dv, a) = (dv(), alpha());
    let y = [0, 1].map(|i| dv * sin(theta + a[i]));
    let den = y[1] - y[0];
    [(m + y[1] * f) / den, -(m + y[0] * f) / den]
}

#[cfg(test)]
mod tests {
    use super::*;
    use marths_core::transform::{frame_to_actuators, Frame};

    #[test]
    fn virtual_work_of_the_exact_transform() {
        // f . d(x_a) = F dx + M dtheta for small motions, with d(x_a) from the transform itself.
        for theta in [0.0, 0.03, -0.05] {
            let (f, m) = (1500.0, -80.0);
            let l = actuator_forces(f, m, theta);
            let base = Frame { x: 0.01, theta };
            let d = 1e-7;
            let xa0 = frame_to_actuators(base);
            let xa_x = frame_to_actuators(Frame {
                x: base.x + d,
                ..base
            });
            let xa_t = frame_to_actuators(Frame {
                theta: theta + d,
                ..base
            });
            let wx: f64 = (0..2).map(|i| l[i] * (xa_x[i] - xa0[i])).sum();
            let wt: f64 = (0..2).map(|i| l[i] * (xa_t[i] - xa0[i])).sum();
            assert!((wx - f * d).abs() < 1e-6 * f.abs() * d, "{wx} vs {}", f * d);
            assert!((wt - m * d).abs() < 1e-5 * m.abs() * d, "{wt} vs {}", m * d);
        }
    }

    #[test]
    fn level_coupler_splits_force_and_moment() {
        let l = actuator_forces(100.0, 0.0, 0.0);
        assert!((l[0] - 50.0).abs() < 1e-12 && (l[1] - 50.0).abs() < 1e-12);
        let l = actuator_forces(0.0, 25.4, 0.0);
        assert!(
            (l[0] - 100.0).abs() < 1e-9 && (l[1] + 100.0).abs() < 1e-9,
            "{l:?}"
        );
    }
}
