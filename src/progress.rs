//! The progress bars of long work (packing, runs, sweeps, calibrations): one look, drawn on stderr
//! a few times a second, hidden when not wanted.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A bar of `total` units with `template` (indicatif's), or a hidden one when `enabled` is false.
pub fn bar(enabled: bool, total: u64, template: &str) -> ProgressBar {
    if !enabled {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr_with_hz(4));
    b.set_style(
        ProgressStyle::with_template(template)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    b
}
