//! Micro <-> macro fitting (`dempipe calibrate`): a calibration file is a pipeline without a
//! scene, whose material is the start and whose `calibrate` section names the targets, the free
//! micro-parameters and the seeds. Each trial runs the tests the targets need (UCS for E, nu and
//! UCS; the Brazilian disc of the specimen's width; direct tension; the permeameter) once per seed,
//! as child `dempipe run`s through the sweep's machinery, and [`fit::next`] chooses the next
//! parameters. Every trial is archived under `trials/`; a finished, fresh trial run is reused, so
//! an interrupted calibration replays its trials and continues where it stopped.

pub mod fit;

use crate::archive::calibration::{self, CalibrationFile, FreeRow, RunRow, TargetRow};
use crate::archive::{h5, Provenance};
use crate::config::calibrate::Tolerance;
use crate::config::{self, CalibrateParams, MaterialParams, Param, Pipeline, SceneKind};
use crate::sweep::run::{self as cells, Layout, Prepared};
use crate::sweep::yaml::{self, Node};
use crate::sweep::{format_value, Cell};
use anyhow::{anyhow, bail, Context, Result};
use fit::{Next, Point, Problem};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// How a calibration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The chosen trial meets every tolerance.
    Converged,
    /// The free parameters cannot reach a target; the best trial is chosen.
    Unreachable,
    /// `max_trials` ran out; the best trial is chosen.
    Budget,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::Unreachable => "unreachable",
            Status::Budget => "budget",
        }
    }
}

/// A calibration file, loaded.
pub struct Calibration {
    pub pipeline: Pipeline,
    pub params: CalibrateParams,
    tree: Node,
}

pub struct Options {
    pub jobs: Option<usize>,
    pub quiet: bool,
    pub progress: bool,
    /// Recompute even when calibrate.h5 is fresh (the trial runs are still reused).
    pub force: bool,
}

/// What `run` did.
pub struct Outcome {
    pub status: Status,
    pub message: String,
    pub path: PathBuf,
    pub file: CalibrationFile,
    /// False when calibrate.h5 was fresh and nothing ran.
    pub ran: bool,
}

impl Calibration {
    /// Load a calibration file; `out` overrides its output root.
    pub fn load(path: &Path, out: Option<&Path>) -> Result<Calibration> {
        let mut pipeline = config::load(path).map_err(|errors| {
            let list: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
            anyhow!(
                "invalid calibration file ({} problem{}):\n  {}",
                list.len(),
                if list.len() == 1 { "" } else { "s" },
                list.join("\n  ")
            )
        })?;
        if let Some(o) = out {
            pipeline.output = o.to_path_buf();
        }
        let Some(params) = pipeline.calibrate.clone() else {
            bail!(
                "{}: has no calibrate section (targets, free parameters); see the reference, \
                 \"dempipe calibrate\"",
                path.display()
            );
        };
        let tree =
            yaml::parse(&pipeline.source_text).map_err(|m| anyhow!("{}: {m}", path.display()))?;
        Ok(Calibration {
            pipeline,
            params,
            tree,
        })
    }

    /// `<output>/<name>/`.
    pub fn dir(&self) -> PathBuf {
        self.pipeline.run_dir()
    }

    pub fn archive_path(&self) -> PathBuf {
        self.dir().join("calibrate.h5")
    }

    fn problem(&self) -> Problem {
        let start = self
            .params
            .free
            .iter()
            .map(|f| self.value_of(f.param))
            .collect();
        Problem {
            targets: self.params.targets.clone(),
            free: self.params.free.clone(),
            start,
        }
    }

    fn value_of(&self, p: Param) -> f64 {
        let m = &self.pipeline.material;
        match p {
            Param::YoungModulus => m.young_modulus,
            Param::StiffnessRatio => m.stiffness_ratio,
            Param::TensileStrength => m.tensile_strength,
            Param::ShearStrength => m.shear_strength,
            Param::InitialAperture => self
                .pipeline
                .fluid
                .as_ref()
                .map_or(0.0, |f| f.initial_aperture),
        }
    }

