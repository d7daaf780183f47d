//! The `plant` FMU: a thin adapter from the FMI variables to the plant models (the interface is the
//! variable table below; docs/MODEL.md "Control plant (state space)", "Virtual plant").
//!
//! Parameters `mode` (state-space | virtual), `trial` (0 nominal, n > 0 the n-th uncertain
//! plant), `seed` (trials and sensor noise), `noise` (sensor noise on the measured strokes);
//! the camera of the virtual mode: `camera` (Boolean, default true; the state-space mode has no
//! camera and ignores it and the other camera parameters), `camera_width` x `camera_height`
//! [px] (default 320 x 240; seed intrinsics at every size), `camera_rate` [Hz] (default 1024),
//! `tracker` (improved | seed-lk, default improved), `frames_dir` (PNG of every frame; empty:
//! none), `roi_width` x `roi_height` [px] (default 128 x 32), `camera_pipeline` (default false:
//! draw and track each step's frames on a second thread and output their reading one
//! communication step later, crate::camera_pipeline).
//! Inputs `u1`, `u2` [mm], held over the step. Outputs `stroke1_meas`, `stroke2_meas`,
//! `stroke1`, `stroke2` [mm], `x_node` [m], `theta_node` [rad], `F27` [N], `M21`, `M29` [N.m],
//! `load1`, `load2` [N], `x_camera` [m], `theta_camera` [rad], `frame` (0 without a camera).
//!
//! Engines: [`crate::state_space`] (`mode = state-space`) and [`crate::virtual_plant`]
//! (`mode = virtual`), with the camera of [`crate::camera_link`] in the loop when `camera` is
//! on. Opening the graphics adapter happens at initialization: without a GPU or Mesa's software
//! renderer it is an fmi2Error naming the apt packages to install (or set `camera = false`).
//!
//! Any communication step: the continuous dynamics advance exactly over the step with the
//! commands held, cut at the instants of the sensors (1024 Hz) and the camera (`camera_rate`)
//! that fall in it (`marths_core::sample_clock`: instants `k / fs` after the start time in
//! `(t, t + h]`); the sensor outputs (`stroke*_meas`, `F27`, `M21`, `M29`, `load*`) and the
//! camera outputs are the samples of the last instant, held; `stroke*`, `x_node`, `theta_node`
//! are the true motion at `t + h`. A command beyond +/-50 mm or not finite is an fmi2Error and the step is
//! not applied. A camera error (tracking lost, device lost) is an fmi2Error after the physics
//! has advanced: restore an FMU state or terminate.
//!
//! FMU state: the parameters, the whole engine (the bay's rapier world included, and the
//! camera's last reading), the clocks and the camera's memory (`CameraMemory`: its last two
//! image motions and the tracker's memory; with `camera_pipeline`, after the frames in flight,
//! and the reading in flight) are saved and restored bit-identically, so a run
//! goes on after a restore exactly as it went on after the save, camera readings included. The
//! camera's GPU state is not saved: the instance keeps its camera where it was built with the
//! same settings for the same bay at rest, or builds one (whose reference frame is the bay at
//! rest, like every camera's). A state saved before initialization (FMI 2.0 allows
//! fmi2GetFMUstate in the instantiated state) holds no plant; the FMI layer restores it as
//! such.

use std::path::{Path, PathBuf};

use marths_camera::TrackerMode;
use marths_core::data::BenchmarkDir;
use marths_core::hold_simulator::Hold;
use marths_core::identified_plant::{IdentifiedPlant, SAMPLE_TIME};
use marths_core::sample_clock::{SampleClock, Segment, Segments};
use marths_fmi2::{Context, Error, FmuSpec, Model, Result, Values, Var};
use serde::{Deserialize, Serialize};

use crate::camera_link::{self, CameraLink, CameraMemory, CameraReading, CameraSettings};
use crate::camera_pipeline::CameraPipeline;
use crate::outputs::PlantOutputs;
use crate::state_space::{check_commands, StateSpacePlant, STROKE_LIMIT_MM};
use crate::virtual_bay::{BayParams, BodyPose, VirtualBay};
use crate::virtual_plant::VirtualPlant;

