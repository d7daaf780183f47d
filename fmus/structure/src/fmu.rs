//! The `structure` FMU: a thin adapter from the FMI variables to [`Simulation`]
//! (docs/MODEL.md "Structure and substructuring" and "Ground motions"; the
//! interface is the variable table below).
//!
//! Parameters `mode` (numerical | reference), `record` (elcentro | kobe | morgan | a file path),
//! `scale`, `density`; inputs `F27` [N], `M21`, `M29` [N.m] (counterclockwise; numerical mode
//! only), acting at the end of the step they are set before (explicit coupling); outputs `x27`,
//! `theta21`, `theta29`, `x26`, `theta22`, `x13`, `theta3` (rotations counterclockwise,
//! `theta = -U` of SAP2000) and `ag`. The step size comes from `fmi2DoStep`; a new one
//! refactorises the integrator.

use std::path::Path;

use marths_core::data::BenchmarkDir;
use marths_fmi::{Context, Error, FmuSpec, Model, Result, Values};
use serde::{Deserialize, Serialize};

use crate::bay::DENSITY_BENCHMARK;
use crate::ground_motion::GroundMotion;
use crate::newmark::NewmarkState;
use crate::reference::ReferenceStructure;
use crate::simulation::{InterfaceForces, Mode, Response, Simulation};
use vr::*;

marths_fmi::variables! {
    /// The FMU's variables.
    pub mod vr {
        MODE: Str = "mode"
            .parameter()
            .start("numerical")
            .doc("numerical: the numerical substructure (inputs F27, M21, M29); reference: the whole frame"),
        RECORD: Str = "record"
            .parameter()
            .start("elcentro")
            .doc("ground motion: elcentro, kobe, morgan, or the path of a .csv (time_s,accel_m_per_s2), .mat (MATLAB v5 [t; a]) or .AT2 (PEER NGA) file"),
        SCALE: Real = "scale"
            .parameter()
            .start(0.8)
            .min(0.0)
            .unit("1")
            .doc("ground motion scale factor (seed study 0.8, benchmark tool 0.4)"),
        DENSITY: Real = "density"
            .parameter()
            .start(DENSITY_BENCHMARK)
            .min(0.0)
            .unit("kg/m3")
            .doc("density of the ideal physical bay subtracted from the reference: 785e3 (benchmark tool, 100 x steel) or 7850 (steel)"),
        F27: Real = "F27"
            .input()
            .start(0.0)
            .unit("N")
            .doc("restoring force of the physical bay on the floor-1 horizontal DOF 27 (numerical mode)"),
        M21: Real = "M21"
            .input()
            .start(0.0)
            .unit("N.m")
            .doc("restoring moment of the physical bay at joint 7 (DOF 21), counterclockwise (numerical mode)"),
        M29: Real = "M29"
            .input()
            .start(0.0)
            .unit("N.m")
            .doc("restoring moment of the physical bay at joint 6 (DOF 29), counterclockwise (numerical mode)"),
        X27: Real = "x27".output().unit("m").doc("floor-1 horizontal displacement (DOF 27), interface target"),
        THETA21: Real = "theta21".output().unit("rad").doc("rotation of joint 7 (DOF 21), counterclockwise (= -U21 of SAP2000), interface target"),
        THETA29: Real = "theta29".output().unit("rad").doc("rotation of joint 6 (DOF 29), counterclockwise"),
        X26: Real = "x26".output().unit("m").doc("floor-2 horizontal displacement (DOF 26)"),
        THETA22: Real = "theta22".output().unit("rad").doc("rotation of joint 12 (DOF 22), counterclockwise"),
        X13: Real = "x13".output().unit("m").doc("floor-3 horizontal displacement (DOF 13)"),
        THETA3: Real = "theta3".output().unit("rad").doc("rotation of joint 16 (DOF 3), counterclockwise"),
        AG: Real = "ag".output().unit("m/s2").doc("scaled ground acceleration applied at this time"),
        MODE_ID: Int = "mode_id".parameter().number_of(MODE, &["numerical", "reference"]),
        RECORD_ID: Int = "record_id".parameter().number_of(RECORD, &["elcentro", "kobe", "morgan"]),
    }
}

/// Default communication step [s].
pub const STEP: f64 = 1.0 / 1024.0;

/// Parameters the model is built from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Params {
    mode: String,
    record: String,
    scale: f64,
    density: f64,
}

/// What `save_state` stores: the parameters (so a fresh instance can rebuild the model) and
/// the integrator's state (the step size comes with each `do_step`).
#[derive(Serialize, Deserialize)]
struct Saved {
    params: Params,
    newmark: NewmarkState,
    ag: f64,
}

