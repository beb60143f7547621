//! The staged commands: `pack`, `run` (which builds a missing or stale pack first, and analyses at
//! its end when the pipeline has an `analyse` section), `analyse`, `validate`, `export`. Which
//! stage is stale is `crate::run::stages`'s to say.

use crate::analyse;
use crate::archive::{self, Provenance};
use crate::calibrate;
use crate::config::{self, AnalyseParams, Pipeline};
use crate::record::RunPaths;
use crate::run::stages::{ensure_pack, run_is_fresh};
use crate::run::{self, RunOptions};
use crate::scene::Scene;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

fn load(path: &Path, out: Option<&Path>) -> Result<Pipeline> {
    match config::load(path) {
        Ok(mut p) => {
            if let Some(o) = out {
                p.output = o.to_path_buf();
            }
            Ok(p)
        }
        Err(errors) => {
            let list: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
            bail!(
                "invalid pipeline ({} problem{}):\n  {}",
                list.len(),
                if list.len() == 1 { "" } else { "s" },
                list.join("\n  ")
            )
        }
    }
}

/// The files a run directory holds; any of them names its directory.
pub(crate) const RUN_FILES: [&str; 7] = [
    "run.h5",
    "pack.h5",
    "events.parquet",
    "series.parquet",
    "run.mcap",
    "run.xdmf",
    "checkpoint.h5",
];

/// What a command's path argument names.
pub(crate) enum Target {
    Pipeline(PathBuf),
    RunDir(PathBuf),
}

/// A pipeline YAML, a run directory, or one archive file in a run directory (taken as that
/// directory); anything else is refused with what was expected.
pub(crate) fn target(path: &Path) -> Result<Target> {
    if path.is_dir() {
        return Ok(Target::RunDir(path.to_path_buf()));
    }
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if RUN_FILES.contains(&name) {
        let dir = path
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        return Ok(Target::RunDir(dir.to_path_buf()));
    }
    if matches!(ext, "yaml" | "yml") || !path.exists() {
        return Ok(Target::Pipeline(path.to_path_buf()));
    }
    let mut head = [0u8; 8];
    let n = std::fs::File::open(path)
        .and_then(|mut f| std::io::Read::read(&mut f, &mut head))
        .unwrap_or(0);
    let kind = match &head[..n.min(8)] {
        [0x89, b'H', b'D', b'F', ..] => Some("an HDF5 file"),
        [b'P', b'A', b'R', b'1', ..] => Some("a Parquet file"),
        [0x89, b'M', b'C', b'A', b'P', ..] => Some("an MCAP file"),
        _ => None,
    };
    match kind {
        Some(kind) => bail!(
            "{}: {kind}, but not one of a run directory's files ({}); give the run directory, \
             one of its files, or a pipeline YAML",
            path.display(),
            RUN_FILES.join(", ")
        ),
        // Anything else is read as YAML, whose errors name the file and the line.
        None => Ok(Target::Pipeline(path.to_path_buf())),
    }
}

pub fn validate_cmd(paths: &[PathBuf]) -> Result<()> {
    let mut bad = 0;
    for p in paths {
        match config::load(p) {
            Ok(pl) if pl.calibrate.is_some() => {
                let c = pl.calibrate.as_ref().expect("checked");
                let tests: Vec<&str> = c.tests().iter().map(|t| t.name()).collect();
                match calibrate::Calibration::load(p, None).and_then(|cal| cal.check()) {
                    Ok(()) => println!(
                        "{}: ok (calibration {}: {} targets, {} free parameters; trials run {})",
                        p.display(),
                        pl.name,
                        c.targets.len(),
                        c.free.len(),
                        tests.join(", ")
                    ),
                    Err(e) => {
                        bad += 1;
                        println!("{e:#}");
                    }
                }
            }
            Ok(pl) => println!(
                "{}: ok (scene {}, name {})",
                p.display(),
                pl.scene.name(),
                pl.name
            ),
            Err(errors) => {
                bad += 1;
                for e in errors {
                    println!("{e}");
                }
            }
        }
    }
    if bad > 0 {
        bail!("{bad} of {} pipelines invalid", paths.len());
    }
    Ok(())
}

pub fn pack_cmd(pipeline: &Path, out: Option<&Path>, force: bool, quiet: bool) -> Result<()> {
    let pl = load(pipeline, out)?;
    ensure_pack(&pl, force, quiet)?;
    Ok(())
}

pub fn run_cmd(
    pipeline: &Path,
    out: Option<&Path>,
    force: bool,
    resume: bool,
    quiet: bool,
    progress: bool,
) -> Result<()> {
    let mut pl = load(pipeline, out)?;
    if pl.calibrate.is_some() {
        bail!(
            "{}: is a calibration file (it has a calibrate section); run `dempipe calibrate {}`",
            pipeline.display(),
            pipeline.display()
        );
    }
    let calibration = calibrate::apply(
        &mut pl,
        &calibrate::Options {
            jobs: None,
            quiet,
            progress,
            force: false,
        },
    )?;
    let pack_path = ensure_pack(&pl, force, quiet)?;
    let (packing, _) = crate::run::stages::load_pack(&pack_path)?;
    let mut scene = Scene::build(&pl, &packing)
        .with_context(|| format!("{}: building the scene", pipeline.display()))?;
    let mut prov = Provenance::new(
        "dempipe.run",
        &pl.source_text,
        pl.seed,
        &pl.run_config_text(),
    );
    prov.inputs
        .insert("pack.h5".into(), archive::file_sha256(&pack_path)?);
    if let Some((name, sha)) = calibration {
        prov.inputs.insert(name, sha);
    }
    let paths = RunPaths::new(&pl.run_dir());
    if resume && !paths.checkpoint.exists() {
        bail!("{}: no checkpoint to resume from (the run finished or never reached its first checkpoint)", paths.checkpoint.display());
    }
    if !quiet {
        eprintln!(
            "run: scene {}, {} particles, {} bonds, dt = {:.3e} s ({:.2} of critical)",
            pl.scene.name(),
            scene.particles.len(),
            scene.bonds.as_ref().map_or(0, |b| b.len()),
            scene.dt,
            scene.dt / scene.dt_critical
        );
    }
    let summary = run::run(
        &pl,
        &mut scene,
        &prov,
        &paths,
        &RunOptions { progress, resume },
    )?;
    let mut line = format!(
        "run: {} steps in {:.1} s ({})",
        summary.steps, summary.wall_seconds, summary.stop_reason
    );
    for (k, v) in &summary.numbers {
        if is_headline(k) {
            line.push_str(&format!("; {k} = {v:.4e}"));
        }
    }
    println!("{line}");
    if !quiet {
        eprintln!("run: archives in {}", paths.dir.display());
    }
    if let Some(params) = &pl.analyse {
        analyse_dir(&paths.dir, params, quiet)?;
    }
    Ok(())
}

