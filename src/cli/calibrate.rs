//! `dempipe calibrate`: load the calibration file, run the trials (or find calibrate.h5 fresh)
//! and report the fitted micro-parameters against the targets.

use crate::calibrate::fit::shown;
use crate::calibrate::{self, Calibration, Status};
use crate::sweep::format_value;
use anyhow::{bail, Result};
use std::path::Path;

pub fn calibrate_cmd(
    file: &Path,
    out: Option<&Path>,
    force: bool,
    jobs: Option<usize>,
    quiet: bool,
    progress: bool,
) -> Result<()> {
    let cal = Calibration::load(file, out)?;
    let outcome = calibrate::run(
        &cal,
        &calibrate::Options {
            jobs,
            quiet,
            progress,
            force,
        },
    )?;
    let f = &outcome.file;
    if !outcome.ran && !quiet {
        eprintln!("calibrate: {} is up to date", outcome.path.display());
    }
    let mut line = format!("calibrate: {}", f.status);
    if outcome.ran {
        line.push_str(&format!(
            " after {} trial{} in {:.0} s (chosen: trial {})",
            f.params.len(),
            if f.params.len() == 1 { "" } else { "s" },
            f.wall_seconds,
            f.chosen_trial
        ));
    }
    println!("{line}");
    for r in &f.free {
        if r.units == "1" {
            println!("  {} = {}", r.key, format_value(r.fitted));
        } else {
            let (v, u) = (shown(&r.units, r.fitted), format_value(r.fitted));
            println!("  {} = {v} ({u} {})", r.key, r.units);
        }
    }
    if outcome.ran {
        let k = f.chosen_trial as usize - 1;
        for (i, t) in f.targets.iter().enumerate() {
            println!(
                "  {}: {} (target {}, error {})",
                t.name,
                shown(&t.units, f.measured[k][i]),
                shown(&t.units, t.value),
                if t.tolerance_kind == "absolute" {
                    let e = f.error[k][i];
                    let sign = if e < 0.0 { "-" } else { "+" };
                    format!("{sign}{}", shown(&t.units, e.abs()))
                } else {
                    format!("{:+.1}%", 100.0 * f.error[k][i])
                }
            );
        }
    }
    if !quiet {
        eprintln!(
            "calibrate: {} and calibrated.yaml in {}",
            outcome.path.display(),
            cal.dir().display()
        );
    }
    if outcome.status != Status::Converged {
        bail!(
            "{}: the calibration did not converge ({}): {}; calibrate.h5 holds every trial, \
             and its best is the fitted set",
            file.display(),
            outcome.status.name(),
            outcome.message
        );
    }
    Ok(())
}
