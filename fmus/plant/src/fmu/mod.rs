//! The `plant` FMU: a thin adapter from the FMI variables to the plant models (the interface is the
//! variable table [`vr`]; docs/MODEL.md "Control plant (state space)", "Virtual plant").
//!
//! Parameters `mode` (state-space | virtual), `trial` (0 nominal, n > 0 the n-th uncertain
//! plant), `seed` (trials and sensor noise), `noise` (sensor noise on the measured strokes);
//! the camera of the virtual mode: `camera` (Boolean, default true; the state-space mode has no
//! camera and ignores it and the other camera parameters), `camera_width` x `camera_height`
//! [px] (default 320 x 240; seed intrinsics at every size), `camera_rate` [Hz] (default 1024),
//! `tracker` (improved | seed-lk | external | events, default improved), `frames_dir` (PNG of every frame; empty:
//! none), `roi_width` x `roi_height` [px] (default 128 x 32), `camera_pipeline` (default false:
//! draw and track each step's frames on a second thread and output their reading one
//! communication step later, crate::camera_pipeline).
//! Inputs `u1`, `u2` [mm], held over the step; `aoi_x`, `aoi_y`, `aoi_width`, `aoi_height` [px]
//! (Int32, `tracker = external` only, start 0: the whole sensor). Outputs `stroke1_meas`, `stroke2_meas`,
//! `stroke1`, `stroke2` [mm], `x_node` [m], `theta_node` [rad], `F27` [N], `M21`, `M29` [N.m],
//! `load1`, `load2` [N], `x_camera` [m], `theta_camera` [rad], `frame` (0 without a camera),
//! and the Binaries `image` (FMI 3.0 only; empty unless `tracker = external`) and `events`
//! (FMI 3.0 only; the count 0 unless `tracker = events`).
//!
//! `tracker = external` (docs/MODEL.md "Tracker"): the camera draws each frame as for the
//! built-in tracker but in the window of the inputs `aoi_*` (a size 0 reaches the sensor's
//! edge), tracks nothing, and outputs the frame as `image` (`marths_camera::gray_frame`: the
//! reference frame at initialization, then each step's); `x_camera`, `theta_camera` stay 0 and
//! `frame` counts. A tracker FMU reads `image` and gives the next window back. A window outside
//! the sensor is an fmi2Error naming the inputs, and so is a step that holds more than one
//! camera instant (one image per step: steps of at most `1 / camera_rate`); both leave the
//! plant as it was. `camera_pipeline` is refused with it.
//!
//! `tracker = events` (docs/MODEL.md "Event camera"): the camera is an event camera
//! (`crate::camera_link::EventCamera`: DVS pixels on CPU ray-cast renders of a fixed window,
//! the event tracker) whose reading is `x_camera`, `theta_camera` at every camera instant as a
//! frame tracker's; parameters `event_threshold` (0.2, log intensity), `event_threshold_sigma`
//! (0.03), `event_refractory` [s] (100e-6), `event_cutoff` [Hz] (0: none), `event_render_rate`
//! [Hz] (1024) and `events_file` (*.aedat4 or *.raw; empty: none); the local Integers
//! `events_on`, `events_off` count the events, and (FMI 3.0) the Binary output `events` holds
//! each step's events (`camera_link::encode_packet`: u32 count, then 13 bytes per event: u16 x,
//! u16 y, i64 t [us], u8 polarity; the count 0 alone with another tracker) and, from
//! initialization on, the Binary output `event_reference` the tracker's reference (the window's
//! linear intensities at rest, `marths_camera::events::EventReference`; the header alone with
//! another tracker), so an event tracker FMU can track them instead. Its FMU state holds the
//! event camera's memory (`camera_link::EventCameraMemory`: the DVS pixels' levels, references
//! and refractory ends, their time, noise generator and counts; the event tracker's memory with
//! its motion model; the bodies' poses at the last instant; the last instant's events), so a
//! restored plant steps on bit for bit; with `events_file` set it is refused (an fmi2Error
//! naming events_file: a file written cannot be rewound; leave it empty to use FMU states).
//! `camera_pipeline` is refused with it.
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
//! image motions and the tracker's memory, or with `tracker = events` the event camera's; with
//! `camera_pipeline`, after the frames in flight, and the reading in flight) are saved and
//! restored bit-identically, so a run goes on after a restore exactly as it went on after the
//! save, camera readings included. The camera's GPU state is not saved: the instance keeps its
//! camera where it was built with the same settings for the same bay at rest, or builds one
//! (whose reference frame is the bay at rest, like every camera's). A state saved before
//! initialization (FMI 2.0 allows fmi2GetFMUstate in the instantiated state) holds no plant;
//! the FMI layer restores it as such.