marths_fmi2::variables! {
    /// The FMU's variables (the variable table is the one source of modelDescription.xml).
    pub mod vr {
        MODE: Str = "mode"
            .parameter()
            .start("state-space")
            .doc("plant representation: state-space (the benchmark's identified plant) | virtual (physics-engine bay)"),
        TRIAL: Int = "trial"
            .parameter()
            .start(0)
            .min(0.0)
            .doc("0 = nominal plant; n > 0 = the n-th uncertain plant drawn from seed"),
        SEED: Int = "seed"
            .parameter()
            .start(DEFAULT_SEED)
            .doc("seed of the uncertain-plant trials and of the sensor noise"),
        NOISE: Bool = "noise"
            .parameter()
            .start(true)
            .doc("band-limited white noise (std 0.0124 mm) on the measured strokes"),
        U1: Real = "u1".with(command).doc("command of actuator 1"),
        U2: Real = "u2".with(command).doc("command of actuator 2"),
        STROKE1_MEAS: Real = "stroke1_meas".output().unit("mm").doc("measured stroke of actuator 1 (with sensor noise)"),
        STROKE2_MEAS: Real = "stroke2_meas".output().unit("mm").doc("measured stroke of actuator 2 (with sensor noise)"),
        STROKE1: Real = "stroke1".output().unit("mm").doc("true stroke of actuator 1"),
        STROKE2: Real = "stroke2".output().unit("mm").doc("true stroke of actuator 2"),
        X_NODE: Real = "x_node".output().unit("m").doc("true horizontal displacement of the node (joint 7)"),
        THETA_NODE: Real = "theta_node".output().unit("rad").doc("true rotation of the node, counterclockwise"),
        F27: Real = "F27".output().unit("N").doc("feedback force of the bay on x27 (5-DOF model, true node motion)"),
        M21: Real = "M21".output().unit("N.m").doc("feedback moment on theta21 (interface joint 7), counterclockwise"),
        M29: Real = "M29".output().unit("N.m").doc("feedback moment on theta29 (joint 6), counterclockwise"),
        LOAD1: Real = "load1".output().unit("N").doc("load cell of actuator 1 (positive pushing the coupler to +x)"),
        LOAD2: Real = "load2".output().unit("N").doc("load cell of actuator 2 (positive pushing the coupler to +x)"),
        X_CAMERA: Real = "x_camera".output().unit("m").doc("camera estimate of the node displacement (0 in state-space mode)"),
        THETA_CAMERA: Real = "theta_camera".output().unit("rad").doc("camera estimate of the node rotation (0 in state-space mode)"),
        FRAME: Int = "frame".output().doc("camera frame counter (0 in state-space mode)"),
        CAMERA: Bool = "camera"
            .parameter()
            .start(true)
            .doc("virtual mode: render the bay and track the coupler every camera frame (x_camera, theta_camera, frame); needs a GPU or Mesa's software renderer; ignored in state-space mode"),
        CAMERA_WIDTH: Int = "camera_width"
            .parameter()
            .start(camera_link::DEFAULT_WIDTH as i32)
            .min(16.0)
            .doc("camera sensor width [px] (seed intrinsics, 0.406 mm per px on the coupler)"),
        CAMERA_HEIGHT: Int = "camera_height"
            .parameter()
            .start(camera_link::DEFAULT_HEIGHT as i32)
            .min(16.0)
            .doc("camera sensor height [px]"),
        CAMERA_RATE: Real = "camera_rate"
            .parameter()
            .start(camera_link::DEFAULT_RATE_HZ)
            .unit("Hz")
            .min(0.0)
            .max(1024.0)
            .doc("camera frames per second (at most the plant's 1024; held between frames)"),
        TRACKER: Str = "tracker"
            .parameter()
            .start("improved")
            .doc("node tracker: improved (drift-free inverse-compositional rigid alignment) | seed-lk (the seed study's frame-to-frame Lucas-Kanade)"),
        FRAMES_DIR: Str = "frames_dir"
            .parameter()
            .start("")
            .doc("directory for a PNG of every camera frame (the drawn window); empty: none"),
        ROI_WIDTH: Int = "roi_width"
            .parameter()
            .start(camera_link::DEFAULT_ROI_PX[0] as i32)
            .min(8.0)
            .doc("width of the region of interest on the coupler face [px], centred on the image"),
        ROI_HEIGHT: Int = "roi_height"
            .parameter()
            .start(camera_link::DEFAULT_ROI_PX[1] as i32)
            .min(8.0)
            .doc("height of the region of interest [px]"),
        CAMERA_PIPELINE: Bool = "camera_pipeline"
            .parameter()
            .start(false)
            .doc("virtual mode with the camera: draw and track each step's frames on a second thread while the master goes on, and output their reading one communication step later (one sample at 1024 Hz)"),
    }
}

