//! The `structure` FMU: a thin adapter from the FMI variables to [`Simulation`]
//! (BENCHMARK.md "Reference structure", "Substructuring", "Ground motions"; the interface in
//! the project's FMU table).
//!
//! Parameters `mode` (numerical | reference), `record` (elcentro | kobe | morgan | a file path),
//! `scale`, `density`; inputs `F27` [N], `M21`, `M29` [N.m] (counterclockwise; numerical mode
//! only), acting at the end of the step they are set before (explicit coupling); outputs `x27`,
//! `theta21`, `theta29`, `x26`, `theta22`, `x13`, `theta3` (rotations counterclockwise,
//! `theta = -U` of SAP2000) and `ag`. The step size comes from `fmi2DoStep`; a new one
//! refactorises the integrator.

use std::path::{Path, PathBuf};

use marths_core::data::BenchmarkDir;
use marths_fmi2::{Context, Error, FmuSpec, Model, Result, Values, Var};
use serde::{Deserialize, Serialize};

use crate::bay::DENSITY_BENCHMARK;
use crate::ground_motion::GroundMotion;
use crate::newmark::NewmarkState;
use crate::reference::ReferenceStructure;
use crate::simulation::{InterfaceForces, Mode, Response, Simulation};

/// Value references of the FMU's variables.
pub mod vr {
    pub const MODE: u32 = 0;
    pub const RECORD: u32 = 1;
    pub const SCALE: u32 = 2;
    pub const DENSITY: u32 = 3;
    pub const F27: u32 = 4;
    pub const M21: u32 = 5;
    pub const M29: u32 = 6;
    pub const X27: u32 = 7;
    pub const THETA21: u32 = 8;
    pub const THETA29: u32 = 9;
    pub const X26: u32 = 10;
    pub const THETA22: u32 = 11;
    pub const X13: u32 = 12;
    pub const THETA3: u32 = 13;
    pub const AG: u32 = 14;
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

/// The FMU's instance.
pub struct Structure {
    resource_dir: Option<PathBuf>,
    built: Option<(Params, Simulation)>,
}

impl Structure {
    /// An instance whose data come from `resource_dir` (see [`BenchmarkDir::locate`]).
    pub fn new(resource_dir: Option<&Path>) -> Structure {
        Structure {
            resource_dir: resource_dir.map(Path::to_path_buf),
            built: None,
        }
    }

    fn build(&self, p: &Params) -> std::result::Result<Simulation, String> {
        let mode = Mode::parse(&p.mode)?;
        let dir = BenchmarkDir::locate(self.resource_dir.as_deref())?;
        let reference = ReferenceStructure::load(&dir)?;
        let ground = GroundMotion::load(&p.record, Some(&dir))?;
        Simulation::new(mode, &reference, p.density, ground, p.scale, STEP)
    }

    /// Read the parameters, build the model at rest at `start_time`, write the outputs.
    pub fn setup(&mut self, vars: &mut Values, start_time: f64) -> Result<()> {
        let p = Params {
            mode: vars.string(vr::MODE).to_string(),
            record: vars.string(vr::RECORD).to_string(),
            scale: vars.real(vr::SCALE),
            density: vars.real(vr::DENSITY),
        };
        let mut sim = self.build(&p).map_err(Error::new)?;
        let r = sim.start(start_time).map_err(Error::new)?;
        write_outputs(vars, &r);
        self.built = Some((p, sim));
        Ok(())
    }

    /// Advance from `time` by `step` with the current inputs, write the outputs.
    pub fn advance(&mut self, vars: &mut Values, time: f64, step: f64) -> Result<()> {
        let (_, sim) = self
            .built
            .as_mut()
            .ok_or_else(|| Error::new("do_step before initialization: the model is not built"))?;
        let f = InterfaceForces {
            f27: vars.real(vr::F27),
            m21: vars.real(vr::M21),
            m29: vars.real(vr::M29),
        };
        if !(f.f27.is_finite() && f.m21.is_finite() && f.m29.is_finite()) {
            return Err(Error::new(format!(
                "interface forces are not finite (F27 = {}, M21 = {}, M29 = {}); check the \
                 plant's outputs",
                f.f27, f.m21, f.m29
            )));
        }
        let r = sim.step(time + step, step, &f).map_err(Error::new)?;
        write_outputs(vars, &r);
        Ok(())
    }

