//! Recorders and the run loop: steps the scene, takes a series row every `series_every` steps,
//! a frame every `frame_every`, a checkpoint every `checkpoint_every`, runs the stability guard,
//! and leaves every archive readable whatever happens (flushes before reporting an error).
//! Sits between integrate (which it drives) and archive (which it writes).

use crate::archive::h5::{Checkpoint, FrameInteractions, RunFile};
use crate::archive::mcap_stream::McapStream;
use crate::archive::tables::{self, Column};
use crate::archive::{ArchiveError, Provenance};
use crate::config::{ControlMethod, Pipeline, SceneKind};
use crate::integrate::{self, Blowup};
use crate::physics::{Event, EventKind};
use crate::protocol::radial::Verdict;
use crate::protocol::{Reading, Stop};
use crate::scene::Scene;
use crate::scenes;
use crate::state::ContactHistory;
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    #[error("{0} (archives flushed up to this point)")]
    Blowup(Blowup),
    #[error("checkpoint does not fit this pipeline: {0}")]
    Resume(String),
    #[error("{0} (archives flushed up to this point)")]
    Control(String),
}

impl From<Blowup> for RunError {
    fn from(b: Blowup) -> RunError {
        RunError::Blowup(b)
    }
}

/// A column every fluid scene or every scene records, with its getter.
#[derive(Clone, Copy)]
struct Common {
    column: Column,
    get: fn(&Scene) -> f64,
}

const fn common(
    name: &'static str,
    units: &'static str,
    count: bool,
    get: fn(&Scene) -> f64,
) -> Common {
    Common {
        column: Column { name, units, count },
        get,
    }
}

/// The pore network's volume ledger and domains (fluid scenes).
const FLUID: [Common; 5] = [
    common("injected_volume_m2", "m2", false, |s| {
        s.flow.as_ref().map_or(0.0, |f| f.injected)
    }),
    common("drained_volume_m2", "m2", false, |s| {
        s.flow.as_ref().map_or(0.0, |f| f.drained)
    }),
    common("stored_volume_m2", "m2", false, |s| {
        s.flow.as_ref().map_or(0.0, |f| f.stored())
    }),
    common("domains", "1", true, |s| {
        s.flow.as_ref().map_or(0.0, |f| f.domains() as f64)
    }),
    common("saturated_domains", "1", true, |s| {
        s.flow.as_ref().map_or(0.0, |f| f.saturated() as f64)
    }),
];

/// What every scene ends its rows with.
const ALWAYS: [Common; 4] = [
    common("kinetic_energy_j", "J/m", false, |s| {
        s.particles.kinetic_energy()
    }),
    common("cracks_tensile", "1", true, |s| s.cracks_tensile as f64),
    common("cracks_shear", "1", true, |s| s.cracks_shear as f64),
    common("slips", "1", true, |s| s.slips as f64),
];

/// A scene's series after `step` and `time`: its test's columns, the fluid's, the common ones.
pub struct SeriesTable {
    test: &'static [scenes::Series],
    common: Vec<Common>,
}

impl SeriesTable {
    pub fn of(kind: SceneKind) -> SeriesTable {
        let fluid: &[Common] = if kind.has_fluid() { &FLUID } else { &[] };
        SeriesTable {
            test: scenes::of(kind).series(),
            common: fluid.iter().chain(&ALWAYS).copied().collect(),
        }
    }

    pub fn columns(&self) -> Vec<Column> {
        let test = self.test.iter().map(|c| c.column);
        test.chain(self.common.iter().map(|c| c.column)).collect()
    }

    fn row(&self, s: &Scene, r: &Reading) -> Vec<f64> {
        let test = self.test.iter().map(|c| (c.get)(r));
        test.chain(self.common.iter().map(|c| (c.get)(s))).collect()
    }
}

/// Where the archives of a run go.
#[derive(Debug, Clone)]
pub struct RunPaths {
    pub dir: PathBuf,
    pub run_h5: PathBuf,
    pub checkpoint: PathBuf,
    pub events: PathBuf,
    pub series: PathBuf,
    pub mcap: PathBuf,
}

impl RunPaths {
    pub fn new(dir: &Path) -> RunPaths {
        RunPaths {
            dir: dir.into(),
            run_h5: dir.join("run.h5"),
            checkpoint: dir.join("checkpoint.h5"),
            events: dir.join("events.parquet"),
            series: dir.join("series.parquet"),
            mcap: dir.join("run.mcap"),
        }
    }
}