/// The setters of the commands `u1`, `u2`: inputs in mm, at rest by default, within the
/// actuators' stroke.
fn command(v: Var) -> Var {
    v.input()
        .start(0.0)
        .unit("mm")
        .min(-STROKE_LIMIT_MM)
        .max(STROKE_LIMIT_MM)
}

/// Default seed of the trials and the noise.
pub const DEFAULT_SEED: i32 = 1;

/// The plant's representation, parameter `mode`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    StateSpace,
    Virtual,
}

impl Mode {
    /// Parse the `mode` parameter.
    pub fn parse(s: &str) -> std::result::Result<Mode, String> {
        match s {
            "state-space" => Ok(Mode::StateSpace),
            "virtual" => Ok(Mode::Virtual),
            other => Err(format!(
                "plant mode {other:?} is unknown; use \"state-space\" or \"virtual\""
            )),
        }
    }
}

/// Parameters the plant is built from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    pub mode: Mode,
    pub trial: u32,
    pub seed: u64,
    pub noise: bool,
    /// The camera of the virtual mode (None: no camera, or the state-space mode).
    pub camera: Option<CameraSettings>,
}

impl Params {
    /// Read and check the parameters.
    pub fn read(vars: &Values) -> std::result::Result<Params, String> {
        let mode = Mode::parse(vars.string(vr::MODE))?;
        let trial = vars.integer(vr::TRIAL);
        let trial = u32::try_from(trial)
            .map_err(|_| format!("trial = {trial} is negative; use 0 (nominal plant) or n > 0"))?;
        // every i32 is a distinct seed (negative ones too)
        let seed = u64::from(vars.integer(vr::SEED) as u32);
        let camera = if mode == Mode::Virtual && vars.boolean(vr::CAMERA) {
            Some(read_camera(vars)?)
        } else {
            None
        };
        Ok(Params {
            mode,
            trial,
            seed,
            noise: vars.boolean(vr::NOISE),
            camera,
        })
    }
}

/// The camera parameters (virtual mode with `camera` on).
fn read_camera(vars: &Values) -> std::result::Result<CameraSettings, String> {
    let px = |vr, name: &str| {
        let v = vars.integer(vr);
        u32::try_from(v).map_err(|_| format!("{name} = {v} px must be positive"))
    };
    let tracker = vars
        .string(vr::TRACKER)
        .parse::<TrackerMode>()
        .map_err(|e| e.to_string())?;
    let dir = vars.string(vr::FRAMES_DIR);
    let s = CameraSettings {
        width: px(vr::CAMERA_WIDTH, "camera_width")?,
        height: px(vr::CAMERA_HEIGHT, "camera_height")?,
        rate_hz: vars.real(vr::CAMERA_RATE),
        tracker,
        frames_dir: (!dir.is_empty()).then(|| PathBuf::from(dir)),
        roi_px: [
            px(vr::ROI_WIDTH, "roi_width")?,
            px(vr::ROI_HEIGHT, "roi_height")?,
        ],
        pipelined: vars.boolean(vr::CAMERA_PIPELINE),
    };
    s.validate()?;
    Ok(s)
}

/// The model behind the FMU, per mode. Each engine has the same shape: `outputs() ->
/// &PlantOutputs`, `advance(u, hold, sample)` that changes nothing on an error, and Clone + serde
/// for the FMU state.
#[derive(Clone, Debug, Serialize, Deserialize)]
enum Engine {
    StateSpace(Box<StateSpacePlant>),
    Virtual(Box<VirtualPlant>),
}

