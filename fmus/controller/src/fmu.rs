//! The controller FMU: [`Tracking`] behind the marths FMI 2.0 layer (the controller interface
//! of the suite: targets from the structure, measured strokes and camera pose from the plant;
//! commands, actuator targets, estimates and command voltages out).
//!
//! `feedback = actuators`: the node estimate `x_est`, `theta_est` is the exact actuator -> frame
//! transform of the estimated strokes; `feedback = camera` (the seed's configuration): it is the
//! camera-tracked pose `x_camera`, `theta_camera`. The stroke loop runs on the Kalman estimate
//! of the measured strokes in both.
//!
//! Sampled data: the controller is discretised at 1/1024 s and runs on its own clock
//! (`marths_core::sample_clock`): a communication step from `t` to `t + h` executes every
//! sample instant `k / 1024` s after the start time in `(t, t + h]` with the inputs held at
//! their values at `t`, and the outputs hold the last sample's values (the DAC's zero-order
//! hold); a step without an instant changes nothing.
//!
//! Errors (fmi2Error with the cause and the remedy): unknown `mode`/`feedback`, bad gains or
//! covariances (from the designs), non-finite inputs (named), estimates that no coupler pose
//! can give.

use marths_core::data::BenchmarkDir;
use marths_core::identified_plant::{IdentifiedPlant, SAMPLE_TIME};
use marths_core::sample_clock::SampleClock;
use marths_core::transform::{actuators_mm_to_frame, Frame};
use marths_fmi::{state, Context, Error, FmuSpec, Model, Result, Values};
use serde::{Deserialize, Serialize};

use crate::improved::ImprovedWeights;
use crate::kalman::benchmark_sensor_std;
use crate::pi::{SEED_KI, SEED_KP};
use crate::tracking::{Config, Mode, Tracking, DEFAULT_Q};
use crate::voltage::{command_voltage, exceeds_limit};
use vr::*;