mod clocks;
mod engine;
mod params;
mod variables;

pub use params::{read_aoi, Mode, Params};
pub use variables::{vr, DEFAULT_SEED};

use std::path::Path;

use marths_camera::PixelRect;
use marths_core::hold_simulator::Hold;
use marths_fmi::{Context, Error, FmuSpec, Model, Result, Values};
use serde::{Deserialize, Serialize};

use crate::camera_link::{CameraLink, CameraMemory, CameraReading};
use crate::camera_pipeline::CameraPipeline;
use crate::outputs::PlantOutputs;
use crate::state_space::check_commands;
use crate::virtual_bay::{BodyPose, VirtualBay};
use clocks::{Clocks, CAMERA, SENSORS};
use engine::{engine, Engine};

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

impl Plant {
    /// The camera's adapter (name, backend, device type), when a camera is on.
    pub fn camera_adapter(&self) -> Option<&str> {
        self.camera.as_ref().map(|c| c.adapter())
    }

    /// The camera for `p` looking at the bay of `engine` at rest (None without a camera); with
    /// `tracker = external` its reference frame is drawn in `aoi`.
    fn build_camera(
        p: &Params,
        engine: &Engine,
        aoi: Option<PixelRect>,
    ) -> std::result::Result<Option<CameraPipeline>, String> {
        let (Some(settings), Engine::Virtual(v)) = (&p.camera, engine) else {
            return Ok(None);
        };
        let rest = VirtualBay::new(v.bay().params())?.body_poses();
        CameraLink::new(settings, &rest, aoi)
            .and_then(CameraPipeline::new)
            .map(Some)
    }

