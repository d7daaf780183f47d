//! The seed study's MIMO PI (docs/MODEL.md "Controllers"): one PI per actuator on
//! the stroke error, derivative term omitted, `C1(s) = 1.95 + 0.71/s`, `C2(s) = 3.00 + 0.2/s`.
//!
//! Discretised at `h = 1/1024 s` with the backward-Euler integrator `1/s -> h z / (z - 1)`:
//! `I[k] = I[k-1] + Ki h e[k]`, `u[k] = Kp e[k] + I[k]`.
//!
//! Anti-windup by clamping (conditional integration): when the unsaturated command exceeds the
//! stroke limit `u_max` and the error would drive it further out, the integrator keeps
//! `I[k-1]`; the command is clamped to `[-u_max, u_max]`.

use serde::{Deserialize, Serialize};

/// The seed's gains: proportional `[Kp1, Kp2]` [mm/mm] and integral `[Ki1, Ki2]` [1/s].
pub const SEED_KP: [f64; 2] = [1.95, 3.00];
pub const SEED_KI: [f64; 2] = [0.71, 0.2];

/// Two independent discrete PI controllers with clamping anti-windup.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MimoPi {
    kp: [f64; 2],
    ki: [f64; 2],
    h: f64,
    integral: [f64; 2],
}

impl MimoPi {
    /// PI gains `kp`, `ki` and sample time `h` [s]; gains must be finite and >= 0.
    pub fn new(kp: [f64; 2], ki: [f64; 2], h: f64) -> Result<MimoPi, String> {
        for (name, g) in [
            ("kp1", kp[0]),
            ("kp2", kp[1]),
            ("ki1", ki[0]),
            ("ki2", ki[1]),
        ] {
            if !(g.is_finite() && g >= 0.0) {
                return Err(format!(
                    "PI gain {name} = {g} is not valid; give a finite gain >= 0 \
                     (the seed's: kp = 1.95 / 3.00, ki = 0.71 / 0.2)"
                ));
            }
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("PI sample time {h} s must be finite and positive"));
        }
        Ok(MimoPi {
            kp,
            ki,
            h,
            integral: [0.0; 2],
        })
    }

    /// One sample: error `e` [mm] -> command [mm], clamped to `+/-u_max`.
    pub fn step(&mut self, e: [f64; 2], u_max: f64) -> [f64; 2] {
        let mut u = [0.0; 2];
        for i in 0..2 {
            let integral = self.integral[i] + self.ki[i] * self.h * e[i];
            let unsat = self.kp[i] * e[i] + integral;
            let winding = unsat.abs() > u_max && unsat * e[i] > 0.0;
            if !winding {
                self.integral[i] = integral;
            }
            u[i] = (self.kp[i] * e[i] + self.integral[i]).clamp(-u_max, u_max);
        }
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_continuous_pi_on_a_ramp() {
        // e = 1 constant: u(t) = Kp + Ki t; backward Euler gives Kp + Ki h k exactly.
        let h = 1.0 / 1024.0;
        let mut pi = MimoPi::new(SEED_KP, SEED_KI, h).unwrap();
        let mut u = [0.0; 2];
        for _ in 0..1024 {
            u = pi.step([1.0, -1.0], 50.0);
        }
        assert!((u[0] - (1.95 + 0.71)).abs() < 1e-12, "{u:?}");
        assert!((u[1] + (3.00 + 0.2)).abs() < 1e-12, "{u:?}");
    }

    #[test]
    fn anti_windup_keeps_the_integrator_at_the_limit() {
        let mut pi = MimoPi::new([1.0, 1.0], [100.0, 100.0], 1e-2).unwrap();
        for _ in 0..1000 {
            let u = pi.step([10.0, 0.0], 5.0);
            assert!(u[0] <= 5.0);
        }
        // the integrator stopped near the limit, so reversing the error leaves saturation at once
        let u = pi.step([-1.0, 0.0], 5.0);
        assert!(u[0] < 5.0, "wound up: {u:?}");
        assert!(MimoPi::new([-1.0, 0.0], [0.0; 2], 1e-3)
            .unwrap_err()
            .contains("kp1"));
        assert!(MimoPi::new([1.0, 0.0], [f64::NAN, 0.0], 1e-3)
            .unwrap_err()
            .contains("ki1"));
    }
}
