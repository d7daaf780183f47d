//! The plant in `mode = virtual` (docs/MODEL.md "Virtual plant", "Control plant
//! (state space)", "Force model"): the servo-hydraulic actuators drive the
//! physical bay in rapier, and the sensors read the bay.
//!
//! Over each hold interval `d <= Ts = 1/1024 s` of a communication step (a communication step
//! is cut at the sensor and camera instants, `marths_core::sample_clock`), with the commands
//! `u` [mm] held:
//! 1. servo-hydraulic dynamics: `s_drive(t + d) = C x(t + d)`, `x(t + d) = Ad(d) x + Bd(d) u`,
//!    the identified 2x2 plant (trial `n` of the uncertain plant, exact zero-order hold,
//!    `marths_core::hold_simulator`, for `d` in whole picoseconds:
//!    `crate::state_space::servo_hold`), the stroke the valve and its inner loop push each rod
//!    towards (the state-space mode's true stroke);
//! 2. the bay ([`crate::virtual_bay`]) advances `d` (one rapier step) with its rods driven
//!    towards `s_drive`; the rods reach it only as far as the frame's compliance and inertia
//!    let them: the true strokes are the rods' slides (the LVDTs), the node motion
//!    `(x, theta)` is the coupler's pose.
//!
//! At each sample instant of the sensors (1024 Hz), held in between:
//! 1. the load cells: the rod pins' joint forces;
//! 2. measured strokes = true strokes + band-limited white noise (power 1.5e-7, std 0.0124 mm,
//!    seeded; the state-space mode's stream), or the true strokes with `noise = false`;
//! 3. F27, M21, M29 from the 5-DOF feedback force model (`marths_core::force_model`) on the
//!    bay's true node motion, as the benchmark's load-cell model sees it (the interface the
//!    structure FMU expects, in both modes).
//!
//! The camera outputs (`x_camera`, `theta_camera`, `frame`) are written by the camera link
//! ([`crate::camera_link`]) through [`VirtualPlant::set_camera`]; they are part of the state so
//! that a restored plant reports what it reported when it was saved.
//!
//! Commands beyond +/-50 mm or not finite, and servo strokes the bay's actuators cannot take,
//! are rejected before anything changes.

use crate::outputs::measured;
use marths_core::force_model::FeedbackForce;
use marths_core::hold_simulator::{Hold, HoldSimulator};
use marths_core::identified_plant::{IdentifiedPlant, SAMPLE_TIME};
use marths_core::noise::{stream, BandLimitedWhiteNoise};
use serde::{Deserialize, Serialize};

use crate::outputs::PlantOutputs;
use crate::state_space::{check_commands, servo_hold};
use crate::virtual_bay::{BayParams, BodyPose, VirtualBay};

/// The virtual plant: servo dynamics, the bay, the noise generator, the force-model history.
/// Clone and serde as a whole (the FMU state).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct VirtualPlant {
    servo: HoldSimulator,
    bay: VirtualBay,
    noise: Option<BandLimitedWhiteNoise>,
    force: FeedbackForce,
    out: PlantOutputs,
    /// Samples taken since rest.
    samples: u64,
    /// The servo state before the current step (preallocated: to undo a refused step).
    saved: Vec<f64>,
}

impl VirtualPlant {
    /// Trial `trial` of the servo dynamics for `seed`, driving a bay of `bay` at rest; `noise`
    /// switches the sensor noise.
    pub fn new(
        nominal: &IdentifiedPlant,
        trial: u32,
        seed: u64,
        noise: bool,
        bay: &BayParams,
    ) -> Result<VirtualPlant, String> {
        let servo = HoldSimulator::new(nominal.trial(seed, trial).state_space()?, SAMPLE_TIME)?;
        let saved = vec![0.0; servo.states()];
        let noise = noise.then(|| BandLimitedWhiteNoise::benchmark(2, seed, stream::STROKE_NOISE));
        let mut p = VirtualPlant {
            servo,
            bay: VirtualBay::new(bay)?,
            noise,
            force: FeedbackForce::benchmark(),
            out: PlantOutputs::default(),
            samples: 0,
            saved,
        };
        // outputs at rest: zero motion and forces, the first noise sample on the measurements
        p.out.stroke_meas = measured(&mut p.noise, [0.0; 2]);
        Ok(p)
    }

    /// Sample time [s].
    pub fn sample_time(&self) -> f64 {
        SAMPLE_TIME
    }

    /// The latest outputs.
    pub fn outputs(&self) -> &PlantOutputs {
        &self.out
    }

    /// Sensor samples taken since rest.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// The bay (its parameters, sensors and the poses the camera draws).
    pub fn bay(&self) -> &VirtualBay {
        &self.bay
    }

    /// Poses of the bay's bodies now, for the camera.
    pub fn body_poses(&self) -> Vec<BodyPose> {
        self.bay.body_poses()
    }

    /// Record the camera's reading of the current pose.
    pub fn set_camera(&mut self, x: f64, theta: f64, frame: i32) {
        self.out.x_camera = x;
        self.out.theta_camera = theta;
        self.out.frame = frame;
    }