    /// The readout window of the next frame with `tracker = external` (None otherwise).
    fn external_aoi(p: &Params, vars: &Values) -> std::result::Result<Option<PixelRect>, String> {
        match &p.camera {
            Some(c) if c.external => read_aoi(vars, [c.width, c.height]).map(Some),
            _ => Ok(None),
        }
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
        let aoi = Self::external_aoi(&p, vars).map_err(Error::new)?;
        let mut camera = Self::build_camera(&p, &engine, aoi).map_err(Error::new)?;
        write_outputs(vars, engine.outputs());
        if let Some(c) = camera.as_mut().filter(|_| aoi.is_some()) {
            set_image(vars, c.image());
        }
        if let Some(r) = camera.as_mut().and_then(|c| c.event_reference()) {
            vars.set_binary(vr::EVENT_REFERENCE, r);
        }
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
        let aoi = Self::external_aoi(&built.params, vars).map_err(Error::new)?;
        let mut clocks = built.clocks.clone();
        let segments = clocks.segments(time, step);
        let instants = segments.iter().filter(|s| s.fires(CAMERA)).count();
        if aoi.is_some() && instants > 1 {
            return Err(Error::new(format!(
                "the step from t = {time} s by {step} s holds {instants} camera frames, but with \
                 tracker = external the plant outputs one image per step: take steps of at most \
                 1 / camera_rate = {} s",
                1.0 / built.params.camera.as_ref().map_or(1.0, |c| c.rate_hz)
            )));
        }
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
                if let Some(r) = camera.step(frames, aoi).map_err(Error::new)? {
                    if let Engine::Virtual(v) = &mut built.engine {
                        v.set_camera(r.x, r.theta, r.frame);
                    }
                    if aoi.is_some() {
                        set_image(vars, camera.image());
                    }
                }
                if let Some((on, off)) = camera.event_counts() {
                    let count = |n: u64| i32::try_from(n).unwrap_or(i32::MAX);
                    vars.set_integer(vr::EVENTS_ON, count(on));
                    vars.set_integer(vr::EVENTS_OFF, count(off));
                }
                if let Some(packet) = camera.event_packet() {
                    vars.set_binary(vr::EVENTS, packet);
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
        let (s, memory): CameraState = marths_fmi::state::decode(bytes)?;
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
            Self::build_camera(&s.params, &s.engine, None).map_err(Error::new)?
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
        let camera = self.built.params.camera.as_ref();
        if let Some(path) = camera.and_then(|c| c.events.as_ref()?.file.as_ref()) {
            return Err(Error::new(format!(
                "FMU state with events_file = {} is not supported: the events already written \
                 to the file cannot be rewound; leave events_file empty to use FMU states \
                 (tracker = events saves its pixels and tracker then)",
                path.display()
            )));
        }
        let memory = match &self.camera {
            Some(c) => Some(c.memory().map_err(Error::new)?),
            None => None,
        };
        marths_fmi::state::encode(&(&self.built, memory))
    }

    fn load_state(bytes: &[u8], previous: Option<Self>, _ctx: &Context) -> Result<Self> {
        Plant::restore(bytes, previous)
    }
}

/// Write a frame's bytes as `image`; none (the pipelined camera keeps its frames) leaves the
/// header-only [`NO_FRAME`](marths_camera::gray_frame::NO_FRAME): a Binary output is never
/// zero bytes long.
fn set_image(vars: &mut Values, bytes: &[u8]) {
    if bytes.is_empty() {
        vars.set_binary(vr::IMAGE, &marths_camera::gray_frame::NO_FRAME);
    } else {
        vars.set_binary(vr::IMAGE, bytes);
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
            marths_fmi::initial_dependencies::undeclared_initial_dependencies::<Plant>(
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
    fn a_restored_state_goes_on_as_the_run_never_saved_at_a_1_ms_step() {
        // 1 ms host steps on the 1024 Hz sensor clock: hold intervals of every length below a
        // sample, each discretised on first use (state_space::servo_hold); the restored plant
        // (no discretisations yet) must step as the plant that was never saved, bit for bit
        let h = 1e-3;
        for mode in ["state-space", "virtual"] {
            let make = || {
                let mut vars = Values::from_spec(&Plant::spec());
                vars.set_string(vr::MODE, mode);
                vars.set_boolean(vr::CAMERA, false);
                let p = Plant::new(&mut vars, None, 0.0).unwrap();
                (p, vars)
            };
            let drive = |p: &mut Plant, v: &mut Values, k: usize| {
                v.set_real(vr::U1, (k as f64 * 0.07).sin() * 8.0);
                v.set_real(vr::U2, (k as f64 * 0.05).cos() * 4.0);
                p.advance(v, k as f64 * h, h).unwrap();
            };
            let (mut never, mut vn) = make();
            let (mut saved, mut vs) = make();
            for k in 0..60 {
                drive(&mut never, &mut vn, k);
                drive(&mut saved, &mut vs, k);
            }
            let bytes = saved.save_state().unwrap();
            let mut restored = Plant::restore(&bytes, None).unwrap();
            let mut vr_ = vs.clone();
            for k in 60..200 {
                drive(&mut never, &mut vn, k);
                drive(&mut restored, &mut vr_, k);
                assert_eq!(vr_, vn, "{mode}: step {k} after the restore");
            }
        }
    }

    #[test]
    fn servo_holds_are_whole_picoseconds_and_keep_the_period() {
        use crate::state_space::servo_hold;
        let ts = 1.0 / 1024.0;
        assert_eq!(servo_hold(Hold::Period), Hold::Period);
        assert_eq!(servo_hold(Hold::Seconds(0.0)), Hold::Seconds(0.0));
        assert!(servo_hold(Hold::Seconds(ts * (1.0 + 1e-12))).is_period(ts));
        // lengths within half a picosecond are one length, a fixed point of the rounding
        let d = 0.000_023_437_5;
        let Hold::Seconds(a) = servo_hold(Hold::Seconds(d)) else {
            panic!()
        };
        for e in [1e-17, -1e-17, 4e-13, -4e-13] {
            assert_eq!(servo_hold(Hold::Seconds(d + e)), Hold::Seconds(a), "{e}");
        }
        assert_eq!(servo_hold(Hold::Seconds(a)), Hold::Seconds(a));
        assert!((a - d).abs() <= 0.5e-12);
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