    /// What decides the result: the whole file but its name and output (the calibrate section,
    /// the specimen and its overrides, the start material, the seeds, the loading).
    fn config_text(&self) -> String {
        let overrides = self
            .tree
            .get("calibrate.specimen")
            .and_then(|n| yaml::to_text(n).ok())
            .unwrap_or_default();
        format!(
            "{}\n{:?}\ntrial specimen: {overrides}",
            self.pipeline.run_config_text(),
            self.params
        )
    }

    fn provenance(&self) -> Provenance {
        Provenance::new(
            "dempipe.calibrate",
            &self.pipeline.source_text,
            self.pipeline.seed,
            &self.config_text(),
        )
    }

    /// Whether calibrate.h5 exists and was made from this file as it is now.
    pub fn is_fresh(&self) -> bool {
        let path = self.archive_path();
        path.exists()
            && h5::root_attr(&path, "config_sha256")
                .is_ok_and(|h| h == self.provenance().config_sha256)
    }

    /// The pipeline text of one run of a trial.
    fn trial_text(
        &self,
        name: &str,
        scene: SceneKind,
        seed: u64,
        params: &[f64],
    ) -> Result<String> {
        let mut t = self.tree.clone();
        for key in ["calibrate", "analyse", "scene"] {
            t.remove(key);
        }
        let set = |t: &mut Node, k: &str, v: Node| t.set(k, v).map_err(|m| anyhow!("{k}: {m}"));
        set(&mut t, "name", Node::Str(name.into()))?;
        set(&mut t, "scene", Node::Str(scene.name().into()))?;
        set(&mut t, "seed", Node::Int(seed as i64))?;
        if let Some(Node::Map(over)) = self.tree.get("calibrate.specimen") {
            for (k, v) in over {
                set(&mut t, &format!("specimen.{k}"), v.clone())?;
            }
        }
        if scene == SceneKind::Brazilian {
            // The disc of the trial specimen's width, of the same grains.
            let width = self.trial_width()?;
            if let Some(Node::Map(sp)) = t.get("specimen").cloned() {
                let kept: Vec<(String, Node)> = sp
                    .into_iter()
                    .filter(|(k, _)| !matches!(k.as_str(), "width" | "height" | "shape"))
                    .collect();
                set(&mut t, "specimen", Node::Map(kept))?;
            }
            set(&mut t, "specimen.shape", Node::Str("disc".into()))?;
            set(&mut t, "specimen.diameter", Node::Float(width))?;
        }
        if !scene.has_fluid() {
            t.remove("fluid");
        }
        // Trials keep their series and results; frames are not needed to fit.
        set(&mut t, "record.frames", Node::Bool(false))?;
        set(&mut t, "record.mcap", Node::Bool(false))?;
        for (f, v) in self.params.free.iter().zip(params) {
            set(&mut t, f.param.pipeline_key(), Node::Float(*v))?;
        }
        let body = yaml::to_text(&t).map_err(|m| anyhow!(m))?;
        Ok(format!(
            "# Trial run of calibration {}; made by `dempipe calibrate`, which overwrites it.\n{body}",
            self.pipeline.name
        ))
    }

    /// Check that the first trial's runs are valid pipelines (what `validate` reports).
    pub fn check(&self) -> Result<()> {
        let start = self.problem().start;
        let mut problems = Vec::new();
        for scene in self.params.scenes() {
            let text = self.trial_text("check", scene, self.params.seeds[0], &start)?;
            let label = format!(
                "{} (its {} trial run)",
                self.pipeline.source_path.display(),
                scene.name()
            );
            if let Err(errors) = config::parse(&text, Path::new(&label)) {
                problems.extend(errors.iter().map(|e| e.to_string()));
            }
        }
        if !problems.is_empty() {
            bail!("{}", problems.join("\n"));
        }
        Ok(())
    }

