//! The progress bars on stderr: trials of a run, runs of a batch (indicatif), hidden when
//! the output is quiet.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar of `len` steps drawn with `template` (indicatif's syntax), or a hidden one.
pub fn bar(len: u64, template: &str, visible: bool) -> ProgressBar {
    let b = if visible {
        ProgressBar::new(len)
    } else {
        ProgressBar::hidden()
    };
    b.set_style(
        ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b
}
