//! Command to servo-valve voltage (docs/MODEL.md "Control plant (state space)"):
//! `V1 = u1 / (1.053 * 7.4921) - 0.0092 / 7.4921`, `V2 = u2 / (1.055 * 7.3907) + 0.0059 / 7.3907`
//! (u in mm, V in volts); `|V| <= 3.8 V` is the check that a controller is realisable.

/// The realisability limit on the command voltages [V].
pub const VOLTAGE_LIMIT: f64 = 3.8;

/// Command voltages `[V1, V2]` of the commands `u` [mm].
pub fn command_voltage(u: [f64; 2]) -> [f64; 2] {
    [
        u[0] / (1.053 * 7.4921) - 0.0092 / 7.4921,
        u[1] / (1.055 * 7.3907) + 0.0059 / 7.3907,
    ]
}

/// Whether either voltage exceeds [`VOLTAGE_LIMIT`] in magnitude.
pub fn exceeds_limit(v: [f64; 2]) -> bool {
    v.iter().any(|x| x.abs() > VOLTAGE_LIMIT)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn voltages() {
        let v = command_voltage([0.0092 * 1.053, -0.0059 * 1.055]);
        assert!(v[0].abs() < 1e-15 && v[1].abs() < 1e-15);
        let v = command_voltage([10.0, 10.0]);
        assert!(
            (v[0] - 1.2663307).abs() < 1e-7 && (v[1] - 1.2833119).abs() < 1e-7,
            "{v:?}"
        );
        assert!(!exceeds_limit(v) && exceeds_limit([0.0, -3.81]));
    }
}
