//! The plant in `mode = state-space` (docs/MODEL.md "Control plant (state space)"): the
//! benchmark's own representation of the actuators and the frame.
//!
//! Over each hold interval `d` of a communication step (the whole step, or the piece up to a
//! sensor sample; `marths_core::sample_clock`), with the commands `u` [mm] held:
//! 1. true strokes `x(t + d) = C x(t + d)`, `x(t + d) = Ad(d) x(t) + Bd(d) u`: the identified
//!    2x2 plant (trial `n` of the uncertain plant, `marths_core::identified_plant`), exact
//!    zero-order hold for that `d` (`marths_core::hold_simulator`; `d = Ts = 1/1024 s` is the
//!    discrete plant at Ts) in whole picoseconds ([`servo_hold`]: the discretisation of a
//!    length is a function of the length alone, so a restored FMU state goes on bit for bit);
//! 2. node motion as in 3 below, at every interval's end (the true outputs are continuous).
//!
//! At each sample instant of the sensors (1024 Hz, the DAQ of the lab), held in between:
//! 1. measured strokes = true strokes + band-limited white noise (power 1.5e-7, Ts 1/1024 s,
//!    std 0.0124 mm; `marths_core::noise`, seeded), or the true strokes with `noise = false`;
//! 2. node motion `(x, theta)` from the true strokes through the exact actuator -> frame
//!    transform (`marths_core::transform::actuators_mm_to_frame`);
//! 3. F27, M21, M29 from the 5-DOF feedback force model on the true node motion
//!    (`marths_core::force_model`), as a load cell on the specimen sees it;
//! 4. load-cell forces of the two actuators from F27 and M21 ([`crate::load_cells`]).
//!
//! Commands beyond +/-[`STROKE_LIMIT_MM`] or not finite are rejected before anything
//! changes: the plant stays where it was.

use crate::outputs::measured;
use marths_core::force_model::FeedbackForce;
use marths_core::hold_simulator::{Hold, HoldSimulator};
use marths_core::identified_plant::{IdentifiedPlant, SAMPLE_TIME};
use marths_core::noise::{stream, BandLimitedWhiteNoise};
use marths_core::transform::actuators_mm_to_frame;
use serde::{Deserialize, Serialize};

use crate::load_cells::actuator_forces;
use crate::outputs::PlantOutputs;

/// Actuator stroke limit [mm]: commands beyond +/- this are rejected.
pub const STROKE_LIMIT_MM: f64 = 50.0;

/// The hold interval `hold` as the servo dynamics take it: a length of `d` seconds rounded to
/// whole picoseconds (`Hold::Period` is kept, and a length within 1 ns of the period stays
/// the period).
///
/// `marths_core::hold_simulator` discretises a length other than the period on first use and
/// keeps the matrices under the length in whole picoseconds, so the lengths within half a
/// picosecond of each other (the instants' differences a host step cut at the sensor and camera
/// instants leaves, `k / fs - t`, scatter in the last bits) share the matrices of whichever
/// came first. That cache is no part of the FMU state: a restored plant discretised the
/// lengths of its own history and went on some 1e-13 mm away from the run that was never
/// saved (a step of 1 ms, or a camera rate that does not divide 1024 Hz). Given the
/// picosecond's own length, every length of an entry is the same, and the matrices are those
/// of the length alone, the same before and after a restore. The rounding moves an interval by
/// at most 0.5 ps (5e-10 of a sample), what the shared entry moved it by before.
pub(crate) fn servo_hold(hold: Hold) -> Hold {
    match hold {
        Hold::Seconds(d) if d.is_finite() && d > 0.0 => Hold::Seconds((d * 1e12).round() / 1e12),
        other => other,
    }
}

/// Check a command pair: finite and within the stroke.
pub fn check_commands(u: [f64; 2]) -> Result<(), String> {
    for (i, v) in u.iter().enumerate() {
        if !v.is_finite() {
            return Err(format!(
                "command u{} = {v} mm is not a number; check the controller output feeding u{}",
                i + 1,
                i + 1
            ));
        }
        if v.abs() > STROKE_LIMIT_MM {
            return Err(format!(
                "command u{} = {v} mm is beyond the actuator stroke of +/-{STROKE_LIMIT_MM} mm; \
                 the step was not applied (reduce the ground motion scale or retune the \
                 controller)",
                i + 1
            ));
        }
    }
    Ok(())
}

/// The state-space plant: its discrete system, noise generator and force-model history.
/// Serializable as a whole (FMU state save/restore restores it bit-identically).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateSpacePlant {
    sim: HoldSimulator,
    noise: Option<BandLimitedWhiteNoise>,
    force: FeedbackForce,
    out: PlantOutputs,
    /// The discrete state before the current step (preallocated: to undo a refused step).
    saved: Vec<f64>,
}

