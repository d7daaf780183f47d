//! The plant in `mode = state-space` (BENCHMARK.md "Control plant", "Substructuring"): the
//! benchmark's own representation of the actuators and the frame.
//!
//! Each sample of Ts = 1/1024 s, with the commands `u` [mm] held over the sample:
//! 1. true strokes `x(t + Ts) = C x_d[k+1]`, `x_d[k+1] = Ad x_d[k] + Bd u[k]`: the identified
//!    2x2 plant (trial `n` of the uncertain plant, `marths_core::identified_plant`), exact
//!    zero-order hold;
//! 2. measured strokes = true strokes + band-limited white noise (power 1.5e-7, Ts 1/1024 s,
//!    std 0.0124 mm; `marths_core::noise`, seeded), or the true strokes with `noise = false`;
//! 3. node motion `(x, theta)` from the true strokes through the exact actuator -> frame
//!    transform (`marths_core::transform::actuators_mm_to_frame`);
//! 4. F27, M21, M29 from the 5-DOF feedback force model on the true node motion
//!    (`marths_core::force_model`), as a load cell on the specimen sees it;
//! 5. load-cell forces of the two actuators from F27 and M21 ([`crate::load_cells`]).
//!
//! Commands beyond +/-[`STROKE_LIMIT_MM`] or not finite are rejected before anything
//! changes: the plant stays where it was.

use crate::outputs::measured;
use marths_core::force_model::FeedbackForce;
use marths_core::identified_plant::{IdentifiedPlant, SAMPLE_TIME};
use marths_core::lti::DiscreteSimulator;
use marths_core::noise::{stream, BandLimitedWhiteNoise};
use marths_core::transform::actuators_mm_to_frame;
use serde::{Deserialize, Serialize};

use crate::load_cells::actuator_forces;
use crate::outputs::PlantOutputs;

/// Actuator stroke limit [mm]: commands beyond +/- this are rejected.
pub const STROKE_LIMIT_MM: f64 = 50.0;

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
    sim: DiscreteSimulator,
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
        let sys = nominal.trial(seed, trial).discrete()?;
        let saved = vec![0.0; sys.dims().0];
        let noise = noise.then(|| BandLimitedWhiteNoise::benchmark(2, seed, stream::STROKE_NOISE));
        let mut p = StateSpacePlant {
            sim: DiscreteSimulator::new(sys),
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

    /// Advance one sample with the commands `u` [mm] held over it; returns the outputs at its
    /// end. On an error nothing has changed.
    pub fn step(&mut self, u: [f64; 2]) -> Result<&PlantOutputs, String> {
        check_commands(u)?;
        // The transform may refuse the new strokes: keep the old state to undo the step.
        self.saved.copy_from_slice(self.sim.state().as_slice());
        let y = self.sim.advance(&u);
        let stroke = [y[0], y[1]];
        let node = match actuators_mm_to_frame(stroke) {
            Ok(node) => node,
            Err(e) => {
                self.sim.set_state(&self.saved).expect("same size");
                return Err(format!("plant strokes: {e}"));
            }
        };
        let forces = self.force.step(node.x, node.theta);
        let stroke_meas = measured(&mut self.noise, stroke);
        self.out = PlantOutputs {
            stroke_meas,
            stroke,
            x_node: node.x,
            theta_node: node.theta,
            forces,
            load: actuator_forces(forces.f27, forces.m21, node.theta),
            x_camera: 0.0,
            theta_camera: 0.0,
            frame: 0,
        };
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