    /// Advance one sample with the commands `u` [mm] held over it and take the sensor sample
    /// at its end; returns the outputs there (the camera fields keep their last values). On an
    /// error nothing has changed.
    pub fn step(&mut self, u: [f64; 2]) -> Result<&PlantOutputs, String> {
        self.advance(u, Hold::Period, true)
    }

    /// Hold the commands `u` [mm] over `hold` (at most a sample plus the sample clock's
    /// tolerance, an eighth of a sample), then take the sensor sample
    /// when `sample` (module doc); returns the outputs at the end. On an error nothing has
    /// changed.
    pub fn advance(
        &mut self,
        u: [f64; 2],
        hold: Hold,
        sample: bool,
    ) -> Result<&PlantOutputs, String> {
        check_commands(u)?;
        // at most a sample and the instants' tolerance (the FMU cuts its steps at the sensor
        // instants); the bay checks its own bound
        let dt = hold.seconds(SAMPLE_TIME);
        if dt == 0.0 {
            // an instant at the start of the interval: sample only
            if sample {
                let s = *self.bay.state();
                self.sample(s.x_node, s.theta_node, s.stroke_mm, s.load);
            }
            return Ok(&self.out);
        }
        self.saved.copy_from_slice(self.servo.state().as_slice());
        let y = self.servo.advance(&u, servo_hold(hold))?;
        let drive = [y[0], y[1]];
        let s = match self.bay.step(drive, dt) {
            Ok(s) => s,
            Err(e) => {
                self.servo.set_state(&self.saved).expect("same size");
                return Err(format!(
                    "virtual plant: servo strokes {:.3} / {:.3} mm: {e}",
                    drive[0], drive[1]
                ));
            }
        };
        self.out.stroke = s.stroke_mm;
        self.out.x_node = s.x_node;
        self.out.theta_node = s.theta_node;
        if sample {
            self.sample(s.x_node, s.theta_node, s.stroke_mm, s.load);
        }
        Ok(&self.out)
    }

    /// The sensors' sample of the bay now: load cells, measured strokes, the force model.
    fn sample(&mut self, x_node: f64, theta_node: f64, stroke: [f64; 2], load: [f64; 2]) {
        self.out.forces = self.force.step(x_node, theta_node);
        self.out.stroke_meas = measured(&mut self.noise, stroke);
        self.out.load = load;
        self.samples += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use marths_core::data::BenchmarkDir;

    fn plant(noise: bool) -> VirtualPlant {
        let nominal = IdentifiedPlant::load(&BenchmarkDir::locate(None).unwrap()).unwrap();
        VirtualPlant::new(&nominal, 0, 3, noise, &BayParams::default()).unwrap()
    }

    #[test]
    fn rejected_commands_change_nothing() {
        let mut p = plant(true);
        p.step([5.0, -2.0]).unwrap();
        let before = p.to_bytes();
        for u in [[50.5, 0.0], [0.0, -51.0], [f64::NAN, 0.0]] {
            let e = p.step(u).unwrap_err();
            assert!(e.contains("u1") || e.contains("u2"), "{e}");
            assert_eq!(
                p.to_bytes(),
                before,
                "state changed by a rejected step {u:?}"
            );
        }
    }

    #[test]
    fn strokes_follow_the_drive_through_the_bay() {
        // a slow push: the rods reach the servo's stroke up to the servo springs' give, the
        // measured strokes carry the sensor noise, the forces follow the node motion
        let mut p = plant(false);
        for _ in 0..2048 {
            p.step([4.0, 4.0]).unwrap();
        }
        let o = *p.outputs();
        let k = p.bay.params().servo.stiffness;
        for i in 0..2 {
            // at rest each rod's servo spring carries its load cell: k (s_drive - s) = f
            let drive = p.servo.output()[i];
            let give = o.load[i] / k * 1e3;
            assert!(
                (drive - o.stroke[i] - give).abs() < 0.02 * give.abs() + 1e-6,
                "rod {i}: drive {drive} - stroke {} = {} mm, load / k = {give} mm",
                o.stroke[i],
                drive - o.stroke[i]
            );
        }
        assert_eq!(o.stroke_meas, o.stroke, "noise off");
        assert!(o.x_node > 0.0 && o.forces.f27 > 0.0, "{o:?}");
        let sum = o.load[0] + o.load[1];
        // the load cells carry the frame's static reaction, F27 the 5-DOF model's
        assert!(
            (sum - o.forces.f27).abs() < 0.05 * o.forces.f27,
            "{sum} vs {}",
            o.forces.f27
        );
        let mut q = plant(true);
        for _ in 0..4 {
            q.step([4.0, 4.0]).unwrap();
        }
        assert_ne!(q.outputs().stroke_meas, q.outputs().stroke);
    }

    impl VirtualPlant {
        fn to_bytes(&self) -> Vec<u8> {
            postcard::to_stdvec(self).unwrap()
        }
    }
}