impl Engine {
    fn outputs(&self) -> &PlantOutputs {
        match self {
            Engine::StateSpace(p) => p.outputs(),
            Engine::Virtual(p) => p.outputs(),
        }
    }
    fn advance(
        &mut self,
        u: [f64; 2],
        hold: Hold,
        sample: bool,
    ) -> std::result::Result<(), String> {
        match self {
            Engine::StateSpace(p) => p.advance(u, hold, sample).map(|_| ()),
            Engine::Virtual(p) => p.advance(u, hold, sample).map(|_| ()),
        }
    }
    /// Poses of the bay's bodies now, for the camera (None without a bay).
    fn body_poses(&self) -> Option<Vec<BodyPose>> {
        match self {
            Engine::Virtual(p) => Some(p.body_poses()),
            Engine::StateSpace(_) => None,
        }
    }
}

/// Bit of the sensor clock and of the camera clock in a [`Segment`].
const SENSORS: usize = 0;
const CAMERA: usize = 1;

/// The plant's sample clocks from the experiment's start time: the sensors (load cells, the
/// stroke transducers and the force model) at 1024 Hz and the camera at `camera_rate`.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Clocks {
    start: f64,
    sensors: SampleClock,
    camera: Option<SampleClock>,
}

impl Clocks {
    fn new(start: f64, p: &Params) -> std::result::Result<Clocks, String> {
        Ok(Clocks {
            start,
            sensors: SampleClock::new(1.0 / SAMPLE_TIME)?,
            camera: p
                .camera
                .as_ref()
                .map(|c| SampleClock::new(c.rate_hz))
                .transpose()?,
        })
    }

    /// The segments of the step from `time` by `step` [s] (the clocks advance).
    fn segments(&mut self, time: f64, step: f64) -> Vec<Segment> {
        let (start, end) = (time - self.start, time + step - self.start);
        match &mut self.camera {
            Some(camera) => Segments::new(&mut [&mut self.sensors, camera], start, end).collect(),
            None => Segments::new(&mut [&mut self.sensors], start, end).collect(),
        }
    }
}

/// The plant as built at initialization, and what `save_state` stores: the parameters, the
/// whole engine (small: the plant's matrices, its state, the noise generator and the
/// force-model history) and the clocks.
#[derive(Serialize, Deserialize)]
struct Built {
    params: Params,
    engine: Engine,
    clocks: Clocks,
}

/// The FMU's model as built at initialization.
pub struct Plant {
    built: Built,
    /// The camera of the virtual mode (GPU state, outside the saved state; its reading in
    /// flight is saved beside [`Built`]).
    camera: Option<CameraPipeline>,
}

/// What `save_state` stores and `restore` reads: the built plant and the camera's memory with
/// the reading in flight (None without a camera).
type CameraState = (Built, Option<(CameraMemory, Option<CameraReading>)>);

/// The engine for the parameters `p`, with the data of `resource_dir` (see
/// [`BenchmarkDir::locate`]).
fn engine(p: &Params, resource_dir: Option<&Path>) -> std::result::Result<Engine, String> {
    let dir = BenchmarkDir::locate(resource_dir)?;
    let nominal = IdentifiedPlant::load(&dir)?;
    Ok(match p.mode {
        Mode::StateSpace => Engine::StateSpace(Box::new(StateSpacePlant::new(
            &nominal, p.trial, p.seed, p.noise,
        )?)),
        Mode::Virtual => Engine::Virtual(Box::new(VirtualPlant::new(
            &nominal,
            p.trial,
            p.seed,
            p.noise,
            &BayParams::default(),
        )?)),
    })
}

impl Plant {
    /// The camera's adapter (name, backend, device type), when a camera is on.
    pub fn camera_adapter(&self) -> Option<&str> {
        self.camera.as_ref().map(|c| c.adapter())
    }

