//! Writing the cell pipelines, checking them all before anything runs, and running the cells as
//! child processes of this binary, a few at a time. A cell whose run is finished and fresh is
//! skipped, so an interrupted sweep continues where it stopped.

use super::{Cell, Sweep};
use crate::config::{self, Pipeline};
use anyhow::{bail, Context, Result};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// A cell with its pipeline file written and resolved.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub cell: Cell,
    pub yaml: PathBuf,
    /// The cell pipeline with its output set to the sweep's `runs/`.
    pub pipeline: Pipeline,
}

impl Prepared {
    pub fn run_dir(&self) -> PathBuf {
        self.pipeline.run_dir()
    }
}

/// Where a sweep keeps its files.
#[derive(Debug, Clone)]
pub struct Layout {
    pub dir: PathBuf,
    pub cells: PathBuf,
    pub runs: PathBuf,
}

impl Layout {
    pub fn new(dir: &Path) -> Layout {
        Layout {
            dir: dir.to_path_buf(),
            cells: dir.join("cells"),
            runs: dir.join("runs"),
        }
    }
}

/// Write a file only when its content changes, so unchanged cells keep their modification time
/// (Snakemake decides by it).
fn write_if_changed(path: &Path, text: &str) -> std::io::Result<()> {
    if std::fs::read_to_string(path).is_ok_and(|t| t == text) {
        return Ok(());
    }
    std::fs::write(path, text)
}

/// Write every cell pipeline to `cells/<cell>.yaml` and resolve it; all problems of all cells
/// are reported together, each naming its cell and, when an axis set the key, that axis.
pub fn prepare(sweep: &Sweep, layout: &Layout) -> Result<Vec<Prepared>> {
    std::fs::create_dir_all(&layout.cells)
        .with_context(|| format!("cannot create {}", layout.cells.display()))?;
    let mut out = Vec::new();
    let mut problems: Vec<String> = Vec::new();
    for cell in &sweep.cells {
        let text = match sweep.cell_text(cell) {
            Ok(t) => t,
            Err(m) => {
                problems.push(format!("{}: cell {}: {m}", sweep.path.display(), cell.name));
                continue;
            }
        };
        let yaml = layout.cells.join(format!("{}.yaml", cell.name));
        write_if_changed(&yaml, &text)
            .with_context(|| format!("cannot write {}", yaml.display()))?;
        match config::load(&yaml) {
            Ok(mut pl) => {
                pl.output = layout.runs.clone();
                out.push(Prepared {
                    cell: cell.clone(),
                    yaml,
                    pipeline: pl,
                });
            }
            Err(errors) => {
                for e in errors {
                    // Unknown keys come as syntax errors without a key path: match the leaf.
                    let axis = sweep.axis_of_key(&e.path).or_else(|| {
                        sweep.axes.iter().find(|a| {
                            let leaf = a.key.rsplit('.').next().unwrap_or(&a.key);
                            e.message.contains(&format!("unknown field `{leaf}`"))
                        })
                    });
                    let from = match axis {
                        Some(a) => format!(
                            " (set by axis {} at {}:{}:{})",
                            a.name,
                            sweep.path.display(),
                            a.line,
                            a.column
                        ),
                        None => String::new(),
                    };
                    problems.push(format!("cell {}: {e}{from}", cell.name));
                }
            }
        }
    }
    if !problems.is_empty() {
        bail!(
            "invalid sweep ({} problem{}):\n  {}",
            problems.len(),
            if problems.len() == 1 { "" } else { "s" },
            problems.join("\n  ")
        );
    }
    Ok(out)
}

pub struct RunOptions {
    /// Cells run at the same time.
    pub jobs: usize,
    pub quiet: bool,
    pub progress: bool,
    /// The dempipe binary the cells run with.
    pub exe: PathBuf,
}

/// What a sweep run did.
#[derive(Debug, Default)]
pub struct Outcome {
    pub ran: Vec<String>,
    pub skipped: Vec<String>,
    pub failed: Vec<String>,
}

