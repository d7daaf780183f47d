//! The layer's test FMU: a damped oscillator with an exact, analytic step.
//!
//! x'' + 2 zeta omega x' + omega^2 x = omega^2 u, u the input (held constant over a step), with
//! 0 <= zeta < 1. With y = x - u the step from t to t + h is the free response
//! y(h) = e^{-zeta omega h} (y0 cos(wd h) + (v0 + zeta omega y0)/wd sin(wd h)),
//! wd = omega sqrt(1 - zeta^2), and v(h) its derivative; so with u = 0 the FMU reproduces
//! the analytic solution from (x0, v0) at every communication point, whatever the step.
//!
//! It exercises every base type (Integer `steps`, Boolean `moving`, String `label`, and in FMI
//! 3.0 Binary `blob`, echoed in `blob_out`; an FMI 2.0 description leaves those two out) and has four
//! fault parameters for the layer's tests, each acting once t passes it: `panic_at` (a panic
//! inside fmi2DoStep), `fail_at` (an ordinary model error: fmi2Error, the error state),
//! `fatal_at` (fmi2Fatal, the fatal state) and `discard_at` (fmi2Discard, the step not taken:
//! the stepFailed state).

use marths_fmi::{state, Context, Error, FmuSpec, Model, Result, Values};
use serde::{Deserialize, Serialize};
use vr::*;

marths_fmi::variables! {
    /// The oscillator's variables.
    pub mod vr {
        OMEGA: Real = "omega"
            .parameter()
            .start(2.0 * std::f64::consts::PI)
            .unit("rad/s")
            .min(1e-6)
            .doc("natural circular frequency"),
        ZETA: Real = "zeta"
            .parameter()
            .start(0.05)
            .unit("1")
            .min(0.0)
            .max(0.999)
            .doc("damping ratio"),
        X0: Real = "x0"
            .parameter()
            .start(1.0)
            .unit("m")
            .doc("initial displacement"),
        V0: Real = "v0"
            .parameter()
            .start(0.0)
            .unit("m/s")
            .doc("initial velocity"),
        U: Real = "u"
            .input()
            .start(0.0)
            .unit("m")
            .doc("equilibrium displacement (held over a step)"),
        X: Real = "x".output().unit("m").doc("displacement"),
        V: Real = "v".output().unit("m/s").doc("velocity"),
        STEPS: Int = "steps".output().doc("number of steps taken"),
        MOVING: Bool = "moving".output().doc("velocity is not zero"),
        LABEL: Str = "label"
            .parameter()
            .start("osc")
            .doc("a name echoed in label_out"),
        LABEL_OUT: Str = "label_out".output().doc("label#steps"),
        PANIC_AT: Real = "panic_at"
            .parameter()
            .start(-1.0)
            .unit("s")
            .doc("test fault: panic in fmi2DoStep once t >= panic_at (negative: never)"),
        FAIL_AT: Real = "fail_at"
            .parameter()
            .start(-1.0)
            .unit("s")
            .doc("test fault: fmi2Error from fmi2DoStep once t >= fail_at (negative: never)"),
        GAIN: Real = "gain"
            .parameter()
            .tunable()
            .start(1.0)
            .unit("1")
            .doc("tunable output gain (scales nothing but itself; exercises tunable sets)"),
        FATAL_AT: Real = "fatal_at"
            .parameter()
            .start(-1.0)
            .unit("s")
            .doc("test fault: fmi2Fatal from fmi2DoStep once t >= fatal_at (negative: never)"),
        DISCARD_AT: Real = "discard_at"
            .parameter()
            .start(-1.0)
            .unit("s")
            .doc("test fault: fmi2Discard from fmi2DoStep once t >= discard_at, the step not taken (negative: never)"),
        BLOB: Bin = "blob"
            .input()
            .start(vec![0xca_u8, 0xfe])
            .max_size(16)
            .mime_type("application/octet-stream")
            .doc("test Binary input (FMI 3.0 only), at most 16 bytes, echoed in blob_out"),
        BLOB_OUT: Bin = "blob_out"
            .output()
            .doc("the bytes of blob at the last communication point (FMI 3.0 only)"),
    }
}

/// The oscillator's state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Oscillator {
    x: f64,
    v: f64,
    steps: i32,
}

