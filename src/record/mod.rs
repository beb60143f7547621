//! Recorders: what a run leaves on disk. The series (a row every `record.series_every` steps),
//! the frames (every `frame_every`), the checkpoints (every `checkpoint_every`), the events and the
//! MCAP stream, each written here; the run loop (`crate::run`) says when. Every archive stays
//! readable whatever happens: tables are written whole, frames flushed before a checkpoint counts
//! them. Sits between the run loop and archive (which it writes).

mod checkpoint;
mod frames;
mod results;
mod series;

pub use results::Summary;
pub use series::SeriesTable;

use crate::archive::checkpoint as checkpoint_data;
use crate::archive::h5::{self, BondTable, FrameState, ParticleTable, RunFile};
use crate::archive::mcap_stream::McapStream;
use crate::archive::tables::{self, Column, EventRow};
use crate::archive::{ArchiveError, Provenance};
use crate::config::Pipeline;
use crate::physics::{Event, EventKind};
use crate::protocol::{Reading, Stop};
use crate::scene::Scene;
use crate::state::Particles;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    #[error("checkpoint does not fit this pipeline: {0}")]
    Resume(String),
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

/// Recorded data kept in memory (the tables are rewritten whole at checkpoints and at the end).
pub struct Log {
    pub steps: Vec<u64>,
    pub rows: Vec<Vec<f64>>,
    pub events: Vec<Event>,
    /// Largest kinetic energy over the work put in, at record rows while injecting.
    pub max_kinetic_share: f64,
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

/// The recorders of one run and what they keep in memory.
pub struct Recorders<'a> {
    pl: &'a Pipeline,
    prov: &'a Provenance,
    paths: &'a RunPaths,
    table: SeriesTable,
    cols: Vec<Column>,
    names: Vec<&'static str>,
    /// Rows and events so far (the tables are rewritten whole from it).
    pub log: Log,
    file: RunFile,
    mcap: Option<McapStream>,
    frame_steps: Vec<u64>,
    room: Room,
    /// A checkpoint continues only the run it came from: same settings but the step cap, same
    /// packing settings (the packing is a function of them).
    key: String,
}

impl<'a> Recorders<'a> {
    /// Open the archives of a new run (`resume` false) or continue those of an interrupted one
    /// from its checkpoint, restoring the scene to it.
    pub fn open(
        pl: &'a Pipeline,
        scene: &mut Scene,
        prov: &'a Provenance,
        paths: &'a RunPaths,
        resume: bool,
    ) -> Result<Recorders<'a>, RecordError> {
        let rec = &pl.record;
        let table = SeriesTable::of(scene.kind);
        let cols = table.columns();
        let names: Vec<&'static str> = cols.iter().map(|c| c.name).collect();
        let mut log = Log {
            steps: Vec::new(),
            rows: Vec::new(),
            events: Vec::new(),
            max_kinetic_share: 0.0,
        };
        let key = crate::archive::sha256_hex(pl.resume_config_text().as_bytes());
        let mut frame_steps: Vec<u64> = Vec::new();
        let file = if resume {
            let cp = h5::read_checkpoint(&paths.checkpoint, "dempipe.run")?;
            if !cp.resume_key.is_empty() && cp.resume_key != key {
                return Err(RecordError::Resume(format!(
                    "{} was written by a run with other settings (only loading.max_steps may change before a resume); run again without --resume",
                    paths.checkpoint.display()
                )));
            }
            checkpoint::restore(scene, &cp, &mut log, cols.len())?;
            frame_steps.clone_from(&cp.frame_steps);
            RunFile::rebuild(
                &paths.run_h5,
                prov,
                &particle_table(&scene.particles),
                &frame_steps,
                scene.dt,
                rec.frames,
                rec.velocities,
                rec.interactions,
                scene.flow.is_some(),
            )?
        } else {
            let _ = std::fs::remove_file(&paths.checkpoint);
            let mut file = RunFile::create(
                &paths.run_h5,
                prov,
                &particle_table(&scene.particles),
                rec.frames,
                rec.velocities,
            )?;
            if rec.frames && rec.interactions {
                file.enable_interactions()?;
            }
            if scene.flow.is_some() && rec.frames {
                file.create_flow()?;
            }
            file
        };
        if let Some(f) = &mut scene.flow {
            // The flow steps before a frame compute every channel's aperture for it.
            f.frame_every = if rec.frames { rec.frame_every } else { 0 };
        }
        // The MCAP stream cannot be appended to: a resumed run writes it afresh from the resume
        // point.
        let mcap = if rec.mcap {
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
        Ok(Recorders {
            pl,
            prov,
            paths,
            table,
            cols,
            names,
            log,
            file,
            mcap,
            frame_steps,
            room: Room::new(scene),
            key,
        })
    }

    /// The records of a new run's initial state: a row, a frame, the MCAP stream's particles.
    pub fn start(&mut self, scene: &Scene) -> Result<(), RecordError> {
        self.row(scene)?;
        if self.pl.record.frames {
            self.write_frame(scene)?;
        }
        self.mcap_particles(scene)
    }

    /// A series row now; the reading it was taken from.
    pub fn row(&mut self, scene: &Scene) -> Result<Reading, RecordError> {
        series::record_row(
            scene,
            &self.table,
            &mut self.log,
            &mut self.mcap,
            &self.names,
        )
    }

