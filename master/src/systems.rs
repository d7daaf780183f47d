//! Where the shipped systems are and which one a run uses: `--system`, else the one of
//! `--plant` (state-space: systems/vmarths_state_space.ssd, virtual:
//! systems/vmarths_virtual_camera.ssd) in [`dir`].

use std::path::{Path, PathBuf};

use crate::run_options::{PlantMode, RunOptions};
use crate::vmarths::system_file;

/// Where the shipped systems are: $MARTHS_SYSTEMS_DIR, ./systems, or the checkout's.
pub fn dir() -> PathBuf {
    if let Some(d) = std::env::var_os("MARTHS_SYSTEMS_DIR") {
        return PathBuf::from(d);
    }
    let mut c = vec![PathBuf::from("systems")];
    if let Ok(exe) = std::env::current_exe() {
        c.extend(exe.ancestors().skip(1).map(|a| a.join("systems")));
    }
    c.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("../systems"));
    c.into_iter()
        .find(|d| d.join(system_file::STATE_SPACE).is_file())
        .unwrap_or_else(|| PathBuf::from("systems"))
}

/// The system file a run uses.
pub fn file(options: &RunOptions) -> PathBuf {
    options.system.clone().unwrap_or_else(|| {
        dir().join(match options.plant.unwrap_or(PlantMode::StateSpace) {
            PlantMode::StateSpace => system_file::STATE_SPACE,
            PlantMode::Virtual => system_file::VIRTUAL,
        })
    })
}