/// One exact step of the free response of y'' + 2 zeta omega y' + omega^2 y = 0.
pub fn free_response(omega: f64, zeta: f64, y0: f64, v0: f64, h: f64) -> (f64, f64) {
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    let s = zeta * omega;
    let e = (-s * h).exp();
    let (sn, cs) = (wd * h).sin_cos();
    let b = (v0 + s * y0) / wd;
    let y = e * (y0 * cs + b * sn);
    let v = e * (-s * (y0 * cs + b * sn) + (-y0 * wd * sn + b * wd * cs));
    (y, v)
}

impl Oscillator {
    fn outputs(&self, vars: &mut Values) {
        vars.set_real(X, self.x);
        vars.set_real(V, self.v);
        vars.set_integer(STEPS, self.steps);
        vars.set_boolean(MOVING, self.v.abs() > 1e-12);
        let label = format!("{}#{}", vars.string(LABEL), self.steps);
        vars.set_string(LABEL_OUT, &label);
        let blob = vars.binary(BLOB).to_vec();
        vars.set_binary(BLOB_OUT, &blob);
    }
}

impl Model for Oscillator {
    fn spec() -> FmuSpec {
        let mut s = FmuSpec::new(
            "oscillator",
            "Damped oscillator with an exact step (test FMU of the marths FMI layer)",
            vr::variables(),
        );
        s.default_stop = 2.0;
        s
    }

    fn build(vars: &mut Values, _ctx: &Context) -> Result<Self> {
        let o = Oscillator {
            x: vars.real(X0),
            v: vars.real(V0),
            steps: 0,
        };
        o.outputs(vars);
        Ok(o)
    }

    fn do_step(&mut self, vars: &mut Values, time: f64, step: f64, _ctx: &Context) -> Result<()> {
        let panic_at = vars.real(PANIC_AT);
        if panic_at >= 0.0 && time >= panic_at {
            panic!("test fault: panic_at = {panic_at} reached at t = {time}");
        }
        let fail_at = vars.real(FAIL_AT);
        if fail_at >= 0.0 && time >= fail_at {
            return Err(Error::new(format!(
                "test fault: fail_at = {fail_at} reached at t = {time}"
            )));
        }
        let fatal_at = vars.real(FATAL_AT);
        if fatal_at >= 0.0 && time >= fatal_at {
            return Err(Error::fatal(format!(
                "test fault: fatal_at = {fatal_at} reached at t = {time}"
            )));
        }
        let discard_at = vars.real(DISCARD_AT);
        if discard_at >= 0.0 && time >= discard_at {
            return Err(Error::discard(format!(
                "test fault: discard_at = {discard_at} reached at t = {time}"
            )));
        }
        let u = vars.real(U);
        let (y, v) = free_response(vars.real(OMEGA), vars.real(ZETA), self.x - u, self.v, step);
        self.x = y + u;
        self.v = v;
        self.steps += 1;
        self.outputs(vars);
        Ok(())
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

    #[test]
    fn steps_compose_to_the_analytic_solution() {
        let (w, z) = (3.0, 0.1);
        let (mut y, mut v) = (1.0, 0.5);
        for _ in 0..1000 {
            (y, v) = free_response(w, z, y, v, 1e-3);
        }
        let (ya, va) = free_response(w, z, 1.0, 0.5, 1.0);
        assert!((y - ya).abs() < 1e-12 && (v - va).abs() < 1e-12);
        // the free response satisfies the ODE: check with a finite difference
        let e = 1e-5;
        let (y1, _) = free_response(w, z, 1.0, 0.5, 0.3 - e);
        let (y2, _) = free_response(w, z, 1.0, 0.5, 0.3);
        let (y3, _) = free_response(w, z, 1.0, 0.5, 0.3 + e);
        let acc = (y3 - 2.0 * y2 + y1) / (e * e);
        let vel = (y3 - y1) / (2.0 * e);
        assert!((acc + 2.0 * z * w * vel + w * w * y2).abs() < 1e-4);
    }

    #[test]
    fn model_description_is_generated_and_valid() {
        let d = marths_fmi::describe::model_description(&Oscillator::spec()).unwrap();
        let problems = model_description::validate::validate(&d);
        assert!(problems.is_empty(), "{problems:?}");
        let xml = d.to_xml().unwrap();
        let back = model_description::ModelDescription::from_xml(&xml).unwrap();
        assert_eq!(back, d, "read back differs");
    }
}