    /// The events of the step just taken (cracks also go to the MCAP stream).
    pub fn events(&mut self, step: u64, events: &[Event]) -> Result<(), RecordError> {
        if events.is_empty() {
            return Ok(());
        }
        self.log.events.extend_from_slice(events);
        if let Some(m) = &mut self.mcap {
            let cracks: Vec<&Event> = events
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
                m.cracks(step, &pairs, &lines)?;
            }
        }
        Ok(())
    }

    /// A frame now (when the run records frames), with the MCAP stream's particles.
    pub fn frame(&mut self, scene: &Scene) -> Result<(), RecordError> {
        if !self.pl.record.frames {
            return Ok(());
        }
        self.write_frame(scene)?;
        self.mcap_particles(scene)?;
        self.room.frame_written(self.paths);
        Ok(())
    }

    fn write_frame(&mut self, scene: &Scene) -> Result<(), RecordError> {
        self.room.check(self.paths)?;
        self.file
            .append_frame(scene.step, scene.time, &frame_state(&scene.particles))?;
        if self.pl.record.interactions {
            self.file
                .append_interactions(&frames::interactions(scene))?;
        }
        self.frame_steps.push(scene.step);
        if let Some(f) = &scene.flow {
            self.file
                .append_flow(scene.step, &f.frame(&scene.particles))?;
        }
        Ok(())
    }

    fn mcap_particles(&mut self, scene: &Scene) -> Result<(), RecordError> {
        if let Some(m) = &mut self.mcap {
            m.particles(
                scene.step,
                scene.time,
                &scene.particles.pos,
                &scene.particles.radius,
            )?;
        }
        Ok(())
    }

    /// The run's state now, for a checkpoint.
    fn capture(&self, scene: &Scene) -> checkpoint_data::Checkpoint {
        checkpoint::capture(
            scene,
            &self.log,
            self.cols.len(),
            &self.frame_steps,
            &self.key,
        )
    }

    /// A checkpoint now, with the tables it counts.
    pub fn checkpoint(&mut self, scene: &Scene) -> Result<(), RecordError> {
        // The frames the checkpoint counts must be on disk before it is: a kill after this point
        // must not leave them only in HDF5's chunk cache.
        self.file.flush()?;
        self.room.check(self.paths)?;
        let cp = self.capture(scene);
        h5::write_checkpoint_file(&self.paths.checkpoint, &cp, self.prov)?;
        self.room.checkpoint_written(self.paths);
        Ok(write_tables(
            self.paths, &self.cols, &self.log, scene.dt, self.prov,
        )?)
    }

    /// Close the archives, whatever happened: the bonds, the tables, the results (with `error`
    /// when the run stopped with one), the final checkpoint of a finished run, run.xdmf.
    pub fn finish(
        mut self,
        scene: &Scene,
        stop: Option<&Stop>,
        error: Option<String>,
        wall: f64,
    ) -> Result<Summary, RecordError> {
        let pl: &Pipeline = self.pl;
        if let Some(b) = &scene.bonds {
            self.file.write_bonds(&BondTable {
                i: &b.i,
                j: &b.j,
                broken_step: b.state.iter().map(|s| s.broken_step).collect(),
            })?;
        }
        write_tables(self.paths, &self.cols, &self.log, scene.dt, self.prov)?;
        let mut summary = results::summarize(self.pl, scene, &self.log, &self.cols, stop, wall);
        let finished = error.is_none();
        if let Some(e) = error {
            // A run stopped by the guard says why in its results too (stop_reason stays empty:
            // the run did not finish).
            summary.texts.push(("error", e));
        }
        self.file.write_results(&summary.numbers, &summary.texts)?;
        if let Some(m) = self.mcap.take() {
            m.finish()?;
        }
        if finished {
            let cp = self.capture(scene);
            self.file.write_checkpoint(&cp)?;
        }
        self.file.flush()?;
        if finished {
            let _ = std::fs::remove_file(&self.paths.checkpoint);
        }
        // run.xdmf describes the frames run.h5 holds now (read back once the writer is closed).
        let dir = self.paths.dir.clone();
        drop(self);
        if pl.record.frames {
            crate::archive::xdmf::write(&dir)?;
        }
        Ok(summary)
    }
}

fn write_tables(
    paths: &RunPaths,
    cols: &[Column],
    log: &Log,
    dt: f64,
    prov: &Provenance,
) -> Result<(), ArchiveError> {
    let mut events: Vec<&Event> = log.events.iter().collect();
    events.sort_by_key(|a| (a.step, a.kind, a.i, a.j));
    let rows: Vec<EventRow> = events
        .iter()
        .map(|e| EventRow {
            step: e.step,
            kind: e.kind.name(),
            x: e.x,
            y: e.y,
            energy: e.energy,
            i: e.i,
            j: e.j,
            sigma: e.sigma,
            tau: e.tau,
            angle: e.angle,
        })
        .collect();
    tables::write_events(&paths.events, &rows, dt, prov)?;
    tables::write_series(&paths.series, cols, &log.rows, &log.steps, dt, prov)
}

/// The particles as `run.h5` stores them once.
fn particle_table(p: &Particles) -> ParticleTable<'_> {
    ParticleTable {
        id: p.id.iter().map(|i| i.0).collect(),
        radius: &p.radius,
        mass: &p.mass,
        group: &p.group,
    }
}

/// The particles' state in one frame.
fn frame_state(p: &Particles) -> FrameState<'_> {
    FrameState {
        position: &p.pos,
        rotation: &p.rot,
        velocity: &p.vel,
        angular_velocity: &p.omega,
    }
}
