//! Command line: `dempipe pack | calibrate | run | analyse | sweep | inspect | validate`. Parses arguments, resolves the stages
//! to build, reports results and errors; no physics here.

mod calibrate;
pub mod inspect;
pub(crate) mod stages;
mod sweep;

use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "dempipe",
    version,
    about = "2D DEM for rock and sand fracturing, with versioned archives"
)]
pub struct Cli {
    /// Worker threads (default: all cores). Results are identical for any count.
    #[arg(long, global = true)]
    pub threads: Option<usize>,
    /// Output root (default: the pipeline's `output`, else `out`).
    #[arg(long, global = true)]
    pub out: Option<PathBuf>,
    /// No progress bar, only errors and the final summary line.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// Show the progress bar even when stderr is not a terminal.
    #[arg(long, global = true)]
    pub progress: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Pack the specimen: writes <out>/<name>/pack.h5 (skipped when fresh).
    Pack {
        pipeline: PathBuf,
        /// Rebuild even when pack.h5 is fresh.
        #[arg(long)]
        force: bool,
    },
    /// Fit micro-parameters to the targets of a calibration file: writes
    /// <out>/<name>/calibrate.h5, calibrated.yaml and the trial runs (skipped when fresh).
    Calibrate {
        calibration: PathBuf,
        /// Recompute even when calibrate.h5 is fresh (finished trial runs are still reused).
        #[arg(long)]
        force: bool,
        /// Trial runs at the same time (default: the file's calibrate.jobs, else one per core).
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Run the scene (packing first when pack.h5 is missing or stale).
    Run {
        pipeline: PathBuf,
        /// Rebuild the packing even when fresh.
        #[arg(long)]
        force: bool,
        /// Continue an interrupted run from its last checkpoint.
        #[arg(long)]
        resume: bool,
    },
    /// Analyse a run (a pipeline, run first when its archives are missing or stale, or a run
    /// directory): writes <run dir>/analysis/ (tables, figures, report.md).
    Analyse {
        /// A pipeline YAML, a run directory, or any archive file in one (run.h5,
        /// events.parquet, ...), which stands for its directory.
        path: PathBuf,
        /// Take the settings from the `analyse` section of this YAML file instead (other keys
        /// are ignored, so any pipeline file serves).
        #[arg(long)]
        settings: Option<PathBuf>,
    },
    /// Run a grid of pipelines made from a base pipeline (a sweep file), skipping finished
    /// cells, and write <out>/<sweep>/summary.parquet.
    Sweep {
        sweep: PathBuf,
        /// Cells run at the same time (default: cores / threads_per_run).
        #[arg(long)]
        jobs: Option<usize>,
        /// Write a workflow instead of running: `--emit snakemake DIR` writes DIR/Snakefile.
        #[arg(long, num_args = 2, value_names = ["FORMAT", "DIR"])]
        emit: Option<Vec<String>>,
        /// Only write the summary of the runs there are.
        #[arg(long)]
        summarize: bool,
    },
    /// Write a run's frames in a viewer's format: `lammps-dump` (OVITO, VMD, ASE; default
    /// <run dir>/run.lammpstrj) or `xdmf` (rewrites <run dir>/run.xdmf for ParaView).
    Export {
        /// A run directory, or any archive file in one.
        run: PathBuf,
        #[arg(long, value_enum, default_value = "lammps-dump")]
        format: ExportFormat,
        /// Frames: all, last, K, A:B, A:B:S, comma-separated (lammps-dump only).
        #[arg(long, default_value = "all")]
        frames: String,
        /// Output file (lammps-dump only).
        #[arg(long)]
        output: Option<PathBuf>,
    },
    /// Print what an archive (a run directory or one .h5/.parquet file) holds.
    Inspect {
        path: PathBuf,
        /// Print one JSON document (files, attributes, datasets with shape, dtype and units,
        /// Parquet columns) instead of the human form.
        #[arg(long)]
        json: bool,
    },
    /// Check a pipeline and report every problem with its key path and line.
    Validate {
        pipelines: Vec<PathBuf>,
        /// Print the pipeline JSON schema (every key with its default, unit and range) and stop.
        #[arg(long, conflicts_with = "keys")]
        schema: bool,
        /// Print the table of every pipeline key (Markdown) and stop.
        #[arg(long)]
        keys: bool,
    },
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFormat {
    LammpsDump,
    Xdmf,
}

pub fn main() -> ExitCode {
    crate::archive::quiet_guarded_panics();
    let cli = Cli::parse();
    // The whole command runs inside the pool, so the step loop is itself a worker: parallel
    // loops then cost no hand-over to another thread (with one thread they run inline).
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = cli.threads {
        builder = builder.num_threads(n.max(1));
    }
    let pool = match builder.build() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot set up the worker threads: {e}");
            return ExitCode::from(2);
        }
    };
    pool.install(|| run_command(&cli))
}

fn run_command(cli: &Cli) -> ExitCode {
    let progress = !cli.quiet && (cli.progress || std::io::stderr().is_terminal());
    let result = match &cli.command {
        Command::Pack { pipeline, force } => {
            stages::pack_cmd(pipeline, cli.out.as_deref(), *force, cli.quiet)
        }
        Command::Calibrate {
            calibration,
            force,
            jobs,
        } => calibrate::calibrate_cmd(
            calibration,
            cli.out.as_deref(),
            *force,
            *jobs,
            cli.quiet,
            progress,
        ),
        Command::Run {
            pipeline,
            force,
            resume,
        } => stages::run_cmd(
            pipeline,
            cli.out.as_deref(),
            *force,
            *resume,
            cli.quiet,
            progress,
        ),
        Command::Analyse { path, settings } => stages::analyse_cmd(
            path,
            settings.as_deref(),
            cli.out.as_deref(),
            cli.quiet,
            progress,
        ),
        Command::Sweep {
            sweep,
            jobs,
            emit,
            summarize,
        } => sweep::sweep_cmd(&sweep::SweepArgs {
            file: sweep,
            jobs: *jobs,
            emit: emit.as_deref(),
            summarize: *summarize,
            out: cli.out.as_deref(),
            quiet: cli.quiet,
            progress,
        }),
        Command::Export {
            run,
            format,
            frames,
            output,
        } => stages::export_cmd(run, *format, frames, output.as_deref()),
        Command::Inspect { path, json } => inspect::inspect(path, *json),
        Command::Validate { schema: true, .. } => {
            print!("{}", crate::config::keys::schema_text());
            Ok(())
        }
        Command::Validate { keys: true, .. } => {
            print!("{}", crate::config::keys::key_table());
            Ok(())
        }
        Command::Validate { pipelines, .. } => stages::validate_cmd(pipelines),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