    /// The camera for `p` looking at the bay of `engine` at rest (None without a camera).
    fn build_camera(
        p: &Params,
        engine: &Engine,
    ) -> std::result::Result<Option<CameraPipeline>, String> {
        let (Some(settings), Engine::Virtual(v)) = (&p.camera, engine) else {
            return Ok(None);
        };
        let rest = VirtualBay::new(v.bay().params())?.body_poses();
        CameraLink::new(settings, &rest)
            .and_then(CameraPipeline::new)
            .map(Some)
    }

    /// The bodies of the virtual bay at rest (its camera's reference), None in state-space mode.
    fn rest_poses(engine: &Engine) -> std::result::Result<Option<Vec<BodyPose>>, String> {
        match engine {
            Engine::Virtual(v) => Ok(Some(VirtualBay::new(v.bay().params())?.body_poses())),
            _ => Ok(None),
        }
    }

    /// Read the parameters, build the plant at rest at `start` [s] with the data of
    /// `resource_dir` (and its camera, whose reference frame is the bay at rest), write the
    /// outputs.
    pub fn new(vars: &mut Values, resource_dir: Option<&Path>, start: f64) -> Result<Plant> {
        let p = Params::read(vars).map_err(Error::new)?;
        let engine = engine(&p, resource_dir).map_err(Error::new)?;
        let clocks = Clocks::new(start, &p).map_err(Error::new)?;
        let camera = Self::build_camera(&p, &engine).map_err(Error::new)?;
        write_outputs(vars, engine.outputs());
        Ok(Plant {
            built: Built {
                params: p,
                engine,
                clocks,
            },
            camera,
        })
    }

    /// Advance from `time` by `step` [s] with the current commands held (module doc).
    pub fn advance(&mut self, vars: &mut Values, time: f64, step: f64) -> Result<()> {
        let built = &mut self.built;
        let u = [vars.real(vr::U1), vars.real(vr::U2)];
        check_commands(u).map_err(Error::new)?;
        let mut clocks = built.clocks.clone();
        let segments = clocks.segments(time, step);
        // the physics first, all segments or none; then the frames due in them
        let mut frames = Vec::new();
        let mut run = |engine: &mut Engine| -> std::result::Result<(), String> {
            for seg in &segments {
                engine.advance(u, Hold::Seconds(seg.duration), seg.fires(SENSORS))?;
                if seg.fires(CAMERA) {
                    frames.extend(engine.body_poses());
                }
            }
            Ok(())
        };
        if segments.len() == 1 {
            run(&mut built.engine).map_err(Error::new)?;
        } else {
            let mut trial = built.engine.clone();
            run(&mut trial).map_err(Error::new)?;
            built.engine = trial;
        }
        built.clocks = clocks;
        match self.camera.as_mut() {
            Some(camera) => {
                if let Some(r) = camera.step(frames).map_err(Error::new)? {
                    if let Engine::Virtual(v) = &mut built.engine {
                        v.set_camera(r.x, r.theta, r.frame);
                    }
                }
            }
            None if !frames.is_empty() => {
                return Err(Error::new(
                    "the plant's camera is not open (internal error)",
                ))
            }
            None => {}
        }
        write_outputs(vars, built.engine.outputs());
        Ok(())
    }
}

impl Plant {
    /// The plant of bytes from [`Model::save_state`] (of this or another instance): the
    /// camera of `previous` goes on where it fits the saved parameters, else one is built.
    pub fn restore(bytes: &[u8], previous: Option<Plant>) -> Result<Plant> {
        let (s, memory): CameraState = marths_fmi2::state::decode(bytes)?;
        let rest = Self::rest_poses(&s.engine).map_err(Error::new)?;
        let kept = previous.and_then(|p| p.camera);
        let fits = match (&kept, &s.params.camera, &rest) {
            (Some(c), Some(want), Some(rest)) => c.fits(want, rest),
            (None, None, _) => true,
            _ => false,
        };
        let mut camera = if fits {
            kept
        } else {
            Self::build_camera(&s.params, &s.engine).map_err(Error::new)?
        };
        match (&mut camera, &memory) {
            (Some(camera), Some((m, pending))) => {
                camera.set_memory(m, *pending).map_err(Error::new)?
            }
            (None, None) => {}
            _ => {
                return Err(Error::new(
                    "FMU state bytes are corrupt: the camera's memory does not match the \
                     saved camera parameter",
                ))
            }
        }
        Ok(Plant { built: s, camera })
    }
}