    /// Width of the trial specimen (the file's specimen with `calibrate.specimen` laid over it).
    fn trial_width(&self) -> Result<f64> {
        let mut t = self.tree.clone();
        t.remove("calibrate");
        t.remove("fluid");
        t.set("scene", Node::Str("ucs".into()))
            .map_err(|m| anyhow!(m))?;
        if let Some(Node::Map(over)) = self.tree.get("calibrate.specimen") {
            for (k, v) in over {
                t.set(&format!("specimen.{k}"), v.clone())
                    .map_err(|m| anyhow!(m))?;
            }
        }
        let text = yaml::to_text(&t).map_err(|m| anyhow!(m))?;
        config::parse(&text, &self.pipeline.source_path)
            .map(|p| p.specimen.width)
            .map_err(|e| anyhow!("trial specimen: {}", e[0]))
    }

    /// Write and resolve the runs of trial `k` (1-based).
    fn prepare(
        &self,
        layout: &Layout,
        k: usize,
        params: &[f64],
    ) -> Result<Vec<(SceneKind, u64, Prepared)>> {
        std::fs::create_dir_all(&layout.cells)
            .with_context(|| format!("cannot create {}", layout.cells.display()))?;
        let mut out = Vec::new();
        for scene in self.params.scenes() {
            for &seed in &self.params.seeds {
                let name = format!("t{k:02}_{}_s{seed}", scene.name());
                let text = self.trial_text(&name, scene, seed, params)?;
                let yaml_path = layout.cells.join(format!("{name}.yaml"));
                if std::fs::read_to_string(&yaml_path).map_or(true, |t| t != text) {
                    std::fs::write(&yaml_path, &text)
                        .with_context(|| format!("cannot write {}", yaml_path.display()))?;
                }
                let mut pl = config::load(&yaml_path).map_err(|errors| {
                    let list: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
                    anyhow!(
                        "{}: trial {k} ({}, seed {seed}) is not a valid pipeline:\n  {}",
                        self.pipeline.source_path.display(),
                        scene.name(),
                        list.join("\n  ")
                    )
                })?;
                pl.output = layout.runs.clone();
                reuse_packing(layout, &pl, scene, seed);
                out.push((
                    scene,
                    seed,
                    Prepared {
                        cell: Cell {
                            name,
                            values: Vec::new(),
                        },
                        yaml: yaml_path,
                        pipeline: pl,
                    },
                ));
            }
        }
        Ok(out)
    }
}

/// A trial's packing depends on the seed and the specimen only: start from an earlier trial's
/// pack.h5 (its hash decides whether it is still fresh, so a wrong copy is rebuilt, not used).
fn reuse_packing(layout: &Layout, pl: &Pipeline, scene: SceneKind, seed: u64) {
    let dir = pl.run_dir();
    let target = dir.join("pack.h5");
    if target.exists() {
        return;
    }
    let first = layout
        .runs
        .join(format!("t01_{}_s{seed}", scene.name()))
        .join("pack.h5");
    if first.exists() && std::fs::create_dir_all(&dir).is_ok() {
        let _ = std::fs::copy(first, target);
    }
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Run (or reuse) every run of trial `k` and average the targets over the seeds.
fn evaluate(
    cal: &Calibration,
    layout: &Layout,
    k: usize,
    params: &[f64],
    opt: &Options,
    exe: &Path,
) -> Result<(Point, Vec<RunRow>)> {
    let runs = cal.prepare(layout, k, params)?;
    let prepared: Vec<Prepared> = runs.iter().map(|r| r.2.clone()).collect();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let outcome = cells::run_cells(
        1,
        layout,
        &prepared,
        &cells::RunOptions {
            jobs: opt.jobs.or(cal.params.jobs).unwrap_or(cores).max(1),
            quiet: true,
            progress: false,
            exe: exe.to_path_buf(),
        },
    );
    if let Some(name) = outcome.failed.first() {
        bail!(
            "trial {k}: run {name} failed; see {}",
            layout.runs.join(name).join("stderr.txt").display()
        );
    }
    let targets = &cal.params.targets;
    let mut rows = Vec::new();
    for (scene, seed, p) in &runs {
        let file = p.run_dir().join("run.h5");
        let nums = h5::results_numbers(&file).with_context(|| format!("trial {k}"))?;
        let measured = targets
            .iter()
            .map(|t| {
                if t.target.scene() == *scene {
                    nums.get(t.target.result()).copied().unwrap_or(f64::NAN)
                } else {
                    f64::NAN
                }
            })
            .collect();
        rows.push(RunRow {
            trial: k as u32,
            test: scene.name().into(),
            seed: *seed,
            measured,
            stop_kind: h5::results_text(&file, "stop_kind").unwrap_or_default(),
            wall_seconds: nums.get("wall_seconds").copied().unwrap_or(f64::NAN),
            run_dir: format!("trials/runs/{}", p.cell.name),
        });
    }
    let measured = targets
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let v: Vec<f64> = rows
                .iter()
                .filter(|r| r.test == t.target.scene().name())
                .map(|r| r.measured[i])
                .collect();
            mean(&v)
        })
        .collect();
    Ok((
        Point {
            params: params.to_vec(),
            measured,
        },
        rows,
    ))
}

