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
use crate::config::calibrate::Test;
use crate::config::calibrate::Tolerance;
use crate::config::{
    self, BondKind, CalibrateParams, MaterialParams, Param, Pipeline, SceneKind, Target,
};
use crate::protocol::measure;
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
    /// With the material of `upstream` (its fitted values once it is fresh) when it names one.
    pub pipeline: Pipeline,
    pub params: CalibrateParams,
    tree: Node,
    /// The calibration this one starts from (`material.calibration`): for example w0 fitted on
    /// the sand whose mechanics another calibration fitted.
    upstream: Option<Box<Calibration>>,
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
    /// The calibration's material with the fitted values: what a pipeline naming it runs with.
    pub material: MaterialParams,
}

impl Calibration {
    /// Load a calibration file; `out` overrides its output root. A calibration it starts from
    /// is loaded too, and its fitted material taken when its calibrate.h5 is fresh (else its
    /// start material; [`run`] brings it up to date first and loads this one again).
    pub fn load(path: &Path, out: Option<&Path>) -> Result<Calibration> {
        Calibration::load_chain(path, out, &mut Vec::new())
    }

    fn load_chain(
        path: &Path,
        out: Option<&Path>,
        chain: &mut Vec<PathBuf>,
    ) -> Result<Calibration> {
        let me = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        if chain.contains(&me) {
            let names: Vec<String> = chain.iter().map(|p| p.display().to_string()).collect();
            bail!(
                "{}: material.calibration: the calibrations name each other in a circle ({} -> {})",
                path.display(),
                names.join(" -> "),
                path.display()
            );
        }
        chain.push(me);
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
        let mut tree =
            yaml::parse(&pipeline.source_text).map_err(|m| anyhow!("{}: {m}", path.display()))?;
        let mut params = params;
        let mut upstream = None;
        if let Some(up_path) = pipeline.calibration.clone() {
            let up = Calibration::load_chain(&up_path, Some(&pipeline.output), chain)
                .with_context(|| format!("{}: material.calibration", path.display()))?;
            let fitted = if up.is_fresh() {
                calibration::read_fitted(&up.archive_path())?.0
            } else {
                Vec::new()
            };
            let (material, node) = up.material_with(&fitted)?;
            pipeline.material = material;
            tree.set("material", node).map_err(|m| anyhow!(m))?;
            params.granular = pipeline.material.bond == BondKind::Sand;
            for f in &params.free {
                let v = f.param.get(&pipeline.material, pipeline.fluid.as_ref());
                if f.param.pipeline_key().starts_with("material.") && !(f.lo..=f.hi).contains(&v) {
                    bail!(
                        "{}: calibrate.free.{}: the calibration starts from {} {u} (the material \
                         of {}), outside the bounds [{}, {}] {u}",
                        path.display(),
                        f.param.key(),
                        format_value(v),
                        up_path.display(),
                        format_value(f.lo),
                        format_value(f.hi),
                        u = f.param.units()
                    );
                }
            }
            upstream = Some(Box::new(up));
        }
        chain.pop();
        Ok(Calibration {
            pipeline,
            params,
            tree,
            upstream,
        })
    }