    /// The state as bytes; before initialization (FMI 2.0 allows fmi2GetFMUstate in the
    /// instantiated state) the state of a model not built yet, which restores as such.
    pub fn save(&self) -> Result<Vec<u8>> {
        let saved = self.built.as_ref().map(|(params, sim)| {
            let (newmark, ag) = sim.state();
            Saved {
                params: params.clone(),
                newmark,
                ag,
            }
        });
        marths_fmi2::state::encode(&saved)
    }

    /// Restore bytes from [`Structure::save`], rebuilding the model if its parameters differ
    /// (a state saved before initialization leaves the model unbuilt).
    pub fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let Some(saved): Option<Saved> = marths_fmi2::state::decode(bytes)? else {
            self.built = None;
            return Ok(());
        };
        let same = matches!(&self.built, Some((p, _)) if *p == saved.params);
        if !same {
            let sim = self.build(&saved.params).map_err(Error::new)?;
            self.built = Some((saved.params.clone(), sim));
        }
        let (_, sim) = self.built.as_mut().expect("built above");
        sim.set_state(&saved.newmark, saved.ag).map_err(Error::new)
    }

    /// The current response (None before initialization).
    pub fn response(&self) -> Option<Response> {
        self.built.as_ref().map(|(_, s)| s.response())
    }
}

fn write_outputs(vars: &mut Values, r: &Response) {
    vars.set_real(vr::X27, r.x27);
    vars.set_real(vr::THETA21, r.theta21);
    vars.set_real(vr::THETA29, r.theta29);
    vars.set_real(vr::X26, r.x26);
    vars.set_real(vr::THETA22, r.theta22);
    vars.set_real(vr::X13, r.x13);
    vars.set_real(vr::THETA3, r.theta3);
    vars.set_real(vr::AG, r.ag);
}

impl Model for Structure {
    fn spec() -> FmuSpec {
        let out = |v: u32, name: &str, unit: &str, doc: &str| {
            Var::real(v, name).output().unit(unit).doc(doc)
        };
        let variables = vec![
            Var::string(vr::MODE, "mode")
                .parameter()
                .start("numerical")
                .doc("numerical: the numerical substructure (inputs F27, M21, M29); reference: the whole frame"),
            Var::string(vr::RECORD, "record")
                .parameter()
                .start("elcentro")
                .doc("ground motion: elcentro, kobe, morgan, or the path of a .csv (time_s,accel_m_per_s2), .mat (MATLAB v5 [t; a]) or .AT2 (PEER NGA) file"),
            Var::real(vr::SCALE, "scale")
                .parameter()
                .start(0.8)
                .min(0.0)
                .unit("1")
                .doc("ground motion scale factor (seed study 0.8, benchmark tool 0.4)"),
            Var::real(vr::DENSITY, "density")
                .parameter()
                .start(DENSITY_BENCHMARK)
                .min(0.0)
                .unit("kg/m3")
                .doc("density of the ideal physical bay subtracted from the reference: 785e3 (benchmark tool, 100 x steel) or 7850 (steel)"),
            Var::real(vr::F27, "F27")
                .input()
                .start(0.0)
                .unit("N")
                .doc("restoring force of the physical bay on the floor-1 horizontal DOF 27 (numerical mode)"),
            Var::real(vr::M21, "M21")
                .input()
                .start(0.0)
                .unit("N.m")
                .doc("restoring moment of the physical bay at joint 7 (DOF 21), counterclockwise (numerical mode)"),
            Var::real(vr::M29, "M29")
                .input()
                .start(0.0)
                .unit("N.m")
                .doc("restoring moment of the physical bay at joint 6 (DOF 29), counterclockwise (numerical mode)"),
            out(vr::X27, "x27", "m", "floor-1 horizontal displacement (DOF 27), interface target"),
            out(vr::THETA21, "theta21", "rad", "rotation of joint 7 (DOF 21), counterclockwise (= -U21 of SAP2000), interface target"),
            out(vr::THETA29, "theta29", "rad", "rotation of joint 6 (DOF 29), counterclockwise"),
            out(vr::X26, "x26", "m", "floor-2 horizontal displacement (DOF 26)"),
            out(vr::THETA22, "theta22", "rad", "rotation of joint 12 (DOF 22), counterclockwise"),
            out(vr::X13, "x13", "m", "floor-3 horizontal displacement (DOF 13)"),
            out(vr::THETA3, "theta3", "rad", "rotation of joint 16 (DOF 3), counterclockwise"),
            out(vr::AG, "ag", "m/s2", "scaled ground acceleration applied at this time"),
        ];
        let mut spec = FmuSpec::new(
            "structure",
            "v-maRTHS structure: numerical substructure or reference frame under a ground motion (Newmark average acceleration)",
            variables,
        );
        spec.default_stop = 41.18;
        spec
    }

