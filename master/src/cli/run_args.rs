//! The arguments of `marths run` and their options (crate::run_options::RunOptions of the
//! library): the same names, `--limit` parsed (limit.rs), and the value enums of the command
//! line mapped to the library's.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use marths::run_options::{Feedback, PlantMode, RunOptions};
use marths_host::pacing::OnOverrun;

use super::limit;

/// `--plant`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Plant {
    /// The identified state-space plant (docs/MODEL.md#control-plant-state-space).
    StateSpace,
    /// The physics-engine frame watched by the virtual camera.
    Virtual,
}

/// `--feedback`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum NodeFeedback {
    /// Node motion from the measured actuator strokes (coordinate transform).
    Actuators,
    /// Node motion from the camera tracker.
    Camera,
}

/// `--on-overrun`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Overrun {
    /// Count it and release the next step at once.
    Continue,
    /// End the run at the first miss (the rows so far are kept, as after an interlock).
    Stop,
}

/// The arguments of `marths run` (scripts/fmpy_master.py takes the same).
#[derive(Clone, Debug, Args)]
pub struct RunArgs {
    /// SSP system (.ssd or .ssp); default: the shipped system for --plant.
    #[arg(long)]
    pub system: Option<PathBuf>,
    /// Your controller FMU (FMI 2.0 or 3.0 CS) in the system's `controller` slot, checked
    /// against docs/CONTROLLER_INTERFACE.md (the same as --use controller=FILE).
    #[arg(long, value_name = "FILE.fmu")]
    pub controller: Option<PathBuf>,
    /// Put another FMU into a component of the system: INSTANCE=FILE.fmu (repeatable; e.g.
    /// tracker=my_tracker.fmu). The system's bindings the FMU lacks are left out.
    #[arg(long = "use", value_name = "INSTANCE=FILE.fmu")]
    pub uses: Vec<String>,
    /// An alias: INSTANCE.NAME=VARIABLE (the interface's NAME is the FMU's VARIABLE, e.g.
    /// controller.u1=u[1]), or a TOML mapping file ([controller] u1 = "u[1]"); repeatable.
    #[arg(long = "map", value_name = "INSTANCE.NAME=VARIABLE|FILE")]
    pub maps: Vec<String>,
    /// End the run when one FMU call takes longer than this [s] (a hung FMU); the message
    /// names the instance, the call and the simulated time, and the rows so far are written.
    #[arg(long, allow_negative_numbers = true, value_name = "SECONDS")]
    pub step_timeout: Option<f64>,
    /// Plant model (also picks the default system).
    #[arg(long, value_enum)]
    pub plant: Option<Plant>,
    /// Node-motion feedback of the controller.
    #[arg(long, value_enum)]
    pub feedback: Option<NodeFeedback>,
    /// Ground motion: elcentro, kobe, morgan or a file path.
    #[arg(long)]
    pub record: Option<String>,
    /// Ground-motion scale factor.
    #[arg(long, allow_negative_numbers = true)]
    pub scale: Option<f64>,
    /// Number of trials: trial 0 is the nominal plant, 1.. uncertain plants [default: 4, or 1
    /// for a system without a plant.trial parameter].
    #[arg(long, allow_negative_numbers = true)]
    pub trials: Option<u32>,
    /// Seed of the plant's random draws (noise, uncertain parameters).
    #[arg(long, allow_negative_numbers = true)]
    pub seed: Option<i32>,
    /// Safety interlock on a Real output, on top of the ranges the FMUs declare: the run
    /// stops when it leaves the range (INSTANCE.OUTPUT=MAX for |x| <= MAX, or =MIN:MAX),
    /// for example `--limit plant.load1=25000` for an actuator's force capacity [N].
    #[arg(long = "limit", value_name = "INSTANCE.OUTPUT=[MIN:]MAX")]
    pub limits: Vec<String>,
    /// Simulated time [s]; default: the whole record.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Communication step [s] (the FMUs keep their own sample clocks: the controller and the
    /// sensors at 1024 Hz, the camera at its rate); the indices are evaluated at 1/step
    /// [default: 1/1024 = 0.0009765625].
    #[arg(long, allow_negative_numbers = true)]
    pub step: Option<f64>,
    /// Pace the steps to the wall clock with absolute deadlines (1/1024 s of wall time per
    /// step at --rtf 1) and report them: indices.json `deadlines`, plots/step_times.png.
    #[arg(long)]
    pub realtime: bool,
    /// Real-time factor target of --realtime: simulated / wall time (1 = wall clock, 0.5 =
    /// half speed) [default: 1].
    #[arg(long, allow_negative_numbers = true, value_name = "X")]
    pub rtf: Option<f64>,
    /// What --realtime does at a missed deadline: continue (count it) or stop (end the run
    /// there, keeping the rows so far, as an interlock) [default: continue].
    #[arg(long, value_enum, value_name = "POLICY")]
    pub on_overrun: Option<Overrun>,
    /// SCHED_FIFO priority of the loop thread under --realtime (needs CAP_SYS_NICE or an
    /// rtprio limit; without the right the run goes on at normal priority with a note).
    #[arg(long, allow_negative_numbers = true, value_name = "N")]
    pub rt_priority: Option<i32>,
    /// Pin the loop thread of --realtime to this CPU.
    #[arg(long, value_name = "K")]
    pub cpu: Option<usize>,
    /// Under --realtime, spin this long before each deadline instead of sleeping to it [us]
    /// (absorbs the OS's wake-up latency, at that much CPU time per step) [default: the whole
    /// wait: the loop never sleeps; 50 under SCHED_FIFO with the kernel's RT throttling].
    #[arg(long, allow_negative_numbers = true, value_name = "US")]
    pub spin_us: Option<f64>,
    /// Any parameter: INSTANCE.VARIABLE=VALUE (repeatable; applied last).
    #[arg(long = "set", value_name = "INSTANCE.VARIABLE=VALUE")]
    pub sets: Vec<String>,
    /// Output directory.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Jacobi coupling instead of Gauss-Seidel.
    #[arg(long)]
    pub jacobi: bool,
    /// Also write results_trial<k>.csv for the uncertain trials.
    #[arg(long)]
    pub save_trials: bool,
    /// Skip the PNG plots.
    #[arg(long)]
    pub no_plots: bool,
    /// No progress bar and no table.
    #[arg(long)]
    pub quiet: bool,
    /// Run the nominal trial once more with plant.tracker = TRACKER (e.g. improved beside
    /// --set plant.tracker=events) and show both trackers' accuracy and errors in the report
    /// (indices.json `compared_tracker`); needs the virtual plant's camera.
    #[arg(long, value_name = "TRACKER")]
    pub compare_tracker: Option<String>,
}