fn write_outputs(vars: &mut Values, o: &PlantOutputs) {
    vars.set_real(vr::STROKE1_MEAS, o.stroke_meas[0]);
    vars.set_real(vr::STROKE2_MEAS, o.stroke_meas[1]);
    vars.set_real(vr::STROKE1, o.stroke[0]);
    vars.set_real(vr::STROKE2, o.stroke[1]);
    vars.set_real(vr::X_NODE, o.x_node);
    vars.set_real(vr::THETA_NODE, o.theta_node);
    vars.set_real(vr::F27, o.forces.f27);
    vars.set_real(vr::M21, o.forces.m21);
    vars.set_real(vr::M29, o.forces.m29);
    vars.set_real(vr::LOAD1, o.load[0]);
    vars.set_real(vr::LOAD2, o.load[1]);
    vars.set_real(vr::X_CAMERA, o.x_camera);
    vars.set_real(vr::THETA_CAMERA, o.theta_camera);
    vars.set_integer(vr::FRAME, o.frame);
}

impl Model for Plant {
    fn spec() -> FmuSpec {
        FmuSpec::new(
            "plant",
            "v-maRTHS experimental substructure: servo-hydraulic actuators, frame, load cells, \
             sensor noise (state-space: the benchmark's identified 2x2 plant; virtual: the bay in \
             rapier watched by a wgpu camera and a Lucas-Kanade tracker)",
            vr::variables(),
        )
    }

    fn build(vars: &mut Values, ctx: &Context) -> Result<Self> {
        let p = Plant::new(vars, ctx.resource_dir.as_deref(), ctx.start_time)?;
        if let Some(a) = p.camera_adapter() {
            ctx.log_info(&format!("virtual camera on {a}"));
        }
        Ok(p)
    }

    fn do_step(&mut self, vars: &mut Values, time: f64, step: f64, _ctx: &Context) -> Result<()> {
        self.advance(vars, time, step)
    }

    fn save_state(&self) -> Result<Vec<u8>> {
        let memory = match &self.camera {
            Some(c) => Some(c.memory().map_err(Error::new)?),
            None => None,
        };
        marths_fmi2::state::encode(&(&self.built, memory))
    }