    fn instantiate(ctx: &Context) -> Result<Self> {
        Ok(Structure::new(ctx.resource_dir.as_deref()))
    }

    fn initialize(&mut self, vars: &mut Values, ctx: &Context) -> Result<()> {
        self.setup(vars, ctx.start_time)
    }

    fn do_step(&mut self, vars: &mut Values, time: f64, step: f64, _ctx: &Context) -> Result<()> {
        self.advance(vars, time, step)
    }

    fn save_state(&self) -> Result<Vec<u8>> {
        self.save()
    }

    fn load_state(&mut self, bytes: &[u8], _ctx: &Context) -> Result<()> {
        self.restore(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars() -> Values {
        Values::from_spec(&Structure::spec())
    }

    #[test]
    fn initial_outputs_depend_on_no_input() {
        let ctx = marths_fmi2::Context::new("structure", None);
        let undeclared = marths_fmi2::initial_dependencies::undeclared_initial_dependencies::<
            Structure,
        >(&ctx, &|_| {})
        .unwrap();
        assert!(undeclared.is_empty(), "{undeclared:?}");
    }

    #[test]
    fn value_references_are_dense_and_named_as_the_interface() {
        let spec = Structure::spec();
        for (i, v) in spec.variables.iter().enumerate() {
            assert_eq!(v.vr as usize, i);
        }
        let names: Vec<&str> = spec.variables.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "mode", "record", "scale", "density", "F27", "M21", "M29", "x27", "theta21",
                "theta29", "x26", "theta22", "x13", "theta3", "ag"
            ]
        );
    }

    #[test]
    fn initialization_errors_name_the_cause() {
        let cases: [(u32, marths_fmi2::Value, &str); 5] = [
            (vr::RECORD, "northridge".into(), "unknown record"),
            (vr::RECORD, "/no/such/file.AT2".into(), "/no/such/file.AT2"),
            (vr::SCALE, (-1.0).into(), "scale"),
            (vr::DENSITY, 0.0.into(), "density"),
            (vr::MODE, "hybrid".into(), "unknown mode"),
        ];
        for (v, value, want) in cases {
            let mut x = vars();
            x.put(v, value);
            let e = Structure::new(None).setup(&mut x, 0.0).unwrap_err();
            assert!(e.message.contains(want), "{}", e.message);
        }
        let mut s = Structure::new(None);
        assert!(s
            .advance(&mut vars(), 0.0, STEP)
            .unwrap_err()
            .message
            .contains("before initialization"));
    }

    /// FMI 2.0 allows fmi2GetFMUstate in the instantiated state: the state of an unbuilt
    /// model saves, and restoring it into a built instance unbuilds it (do_step refused again,
    /// initialization builds it anew).
    #[test]
    fn a_state_saved_before_initialization_restores_as_unbuilt() {
        let unbuilt = Structure::new(None).save().unwrap();
        let mut x = vars();
        let mut s = Structure::new(None);
        s.setup(&mut x, 0.0).unwrap();
        s.advance(&mut x, 0.0, STEP).unwrap();
        s.restore(&unbuilt).unwrap();
        assert!(s.response().is_none());
        let e = s.advance(&mut x, STEP, STEP).unwrap_err();
        assert!(e.message.contains("before initialization"), "{}", e.message);
        s.setup(&mut x, 0.0).unwrap();
        assert!(s.response().is_some());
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
        let e = Structure::new(Some(&tmp))
            .setup(&mut vars(), 0.0)
            .unwrap_err();
        std::fs::remove_dir_all(&tmp).unwrap();
        assert!(
            e.message.contains("K_matrix.csv") && e.message.contains("not symmetric"),
            "{}",
            e.message
        );
    }