/// The FMU's model as built at initialization: its parameters and the simulation.
pub struct Structure {
    params: Params,
    sim: Simulation,
}

fn simulate(p: &Params, resource_dir: Option<&Path>) -> std::result::Result<Simulation, String> {
    let mode = Mode::parse(&p.mode)?;
    let dir = BenchmarkDir::locate(resource_dir)?;
    let reference = ReferenceStructure::load(&dir)?;
    let ground = GroundMotion::load(&p.record, Some(&dir))?;
    Simulation::new(mode, &reference, p.density, ground, p.scale, STEP)
}

impl Structure {
    /// Read the parameters, build the model at rest at `start_time` with the data of
    /// `resource_dir` (see [`BenchmarkDir::locate`]), write the outputs.
    pub fn new(
        vars: &mut Values,
        resource_dir: Option<&Path>,
        start_time: f64,
    ) -> Result<Structure> {
        let params = Params {
            mode: vars.string(MODE).to_string(),
            record: vars.string(RECORD).to_string(),
            scale: vars.real(SCALE),
            density: vars.real(DENSITY),
        };
        let mut sim = simulate(&params, resource_dir).map_err(Error::new)?;
        let r = sim.start(start_time).map_err(Error::new)?;
        write_outputs(vars, &r);
        Ok(Structure { params, sim })
    }

    /// Advance from `time` by `step` with the current inputs, write the outputs.
    pub fn advance(&mut self, vars: &mut Values, time: f64, step: f64) -> Result<()> {
        let f = InterfaceForces {
            f27: vars.real(F27),
            m21: vars.real(M21),
            m29: vars.real(M29),
        };
        if !(f.f27.is_finite() && f.m21.is_finite() && f.m29.is_finite()) {
            return Err(Error::new(format!(
                "interface forces are not finite ({} = {}, {} = {}, {} = {}); check the \
                 plant's outputs",
                F27.name(),
                f.f27,
                M21.name(),
                f.m21,
                M29.name(),
                f.m29
            )));
        }
        let r = self.sim.step(time + step, step, &f).map_err(Error::new)?;
        write_outputs(vars, &r);
        Ok(())
    }

    /// The state as bytes.
    pub fn save(&self) -> Result<Vec<u8>> {
        let (newmark, ag) = self.sim.state();
        marths_fmi::state::encode(&Saved {
            params: self.params.clone(),
            newmark,
            ag,
        })
    }

    /// The model of bytes from [`Structure::save`]: `previous` goes on if it was built with
    /// the same parameters, else the model is built anew (with the data of `resource_dir`).
    pub fn restore(
        bytes: &[u8],
        previous: Option<Structure>,
        resource_dir: Option<&Path>,
    ) -> Result<Structure> {
        let saved: Saved = marths_fmi::state::decode(bytes)?;
        let mut s = match previous {
            Some(p) if p.params == saved.params => p,
            _ => Structure {
                sim: simulate(&saved.params, resource_dir).map_err(Error::new)?,
                params: saved.params,
            },
        };
        s.sim
            .set_state(&saved.newmark, saved.ag)
            .map_err(Error::new)?;
        Ok(s)
    }

    /// The current response.
    pub fn response(&self) -> Response {
        self.sim.response()
    }
}

fn write_outputs(vars: &mut Values, r: &Response) {
    vars.set_real(X27, r.x27);
    vars.set_real(THETA21, r.theta21);
    vars.set_real(THETA29, r.theta29);
    vars.set_real(X26, r.x26);
    vars.set_real(THETA22, r.theta22);
    vars.set_real(X13, r.x13);
    vars.set_real(THETA3, r.theta3);
    vars.set_real(AG, r.ag);
}

impl Model for Structure {
    fn spec() -> FmuSpec {
        let mut spec = FmuSpec::new(
            "structure",
            "v-maRTHS structure: numerical substructure or reference frame under a ground motion (Newmark average acceleration)",
            vr::variables(),
        );
        spec.default_stop = 41.18;
        spec
    }

    fn build(vars: &mut Values, ctx: &Context) -> Result<Self> {
        Structure::new(vars, ctx.resource_dir.as_deref(), ctx.start_time)
    }

    fn do_step(&mut self, vars: &mut Values, time: f64, step: f64, _ctx: &Context) -> Result<()> {
        self.advance(vars, time, step)
    }

    fn save_state(&self) -> Result<Vec<u8>> {
        self.save()
    }