    fn load_state(bytes: &[u8], previous: Option<Self>, _ctx: &Context) -> Result<Self> {
        Plant::restore(bytes, previous)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ready(noise: bool) -> (Plant, Values) {
        let mut vars = Values::from_spec(&Plant::spec());
        vars.set_boolean(vr::NOISE, noise);
        let p = Plant::new(&mut vars, None, 0.0).unwrap();
        (p, vars)
    }

    const TS: f64 = 1.0 / 1024.0;

    #[test]
    fn initial_outputs_depend_on_no_input() {
        let ctx = Context::new("plant", None);
        let undeclared =
            marths_fmi2::initial_dependencies::undeclared_initial_dependencies::<Plant>(
                &ctx,
                &|_| {},
            )
            .unwrap();
        assert!(undeclared.is_empty(), "{undeclared:?}");
    }

    #[test]
    fn bad_commands_are_errors_and_leave_the_plant_alone() {
        let (mut p, mut vars) = ready(true);
        vars.set_real(vr::U1, 3.0);
        p.advance(&mut vars, 0.0, TS).unwrap();
        let state = p.save_state().unwrap();
        let outputs = vars.clone();
        for bad in [60.0, -50.01, f64::NAN] {
            vars.set_real(vr::U2, bad);
            let e = p.advance(&mut vars, TS, TS).unwrap_err();
            assert!(e.message.contains("u2"), "{}", e.message);
            assert_eq!(p.save_state().unwrap(), state);
        }
        vars.set_real(vr::U2, outputs.real(vr::U2));
        assert_eq!(vars, outputs, "outputs untouched");
    }

    #[test]
    fn a_step_of_whole_samples_is_those_samples_bit_for_bit() {
        let (mut a, mut va) = ready(true);
        let (mut b, mut vb) = ready(true);
        va.set_real(vr::U1, 2.0);
        vb.set_real(vr::U1, 2.0);
        a.advance(&mut va, 0.0, 4.0 * TS).unwrap();
        for k in 0..4 {
            b.advance(&mut vb, k as f64 * TS, TS).unwrap();
        }
        assert_eq!(va, vb);
    }

    #[test]
    fn any_step_sequence_reaches_the_same_continuous_motion_and_samples() {
        // 3 samples of time as 10 steps of 0.3 Ts, or two of 1.5 Ts, or three of Ts: the
        // true motion is the continuous plant's at 3 Ts (to rounding), the sensors sampled
        // three times (noise on: the same three noise samples)
        let run = |steps: &[f64]| {
            let (mut p, mut v) = ready(true);
            v.set_real(vr::U1, 2.0);
            v.set_real(vr::U2, -1.0);
            let mut t = 0.0;
            for &h in steps {
                p.advance(&mut v, t, h * TS).unwrap();
                t += h * TS;
            }
            v
        };
        let a = run(&[0.3; 10]);
        let b = run(&[1.5, 1.5]);
        let c = run(&[1.0, 1.0, 1.0]);
        for r in [vr::STROKE1, vr::STROKE2, vr::X_NODE, vr::THETA_NODE] {
            for other in [&b, &c] {
                let (x, y) = (a.real(r), other.real(r));
                assert!((x - y).abs() <= 1e-12 * y.abs(), "{}: {x} vs {y}", r.name());
            }
        }
        for r in [vr::STROKE1_MEAS, vr::F27, vr::LOAD1] {
            for other in [&b, &c] {
                let (x, y) = (a.real(r), other.real(r));
                assert!(
                    (x - y).abs() <= 1e-12 * y.abs(),
                    "{}: {x} vs {y}: sampled at the same instants",
                    r.name()
                );
            }
        }
    }

    #[test]
    fn sensors_hold_between_their_samples() {
        // steps of a quarter sample: the sensor outputs change once every four steps
        let (mut p, mut v) = ready(true);
        v.set_real(vr::U1, 5.0);
        let mut changes = 0;
        let mut last = v.real(vr::STROKE1_MEAS);
        for k in 0..16 {
            p.advance(&mut v, k as f64 * TS / 4.0, TS / 4.0).unwrap();
            if v.real(vr::STROKE1_MEAS) != last {
                changes += 1;
                last = v.real(vr::STROKE1_MEAS);
                assert_eq!(k % 4, 3, "a sample at the end of step {k}");
            }
        }
        assert_eq!(changes, 4);
    }

    #[test]
    fn parameters_are_checked() {
        let mut vars = Values::from_spec(&Plant::spec());
        vars.set_string(vr::MODE, "hydraulic");
        assert!(Plant::new(&mut vars, None, 0.0)
            .err()
            .unwrap()
            .message
            .contains("state-space"));
        let mut vars = Values::from_spec(&Plant::spec());
        vars.set_integer(vr::TRIAL, -1);
        assert!(Plant::new(&mut vars, None, 0.0)
            .err()
            .unwrap()
            .message
            .contains("negative"));
    }

    #[test]
    fn saved_state_restores_bit_identically_in_a_fresh_instance() {
        let (mut a, mut va) = ready(true);
        for k in 0..50 {
            va.set_real(vr::U1, (k as f64 * 0.1).sin() * 10.0);
            a.advance(&mut va, k as f64 * TS, TS).unwrap();
        }
        let bytes = a.save_state().unwrap();
        let b = Plant::restore(&bytes, None).unwrap();
        let mut b = Plant::restore(&bytes, Some(b)).unwrap();
        assert!(Plant::restore(&bytes[..bytes.len() / 2], None)
            .err()
            .unwrap()
            .message
            .contains("corrupt"));
        let mut vb = va.clone();
        for k in 50..100 {
            for (p, v) in [(&mut a, &mut va), (&mut b, &mut vb)] {
                v.set_real(vr::U1, (k as f64 * 0.1).sin() * 10.0);
                p.advance(v, k as f64 * TS, TS).unwrap();
            }
        }
        assert_eq!(va, vb);
    }
}
