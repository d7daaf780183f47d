//! Rotational springs that make a chain of rigid segments bend like an Euler-Bernoulli beam
//! (docs/MODEL.md "Virtual plant": each member is split into segments joined with springs so
//! that it bends like an Euler beam).
//!
//! A member of length `L` and bending stiffness `EI` is cut into `N >= 2` rigid segments of
//! length `l = L / N`. Springs sit at the `N + 1` joints `x_i = i l`: `N - 1` interior springs
//! between segments and one at each end (towards the support or the node body). Under end loads
//! (no load along the member, as in the bay: its mass is lumped at the nodes) the bending moment
//! `M(x)` is linear. A spring of stiffness `k_i` turns by `M(x_i) / k_i`, which lumps the
//! curvature `M / EI` of its tributary length `w_i = EI / k_i`. The chain reproduces the beam's
//! end rotations and deflections exactly when the lumping integrates `1`, `x` and `x^2` exactly:
//!
//! - end springs:      `w_end = N l / (2 (N + 1))`,  `k_end = 2 (N + 1) EI / (N l)`;
//! - interior springs: `w_int = N^2 l / (N^2 - 1)`,  `k_int = (N^2 - 1) EI / (N^2 l)`.
//!
//! (Symmetric weights, `2 w_end + (N - 1) w_int = L` and `sum w_i x_i^2 = L^3 / 3`.) The chain's
//! static flexibility matrix is then the Euler beam's for any `N >= 2`, so the discrete frame has
//! the 5-DOF model's stiffness to round-off. The simpler rule `k = EI / l` inside and
//! `2 EI / l` at the ends (trapezoidal lumping) makes a cantilever `1 / (2 N^2)` too flexible
//! (0.78 % at `N = 8`). A pinned end carries no moment, so its spring is left out (a free hinge).

use serde::{Deserialize, Serialize};

/// Spring stiffnesses [N m/rad] of one member's chain.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainSprings {
    /// Between two segments.
    pub interior: f64,
    /// At either end (support or node).
    pub end: f64,
}

/// The exact springs of a member of length `length` [m], stiffness `ei` [N m^2], cut into
/// `segments` rigid pieces (module doc).
pub fn chain_springs(ei: f64, length: f64, segments: usize) -> Result<ChainSprings, String> {
    if segments < 2 {
        return Err(format!(
            "a member needs at least 2 segments for an exact spring chain, got {segments}"
        ));
    }
    if !(ei.is_finite() && ei > 0.0 && length.is_finite() && length > 0.0) {
        return Err(format!(
            "member EI = {ei} N m^2 and length = {length} m must be finite and positive"
        ));
    }
    let n = segments as f64;
    let l = length / n;
    Ok(ChainSprings {
        interior: (n * n - 1.0) * ei / (n * n * l),
        end: 2.0 * (n + 1.0) * ei / (n * l),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tip deflection and rotation of a chain clamped at x = 0 (end spring there), loaded at the
    /// free end x = L by a force `p` and a moment `m`: each spring at x_i turns by M(x_i)/k_i,
    /// which rotates everything beyond it.
    fn cantilever_tip(ei: f64, length: f64, n: usize, p: f64, m: f64) -> (f64, f64) {
        let k = chain_springs(ei, length, n).unwrap();
        let l = length / n as f64;
        let (mut defl, mut rot) = (0.0, 0.0);
        // the spring at the free end carries the end moment too (it joins the tip to its node)
        for i in 0..=n {
            let x = i as f64 * l;
            let moment = p * (length - x) + m;
            let ki = if i == 0 || i == n { k.end } else { k.interior };
            let turn = moment / ki;
            rot += turn;
            defl += turn * (length - x);
        }
        (defl, rot)
    }

    #[test]
    fn chain_reproduces_the_euler_cantilever_exactly() {
        let (ei, length) = (1.4685e5, 0.64135);
        for n in [2, 3, 8, 13] {
            let (d, r) = cantilever_tip(ei, length, n, 1000.0, 0.0);
            let d_exact = 1000.0 * length.powi(3) / (3.0 * ei);
            let r_exact = 1000.0 * length.powi(2) / (2.0 * ei);
            assert!(
                (d / d_exact - 1.0).abs() < 1e-12,
                "N = {n}: {d} vs {d_exact}"
            );
            assert!(
                (r / r_exact - 1.0).abs() < 1e-12,
                "N = {n}: {r} vs {r_exact}"
            );
            let (d, r) = cantilever_tip(ei, length, n, 0.0, 250.0);
            let d_exact = 250.0 * length.powi(2) / (2.0 * ei);
            let r_exact = 250.0 * length / ei;
            assert!(
                (d / d_exact - 1.0).abs() < 1e-12,
                "N = {n}: {d} vs {d_exact}"
            );
            assert!(
                (r / r_exact - 1.0).abs() < 1e-12,
                "N = {n}: {r} vs {r_exact}"
            );
        }
    }

    #[test]
    fn bad_members_are_rejected() {
        assert!(chain_springs(1.0, 1.0, 1)
            .unwrap_err()
            .contains("at least 2"));
        assert!(chain_springs(f64::NAN, 1.0, 8)
            .unwrap_err()
            .contains("finite"));
        assert!(chain_springs(1.0, -1.0, 8)
            .unwrap_err()
            .contains("positive"));
    }
}