/// Key results of a finished run.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    pub steps: u64,
    pub dt: f64,
    pub stop_reason: String,
    pub numbers: Vec<(&'static str, f64)>,
    pub texts: Vec<(&'static str, String)>,
    pub wall_seconds: f64,
}

/// Recorded data kept in memory (the tables are rewritten whole at checkpoints and at the end).
struct Log {
    steps: Vec<u64>,
    rows: Vec<Vec<f64>>,
    events: Vec<Event>,
    /// Largest kinetic energy over the work put in, at record rows while injecting.
    max_kinetic_share: f64,
}

/// What the next frame and checkpoint will take on disk, from what the last ones took: a run
/// stops with a clear error while there is still room to close its archives (HDF5 cannot fail
/// cleanly on a full disk).
struct Room {
    frame: u64,
    checkpoint: u64,
    run_len: u64,
}

impl Room {
    fn new(scene: &Scene) -> Room {
        // First guesses [bytes]: a frame's positions, rotations, velocities and network state;
        // the checkpoint's particles, contacts and bonds.
        let n = scene.particles.len() as u64;
        let bonds = scene.bonds.as_ref().map_or(0, |b| b.len()) as u64;
        Room {
            frame: 300 * n,
            checkpoint: 300 * n + 80 * bonds,
            run_len: 0,
        }
    }
    fn check(&self, paths: &RunPaths) -> Result<(), ArchiveError> {
        let need = 2 * (self.frame + self.checkpoint) + crate::archive::HEADROOM;
        crate::archive::ensure_room(&paths.dir, need)
    }
    fn frame_written(&mut self, paths: &RunPaths) {
        if let Ok(m) = std::fs::metadata(&paths.run_h5) {
            if self.run_len > 0 && m.len() > self.run_len {
                self.frame = self.frame.max(m.len() - self.run_len);
            }
            self.run_len = m.len();
        }
    }
    fn checkpoint_written(&mut self, paths: &RunPaths) {
        if let Ok(m) = std::fs::metadata(&paths.checkpoint) {
            self.checkpoint = self.checkpoint.max(m.len());
        }
    }
}

/// Options of one `run` invocation.
pub struct RunOptions {
    pub progress: bool,
    pub resume: bool,
}

/// Run a scene to its end, writing all archives into `paths.dir`.
pub fn run(
    pl: &Pipeline,
    scene: &mut Scene,
    prov: &Provenance,
    paths: &RunPaths,
    opts: &RunOptions,
) -> Result<Summary, RunError> {
    let started = std::time::Instant::now();
    let rec = &pl.record;
    let table = SeriesTable::of(scene.kind);
    let test = scenes::of(scene.kind);
    let cols = table.columns();
    let mut log = Log {
        steps: Vec::new(),
        rows: Vec::new(),
        events: Vec::new(),
        max_kinetic_share: 0.0,
    };
    let mut file;
    let mut frame_steps: Vec<u64> = Vec::new();
    // A checkpoint continues only the run it came from: same settings but the step cap, same
    // packing settings (the packing is a function of them).
    let key = crate::archive::sha256_hex(pl.resume_config_text().as_bytes());
    if opts.resume {
        let cp = crate::archive::h5::read_checkpoint(&paths.checkpoint, "dempipe.run")?;
        if !cp.resume_key.is_empty() && cp.resume_key != key {
            return Err(RunError::Resume(format!(
                "{} was written by a run with other settings (only loading.max_steps may change before a resume); run again without --resume",
                paths.checkpoint.display()
            )));
        }
        restore(scene, &cp, &mut log, cols.len())?;
        frame_steps.clone_from(&cp.frame_steps);
        file = RunFile::rebuild(
            &paths.run_h5,
            prov,
            &scene.particles,
            &frame_steps,
            scene.dt,
            rec.frames,
            rec.velocities,
            rec.interactions,
            scene.flow.is_some(),
        )?;
    } else {
        let _ = std::fs::remove_file(&paths.checkpoint);
        file = RunFile::create(
            &paths.run_h5,
            prov,
            &scene.particles,
            rec.frames,
            rec.velocities,
        )?;
        if rec.frames && rec.interactions {
            file.enable_interactions()?;
        }
        if scene.flow.is_some() && rec.frames {
            file.create_flow()?;
        }
    }
    if let Some(f) = &mut scene.flow {
        // The flow steps before a frame compute every channel's aperture for it.
        f.frame_every = if rec.frames { rec.frame_every } else { 0 };
    }
    // The MCAP stream cannot be appended to: a resumed run writes it afresh from the resume point.
    let names: Vec<&str> = cols.iter().map(|c| c.name).collect();
    let mut mcap = if rec.mcap {
        Some(McapStream::create(
            &paths.mcap,
            &scene.particles.group,
            &scene.particles.radius,
            scene.dt,
            &names,
        )?)
    } else {
        None
    };
    let mut room = Room::new(scene);
    let bounds = guard_bounds(scene);
    let max_steps = pl.loading.max_steps;
    let expected = expected_steps(pl, scene).min(max_steps);
    let bar = progress_bar(opts.progress, expected, scene.step);
    // Why the run ended; `None` while it runs, and for a run that stopped with an error.
    let mut stop: Option<Stop> = None;
    let rollback = scene
        .protocol
        .radial
        .as_ref()
        .is_some_and(|c| c.method == ControlMethod::Rollback);
    let mut saved: Option<Saved> = None;
    let mut due = Due::default();
    let outcome: Result<(), RunError> = (|| {
        if !opts.resume {
            record_row(scene, &table, &mut log, &mut mcap, &names)?;
            if rec.frames {
                room.check(paths)?;
                file.append_frame(scene.step, scene.time, &scene.particles)?;
                if rec.interactions {
                    file.append_interactions(&interactions(scene))?;
                }
                frame_steps.push(scene.step);
                if let Some(f) = &scene.flow {
                    file.append_flow(scene.step, &f.frame(&scene.particles))?;
                }
            }
            if let Some(m) = &mut mcap {
                m.particles(
                    scene.step,
                    scene.time,
                    &scene.particles.pos,
                    &scene.particles.radius,
                )?;
            }
        }
        while scene.step < max_steps {
            if rollback && saved.is_none() {
                saved = Some(Saved::take(scene, &log)?);
            }
            scene.prepare_step();
            let out = integrate::step(scene)?;
            if !out.events.is_empty() {
                log.events.extend_from_slice(out.events);
                if let Some(m) = &mut mcap {
                    let cracks: Vec<&crate::physics::Event> = out
                        .events
                        .iter()
                        .filter(|e| e.kind != EventKind::Slip)
                        .collect();
                    if !cracks.is_empty() {
                        let pairs: Vec<[u32; 2]> = cracks
                            .iter()
                            .map(|e| [e.i, e.j.unwrap_or(u32::MAX)])
                            .collect();
                        let lines: Vec<([f64; 2], f64, bool)> = cracks
                            .iter()
                            .map(|e| ([e.x, e.y], e.angle, e.kind == EventKind::Tensile))
                            .collect();
                        m.cracks(scene.step, &pairs, &lines)?;
                    }
                }
            }
            let step = scene.step;
            // Crack initiation under injection: the first step in which a bond broke.
            let broke = scene.forces.broke > 0;
            let flow = scene.flow.as_ref();
            scene
                .protocol
                .note_initiation(broke, step, || flow.map_or(0.0, |f| f.borehole_pressure()));
            if let Some(sv) = saved
                .as_ref()
                .filter(|_| step.is_multiple_of(sv_interval(scene)))
            {
                // Roll-back radial control: judge the interval before anything of its end is
                // recorded; a repeat starts again from the saved state with a corrected speed.
                match sv.judge(scene) {
                    Some(speed) => {
                        sv.repeat(scene, &mut log, speed);
                        continue;
                    }
                    None => saved = None,
                }
            }
            if step.is_multiple_of(pl.numerics.guard_every) {
                integrate::guard(scene, bounds)?;
            }
            if step.is_multiple_of(rec.series_every) {
                let reading = record_row(scene, &table, &mut log, &mut mcap, &names)?;
                let cracks = scene.cracks_tensile + scene.cracks_shear;
                scene.protocol.update_peak(&reading, step, cracks);
                if let Some(why) = test.stop(&mut scene.protocol, &reading, step, cracks) {
                    stop = Some(why);
                }
                bar.set_position(step.min(expected));
                bar.set_message(format!(
                    "stress {:.2} MPa  cracks {}  slips {}",
                    reading.stress / 1e6,
                    scene.cracks_tensile + scene.cracks_shear,
                    scene.slips
                ));
            }
            // Under roll-back a frame or checkpoint that falls due inside a control interval
            // waits for the interval's end (nothing of an attempt may reach the disk).
            let (frame_due, checkpoint_due) =
                due.take(step, rec.frame_every, rec.checkpoint_every, saved.is_none());
            if rec.frames && frame_due {
                room.check(paths)?;
                file.append_frame(step, scene.time, &scene.particles)?;
                if rec.interactions {
                    file.append_interactions(&interactions(scene))?;
                }
                frame_steps.push(step);
                if let Some(f) = &scene.flow {
                    file.append_flow(step, &f.frame(&scene.particles))?;
                }
                if let Some(m) = &mut mcap {
                    m.particles(
                        step,
                        scene.time,
                        &scene.particles.pos,
                        &scene.particles.radius,
                    )?;
                }
                room.frame_written(paths);
            }
            if checkpoint_due && stop.is_none() {
                // The frames the checkpoint counts must be on disk before it is: a kill after
                // this point must not leave them only in HDF5's chunk cache.
                file.flush()?;
                room.check(paths)?;
                let cp = capture(scene, &log, cols.len(), &frame_steps, &key);
                crate::archive::h5::write_checkpoint_file(&paths.checkpoint, &cp, prov)?;
                room.checkpoint_written(paths);
                write_tables(paths, &cols, &log, scene.dt, prov)?;
            }
            if stop.is_some() {
                break;
            }
        }
        stop.get_or_insert(Stop::MaxSteps { steps: max_steps });
        Ok(())
    })();
    bar.finish_and_clear();
    // Whatever happened, leave readable archives behind.
    if let Some(b) = &scene.bonds {
        file.write_bonds(b)?;
    }
    write_tables(paths, &cols, &log, scene.dt, prov)?;
    let mut summary = summarize(
        pl,
        scene,
        &log,
        &cols,
        stop.as_ref(),
        started.elapsed().as_secs_f64(),
    );
    if let Err(e) = &outcome {
        // A run stopped by the guard says why in its results too (stop_reason stays empty: the
        // run did not finish).
        summary.texts.push(("error", e.to_string()));
    }
    file.write_results(&summary.numbers, &summary.texts)?;
    if let Some(m) = mcap {
        m.finish()?;
    }
    let done = match outcome {
        Ok(()) => {
            let cp = capture(scene, &log, cols.len(), &frame_steps, &key);
            file.write_checkpoint(&cp)?;
            file.flush()?;
            let _ = std::fs::remove_file(&paths.checkpoint);
            Ok(summary)
        }
        Err(e) => {
            file.flush()?;
            Err(e)
        }
    };
    // run.xdmf describes the frames run.h5 holds now (read back once the writer is closed).
    drop(file);
    if rec.frames {
        crate::archive::xdmf::write(&paths.dir)?;
    }
    done
}

/// Frames and checkpoints that fell due and are not written yet.
#[derive(Default)]
struct Due {
    frame: bool,
    checkpoint: bool,
}

impl Due {
    /// Whether a frame and a checkpoint are written at `step`; `free` says whether anything may
    /// reach the disk now (always, unless inside a roll-back interval).
    fn take(
        &mut self,
        step: u64,
        frame_every: u64,
        checkpoint_every: u64,
        free: bool,
    ) -> (bool, bool) {
        self.frame |= step.is_multiple_of(frame_every);
        self.checkpoint |= step.is_multiple_of(checkpoint_every);
        if !free {
            return (false, false);
        }
        (
            std::mem::take(&mut self.frame),
            std::mem::take(&mut self.checkpoint),
        )
    }
}

/// Roll-back radial control (thesis fig 4.4): the state at the start of a control interval and
/// how much of the record it had.
struct Saved {
    scene: Scene,
    rows: usize,
    events: usize,
    /// Radial strain at the start of the interval.
    e2: f64,
}

fn sv_interval(s: &Scene) -> u64 {
    s.protocol.radial.as_ref().map_or(u64::MAX, |c| c.interval)
}

impl Saved {
    fn take(scene: &Scene, log: &Log) -> Result<Saved, RunError> {
        let copy = scene.snapshot().ok_or_else(|| {
            RunError::Control("roll-back control cannot copy a scene with a pore network".into())
        })?;
        let e2 = scene.reading().radial_strain;
        Ok(Saved {
            scene: copy,
            rows: log.rows.len(),
            events: log.events.len(),
            e2,
        })
    }

    /// At the end of an interval: `None` to accept it, or the speed to repeat it with.
    fn judge(&self, scene: &mut Scene) -> Option<f64> {
        let e2 = scene.reading().radial_strain;
        let (time, dt) = (scene.time, scene.dt);
        match scene.protocol.radial.as_mut()?.judge(self.e2, e2, time, dt) {
            Verdict::Accept => None,
            Verdict::Repeat(speed) => Some(speed),
        }
    }

    /// Go back to the start of the interval, keeping the controller's counters, at `speed`.
    fn repeat(&self, scene: &mut Scene, log: &mut Log, speed: f64) {
        let mut c = scene.protocol.radial.take();
        *scene = self.scene.snapshot().expect("a snapshot copies again");
        if let Some(c) = c.as_mut() {
            c.speed = speed;
        }
        scene.protocol.radial = c;
        log.steps.truncate(self.rows);
        log.rows.truncate(self.rows);
        log.events.truncate(self.events);
    }
}

fn record_row(
    scene: &Scene,
    table: &SeriesTable,
    log: &mut Log,
    mcap: &mut Option<McapStream>,
    names: &[&str],
) -> Result<Reading, RunError> {
    let reading = scene.reading();
    let row = table.row(scene, &reading);
    if let Some(m) = mcap {
        m.scalars(scene.step, scene.time, names, &row)?;
    }
    log.steps.push(scene.step);
    log.rows.push(row);
    if scene.protocol.injection_step.is_some() {
        log.max_kinetic_share = log.max_kinetic_share.max(scene.kinetic_share());
    }
    Ok(reading)
}

/// The bond and contact forces of the last force computation (wall contacts excluded), for
/// `/frames/interactions`; interactions carrying no force are left out.
fn interactions(s: &Scene) -> FrameInteractions {
    let mut out = FrameInteractions::default();
    let mut push = |i: u32, j: u32, bonded: u8, f: &[f64; 4]| {
        if f[0] != 0.0 || f[1] != 0.0 {
            out.i.push(i);
            out.j.push(j);
            out.bonded.push(bonded);
            out.force.push([f[0], f[1]]);
        }
    };
    if let Some(b) = &s.bonds {
        for (k, f) in s.forces.bond_buf.iter().enumerate().take(b.len()) {
            push(b.i[k], b.j[k], 1, f);
        }
    }
    let c = &s.contacts;
    for (k, f) in s.forces.contact_buf.iter().enumerate().take(c.len()) {
        push(c.i[k], c.j[k], 0, f);
    }
    out
}

fn write_tables(
    paths: &RunPaths,
    cols: &[Column],
    log: &Log,
    dt: f64,
    prov: &Provenance,
) -> Result<(), ArchiveError> {
    tables::write_events(&paths.events, &log.events, dt, prov)?;
    tables::write_series(&paths.series, cols, &log.rows, &log.steps, dt, prov)
}

/// Particles far outside the specimen mean the run went wrong.
fn guard_bounds(s: &Scene) -> ([f64; 2], [f64; 2]) {
    let p = &s.particles;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for x in &p.pos {
        for a in 0..2 {
            lo[a] = lo[a].min(x[a]);
            hi[a] = hi[a].max(x[a]);
        }
    }
    let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    ([lo[0] - size, lo[1] - size], [hi[0] + size, hi[1] + size])
}

/// Steps until the strain limit, for the progress bar.
fn expected_steps(pl: &Pipeline, s: &Scene) -> u64 {
    let v = pl.loading.velocity;
    if v > 0.0 && s.kind != SceneKind::Relax {
        ((pl.loading.max_strain * s.protocol.height / v) / s.dt).ceil() as u64
    } else {
        pl.loading.max_steps
    }
}

fn progress_bar(enabled: bool, total: u64, at: u64) -> ProgressBar {
    let bar = crate::progress::bar(
        enabled,
        total,
        "{elapsed_precise} [{bar:30}] step {pos}/{len} ETA {eta} {msg}",
    );
    bar.set_position(at);
    bar
}

fn summarize(
    pl: &Pipeline,
    s: &Scene,
    log: &Log,
    cols: &[Column],
    stop: Option<&Stop>,
    wall: f64,
) -> Summary {
    // A run that stopped with an error did not finish: its stop reason stays empty.
    let why = stop.map_or(String::new(), |s| s.to_string());
    let mut numbers: Vec<(&'static str, f64)> = vec![
        ("dt_s", s.dt),
        ("dt_critical_s", s.dt_critical),
        ("steps", s.step as f64),
        ("particles", s.particles.len() as f64),
        ("bonds", s.bonds.as_ref().map_or(0, |b| b.len()) as f64),
        ("cracks_tensile", s.cracks_tensile as f64),
        ("cracks_shear", s.cracks_shear as f64),
        ("slips", s.slips as f64),
        ("wall_seconds", wall),
        ("loading_velocity_m_per_s", pl.loading.velocity),
    ];
    let mut texts = vec![
        ("stop_reason", why.clone()),
        ("scene", s.kind.name().to_string()),
    ];
    if let Some(stop) = stop {
        texts.push(("stop_kind", stop.kind().to_string()));
    }
    scenes::of(s.kind).results(
        &scenes::Recorded {
            columns: cols,
            steps: &log.steps,
            rows: &log.rows,
            events: &log.events,
            protocol: &s.protocol,
        },
        &mut numbers,
        &mut texts,
    );
    if let Some(c) = &s.protocol.casing {
        numbers.push(("casing_distortion_m", c.max_distortion(&s.particles)));
        numbers.push(("casing_outer_radius_m", c.outer_radius(&s.particles)));
        numbers.push(("casing_x_m", c.centre[0]));
        numbers.push(("casing_y_m", c.centre[1]));
    }
    if let Some(f) = &s.flow {
        numbers.push(("injected_volume_m2", f.injected));
        numbers.push(("drained_volume_m2", f.drained));
        numbers.push(("stored_volume_m2", f.stored()));
        numbers.push(("injection_rate_m2_per_s", f.injection_rate));
        numbers.push(("borehole_volume_m2", f.borehole_volume));
        numbers.push(("domains", f.domains() as f64));
        numbers.push(("domain_rebuilds", f.domain_rebuilds as f64));
        numbers.push(("retriangulations", f.retriangulations as f64));
        numbers.push(("fluid_solver_iterations", f.solver_iterations as f64));
        numbers.push(("time_compression", f.params.time_compression));
        if let Some(crate::config::Injection::PressureRate(q)) = f.params.injection {
            numbers.push(("pressurization_rate_pa_per_s", q));
            if let Some(fl) = &pl.fluid {
                // The thesis's unit: MPa per 1e7 steps of its model (chapter 6).
                numbers.push((
                    "thesis_rate_mpa_per_1e7_steps",
                    q * 1e7 * fl.thesis_step / 1e6,
                ));
                numbers.push(("thesis_step_s", fl.thesis_step));
            }
        }
        numbers.push(("max_kinetic_share", log.max_kinetic_share));
        numbers.push(("fluid_work_j", s.energy.fluid_work));
        texts.push((
            "fluid_solver",
            match f.params.solver {
                crate::config::FluidSolver::Implicit => "implicit (backward Euler, Jacobi-PCG)",
                crate::config::FluidSolver::Explicit => "explicit (eq 5.4, sub-stepped)",
            }
            .to_string(),
        ));
    }
    Summary {
        steps: s.step,
        dt: s.dt,
        stop_reason: why,
        numbers,
        texts,
        wall_seconds: wall,
    }
}

fn hist_row(h: &ContactHistory) -> [f64; 7] {
    [
        h.fn_,
        h.fs,
        h.kn,
        h.slip_energy,
        h.slip_x,
        h.slip_y,
        if h.cohesive { 1.0 } else { 0.0 },
    ]
}

fn hist_from(r: &[f64; 7], slip: i64) -> ContactHistory {
    ContactHistory {
        cohesive: r[6] != 0.0,
        fn_: r[0],
        fs: r[1],
        kn: r[2],
        slip_energy: r[3],
        slip_x: r[4],
        slip_y: r[5],
        slip_start: slip,
    }
}

fn event_row(e: &Event) -> [f64; 10] {
    [
        e.step as f64,
        e.kind as u8 as f64,
        e.x,
        e.y,
        e.energy,
        e.i as f64,
        e.j.map_or(-1.0, |j| j as f64),
        e.sigma,
        e.tau,
        e.angle,
    ]
}

fn event_from(r: &[f64; 10]) -> Event {
    let kind = match r[1] as u8 {
        0 => EventKind::Tensile,
        1 => EventKind::Shear,
        _ => EventKind::Slip,
    };
    Event {
        step: r[0] as u64,
        kind,
        x: r[2],
        y: r[3],
        energy: r[4],
        i: r[5] as u32,
        j: if r[6] < 0.0 { None } else { Some(r[6] as u32) },
        sigma: r[7],
        tau: r[8],
        angle: r[9],
    }
}

/// The state at the start of the next step.
/// The run's state for a resume; `key` names the settings it continues.
fn capture(s: &Scene, log: &Log, ncols: usize, frame_steps: &[u64], key: &str) -> Checkpoint {
    let p = &s.particles;
    let (bond_f, bond_broken) = match &s.bonds {
        Some(b) => (
            b.state
                .iter()
                .map(|st| [st.fn_, st.fs, st.moment])
                .collect(),
            b.state.iter().map(|st| st.broken_step).collect(),
        ),
        None => (Vec::new(), Vec::new()),
    };
    let (ref_pos, ref_wall) = s.neighbors.reference();
    let mut series = Vec::with_capacity(log.rows.len() * (ncols + 1));
    for (st, r) in log.steps.iter().zip(&log.rows) {
        series.push(*st as f64);
        series.extend_from_slice(r);
    }
    Checkpoint {
        step: s.step,
        dt: s.dt,
        pos: p.pos.clone(),
        vel: p.vel.clone(),
        rot: p.rot.clone(),
        omega: p.omega.clone(),
        bond_f,
        bond_broken,
        contact_ij: s
            .contacts
            .i
            .iter()
            .zip(&s.contacts.j)
            .map(|(&i, &j)| [i, j])
            .collect(),
        contact_h: s.contacts.hist.iter().map(hist_row).collect(),
        contact_slip: s.contacts.hist.iter().map(|h| h.slip_start).collect(),
        wall_point: s.walls.list.iter().map(|w| w.point).collect(),
        wall_work: s.walls.list.iter().map(|w| w.work).collect(),
        wall_cand: s.walls.list.iter().map(|w| w.cand.clone()).collect(),
        wall_h: s
            .walls
            .list
            .iter()
            .map(|w| w.hist.iter().map(hist_row).collect())
            .collect(),
        wall_slip: s
            .walls
            .list
            .iter()
            .map(|w| w.hist.iter().map(|h| h.slip_start).collect())
            .collect(),
        ref_pos: ref_pos.to_vec(),
        ref_wall: ref_wall.to_vec(),
        neighbor_builds: s.neighbors.builds,
        scalars: vec![
            s.energy.initial,
            s.energy.wall_work,
            s.protocol.grip_work,
            s.protocol.peak,
            s.protocol.peak_step as f64,
            s.time,
            s.protocol.cracks_at_peak as f64,
            s.energy.fluid_work,
            log.max_kinetic_share,
        ],
        counts: vec![s.cracks_tensile, s.cracks_shear, s.slips],
        series,
        series_cols: ncols + 1,
        events: log.events.iter().map(event_row).collect(),
        frames: frame_steps.len() as u64,
        frame_steps: frame_steps.to_vec(),
        protocol: s.protocol.capture(&s.walls),
        flow: s.flow.as_ref().map(|f| f.capture()),
        resume_key: key.to_string(),
    }
}

fn restore(s: &mut Scene, cp: &Checkpoint, log: &mut Log, ncols: usize) -> Result<(), RunError> {
    let n = s.particles.len();
    if cp.pos.len() != n || cp.series_cols != ncols + 1 || cp.wall_point.len() != s.walls.list.len()
    {
        return Err(RunError::Resume(format!(
            "checkpoint has {} particles, {} series columns and {} walls; the scene has {n}, {} and {}",
            cp.pos.len(),
            cp.series_cols,
            cp.wall_point.len(),
            ncols + 1,
            s.walls.list.len()
        )));
    }
    if cp.dt.to_bits() != s.dt.to_bits() {
        return Err(RunError::Resume(format!(
            "checkpoint time step {:e} s differs from the scene's {:e} s",
            cp.dt, s.dt
        )));
    }
    let p = &mut s.particles;
    p.pos.clone_from(&cp.pos);
    p.vel.clone_from(&cp.vel);
    p.rot.clone_from(&cp.rot);
    p.omega.clone_from(&cp.omega);
    if let Some(b) = &mut s.bonds {
        for (k, st) in b.state.iter_mut().enumerate() {
            st.fn_ = cp.bond_f[k][0];
            st.fs = cp.bond_f[k][1];
            st.moment = cp.bond_f[k][2];
            st.broken_step = cp.bond_broken[k];
        }
    }
    s.contacts.i = cp.contact_ij.iter().map(|p| p[0]).collect();
    s.contacts.j = cp.contact_ij.iter().map(|p| p[1]).collect();
    s.contacts.bond = cp
        .contact_ij
        .iter()
        .map(|p| s.neighbors.bond_of(p[0], p[1]))
        .collect();
    s.contacts.hist = cp
        .contact_h
        .iter()
        .zip(&cp.contact_slip)
        .map(|(h, &sl)| hist_from(h, sl))
        .collect();
    for (w, wall) in s.walls.list.iter_mut().enumerate() {
        wall.point = cp.wall_point[w];
        wall.work = cp.wall_work[w];
        wall.cand.clone_from(&cp.wall_cand[w]);
        wall.hist = cp.wall_h[w]
            .iter()
            .zip(&cp.wall_slip[w])
            .map(|(h, &sl)| hist_from(h, sl))
            .collect();
    }
    s.neighbors
        .set_reference(&cp.ref_pos, &cp.ref_wall, cp.neighbor_builds);
    s.forces.set_contacts(n, &s.contacts);
    s.energy.initial = cp.scalars[0];
    s.energy.wall_work = cp.scalars[1];
    s.protocol.grip_work = cp.scalars[2];
    s.protocol.peak = cp.scalars[3];
    s.protocol.peak_step = cp.scalars[4] as u64;
    s.step = cp.step;
    s.time = cp.scalars[5];
    s.protocol.cracks_at_peak = cp.scalars[6] as u64;
    s.cracks_tensile = cp.counts[0];
    s.cracks_shear = cp.counts[1];
    s.slips = cp.counts[2];
    for row in cp.series.chunks_exact(cp.series_cols) {
        log.steps.push(row[0] as u64);
        log.rows.push(row[1..].to_vec());
    }
    log.events = cp.events.iter().map(event_from).collect();
    // Checkpoints before 1.2.0 hold no protocol or fluid state: enough for the platen tests only.
    let old = cp.protocol.scalars.is_empty();
    if old && (s.flow.is_some() || !s.protocol.servo.is_empty() || s.protocol.casing.is_some()) {
        return Err(RunError::Resume(
            "the checkpoint holds no protocol or fluid state (written before archive schema 1.2.0); run again without --resume".into(),
        ));
    }
    if !old {
        s.protocol
            .restore(&cp.protocol, &mut s.walls)
            .map_err(|e| RunError::Resume(format!("checkpoint: {e}")))?;
        let [fluid_work, kinetic] = [7, 8].map(|k| cp.scalars.get(k).copied());
        let (Some(fluid_work), Some(kinetic)) = (fluid_work, kinetic) else {
            return Err(RunError::Resume(format!(
                "checkpoint holds {} scalars, 9 expected",
                cp.scalars.len()
            )));
        };
        s.energy.fluid_work = fluid_work;
        log.max_kinetic_share = kinetic;
    }
    if let Some(f) = &mut s.flow {
        let Some(st) = &cp.flow else {
            return Err(RunError::Resume(
                "the checkpoint holds no fluid state for this fluid scene".into(),
            ));
        };
        f.restore(st, &s.particles, s.bonds.as_ref(), &s.contacts)
            .map_err(|e| RunError::Resume(format!("checkpoint: {e}")))?;
    }
    Ok(())
}