/// The command that runs one cell; the Snakemake rule runs the same one.
pub fn cell_command(exe: &Path, yaml: &Path, runs: &Path, threads: usize) -> Command {
    let mut c = Command::new(exe);
    c.arg("run")
        .arg(yaml)
        .arg("--out")
        .arg(runs)
        .arg("--threads")
        .arg(threads.to_string())
        .arg("--quiet");
    c
}

/// Run every cell that is not finished and fresh, at most `jobs` at a time (a sweep's cells, or
/// a calibration trial's runs). A failing cell
/// leaves its stderr in `runs/<cell>/stderr.txt` and does not stop the others.
pub fn run_cells(
    threads_per_run: usize,
    layout: &Layout,
    cells: &[Prepared],
    opt: &RunOptions,
) -> Outcome {
    let mut outcome = Outcome::default();
    let mut todo: VecDeque<&Prepared> = VecDeque::new();
    for p in cells {
        if crate::run::stages::run_is_finished(&p.pipeline) {
            outcome.skipped.push(p.cell.name.clone());
        } else {
            todo.push_back(p);
        }
    }
    let total = todo.len() as u64;
    let bar = crate::progress::bar(
        opt.progress && total > 0,
        total,
        "{elapsed_precise} [{bar:30}] cells {pos}/{len} ETA {eta} {msg}",
    );
    let say = |line: String| {
        if opt.progress {
            bar.println(line);
        } else if !opt.quiet {
            eprintln!("{line}");
        }
    };
    if !outcome.skipped.is_empty() {
        say(format!(
            "sweep: {} of {} cells finished and fresh, skipped",
            outcome.skipped.len(),
            cells.len()
        ));
    }
    let queue = Mutex::new(todo);
    let done: Mutex<(Vec<String>, Vec<String>)> = Mutex::new((Vec::new(), Vec::new()));
    let workers = opt.jobs.max(1).min(total.max(1) as usize);
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| loop {
                let Some(p) = queue.lock().expect("queue").pop_front() else {
                    break;
                };
                let name = &p.cell.name;
                bar.set_message(name.clone());
                let t = std::time::Instant::now();
                let result =
                    cell_command(&opt.exe, &p.yaml, &layout.runs, threads_per_run).output();
                let dir = p.run_dir();
                let stderr_file = dir.join("stderr.txt");
                let ok = match result {
                    Ok(out) if out.status.success() => {
                        let _ = std::fs::remove_file(&stderr_file);
                        let line = String::from_utf8_lossy(&out.stdout);
                        let line = line.lines().next().unwrap_or("").trim();
                        say(format!(
                            "sweep: {name}: {line} ({:.1} s)",
                            t.elapsed().as_secs_f64()
                        ));
                        true
                    }
                    Ok(out) => {
                        let _ = std::fs::create_dir_all(&dir);
                        let mut text = out.stderr.clone();
                        text.extend_from_slice(&out.stdout);
                        let _ = std::fs::write(&stderr_file, &text);
                        say(format!(
                            "sweep: {name}: failed ({}), see {}",
                            out.status,
                            stderr_file.display()
                        ));
                        false
                    }
                    Err(e) => {
                        let _ = std::fs::create_dir_all(&dir);
                        let _ = std::fs::write(
                            &stderr_file,
                            format!("cannot start {}: {e}\n", opt.exe.display()),
                        );
                        say(format!("sweep: {name}: cannot start the run: {e}"));
                        false
                    }
                };
                let mut d = done.lock().expect("results");
                if ok {
                    d.0.push(name.clone());
                } else {
                    d.1.push(name.clone());
                }
                bar.inc(1);
            });
        }
    });
    bar.finish_and_clear();
    let (ran, failed) = done.into_inner().expect("results");
    outcome.ran = ran;
    outcome.failed = failed;
    // Report in cell order, not completion order.
    let order = |v: &mut Vec<String>| {
        v.sort_by_key(|n| cells.iter().position(|p| p.cell.name == *n));
    };
    order(&mut outcome.ran);
    order(&mut outcome.failed);
    outcome
}