marths_fmi::variables! {
    /// The controller's variables.
    pub mod vr {
        MODE: Str = "mode".parameter().start("seed-pi").doc("command law: seed-pi (the seed study's MIMO PI) or improved (model-following feedforward + LQI feedback)"),
        FEEDBACK: Str = "feedback".parameter().start("actuators").doc("source of x_est/theta_est: actuators (transform of the estimated strokes) or camera (x_camera/theta_camera)"),
        Q: Real = "q".parameter().start(DEFAULT_Q).min(0.0).doc("Kalman process noise covariance [mm2], Q = q I on the balanced plant states"),
        SENSOR_STD: Real = "sensor_std".parameter().start(benchmark_sensor_std()).unit("mm").min(0.0).doc("sensor noise std of each measured stroke, R = sensor_std^2 I"),
        KP1: Real = "kp1".parameter().start(SEED_KP[0]).unit("1").min(0.0).doc("seed-pi proportional gain, actuator 1"),
        KI1: Real = "ki1".parameter().start(SEED_KI[0]).min(0.0).doc("seed-pi integral gain [1/s], actuator 1"),
        KP2: Real = "kp2".parameter().start(SEED_KP[1]).unit("1").min(0.0).doc("seed-pi proportional gain, actuator 2"),
        KI2: Real = "ki2".parameter().start(SEED_KI[1]).min(0.0).doc("seed-pi integral gain [1/s], actuator 2"),
        U_MAX: Real = "u_max".parameter().start(50.0).unit("mm").doc("command limit (actuator stroke); anti-windup acts here"),
        RHO_FF: Real = "rho_ff".parameter().start(ImprovedWeights::default().rho_ff).unit("1").doc("improved: input weight of the feedforward model loop (output weight 1)"),
        RHO_FB: Real = "rho_fb".parameter().start(ImprovedWeights::default().rho_fb).unit("1").doc("improved: input weight of the LQI feedback"),
        Q_INT: Real = "q_int".parameter().start(ImprovedWeights::default().q_int).unit("1").min(0.0).doc("improved: weight of the integrated stroke deviation in the LQI feedback"),
        X_TARGET: Real = "x_target".input().start(0.0).unit("m").doc("target node displacement (structure x27)"),
        THETA_TARGET: Real = "theta_target".input().start(0.0).unit("rad").doc("target node rotation, counterclockwise (structure theta21)"),
        STROKE1_MEAS: Real = "stroke1_meas".input().start(0.0).unit("mm").doc("measured stroke of actuator 1 (noisy)"),
        STROKE2_MEAS: Real = "stroke2_meas".input().start(0.0).unit("mm").doc("measured stroke of actuator 2 (noisy)"),
        X_CAMERA: Real = "x_camera".input().start(0.0).unit("m").doc("camera-tracked node displacement (feedback = camera)"),
        THETA_CAMERA: Real = "theta_camera".input().start(0.0).unit("rad").doc("camera-tracked node rotation (feedback = camera)"),
        U1: Real = "u1".output().unit("mm").doc("command of actuator 1"),
        U2: Real = "u2".output().unit("mm").doc("command of actuator 2"),
        STROKE1_TARGET: Real = "stroke1_target".output().unit("mm").initially_from(&[X_TARGET, THETA_TARGET]).doc("actuator 1 target (exact frame -> actuator transform)"),
        STROKE2_TARGET: Real = "stroke2_target".output().unit("mm").initially_from(&[X_TARGET, THETA_TARGET]).doc("actuator 2 target (exact frame -> actuator transform)"),
        STROKE1_EST: Real = "stroke1_est".output().unit("mm").doc("Kalman estimate of stroke 1 at the end of the step"),
        STROKE2_EST: Real = "stroke2_est".output().unit("mm").doc("Kalman estimate of stroke 2 at the end of the step"),
        X_EST: Real = "x_est".output().unit("m").initially_from(&[X_CAMERA, THETA_CAMERA]).doc("estimated node displacement (see feedback)"),
        THETA_EST: Real = "theta_est".output().unit("rad").initially_from(&[X_CAMERA, THETA_CAMERA]).doc("estimated node rotation, counterclockwise (see feedback)"),
        V1: Real = "V1".output().unit("V").min(-10.0).max(10.0).doc("command voltage of actuator 1, V1 = u1 / (1.053 * 7.4921) - 0.0092 / 7.4921: -0.001228 V at u1 = 0 (the valve's calibration offset); [-10, 10] V is the servo-valve input range, a host may stop the test outside it (the marths master does)"),
        V2: Real = "V2".output().unit("V").min(-10.0).max(10.0).doc("command voltage of actuator 2, V2 = u2 / (1.055 * 7.3907) + 0.0059 / 7.3907: +0.000798 V at u2 = 0 (the valve's calibration offset); [-10, 10] V is the servo-valve input range, a host may stop the test outside it (the marths master does)"),
        V_EXCEEDED: Bool = "V_exceeded".output().doc("|V1| or |V2| above 3.8 V (the realisability check)"),
        MODE_ID: Int = "mode_id".parameter().number_of(MODE, &["seed-pi", "improved"]),
        FEEDBACK_ID: Int = "feedback_id".parameter().number_of(FEEDBACK, &["actuators", "camera"]),
    }
}

/// Where the node estimate comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Feedback {
    Actuators,
    Camera,
}

impl Feedback {
    pub fn parse(s: &str) -> std::result::Result<Feedback, String> {
        match s {
            "actuators" => Ok(Feedback::Actuators),
            "camera" => Ok(Feedback::Camera),
            other => Err(format!(
                "controller feedback {other:?} is unknown; use actuators or camera"
            )),
        }
    }
}

/// The controller FMU's model, as built at initialization.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Controller {
    tracking: Tracking,
    feedback: Feedback,
    /// The start time [s] and the sample clock.
    clock: (f64, SampleClock),
}

fn config(vars: &Values) -> std::result::Result<Config, String> {
    let s = vars.real(SENSOR_STD);
    Ok(Config {
        mode: Mode::parse(vars.string(MODE))?,
        q: vars.real(Q),
        sensor_std: [s, s],
        kp: [vars.real(KP1), vars.real(KP2)],
        ki: [vars.real(KI1), vars.real(KI2)],
        u_max: vars.real(U_MAX),
        improved: ImprovedWeights {
            rho_ff: vars.real(RHO_FF),
            rho_fb: vars.real(RHO_FB),
            q_int: vars.real(Q_INT),
        },
    })
}

