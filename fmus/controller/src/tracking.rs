//! The tracking controller of the hybrid test, FMI-free (docs/MODEL.md
//! "Controllers", docs/transform.md): node targets -> actuator targets (exact
//! frame -> actuator transform), Kalman estimate of the strokes from the noisy measurements,
//! and the command law of the chosen [`Mode`].
//!
//! One call of [`Tracking::step`] is one sample `k` of the loop structure -> controller ->
//! plant: it receives the node target for the end of the step (`t_{k+1}`) and the strokes
//! measured at `t_k`, and returns the commands held over `[t_k, t_{k+1}]` together with the
//! stroke estimate for `t_{k+1}` (the estimator's one-step prediction `C x[k+1|k]`).

use marths_core::identified_plant::IdentifiedPlant;
use marths_core::lti::DiscreteStateSpace;
use marths_core::transform::{frame_to_actuators_mm, Frame};
use serde::{Deserialize, Serialize};

use crate::balance::balance;
use crate::improved::{Improved, ImprovedDesign, ImprovedWeights};
use crate::kalman::{benchmark_sensor_std, design, KalmanEstimator};
use crate::pi::{MimoPi, SEED_KI, SEED_KP};

/// The command law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    /// The seed study's MIMO PI on the Kalman estimate ([`crate::pi`]).
    SeedPi,
    /// Model-following feedforward + LQI feedback ([`crate::improved`]).
    Improved,
}

impl Mode {
    /// Parse the FMU parameter `mode`.
    pub fn parse(s: &str) -> Result<Mode, String> {
        match s {
            "seed-pi" => Ok(Mode::SeedPi),
            "improved" => Ok(Mode::Improved),
            other => Err(format!(
                "controller mode {other:?} is unknown; use seed-pi or improved"
            )),
        }
    }
}

/// Everything the controller is configured with.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    pub mode: Mode,
    /// Kalman process noise covariance `Q = q I` on the balanced plant states [mm^2].
    pub q: f64,
    /// Sensor noise std of each measured stroke [mm] (`R = diag(std^2)`).
    pub sensor_std: [f64; 2],
    /// Seed PI gains (mode seed-pi).
    pub kp: [f64; 2],
    pub ki: [f64; 2],
    /// Command limit [mm] (the actuator stroke); the anti-windup acts here.
    pub u_max: f64,
    /// Weights of mode improved.
    pub improved: ImprovedWeights,
}

/// Default Kalman process noise `q` [mm^2]. With `R = (0.0124 mm)^2` the steady-state
/// posterior std of each estimated stroke is about 0.010 mm (84 % of the sensor's): the estimate
/// leans on the measurements rather than on the nominal model, so it follows a plant that
/// departs from the model (the uncertain trials, the virtual bay) and the feedback sees that
/// departure; smaller `q` (1e-4: 0.004 mm) smooths more but hides model error from the feedback.
pub const DEFAULT_Q: f64 = 1e-2;

impl Default for Config {
    fn default() -> Self {
        let s = benchmark_sensor_std();
        Config {
            mode: Mode::SeedPi,
            q: DEFAULT_Q,
            sensor_std: [s, s],
            kp: SEED_KP,
            ki: SEED_KI,
            u_max: 50.0,
            improved: ImprovedWeights::default(),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
enum Law {
    SeedPi(MimoPi),
    Improved(Box<Improved>),
}

/// The running controller (serializable: FMU state save/restore).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tracking {
    estimator: KalmanEstimator,
    law: Law,
    u_max: f64,
}

/// What one step gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutput {
    /// Commands [mm], held over the step.
    pub u: [f64; 2],
    /// Actuator targets of the node target [mm].
    pub stroke_target: [f64; 2],
    /// Estimated strokes at the end of the step [mm].
    pub stroke_est: [f64; 2],
}

impl Tracking {
    /// A controller for the nominal plant `plant` (any realisation: it is balanced here).
    pub fn new(plant: &DiscreteStateSpace, cfg: &Config) -> Result<Tracking, String> {
        if !(cfg.u_max.is_finite() && cfg.u_max > 0.0) {
            return Err(format!(
                "controller u_max = {} mm must be finite and > 0",
                cfg.u_max
            ));
        }
        // every parameter is checked, also those the chosen mode does not use
        let pi = MimoPi::new(cfg.kp, cfg.ki, plant.ts)?;
        cfg.improved.check()?;
        let model = balance(plant)?.sys;
        let kd = design(&model, cfg.q, &cfg.sensor_std)?;
        let estimator = KalmanEstimator::new(&model, &kd);
        let law = match cfg.mode {
            Mode::SeedPi => Law::SeedPi(pi),
            Mode::Improved => {
                let d = ImprovedDesign::new(&model, cfg.improved)?;
                Law::Improved(Box::new(Improved::new(&model, &d)?))
            }
        };
        Ok(Tracking {
            estimator,
            law,
            u_max: cfg.u_max,
        })
    }

    /// A controller for the benchmark's identified plant (nominal), discretised at 1/1024 s.
    pub fn for_identified(plant: &IdentifiedPlant, cfg: &Config) -> Result<Tracking, String> {
        Tracking::new(&plant.discrete()?, cfg)
    }

    /// One sample (module doc). Inputs must be finite (the FMU checks them first).
    pub fn step(&mut self, target: Frame, stroke_meas: [f64; 2]) -> StepOutput {
        let stroke_target = frame_to_actuators_mm(target);
        self.estimator.update(&stroke_meas);
        let u = match &mut self.law {
            Law::SeedPi(pi) => {
                let y = self.estimator.filtered_strokes();
                pi.step(
                    [stroke_target[0] - y[0], stroke_target[1] - y[1]],
                    self.u_max,
                )
            }
            Law::Improved(c) => c.step(stroke_target, self.estimator.filtered_state(), self.u_max),
        };
        self.estimator.predict(&u);
        let y = self.estimator.predicted_strokes();
        StepOutput {
            u,
            stroke_target,
            stroke_est: [y[0], y[1]],
        }
    }
}
