//! `dempipe sweep`: load the sweep file, write and check every cell, then run the cells, write
//! the summary, or emit a Snakemake workflow.

use crate::sweep::{self, run, snakemake, summary};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

pub struct SweepArgs<'a> {
    pub file: &'a Path,
    pub jobs: Option<usize>,
    /// `[FORMAT, DIR]` of `--emit`.
    pub emit: Option<&'a [String]>,
    pub summarize: bool,
    pub out: Option<&'a Path>,
    pub quiet: bool,
    pub progress: bool,
}

pub fn sweep_cmd(a: &SweepArgs) -> Result<()> {
    let sw = sweep::load(a.file).map_err(|errors| {
        let list: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
        anyhow::anyhow!(
            "invalid sweep file ({} problem{}):\n  {}",
            list.len(),
            if list.len() == 1 { "" } else { "s" },
            list.join("\n  ")
        )
    })?;
    let layout = run::Layout::new(&sw.dir(a.out));
    let cells = run::prepare(&sw, &layout)?;
    let exe = std::env::current_exe().context("cannot locate the dempipe binary")?;
    if let Some(emit) = a.emit {
        let (format, dir) = (&emit[0], PathBuf::from(&emit[1]));
        if format != "snakemake" {
            bail!("--emit {format}: the only workflow format is snakemake");
        }
        let path = snakemake::emit(&sw, &layout, &sw.root(a.out), &cells, &exe, &dir)?;
        println!(
            "sweep: {} cells; workflow in {} (run: snakemake -s {} --cores N)",
            cells.len(),
            path.display(),
            path.display()
        );
        return Ok(());
    }
    let mut failed = Vec::new();
    if !a.summarize {
        // Calibrations the cells name are brought up to date once, before the cells start, so
        // that parallel cells do not each refit them.
        let mut seen: Vec<PathBuf> = Vec::new();
        for c in &cells {
            if let Some(path) = &c.pipeline.calibration {
                if !seen.contains(path) {
                    seen.push(path.clone());
                    let cal = crate::calibrate::Calibration::load(path, Some(&layout.runs))?;
                    crate::calibrate::run(
                        &cal,
                        &crate::calibrate::Options {
                            jobs: a.jobs,
                            quiet: a.quiet,
                            progress: a.progress,
                            force: false,
                        },
                    )?;
                }
            }
        }
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let jobs = a.jobs.unwrap_or((cores / sw.threads_per_run).max(1)).max(1);
        let outcome = run::run_cells(
            sw.threads_per_run,
            &layout,
            &cells,
            &run::RunOptions {
                jobs,
                quiet: a.quiet,
                progress: a.progress,
                exe,
            },
        );
        println!(
            "sweep: {} cells: {} run, {} skipped (finished and fresh), {} failed",
            cells.len(),
            outcome.ran.len(),
            outcome.skipped.len(),
            outcome.failed.len()
        );
        failed = outcome.failed;
    }
    for note in summary::write(&sw, &layout, &cells)? {
        eprintln!("sweep: {note}");
    }
    if !a.quiet {
        eprintln!(
            "sweep: summary in {}",
            layout.dir.join("summary.parquet").display()
        );
    }
    if !failed.is_empty() {
        bail!(
            "{} of {} cells failed: {} (each one's stderr is in {}/<cell>/stderr.txt)",
            failed.len(),
            cells.len(),
            failed.join(", "),
            layout.runs.display()
        );
    }
    Ok(())
}