impl Controller {
    fn write_outputs(
        &self,
        vars: &mut Values,
        u: [f64; 2],
        target: [f64; 2],
        est: [f64; 2],
    ) -> Result<()> {
        let node = match self.feedback {
            Feedback::Camera => Frame {
                x: vars.real(X_CAMERA),
                theta: vars.real(THETA_CAMERA),
            },
            Feedback::Actuators => actuators_mm_to_frame(est).map_err(|e| {
                Error::new(format!(
                    "estimated strokes {est:?} mm give no coupler pose: {e}"
                ))
            })?,
        };
        let v = command_voltage(u);
        vars.set_real(U1, u[0]);
        vars.set_real(U2, u[1]);
        vars.set_real(STROKE1_TARGET, target[0]);
        vars.set_real(STROKE2_TARGET, target[1]);
        vars.set_real(STROKE1_EST, est[0]);
        vars.set_real(STROKE2_EST, est[1]);
        vars.set_real(X_EST, node.x);
        vars.set_real(THETA_EST, node.theta);
        vars.set_real(V1, v[0]);
        vars.set_real(V2, v[1]);
        vars.set_boolean(V_EXCEEDED, exceeds_limit(v));
        Ok(())
    }
}

impl Controller {
    /// `build` without the FMI context: read the parameters, load the identified plant
    /// from the benchmark data (`resources`, see `BenchmarkDir::locate`), design, write outputs.
    pub fn new(
        vars: &mut Values,
        resources: Option<&std::path::Path>,
        start: f64,
    ) -> Result<Controller> {
        let cfg = config(vars)?;
        let feedback = Feedback::parse(vars.string(FEEDBACK))?;
        let dir = BenchmarkDir::locate(resources)?;
        let plant = IdentifiedPlant::load(&dir)?;
        let c = Controller {
            tracking: Tracking::for_identified(&plant, &cfg)?,
            feedback,
            clock: (start, SampleClock::new(1.0 / SAMPLE_TIME)?),
        };
        let target = marths_core::transform::frame_to_actuators_mm(Frame {
            x: vars.real(X_TARGET),
            theta: vars.real(THETA_TARGET),
        });
        c.write_outputs(vars, [0.0; 2], target, [0.0; 2])?;
        Ok(c)
    }

    /// `do_step` without the FMI context: the samples of the step from `time` by `step`
    /// (module doc).
    pub fn advance(&mut self, vars: &mut Values, time: f64, step: f64) -> Result<()> {
        let (start, clock) = &self.clock;
        let mut clock = clock.clone();
        let n = clock.take_until(time + step - start);
        if n == 0 {
            return Ok(());
        }
        vars.finite(&[X_TARGET, THETA_TARGET, STROKE1_MEAS, STROKE2_MEAS])?;
        if self.feedback == Feedback::Camera {
            vars.finite(&[X_CAMERA, THETA_CAMERA])?;
        }
        let start = *start;
        let tracking = &mut self.tracking;
        let target = Frame {
            x: vars.real(X_TARGET),
            theta: vars.real(THETA_TARGET),
        };
        let meas = [vars.real(STROKE1_MEAS), vars.real(STROKE2_MEAS)];
        // every sample of the step or none: a diverged sample leaves the controller as it was
        let mut trial = (n > 1).then(|| tracking.clone());
        let law = trial.as_mut().unwrap_or(tracking);
        let mut out = law.step(target, meas);
        for _ in 1..n {
            if out.u.iter().chain(&out.stroke_est).any(|v| !v.is_finite()) {
                break;
            }
            out = law.step(target, meas);
        }
        if out.u.iter().chain(&out.stroke_est).any(|v| !v.is_finite()) {
            return Err(Error::new(format!(
                "controller output is not finite at t = {time} s (u = {:?} mm); the loop \
                 diverged: check the gains",
                out.u
            )));
        }
        if let Some(t) = trial {
            *tracking = t;
        }
        self.write_outputs(vars, out.u, out.stroke_target, out.stroke_est)?;
        self.clock = (start, clock);
        Ok(())
    }
}

impl Model for Controller {
    fn spec() -> FmuSpec {
        let mut s = FmuSpec::new(
            "controller",
            "v-maRTHS tracking controller: coupler transforms, Kalman stroke estimator, the seed's MIMO PI (seed-pi) or model-following feedforward + LQI (improved)",
            vr::variables(),
        );
        s.default_stop = 41.0;
        s
    }