    fn load_state(bytes: &[u8], previous: Option<Self>, ctx: &Context) -> Result<Self> {
        Structure::restore(bytes, previous, ctx.resource_dir.as_deref())
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    fn vars() -> Values {
        Values::from_spec(&Structure::spec())
    }

    #[test]
    fn initial_outputs_depend_on_no_input() {
        let ctx = marths_fmi::Context::new("structure", None);
        let undeclared = marths_fmi::initial_dependencies::undeclared_initial_dependencies::<
            Structure,
        >(&ctx, &|_| {})
        .unwrap();
        assert!(undeclared.is_empty(), "{undeclared:?}");
    }

    #[test]
    fn variables_are_named_as_the_interface() {
        let spec = Structure::spec();
        let names: Vec<&str> = spec.variables.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "mode",
                "record",
                "scale",
                "density",
                "F27",
                "M21",
                "M29",
                "x27",
                "theta21",
                "theta29",
                "x26",
                "theta22",
                "x13",
                "theta3",
                "ag",
                "mode_id",
                "record_id"
            ]
        );
    }

    #[test]
    fn initialization_errors_name_the_cause() {
        let error_of = |set: &dyn Fn(&mut Values)| {
            let mut x = vars();
            set(&mut x);
            Structure::new(&mut x, None, 0.0).err().unwrap().message
        };
        for (message, want) in [
            (
                error_of(&|x| x.set_string(RECORD, "northridge")),
                "unknown record",
            ),
            (
                error_of(&|x| x.set_string(RECORD, "/no/such/file.AT2")),
                "/no/such/file.AT2",
            ),
            (error_of(&|x| x.set_real(SCALE, -1.0)), "scale"),
            (error_of(&|x| x.set_real(DENSITY, 0.0)), "density"),
            (error_of(&|x| x.set_string(MODE, "hybrid")), "unknown mode"),
        ] {
            assert!(message.contains(want), "{message}");
        }
    }

    /// Where a test of an FMU's resources/ gets the benchmark data: MARTHS_BENCHMARK_DIR
    /// overrides resources/, so where it is set (the README's setup) the test runs again in a
    /// child process of this test binary without it, which gets the data directory through
    /// MARTHS_TEST_DATA_DIR; `None` then (the child passed). Otherwise the data directory.
    fn data_for_a_resources_test(test: &str) -> Option<PathBuf> {
        const FORWARD: &str = "MARTHS_TEST_DATA_DIR";
        let Some(dir) = std::env::var_os(marths_core::data::ENV_VAR) else {
            return Some(match std::env::var_os(FORWARD) {
                Some(d) => PathBuf::from(d),
                None => BenchmarkDir::locate(None).unwrap().root,
            });
        };
        let out = std::process::Command::new(std::env::current_exe().unwrap())
            .args([test, "--exact", "--nocapture", "--test-threads", "1"])
            .env_remove(marths_core::data::ENV_VAR)
            .env(FORWARD, &dir)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success() && stdout.contains("test result: ok. 1 passed"),
            "{test} without {}: {stdout}{}",
            marths_core::data::ENV_VAR,
            String::from_utf8_lossy(&out.stderr)
        );
        None
    }

    #[test]
    fn bad_matrix_file_is_an_initialization_error() {
        if data_for_a_resources_test("fmu::tests::bad_matrix_file_is_an_initialization_error")
            .is_none()
        {
            return; // it ran without MARTHS_BENCHMARK_DIR in a child process, and passed
        }
        let tmp = std::env::temp_dir().join(format!("marths-structure-fmu-{}", std::process::id()));
        let d = tmp.join("reference_structure");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("K_matrix.csv"), "1,2\n3,4\n").unwrap();
        std::fs::write(d.join("M_matrix.csv"), "1,0\n0,1\n").unwrap();
        let e = Structure::new(&mut vars(), Some(&tmp), 0.0).err().unwrap();
        std::fs::remove_dir_all(&tmp).unwrap();
        assert!(
            e.message.contains("K_matrix.csv") && e.message.contains("not symmetric"),
            "{}",
            e.message
        );
    }

    /// The official companion package's layout (Support_files/..., no joint_dof.csv, records
    /// only as .mat) gives the same model as the developers' data folder.
    #[test]
    fn companion_package_layout_gives_the_same_response() {
        let Some(root) = data_for_a_resources_test(
            "fmu::tests::companion_package_layout_gives_the_same_response",
        ) else {
            return; // it ran without MARTHS_BENCHMARK_DIR in a child process, and passed
        };
        let shared = BenchmarkDir::at(&root);
        let tmp = std::env::temp_dir().join(format!("marths-companion-{}", std::process::id()));
        let fe = tmp.join("Support_files/FE_Model/REF_SAP2000_Model");
        let gm = tmp.join("Support_files/Ground_motions");
        std::fs::create_dir_all(&fe).unwrap();
        std::fs::create_dir_all(&gm).unwrap();
        for f in ["K_matrix.csv", "M_matrix.csv"] {
            let src = shared.file(&format!("reference_structure/{f}")).unwrap();
            std::fs::copy(src, fe.join(f)).unwrap();
        }
        let src = shared
            .file("ground_motions/ElCentroAccelNoScaling.mat")
            .unwrap();
        std::fs::copy(src, gm.join("ElCentroAccelNoScaling.mat")).unwrap();
        let mut x = vars();
        x.set_string(MODE, "reference");
        let (mut xa, mut xb) = (x.clone(), x);
        let mut a = Structure::new(&mut xa, Some(&root), 0.0).unwrap();
        let mut b = Structure::new(&mut xb, Some(&tmp), 0.0).unwrap();
        for k in 0..7 * 1024 {
            a.advance(&mut xa, k as f64 * STEP, STEP).unwrap();
            b.advance(&mut xb, k as f64 * STEP, STEP).unwrap();
        }
        std::fs::remove_dir_all(&tmp).unwrap();
        for v in [X27, THETA21, X13, AG] {
            let (p, q) = (xa.real(v), xb.real(v));
            // the CSV rounds the .mat originals to about 5e-10 m/s2
            assert!(
                (p - q).abs() <= 1e-7 * p.abs() && p != 0.0,
                "{}: {p} vs {q}",
                v.name()
            );
        }
    }

    #[test]
    fn state_round_trips_into_a_fresh_instance() {
        let mut x = vars();
        x.set_string(MODE, "reference");
        let mut a = Structure::new(&mut x, None, 0.0).unwrap();
        let n0 = (6.0 / STEP) as usize; // into the strong motion
        for k in 0..n0 {
            a.advance(&mut x, k as f64 * STEP, STEP).unwrap();
        }
        let saved = a.save().unwrap();
        let mut b = Structure::restore(&saved, None, None).unwrap();
        let mut y = x.clone();
        for k in n0..n0 + 200 {
            a.advance(&mut x, k as f64 * STEP, STEP).unwrap();
            b.advance(&mut y, k as f64 * STEP, STEP).unwrap();
        }
        assert_eq!(x, y);
        assert!(x.real(X27).abs() > 1e-4, "moving: {}", x.real(X27));
        assert!(Structure::restore(&saved[..saved.len() / 2], Some(b), None)
            .err()
            .unwrap()
            .message
            .contains("corrupt"));
    }

    #[test]
    fn a_new_step_size_matches_a_model_built_for_it() {
        // at t = 6 s the FMU goes on at h/2; a Simulation built for h/2, given the same state,
        // takes the same two steps
        let mut x = vars();
        x.set_string(MODE, "reference");
        let mut a = Structure::new(&mut x, None, 0.0).unwrap();
        for k in 0..6144 {
            a.advance(&mut x, k as f64 * STEP, STEP).unwrap();
        }
        let mut one_step = x.clone();
        let mut same = Structure::restore(&a.save().unwrap(), None, None).unwrap();
        same.advance(&mut one_step, 6.0, STEP).unwrap();
        let (state, ag) = a.sim.state();
        let dir = BenchmarkDir::locate(None).unwrap();
        let h2 = STEP / 2.0;
        let mut built = Simulation::new(
            Mode::Reference,
            &ReferenceStructure::load(&dir).unwrap(),
            x.real(DENSITY),
            GroundMotion::load(x.string(RECORD), Some(&dir)).unwrap(),
            x.real(SCALE),
            h2,
        )
        .unwrap();
        built.set_state(&state, ag).unwrap();
        let no_force = InterfaceForces {
            f27: 0.0,
            m21: 0.0,
            m29: 0.0,
        };
        let mut want = built.response();
        for k in 0..2 {
            let t = 6.0 + k as f64 * h2;
            a.advance(&mut x, t, h2).unwrap();
            want = built.step(t + h2, h2, &no_force).unwrap();
        }
        assert_eq!(a.sim.step_size(), h2);
        let got = a.response();
        for (name, g, w) in [
            ("x27", got.x27, want.x27),
            ("theta21", got.theta21, want.theta21),
            ("x13", got.x13, want.x13),
        ] {
            assert!((g - w).abs() <= 1e-12 * w.abs(), "{name}: {g} vs {w}");
        }
        // the step did change: one step of h from the same state lands elsewhere
        let (ra, rb) = (x.real(X27), one_step.real(X27));
        assert!(
            ra != rb && (ra - rb).abs() < 1e-3 * rb.abs(),
            "{ra} vs {rb}"
        );
        assert_eq!(x.real(AG), one_step.real(AG));
    }
}