impl StateSpacePlant {
    /// Trial `trial` of the plant for `seed`, at rest; `noise` switches the sensor noise.
    pub fn new(
        nominal: &IdentifiedPlant,
        trial: u32,
        seed: u64,
        noise: bool,
    ) -> Result<StateSpacePlant, String> {
        let sim = HoldSimulator::new(nominal.trial(seed, trial).state_space()?, SAMPLE_TIME)?;
        let saved = vec![0.0; sim.states()];
        let noise = noise.then(|| BandLimitedWhiteNoise::benchmark(2, seed, stream::STROKE_NOISE));
        let mut p = StateSpacePlant {
            sim,
            noise,
            force: FeedbackForce::benchmark(),
            out: PlantOutputs::default(),
            saved,
        };
        // outputs at rest: zero motion and forces, the first noise sample on the measurements
        p.out.stroke_meas = measured(&mut p.noise, [0.0; 2]);
        Ok(p)
    }

    /// Sample time of the discrete plant [s].
    pub fn sample_time(&self) -> f64 {
        SAMPLE_TIME
    }

    /// The latest outputs.
    pub fn outputs(&self) -> &PlantOutputs {
        &self.out
    }

    /// Advance one sample with the commands `u` [mm] held over it and take the sensor sample
    /// at its end; returns the outputs there. On an error nothing has changed.
    pub fn step(&mut self, u: [f64; 2]) -> Result<&PlantOutputs, String> {
        self.advance(u, Hold::Period, true)
    }

    /// Hold the commands `u` [mm] over `hold`, then take the sensor sample when `sample`
    /// (module doc); returns the outputs at the end. On an error nothing has changed.
    pub fn advance(
        &mut self,
        u: [f64; 2],
        hold: Hold,
        sample: bool,
    ) -> Result<&PlantOutputs, String> {
        check_commands(u)?;
        // The transform may refuse the new strokes: keep the old state to undo the step.
        self.saved.copy_from_slice(self.sim.state().as_slice());
        let y = self.sim.advance(&u, servo_hold(hold))?;
        let stroke = [y[0], y[1]];
        let node = match actuators_mm_to_frame(stroke) {
            Ok(node) => node,
            Err(e) => {
                self.sim.set_state(&self.saved).expect("same size");
                return Err(format!("plant strokes: {e}"));
            }
        };
        self.out.stroke = stroke;
        self.out.x_node = node.x;
        self.out.theta_node = node.theta;
        if sample {
            let forces = self.force.step(node.x, node.theta);
            self.out.stroke_meas = measured(&mut self.noise, stroke);
            self.out.forces = forces;
            self.out.load = actuator_forces(forces.f27, forces.m21, node.theta);
        }
        Ok(&self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use marths_core::data::BenchmarkDir;

    fn nominal() -> IdentifiedPlant {
        IdentifiedPlant::load(&BenchmarkDir::locate(None).unwrap()).unwrap()
    }

    #[test]
    fn rejected_commands_change_nothing() {
        let mut p = StateSpacePlant::new(&nominal(), 0, 3, true).unwrap();
        p.step([5.0, -2.0]).unwrap();
        let before = p.clone();
        for u in [
            [50.5, 0.0],
            [0.0, -51.0],
            [f64::NAN, 0.0],
            [0.0, f64::INFINITY],
        ] {
            let e = p.step(u).unwrap_err();
            assert!(e.contains("u1") || e.contains("u2"), "{e}");
            assert_eq!(p, before, "state changed by a rejected step {u:?}");
        }
        assert!(p.step([50.0, -50.0]).is_ok(), "the limit itself is allowed");
    }

    #[test]
    fn steady_state_follows_dc_gain_and_forces_are_static() {
        let plant = nominal();
        let g = plant.dc_gain();
        let mut p = StateSpacePlant::new(&plant, 0, 1, false).unwrap();
        let u = [10.0, 4.0];
        for _ in 0..4096 {
            p.step(u).unwrap();
        }
        let o = *p.outputs();
        for (i, gi) in g.iter().enumerate() {
            let want = gi[0] * u[0] + gi[1] * u[1];
            assert!(
                (o.stroke[i] - want).abs() < 1e-9,
                "stroke {i}: {} vs {want}",
                o.stroke[i]
            );
            assert_eq!(o.stroke_meas[i], o.stroke[i], "noise off");
        }
        // at rest the force model gives its static part: K T [x, theta]
        let m = marths_core::force_model::FrameModel::benchmark();
        let kt = m.k * m.condensation();
        let st = kt * nalgebra::Vector2::new(o.x_node, o.theta_node);
        assert!((o.forces.f27 - st[0]).abs() < 1e-6 * st[0].abs());
        assert!((o.forces.m21 - st[1]).abs() < 1e-6 * st[1].abs().max(1.0));
        let sum = o.load[0] + o.load[1];
        assert!((sum - o.forces.f27).abs() < 1e-9 * o.forces.f27.abs());
    }

    #[test]
    fn noise_is_reproducible_and_switchable() {
        let run = |seed, noise| {
            let mut p = StateSpacePlant::new(&nominal(), 1, seed, noise).unwrap();
            (0..200)
                .map(|k| p.step([(k as f64 * 0.05).sin(), 0.0]).unwrap().stroke_meas)
                .collect::<Vec<_>>()
        };
        let bits = |v: Vec<[f64; 2]>| {
            v.iter()
                .flat_map(|s| s.map(f64::to_bits))
                .collect::<Vec<u64>>()
        };
        assert_eq!(bits(run(9, true)), bits(run(9, true)));
        assert_ne!(bits(run(9, true)), bits(run(10, true)));
        assert_ne!(bits(run(9, true)), bits(run(9, false)));
    }
}