    fn build(vars: &mut Values, ctx: &Context) -> Result<Self> {
        Controller::new(vars, ctx.resource_dir.as_deref(), ctx.start_time)
    }

    fn do_step(&mut self, vars: &mut Values, time: f64, step: f64, _ctx: &Context) -> Result<()> {
        self.advance(vars, time, step)
    }

    fn save_state(&self) -> Result<Vec<u8>> {
        state::encode(self)
    }

    fn load_state(bytes: &[u8], _previous: Option<Self>, _ctx: &Context) -> Result<Self> {
        state::decode(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ready(mode: &str, feedback: &str) -> (Controller, Values) {
        let mut vars = Values::from_spec(&Controller::spec());
        vars.set_string(MODE, mode);
        vars.set_string(FEEDBACK, feedback);
        let c = Controller::new(&mut vars, None, 0.0).unwrap();
        (c, vars)
    }

    fn step(c: &mut Controller, vars: &mut Values, k: usize) -> Result<()> {
        vars.set_real(X_TARGET, 1e-3 * (k as f64 * 0.02).sin());
        vars.set_real(STROKE1_MEAS, 0.5 * (k as f64 * 0.02 - 0.1).sin());
        c.advance(vars, k as f64 * SAMPLE_TIME, SAMPLE_TIME)
    }

    #[test]
    fn nan_inputs_are_refused_by_name_and_camera_inputs_only_in_camera_mode() {
        let (mut c, mut vars) = ready("improved", "actuators");
        vars.set_real(X_CAMERA, f64::NAN); // unused with feedback = actuators
        step(&mut c, &mut vars, 0).unwrap();
        vars.set_real(STROKE2_MEAS, f64::NAN);
        let e = c.advance(&mut vars, SAMPLE_TIME, SAMPLE_TIME).unwrap_err();
        assert!(e.message.contains("stroke2_meas"), "{e}");
        let (mut c, mut vars) = ready("seed-pi", "camera");
        vars.set_real(THETA_CAMERA, f64::INFINITY);
        let e = step(&mut c, &mut vars, 0).unwrap_err();
        assert!(e.message.contains("theta_camera"), "{e}");
    }

    #[test]
    fn any_step_executes_the_samples_in_it_with_the_inputs_held() {
        // reference: one sample per step, the inputs changed only at whole 4-sample blocks
        let hold = |k: usize| 4 * (k / 4);
        let (mut a, mut va) = ready("improved", "actuators");
        for k in 0..64 {
            let j = hold(k);
            va.set_real(X_TARGET, 1e-3 * (j as f64 * 0.02).sin());
            va.set_real(STROKE1_MEAS, 0.5 * (j as f64 * 0.02 - 0.1).sin());
            a.advance(&mut va, k as f64 * SAMPLE_TIME, SAMPLE_TIME)
                .unwrap();
        }
        // one step of 4 samples per block: the same samples, the same outputs, bit for bit
        let (mut b, mut vb) = ready("improved", "actuators");
        for blk in 0..16 {
            let k = 4 * blk;
            vb.set_real(X_TARGET, 1e-3 * (k as f64 * 0.02).sin());
            vb.set_real(STROKE1_MEAS, 0.5 * (k as f64 * 0.02 - 0.1).sin());
            b.advance(&mut vb, k as f64 * SAMPLE_TIME, 4.0 * SAMPLE_TIME)
                .unwrap();
        }
        for vr in [U1, U2, STROKE1_EST, V1] {
            assert_eq!(
                va.real(vr).to_bits(),
                vb.real(vr).to_bits(),
                "{}",
                vr.name()
            );
        }
        // steps of 0.3 samples: outputs change only at the steps that hold an instant (the
        // seed PI's integrator moves the command every sample while the target is off)
        let (mut c, mut vc) = ready("seed-pi", "actuators");
        vc.set_real(X_TARGET, 2e-3);
        let mut t = 0.0;
        let mut last = vc.real(U1);
        let mut changes = vec![];
        for j in 0..20 {
            let h = 0.3 * SAMPLE_TIME;
            c.advance(&mut vc, t, h).unwrap();
            t += h;
            if vc.real(U1) != last {
                changes.push(j);
                last = vc.real(U1);
            }
        }
        // instants 1..6 fall at the ends of steps 3, 6, 9, 13, 16, 19 (step j ends at 0.3 (j + 1))
        assert_eq!(changes, [3, 6, 9, 13, 16, 19]);
    }

    #[test]
    fn initial_outputs_declare_the_inputs_they_are_computed_from() {
        let ctx = Context::new("controller", None);
        for feedback in ["actuators", "camera"] {
            let undeclared = marths_fmi::initial_dependencies::undeclared_initial_dependencies::<
                Controller,
            >(&ctx, &|v| v.set_string(FEEDBACK, feedback))
            .unwrap();
            assert!(undeclared.is_empty(), "{feedback}: {undeclared:?}");
        }
        // the check sees a dependency: the targets follow x_target at initialization
        let spec = Controller::spec();
        assert!(spec.variables[STROKE1_TARGET.vr() as usize]
            .init_inputs
            .contains(&X_TARGET.vr()));
    }

    #[test]
    fn saved_state_restores_bit_identically_in_a_fresh_instance() {
        for mode in ["seed-pi", "improved"] {
            let (mut a, mut va) = ready(mode, "actuators");
            for k in 0..300 {
                step(&mut a, &mut va, k).unwrap();
            }
            let bytes = a.save_state().unwrap();
            // the layer keeps the Values itself; the model restores from its bytes
            let mut b: Controller = state::decode(&bytes).unwrap();
            let mut vb = va.clone();
            for k in 300..600 {
                step(&mut a, &mut va, k).unwrap();
                step(&mut b, &mut vb, k).unwrap();
            }
            assert_eq!(va, vb, "{mode}: restored instance diverged");
            assert!(va.real(U1) != 0.0 && va.real(STROKE1_EST) != 0.0);
        }
    }

    /// The coupler formulas of docs/transform.md written out again here, not the crate's transforms or
    /// voltage function: the node's attachment point `(xv, yv_i)` = (0.2667, -/+0.127) m turned
    /// as a rigid body by `theta` and moved by `x` moves horizontally by
    /// `x + xv (cos theta - 1) - yv_i sin theta` [m]; the servo-valve voltages are
    /// `V1 = u1 / (1.053 * 7.4921) - 0.0092 / 7.4921`, `V2 = u2 / (1.055 * 7.3907) + 0.0059 / 7.3907`.
    fn strokes_mm_of(x: f64, theta: f64) -> [f64; 2] {
        [-0.127, 0.127].map(|yv: f64| 1e3 * (x + 0.2667 * (theta.cos() - 1.0) - yv * theta.sin()))
    }

    #[test]
    fn outputs_follow_the_benchmark_formulas() {
        let (mut c, mut vars) = ready("seed-pi", "actuators");
        for k in 0..50 {
            vars.set_real(THETA_TARGET, 0.01 * (k as f64 * 0.05).cos());
            step(&mut c, &mut vars, k).unwrap();
        }
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                "{what}: {a} vs {b}"
            );
        };
        // targets: the node target turned into strokes
        let want = strokes_mm_of(vars.real(X_TARGET), vars.real(THETA_TARGET));
        assert!(want[0] != want[1], "a rotation is in the targets: {want:?}");
        close(vars.real(STROKE1_TARGET), want[0], "stroke1_target");
        close(vars.real(STROKE2_TARGET), want[1], "stroke2_target");
        // the node estimate is the pose whose strokes are the estimated strokes
        let back = strokes_mm_of(vars.real(X_EST), vars.real(THETA_EST));
        close(
            back[0],
            vars.real(STROKE1_EST),
            "stroke1 of (x_est, theta_est)",
        );
        close(
            back[1],
            vars.real(STROKE2_EST),
            "stroke2 of (x_est, theta_est)",
        );
        assert!(vars.real(THETA_EST) != 0.0);
        // command voltages
        let (u1, u2) = (vars.real(U1), vars.real(U2));
        assert!(u1 != 0.0 && u2 != 0.0);
        close(vars.real(V1), u1 / (1.053 * 7.4921) - 0.0092 / 7.4921, "V1");
        close(vars.real(V2), u2 / (1.055 * 7.3907) + 0.0059 / 7.3907, "V2");
    }
}