    /// The material with fitted `values` (pipeline key, SI) laid over it, typed and as YAML.
    fn material_with(&self, values: &[(String, f64)]) -> Result<(MaterialParams, Node)> {
        let mut m = self.pipeline.material.clone();
        let mut node = self
            .tree
            .get("material")
            .cloned()
            .unwrap_or(Node::Map(Vec::new()));
        for (key, v) in values {
            let Some(p) = Param::from_pipeline_key(key) else {
                bail!(
                    "{}: unknown fitted key {key}",
                    self.archive_path().display()
                );
            };
            if let Some(k) = key.strip_prefix("material.") {
                p.set(&mut m, None, *v);
                node.set(k, Node::Float(*v)).map_err(|e| anyhow!(e))?;
            }
        }
        Ok((m, node))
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
            .map(|f| {
                f.param
                    .get(&self.pipeline.material, self.pipeline.fluid.as_ref())
            })
            .collect();
        Problem {
            targets: self.params.targets.clone(),
            free: self.params.free.clone(),
            start,
            granular: self.params.granular,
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
        let mut p = Provenance::new(
            "dempipe.calibrate",
            &self.pipeline.source_text,
            self.pipeline.seed,
            &self.config_text(),
        );
        if let Some(up) = &self.upstream {
            if let Ok(sha) = crate::archive::file_sha256(&up.archive_path()) {
                p.inputs
                    .insert(format!("{}/calibrate.h5", up.pipeline.name), sha);
            }
        }
        p
    }

    /// Whether calibrate.h5 exists and was made from this file as it is now.
    pub fn is_fresh(&self) -> bool {
        let path = self.archive_path();
        path.exists()
            && h5::root_attr(&path, "config_sha256")
                .is_ok_and(|h| h == self.provenance().config_sha256)
    }

    /// The pipeline text of one run of a trial.
    fn trial_text(&self, name: &str, test: Test, seed: u64, params: &[f64]) -> Result<String> {
        let scene = test.scene();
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
        if let Some(p) = self.params.confining_of(test) {
            set(&mut t, "loading.confining_x", Node::Float(p))?;
            set(&mut t, "loading.confining_y", Node::Float(p))?;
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
        for test in self.params.tests() {
            let text = self.trial_text("check", test, self.params.seeds[0], &start)?;
            let label = format!(
                "{} (its {} trial run)",
                self.pipeline.source_path.display(),
                test.name()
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
    ) -> Result<Vec<(Test, u64, Prepared)>> {
        std::fs::create_dir_all(&layout.cells)
            .with_context(|| format!("cannot create {}", layout.cells.display()))?;
        let mut out = Vec::new();
        for test in self.params.tests() {
            for &seed in &self.params.seeds {
                let name = format!("t{k:02}_{}_s{seed}", test.name());
                let text = self.trial_text(&name, test, seed, params)?;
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
                        test.name(),
                        list.join("\n  ")
                    )
                })?;
                pl.output = layout.runs.clone();
                reuse_packing(layout, &pl, test, seed);
                out.push((
                    test,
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
fn reuse_packing(layout: &Layout, pl: &Pipeline, test: Test, seed: u64) {
    let dir = pl.run_dir();
    let target = dir.join("pack.h5");
    if target.exists() {
        return;
    }
    let first = layout
        .runs
        .join(format!("t01_{}_s{seed}", test.name()))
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
        let log = layout.runs.join(name).join("stderr.txt");
        // The run's own error (a guard, a bad value) says why; the parameters say where.
        let cause = std::fs::read_to_string(&log)
            .ok()
            .and_then(|t| {
                let line = t.lines().rev().find(|l| !l.trim().is_empty())?;
                Some(line.strip_prefix("error: ").unwrap_or(line).to_owned())
            })
            .unwrap_or_default();
        let at: Vec<String> = cal
            .params
            .free
            .iter()
            .zip(params)
            .map(|(f, v)| format!("{} = {}", f.param.key(), fit::shown(f.param.units(), *v)))
            .collect();
        bail!(
            "trial {k} ({}): run {name} failed: {cause}; the free parameters' bounds may \
             reach beyond what the model can run; see {}",
            at.join(", "),
            log.display()
        );
    }
    let targets = &cal.params.targets;
    let granular = cal.params.granular;
    let mut results = Vec::new();
    for (_, _, p) in &runs {
        let file = p.run_dir().join("run.h5");
        results.push(h5::results_numbers(&file).with_context(|| format!("trial {k}"))?);
    }
    // Each target per seed, from the runs of that seed that measure it.
    let of_seed = |seed: u64, t: Target| {
        measure(t, granular, |test, key| {
            runs.iter()
                .zip(&results)
                .find(|((rt, rs, _), _)| *rt == test && *rs == seed)
                .and_then(|(_, nums)| nums.get(key).copied())
                .unwrap_or(f64::NAN)
        })
    };
    let mut rows = Vec::new();
    for ((test, seed, p), nums) in runs.iter().zip(&results) {
        let file = p.run_dir().join("run.h5");
        let measured = targets
            .iter()
            .map(|t| {
                if t.target.tests(granular).contains(test) {
                    of_seed(*seed, t.target)
                } else {
                    f64::NAN
                }
            })
            .collect();
        rows.push(RunRow {
            trial: k as u32,
            test: test.name().into(),
            seed: *seed,
            measured,
            stop_kind: h5::results_text(&file, "stop_kind").unwrap_or_default(),
            wall_seconds: nums.get("wall_seconds").copied().unwrap_or(f64::NAN),
            run_dir: format!("trials/runs/{}", p.cell.name),
        });
    }
    let measured = targets
        .iter()
        .map(|t| {
            let v: Vec<f64> = cal
                .params
                .seeds
                .iter()
                .map(|s| of_seed(*s, t.target))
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

/// A target from the `/results` numbers of one seed's runs (`get(test, key)`, NaN if absent):
/// one number of one run, or for the friction angle and the cohesion the Mohr-Coulomb line
/// through the peaks of the biaxial pair.
fn measure(t: Target, granular: bool, get: impl Fn(Test, &str) -> f64) -> f64 {
    match t.result() {
        Some(key) => get(t.tests(granular)[0], key),
        None => {
            let peak = |test| {
                (
                    get(test, "confining_at_peak_pa"),
                    get(test, "peak_axial_stress_pa"),
                )
            };
            let mc = measure::mohr_coulomb(peak(Test::BiaxialLow), peak(Test::BiaxialHigh));
            match (t, mc) {
                (Target::FrictionAngle, Some(m)) => m.friction_angle,
                (Target::Cohesion, Some(m)) => m.cohesion,
                _ => f64::NAN,
            }
        }
    }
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

/// Run the calibration (or find calibrate.h5 fresh) and write calibrate.h5 and calibrated.yaml,
/// after the calibration it starts from, when that one is missing or stale.
pub fn run(cal: &Calibration, opt: &Options) -> Result<Outcome> {
    if let Some(up) = &cal.upstream {
        if !up.is_fresh() {
            if !opt.quiet {
                eprintln!(
                    "calibrate: {} starts from {}, which is missing or stale: calibrating it first",
                    cal.pipeline.source_path.display(),
                    up.archive_path().display()
                );
            }
            let done = run(
                up,
                &Options {
                    force: false,
                    ..*opt
                },
            )?;
            warn_unconverged(&done, opt);
            if !up.is_fresh() {
                bail!(
                    "{}: not fresh after calibrating",
                    up.archive_path().display()
                );
            }
            // This one was loaded with the old material: load it again.
            let again = Calibration::load(&cal.pipeline.source_path, Some(&cal.pipeline.output))?;
            return run(&again, opt);
        }
    }
    let dir = cal.dir();
    let path = cal.archive_path();
    if !opt.force && cal.is_fresh() {
        let file = read_summary(cal, &path)?;
        let status = match file.status.as_str() {
            "converged" => Status::Converged,
            "unreachable" => Status::Unreachable,
            _ => Status::Budget,
        };
        let material = fitted_material(cal, &file)?;
        return Ok(Outcome {
            status,
            message: file.message.clone(),
            path,
            file,
            ran: false,
            material,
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
    let material = fitted_material(cal, &file)?;
    Ok(Outcome {
        status,
        message,
        path,
        file,
        ran: true,
        material,
    })
}

/// The calibration's material with the fitted values of `f`.
fn fitted_material(cal: &Calibration, f: &CalibrationFile) -> Result<MaterialParams> {
    let values: Vec<(String, f64)> = f.free.iter().map(|r| (r.key.clone(), r.fitted)).collect();
    Ok(cal.material_with(&values)?.0)
}

fn warn_unconverged(out: &Outcome, opt: &Options) {
    if out.status != Status::Converged && !opt.quiet {
        eprintln!(
            "calibrate: warning: {} did not converge ({}); its best trial is used: {}",
            out.path.display(),
            out.status.name(),
            out.message
        );
    }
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
    let test = cal.params.tests()[0];
    let scene = test.scene();
    set(&mut t, "scene", Node::Str(scene.name().into()))?;
    if let Some(p) = cal.params.confining_of(test) {
        set(&mut t, "loading.confining_x", Node::Float(p))?;
        set(&mut t, "loading.confining_y", Node::Float(p))?;
    }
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
    warn_unconverged(&out, opt);
    let values: Vec<(String, f64)> = out
        .file
        .free
        .iter()
        .map(|r| (r.key.clone(), r.fitted))
        .collect();
    let (material, node) = cal.material_with(&values)?;
    pl.material = material;
    // The run stores its pipeline with the calibration resolved, so that its archive alone
    // re-runs and re-analyses it (without the calibration file beside it).
    let mut tree = yaml::parse(&pl.source_text).map_err(|m| anyhow!(m))?;
    let named = match tree.get("material.calibration") {
        Some(Node::Str(s)) => s.clone(),
        _ => file.display().to_string(),
    };
    tree.set("material", node).map_err(|m| anyhow!(m))?;
    for r in &out.file.free {
        if r.key == Param::InitialAperture.pipeline_key() {
            if tree.get(&r.key).is_some() {
                bail!(
                    "{}: {}: the calibration {} fits it; remove it from the pipeline",
                    pl.source_path.display(),
                    r.key,
                    file.display()
                );
            }
            Param::InitialAperture.set(&mut pl.material, pl.fluid.as_mut(), r.fitted);
            tree.set(&r.key, Node::Float(r.fitted))
                .map_err(|m| anyhow!(m))?;
        }
    }
    pl.source_text = format!(
        "# {} with its material.calibration ({named}, calibration {}) resolved to the fitted \
         values\n{}",
        pl.source_path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        cal.pipeline.name,
        yaml::to_text(&tree).map_err(|m| anyhow!(m))?
    );
    pl.calibration = None;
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
