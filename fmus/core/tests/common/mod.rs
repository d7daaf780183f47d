//! What the oracle tests share: the Python that runs the numpy/scipy oracles.

use std::path::PathBuf;

/// `$MARTHS_PYTHON`, else the checkout's `.venv/bin/python` (scripts/setup makes it, with
/// numpy and scipy); a missing venv fails the test with the remedy.
pub fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("MARTHS_PYTHON") {
        return PathBuf::from(p);
    }
    // the checkout's root, resolved first: Python finds its venv from the path it is started by
    let root = std::fs::canonicalize(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.."))
        .expect("the checkout root exists");
    let venv = root.join(".venv/bin/python");
    assert!(
        venv.is_file(),
        "no Python for the numpy/scipy oracle at {}: run scripts/setup, or set MARTHS_PYTHON to a \
         Python with numpy and scipy",
        venv.display()
    );
    venv
}