/// The results the one-line run summary shows: stresses and moduli, Poisson's ratios, earth
/// pressure coefficients, the permeability in mD and the fracture's orientation (the rest is in
/// `/results`).
fn is_headline(key: &str) -> bool {
    key.ends_with("_pa")
        || key.starts_with("poisson")
        || key.starts_with("k0")
        || key == "permeability_md"
        || key == "fracture_orientation_deg"
}

/// `analyse PIPELINE | RUN_DIR`: a pipeline's run is made first when missing or stale (its
/// settings come from the pipeline); a run directory is analysed with the settings stored in its
/// run file (defaults when it has none).
pub fn analyse_cmd(
    path: &Path,
    settings: Option<&Path>,
    out: Option<&Path>,
    quiet: bool,
    progress: bool,
) -> Result<()> {
    let chosen = match settings {
        None => None,
        Some(f) => Some(config::analyse::load_settings(f).map_err(|errors| {
            let list: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
            anyhow::anyhow!("invalid analysis settings:\n  {}", list.join("\n  "))
        })?),
    };
    let path = match target(path)? {
        Target::RunDir(dir) => {
            let params = match chosen {
                Some(p) => p,
                None => analyse::settings_of_run(&dir)?,
            };
            return analyse_dir(&dir, &params, quiet);
        }
        Target::Pipeline(p) => p,
    };
    let path = path.as_path();
    let mut pl = load(path, out)?;
    // `run` analyses at its end with the pipeline's own section, if it has one.
    let run_analyses = pl.analyse.is_some();
    let replaced = chosen.is_some();
    if replaced {
        pl.analyse = chosen;
    }
    let dir = pl.run_dir();
    let fresh = run_is_fresh(&pl)
        && dir.join("events.parquet").exists()
        && dir.join("series.parquet").exists();
    if fresh {
        analyse_dir(&dir, &pl.analyse.clone().unwrap_or_default(), quiet)
    } else {
        if !quiet {
            eprintln!("analyse: the run archive is missing or stale, running the pipeline first");
        }
        run_cmd(path, out, false, false, quiet, progress)?;
        if replaced || !run_analyses {
            analyse_dir(&dir, &pl.analyse.clone().unwrap_or_default(), quiet)?;
        }
        Ok(())
    }
}

fn analyse_dir(dir: &Path, params: &AnalyseParams, quiet: bool) -> Result<()> {
    let r =
        analyse::analyse(dir, params).with_context(|| format!("analysing {}", dir.display()))?;
    let s = &r.summary;
    let f = |k: &str| s.get(k).map_or("-".to_string(), |v| format!("{v:.3}"));
    let phases: Vec<String> = r
        .phases
        .list
        .iter()
        .map(|p| {
            format!(
                "{} b = {}",
                p.name,
                f(&format!("phase_{}_b_value", p.name.to_lowercase()))
            )
        })
        .collect();
    println!(
        "analyse: {} events, b = {} ({}), {} grouped events, {} clusters, in {:.2} s",
        r.catalog.events.len(),
        f("b_value"),
        phases.join(", "),
        r.groups.len(),
        s.get("clusters").unwrap_or(0.0),
        s.wall_seconds
    );
    for n in &r.notes {
        eprintln!("analyse: {n}");
    }
    if !quiet {
        eprintln!("analyse: report in {}", s.dir.join("report.md").display());
    }
    Ok(())
}

/// `export RUN_DIR`: the run's frames in a viewer's format.
pub fn export_cmd(
    run: &Path,
    format: super::ExportFormat,
    frames: &str,
    output: Option<&Path>,
) -> Result<()> {
    let dir = match target(run)? {
        Target::RunDir(d) => d,
        Target::Pipeline(p) => bail!(
            "{}: export takes a run directory (or one of its files: {}), not a pipeline",
            p.display(),
            RUN_FILES.join(", ")
        ),
    };
    match format {
        super::ExportFormat::LammpsDump => {
            let out = output.map_or_else(|| dir.join("run.lammpstrj"), Path::to_path_buf);
            let w = crate::export::lammps::write(&dir, frames, &out)?;
            println!(
                "export: {} frames of {} particles to {}",
                w.frames,
                w.particles,
                out.display()
            );
        }
        super::ExportFormat::Xdmf => {
            if output.is_some() || frames != "all" {
                bail!("export --format xdmf writes <run dir>/run.xdmf over every frame; drop --output and --frames");
            }
            let n = archive::xdmf::write(&dir)?;
            println!(
                "export: {n} frames described in {}",
                dir.join(archive::xdmf::FILE).display()
            );
        }
    }
    Ok(())
}
