//! The model behind the FMU, per mode: the identified state-space plant or the virtual bay,
//! built from the parameters and the benchmark's data.

use std::path::Path;

use marths_core::data::BenchmarkDir;
use marths_core::hold_simulator::Hold;
use marths_core::identified_plant::IdentifiedPlant;
use serde::{Deserialize, Serialize};

use super::{Mode, Params};
use crate::outputs::PlantOutputs;
use crate::state_space::StateSpacePlant;
use crate::virtual_bay::{BayParams, BodyPose};
use crate::virtual_plant::VirtualPlant;

/// The model behind the FMU, per mode. Each engine has the same shape: `outputs() ->
/// &PlantOutputs`, `advance(u, hold, sample)` that changes nothing on an error, and Clone + serde
/// for the FMU state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) enum Engine {
    StateSpace(Box<StateSpacePlant>),
    Virtual(Box<VirtualPlant>),
}

impl Engine {
    pub(super) fn outputs(&self) -> &PlantOutputs {
        match self {
            Engine::StateSpace(p) => p.outputs(),
            Engine::Virtual(p) => p.outputs(),
        }
    }
    pub(super) fn advance(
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
    pub(super) fn body_poses(&self) -> Option<Vec<BodyPose>> {
        match self {
            Engine::Virtual(p) => Some(p.body_poses()),
            Engine::StateSpace(_) => None,
        }
    }
}

/// The engine for the parameters `p`, with the data of `resource_dir` (see
/// [`BenchmarkDir::locate`]).
pub(super) fn engine(
    p: &Params,
    resource_dir: Option<&Path>,
) -> std::result::Result<Engine, String> {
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