/// One line per trial: the measured targets and the worst error.
fn trial_line(cal: &Calibration, pr: &Problem, k: usize, p: &Point) -> String {
    let mut s = format!("calibrate: trial {k}:");
    for (t, m) in cal.params.targets.iter().zip(&p.measured) {
        let _ = write!(
            s,
            " {} {}",
            t.target.key(),
            fit::shown(t.target.units(), *m)
        );
    }
    let _ = write!(
        s,
        " (worst error {:.2} x tolerance)",
        fit::score(pr, &p.measured)
    );
    s
}

/// Run the calibration (or find calibrate.h5 fresh) and write calibrate.h5 and calibrated.yaml.
pub fn run(cal: &Calibration, opt: &Options) -> Result<Outcome> {
    let dir = cal.dir();
    let path = cal.archive_path();
    if !opt.force && cal.is_fresh() {
        let file = read_summary(cal, &path)?;
        let status = match file.status.as_str() {
            "converged" => Status::Converged,
            "unreachable" => Status::Unreachable,
            _ => Status::Budget,
        };
        return Ok(Outcome {
            status,
            message: file.message.clone(),
            path,
            file,
            ran: false,
        });
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let exe = std::env::current_exe().context("cannot locate the dempipe binary")?;
    let layout = Layout {
        dir: dir.join("trials"),
        cells: dir.join("trials"),
        runs: dir.join("trials").join("runs"),
    };
    let pr = cal.problem();
    let t0 = std::time::Instant::now();
    let max = cal.params.max_trials as usize;
    let bar = crate::progress::bar(
        opt.progress && !opt.quiet,
        max as u64,
        "calibrate: {elapsed_precise} [{bar:30}] trial {pos}/{len} (at most) ETA {eta} {msg}",
    );
    let say = |line: String| {
        if opt.progress {
            bar.println(line);
        } else if !opt.quiet {
            eprintln!("{line}");
        }
    };
    let mut history: Vec<Point> = Vec::new();
    let mut runs: Vec<RunRow> = Vec::new();
    let (status, message) = loop {
        match fit::next(&pr, &history) {
            Next::Try(params) => {
                if history.len() == max {
                    break (
                        Status::Budget,
                        format!(
                            "no trial met every tolerance in max_trials = {max}: {}",
                            fit::missed(&pr, &history)
                        ),
                    );
                }
                let k = history.len() + 1;
                let (point, rows) = evaluate(cal, &layout, k, &params, opt, &exe)?;
                say(trial_line(cal, &pr, k, &point));
                history.push(point);
                runs.extend(rows);
                bar.inc(1);
            }
            Next::Converged => {
                break (
                    Status::Converged,
                    format!(
                        "every target within its tolerance at trial {}",
                        history.len()
                    ),
                )
            }
            Next::Unreachable(m) => break (Status::Unreachable, m),
            Next::Failed(m) => bail!("{}: {m}", cal.pipeline.source_path.display()),
        }
    };
    bar.finish_and_clear();
    let chosen = if status == Status::Converged {
        history.len() - 1
    } else {
        fit::best(&pr, &history).unwrap_or(0)
    };
    let file = CalibrationFile {
        targets: cal
            .params
            .targets
            .iter()
            .map(|t| TargetRow {
                name: t.target.key().into(),
                value: t.value,
                tolerance: t.tolerance,
                tolerance_kind: match t.target.tolerance_kind() {
                    Tolerance::Relative => "relative",
                    Tolerance::Absolute => "absolute",
                }
                .into(),
                units: t.target.units().into(),
            })
            .collect(),
        free: cal
            .params
            .free
            .iter()
            .enumerate()
            .map(|(i, f)| FreeRow {
                key: f.param.pipeline_key().into(),
                lo: f.lo,
                hi: f.hi,
                start: pr.start[i],
                fitted: history[chosen].params[i],
                units: f.param.units().into(),
            })
            .collect(),
        params: history.iter().map(|p| p.params.clone()).collect(),
        measured: history.iter().map(|p| p.measured.clone()).collect(),
        error: history
            .iter()
            .map(|p| fit::errors(&pr, &p.measured))
            .collect(),
        score: history
            .iter()
            .map(|p| fit::score(&pr, &p.measured))
            .collect(),
        runs,
        status: status.name().into(),
        message: message.clone(),
        chosen_trial: chosen as u32 + 1,
        wall_seconds: t0.elapsed().as_secs_f64(),
    };
    calibration::write(&path, &file, &cal.provenance())?;
    let yaml_path = dir.join("calibrated.yaml");
    std::fs::write(&yaml_path, calibrated_yaml(cal, &file)?)
        .with_context(|| format!("cannot write {}", yaml_path.display()))?;
    if let Err(e) = draw_convergence(&file, &dir.join("convergence.png")) {
        say(format!("calibrate: no convergence figure: {e}"));
    }
    Ok(Outcome {
        status,
        message,
        path,
        file,
        ran: true,
    })
}

/// The calibration file as a runnable pipeline (the UCS test, or the first test the targets
/// need) with the fitted values.
fn calibrated_yaml(cal: &Calibration, f: &CalibrationFile) -> Result<String> {
    let mut t = cal.tree.clone();
    t.remove("calibrate");
    let set = |t: &mut Node, k: &str, v: Node| t.set(k, v).map_err(|m| anyhow!("{k}: {m}"));
    set(
        &mut t,
        "name",
        Node::Str(format!("{}_calibrated", cal.pipeline.name)),
    )?;
    let scene = cal.params.scenes()[0];
    set(&mut t, "scene", Node::Str(scene.name().into()))?;
    if !scene.has_fluid() {
        t.remove("fluid");
    }
    for r in &f.free {
        set(&mut t, &r.key, Node::Float(r.fitted))?;
    }
    let body = yaml::to_text(&t).map_err(|m| anyhow!(m))?;
    let mut head = format!(
        "# Fitted by `dempipe calibrate {}` ({}, trial {} of {}): {}\n",
        cal.pipeline.source_path.display(),
        f.status,
        f.chosen_trial,
        f.params.len(),
        f.message
    );
    for (k, t) in f.targets.iter().enumerate() {
        let m = f.measured[f.chosen_trial as usize - 1][k];
        let _ = writeln!(
            head,
            "# {}: target {} {u}, measured {} {u}",
            t.name,
            format_value(t.value),
            format_value(m),
            u = t.units
        );
    }
    Ok(format!("{head}{body}"))
}

/// The summary of an existing calibrate.h5 (for a fresh calibration).
fn read_summary(cal: &Calibration, path: &Path) -> Result<CalibrationFile> {
    let (fitted, status) = calibration::read_fitted(path)?;
    let message = h5::root_attr(path, "message").unwrap_or_default();
    Ok(CalibrationFile {
        targets: Vec::new(),
        free: fitted
            .into_iter()
            .zip(&cal.params.free)
            .map(|((key, v), f)| FreeRow {
                key,
                lo: f.lo,
                hi: f.hi,
                start: f64::NAN,
                fitted: v,
                units: f.param.units().into(),
            })
            .collect(),
        params: Vec::new(),
        measured: Vec::new(),
        error: Vec::new(),
        score: Vec::new(),
        runs: Vec::new(),
        status,
        message,
        chosen_trial: 0,
        wall_seconds: 0.0,
    })
}

/// A pipeline that names `material.calibration` gets the calibration's material with the fitted
/// values (and its fitted w0), refreshing a missing or stale calibrate.h5 first. Returns the
/// calibration's archive name (`<calibration>/calibrate.h5`) and its SHA-256 for the run's
/// provenance.
pub fn apply(pl: &mut Pipeline, opt: &Options) -> Result<Option<(String, String)>> {
    let Some(file) = pl.calibration.clone() else {
        return Ok(None);
    };
    let cal = Calibration::load(&file, Some(&pl.output))
        .with_context(|| format!("{}: material.calibration", pl.source_path.display()))?;
    if !cal.is_fresh() && !opt.quiet {
        eprintln!(
            "calibrate: {} is missing or stale, calibrating first",
            cal.archive_path().display()
        );
    }
    let out = run(&cal, opt)?;
    if out.status != Status::Converged && !opt.quiet {
        eprintln!(
            "calibrate: warning: {} did not converge ({}); the run uses its best trial: {}",
            out.path.display(),
            out.status.name(),
            out.message
        );
    }
    let mut material: MaterialParams = cal.pipeline.material.clone();
    for r in &out.file.free {
        match r.key.as_str() {
            "material.young_modulus" => material.young_modulus = r.fitted,
            "material.stiffness_ratio" => material.stiffness_ratio = r.fitted,
            "material.tensile_strength" => material.tensile_strength = r.fitted,
            "material.shear_strength" => material.shear_strength = r.fitted,
            "fluid.initial_aperture" => {
                if let Some(f) = pl.fluid.as_mut() {
                    f.initial_aperture = r.fitted;
                }
            }
            other => bail!("{}: unknown fitted key {other}", out.path.display()),
        }
    }
    pl.material = material;
    let sha = crate::archive::file_sha256(&out.path)
        .with_context(|| format!("cannot read {}", out.path.display()))?;
    Ok(Some((format!("{}/calibrate.h5", cal.pipeline.name), sha)))
}

/// Worst error (in tolerances) against the trial number, one line per target.
fn draw_convergence(f: &CalibrationFile, path: &Path) -> Result<(), String> {
    use plotters::prelude::*;
    let n = f.params.len();
    if n == 0 {
        return Ok(());
    }
    if !crate::analyse::figures::font_ready() {
        return Err("no TrueType font found (install fonts-dejavu-core)".into());
    }
    let ratio: Vec<Vec<f64>> = f
        .error
        .iter()
        .map(|row| {
            row.iter()
                .zip(&f.targets)
                .map(|(e, t)| (e.abs() / t.tolerance).max(1e-3))
                .collect()
        })
        .collect();
    let hi = ratio
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .fold(1.0f64, f64::max);
    let hi = 10f64.powf((hi * 1.5).log10().ceil());
    let root = BitMapBackend::new(path, (800, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "calibration: |error| / tolerance per target",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.5f64..(n as f64 + 0.5), (1e-3f64..hi).log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("trial")
        .y_desc("|error| / tolerance")
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(LineSeries::new(
            [(0.5, 1.0), (n as f64 + 0.5, 1.0)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| e.to_string())?;
    for (k, t) in f.targets.iter().enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        let pts: Vec<(f64, f64)> = ratio
            .iter()
            .enumerate()
            .filter(|(_, r)| r[k].is_finite())
            .map(|(i, r)| (i as f64 + 1.0, r[k]))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(t.name.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], colour.stroke_width(2)));
        chart
            .draw_series(pts.iter().map(|p| Circle::new(*p, 3, colour.filled())))
            .map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}
