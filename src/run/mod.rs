//! The run loop: open the recorders (a new run or a resumed one), step the scene, let the
//! recorders take what falls due, judge the stop rule and the stability guard, finish the
//! archives whatever happened. Roll-back radial control repeats an interval from a snapshot.
//! Sits between the scene (which it steps) and the recorders (which write the archives);
//! `stages` decides which stages a command must run first.

pub mod stages;

use crate::archive::{ArchiveError, Provenance};
use crate::config::{ControlMethod, Pipeline, SceneKind};
use crate::integrate::{self, Blowup};
use crate::protocol::radial::Verdict;
use crate::protocol::Stop;
use crate::record::{Log, RecordError, Recorders, RunPaths, Summary};
use crate::scene::Scene;
use crate::scenes;
use indicatif::ProgressBar;

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error("{0} (archives flushed up to this point)")]
    Blowup(Blowup),
    #[error("{0} (archives flushed up to this point)")]
    Control(String),
}

impl From<Blowup> for RunError {
    fn from(b: Blowup) -> RunError {
        RunError::Blowup(b)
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
    let test = scenes::of(scene.kind);
    let mut recorders = Recorders::open(pl, scene, prov, paths, opts.resume)?;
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
    // Under roll-back, a stop that an attempt reaches inside its interval waits for the
    // interval's end: a repeat may not reach it.
    let mut pending: Option<Stop> = None;
    let mut due = Due::default();
    let outcome: Result<(), RunError> = (|| {
        if !opts.resume {
            recorders.start(scene)?;
        }
        while scene.step < max_steps {
            if rollback && saved.is_none() {
                saved = Some(Saved::take(scene, &recorders.log)?);
            }
            scene.prepare_step();
            let out = integrate::step(scene)?;
            recorders.events(out.step, out.events)?;
            let step = scene.step;
            // Crack initiation under injection: the first step in which a bond broke.
            let broke = scene.forces.broke > 0;
            let flow = scene.flow.as_ref();
            scene
                .protocol
                .note_initiation(broke, step, || flow.map_or(0.0, |f| f.borehole_pressure()));
            if let Some(sv) = &saved {
                // Roll-back with continuous checks: a miss inside the interval repeats it now.
                if let Some(speed) = sv.judge_inside(scene) {
                    sv.repeat(scene, &mut recorders.log, speed);
                    pending = None;
                    continue;
                }
            }
            if let Some(sv) = saved
                .as_ref()
                .filter(|_| step.is_multiple_of(sv_interval(scene)))
            {
                // Roll-back radial control: judge the interval before anything of its end is
                // recorded; a repeat starts again from the saved state with a corrected speed.
                match sv.judge(scene) {
                    Some(speed) => {
                        sv.repeat(scene, &mut recorders.log, speed);
                        pending = None;
                        continue;
                    }
                    None => {
                        saved = None;
                        stop = pending.take();
                    }
                }
            }
            if step.is_multiple_of(pl.numerics.guard_every) {
                integrate::guard(scene, bounds)?;
            }
            if step.is_multiple_of(rec.series_every) {
                let reading = recorders.row(scene)?;
                let cracks = scene.cracks_tensile + scene.cracks_shear;
                scene.protocol.update_peak(&reading, step, cracks);
                if let Some(why) = test.stop(&mut scene.protocol, &reading, step, cracks) {
                    match saved {
                        Some(_) => _ = pending.get_or_insert(why),
                        None => _ = stop.get_or_insert(why),
                    }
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
            if frame_due {
                recorders.frame(scene)?;
            }
            if checkpoint_due && stop.is_none() {
                recorders.checkpoint(scene)?;
            }
            if stop.is_some() {
                break;
            }
        }
        // The step cap inside an interval ends its attempt unjudged: a stop it met does not stand.
        stop.get_or_insert(Stop::MaxSteps { steps: max_steps });
        Ok(())
    })();
    bar.finish_and_clear();
    // Whatever happened, leave readable archives behind.
    let error = outcome.as_ref().err().map(|e| e.to_string());
    let summary = recorders.finish(scene, stop.as_ref(), error, started.elapsed().as_secs_f64())?;
    outcome.map(|()| summary)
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

    /// Inside an interval, under continuous checks: `None` to go on, or the speed to repeat it
    /// with.
    fn judge_inside(&self, scene: &mut Scene) -> Option<f64> {
        let elapsed = scene.step - self.scene.step;
        let c = scene.protocol.radial.as_ref()?;
        if !c.checks_inside(elapsed) {
            return None;
        }
        let (_, e2) = scene.protocol.gauges.as_ref()?.strains(&scene.particles);
        let (time, dt) = (scene.time, scene.dt);
        let c = scene.protocol.radial.as_mut()?;
        c.judge_inside(self.e2, e2, time, dt, elapsed)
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

/// Particles far outside the specimen mean the run went wrong.
fn guard_bounds(s: &Scene) -> ([f64; 2], [f64; 2]) {
    let p = &s.particles;
    let (lo, hi) = crate::stats::bounds(&p.pos);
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
