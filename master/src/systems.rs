//! Where the shipped systems are and which one a run uses: `--system`, else the one of
//! `--plant` (state-space: systems/vmarths_state_space.ssd, virtual:
//! systems/vmarths_virtual_camera.ssd) in [`dir`].

use std::path::PathBuf;

use crate::run_options::{PlantMode, RunOptions};
use crate::vmarths::system_file;

/// Where the shipped systems are looked for, in order: $MARTHS_SYSTEMS_DIR, ./systems, and a
/// `systems/` beside the executable or in a folder above it (a checkout's target/release/marths,
/// or an unpacked release). Never the folder the binary was built in: a copied binary uses what
/// is beside it, or says where it looked.
pub fn candidates() -> Vec<PathBuf> {
    if let Some(d) = std::env::var_os("MARTHS_SYSTEMS_DIR") {
        return vec![PathBuf::from(d)];
    }
    let mut c = vec![PathBuf::from("systems")];
    if let Ok(exe) = std::env::current_exe() {
        c.extend(exe.ancestors().skip(1).map(|a| a.join("systems")));
    }
    c
}

/// The folder of the shipped systems; the error lists where they were looked for and how to
/// point at them.
pub fn dir() -> Result<PathBuf, String> {
    let c = candidates();
    c.iter()
        .find(|d| d.join(system_file::STATE_SPACE).is_file())
        .cloned()
        .ok_or_else(|| {
            format!(
                "the shipped systems ({}) are not in {}; run from the checkout or an unpacked release, set MARTHS_SYSTEMS_DIR to the folder that holds them, or give --system FILE",
                system_file::STATE_SPACE,
                c.iter()
                    .map(|d| d.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
}

/// The system file a run uses.
pub fn file(options: &RunOptions) -> Result<PathBuf, String> {
    if let Some(s) = &options.system {
        return Ok(s.clone());
    }
    Ok(
        dir()?.join(match options.plant.unwrap_or(PlantMode::StateSpace) {
            PlantMode::StateSpace => system_file::STATE_SPACE,
            PlantMode::Virtual => system_file::VIRTUAL,
        }),
    )
}