    /// The official companion package's layout (Support_files/..., no joint_dof.csv, records
    /// only as .mat) gives the same model as ../shared/benchmark.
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
        x.put(vr::MODE, "reference".into());
        let (mut a, mut b) = (Structure::new(Some(&root)), Structure::new(Some(&tmp)));
        let (mut xa, mut xb) = (x.clone(), x);
        a.setup(&mut xa, 0.0).unwrap();
        b.setup(&mut xb, 0.0).unwrap();
        for k in 0..7 * 1024 {
            a.advance(&mut xa, k as f64 * STEP, STEP).unwrap();
            b.advance(&mut xb, k as f64 * STEP, STEP).unwrap();
        }
        std::fs::remove_dir_all(&tmp).unwrap();
        for v in [vr::X27, vr::THETA21, vr::X13, vr::AG] {
            let (p, q) = (xa.real(v), xb.real(v));
            // the CSV rounds the .mat originals to about 5e-10 m/s2
            assert!(
                (p - q).abs() <= 1e-7 * p.abs() && p != 0.0,
                "vr {v}: {p} vs {q}"
            );
        }
    }

    #[test]
    fn state_round_trips_into_a_fresh_instance() {
        let mut x = vars();
        x.put(vr::MODE, "reference".into());
        let mut a = Structure::new(None);
        a.setup(&mut x, 0.0).unwrap();
        let n0 = (6.0 / STEP) as usize; // into the strong motion
        for k in 0..n0 {
            a.advance(&mut x, k as f64 * STEP, STEP).unwrap();
        }
        let saved = a.save().unwrap();
        let mut b = Structure::new(None);
        b.restore(&saved).unwrap();
        let mut y = x.clone();
        for k in n0..n0 + 200 {
            a.advance(&mut x, k as f64 * STEP, STEP).unwrap();
            b.advance(&mut y, k as f64 * STEP, STEP).unwrap();
        }
        assert_eq!(x, y);
        assert!(x.real(vr::X27).abs() > 1e-4, "moving: {}", x.real(vr::X27));
        assert!(b
            .restore(&saved[..saved.len() / 2])
            .unwrap_err()
            .message
            .contains("corrupt"));
    }

    #[test]
    fn a_new_step_size_matches_a_model_built_for_it() {
        // at t = 6 s the FMU goes on at h/2; a Simulation built for h/2, given the same state,
        // takes the same two steps
        let mut x = vars();
        x.put(vr::MODE, "reference".into());
        let mut a = Structure::new(None);
        a.setup(&mut x, 0.0).unwrap();
        for k in 0..6144 {
            a.advance(&mut x, k as f64 * STEP, STEP).unwrap();
        }
        let mut one_step = x.clone();
        let mut same = Structure::new(None);
        same.restore(&a.save().unwrap()).unwrap();
        same.advance(&mut one_step, 6.0, STEP).unwrap();
        let (state, ag) = a.built.as_ref().unwrap().1.state();
        let dir = BenchmarkDir::locate(None).unwrap();
        let h2 = STEP / 2.0;
        let mut built = Simulation::new(
            Mode::Reference,
            &ReferenceStructure::load(&dir).unwrap(),
            x.real(vr::DENSITY),
            GroundMotion::load(x.string(vr::RECORD), Some(&dir)).unwrap(),
            x.real(vr::SCALE),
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
        assert_eq!(a.built.as_ref().unwrap().1.step_size(), h2);
        let got = a.response().unwrap();
        for (name, g, w) in [
            ("x27", got.x27, want.x27),
            ("theta21", got.theta21, want.theta21),
            ("x13", got.x13, want.x13),
        ] {
            assert!((g - w).abs() <= 1e-12 * w.abs(), "{name}: {g} vs {w}");
        }
        // the step did change: one step of h from the same state lands elsewhere
        let (ra, rb) = (x.real(vr::X27), one_step.real(vr::X27));
        assert!(
            ra != rb && (ra - rb).abs() < 1e-3 * rb.abs(),
            "{ra} vs {rb}"
        );
        assert_eq!(x.real(vr::AG), one_step.real(vr::AG));
    }
}