impl RunArgs {
    /// The options of these arguments; an error names a malformed `--limit`.
    pub fn options(&self) -> Result<RunOptions, String> {
        Ok(RunOptions {
            system: self.system.clone(),
            controller: self.controller.clone(),
            uses: self.uses.clone(),
            maps: self.maps.clone(),
            step_timeout: self.step_timeout,
            plant: self.plant.map(|p| match p {
                Plant::StateSpace => PlantMode::StateSpace,
                Plant::Virtual => PlantMode::Virtual,
            }),
            feedback: self.feedback.map(|f| match f {
                NodeFeedback::Actuators => Feedback::Actuators,
                NodeFeedback::Camera => Feedback::Camera,
            }),
            record: self.record.clone(),
            scale: self.scale,
            trials: self.trials,
            seed: self.seed,
            limits: self
                .limits
                .iter()
                .map(|l| limit::parse(l))
                .collect::<Result<_, _>>()?,
            duration: self.duration,
            step: self.step,
            realtime: self.realtime,
            rtf: self.rtf,
            on_overrun: self.on_overrun.map(|o| match o {
                Overrun::Continue => OnOverrun::Continue,
                Overrun::Stop => OnOverrun::Stop,
            }),
            rt_priority: self.rt_priority,
            cpu: self.cpu,
            spin_us: self.spin_us,
            sets: self.sets.clone(),
            out: self.out.clone(),
            jacobi: self.jacobi,
            save_trials: self.save_trials,
            no_plots: self.no_plots,
            quiet: self.quiet,
            compare_tracker: self.compare_tracker.clone(),
            invocation: Vec::new(),
        })
    }
}
