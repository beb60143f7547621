//! LAMMPS text dump of a run's frames (`ITEM: TIMESTEP` ... `ITEM: ATOMS`), the format OVITO
//! and many other tools read natively. Columns: `id type x y z radius mass rotation`, then
//! `vx vy vz omegaz` when the run recorded velocities. LAMMPS numbers atoms and types from 1, so
//! `id` is the particle id + 1 and `type` the particle group + 1; z is 0 (2D) and the box spans
//! the frame's particles (non-periodic, `ff ff pp`). Numbers are written in Rust's shortest
//! round-trip form, so a reader gets the archive's f64 values exactly.

use crate::archive::{self, h5, ArchiveError};
use std::io::Write;
use std::path::Path;

/// What was written.
pub struct Written {
    pub frames: usize,
    pub particles: usize,
}

/// Write the chosen frames of `run_dir/run.h5` to `out` (through a temporary file and a rename).
pub fn write(run_dir: &Path, frames: &str, out: &Path) -> Result<Written, ArchiveError> {
    let path = run_dir.join("run.h5");
    let e = ArchiveError::h5(&path);
    let f = h5::open_checked(&path, "dempipe.run")?;
    let p = f.group("particles").map_err(&e)?;
    let id: Vec<u32> = p.dataset("id").and_then(|d| d.read_raw()).map_err(&e)?;
    let radius: Vec<f64> = p.dataset("radius").and_then(|d| d.read_raw()).map_err(&e)?;
    let mass: Vec<f64> = p.dataset("mass").and_then(|d| d.read_raw()).map_err(&e)?;
    let group: Vec<u8> = p.dataset("group").and_then(|d| d.read_raw()).map_err(&e)?;
    let fr = f.group("frames").map_err(|_| ArchiveError::Format {
        path: path.clone(),
        message: "the run recorded no frames (record.frame_every: 0); nothing to export".into(),
    })?;
    let step: Vec<u64> = fr.dataset("step").and_then(|d| d.read_raw()).map_err(&e)?;
    let chosen = super::select_frames(frames, step.len(), &path)?;
    let velocities = fr.link_exists("velocity");
    let n = id.len();
    let frame = |name: &str, k: usize, cols: usize| -> Result<Vec<f64>, ArchiveError> {
        let ds = fr.dataset(name).map_err(&e)?;
        let v: Vec<f64> = if cols == 0 {
            ds.read_slice_1d::<f64, _>(ndarray::s![k, ..])
                .map_err(&e)?
                .to_vec()
        } else {
            ds.read_slice_2d::<f64, _>(ndarray::s![k, .., ..])
                .map_err(&e)?
                .iter()
                .copied()
                .collect()
        };
        if v.len() != n * cols.max(1) {
            return Err(ArchiveError::Format {
                path: path.clone(),
                message: format!(
                    "/frames/{name} frame {k} holds {} values, {n} particles",
                    v.len()
                ),
            });
        }
        Ok(v)
    };
    archive::write_atomic(out, |tmp| {
        let io = ArchiveError::io(tmp);
        let file = std::fs::File::create(tmp).map_err(&io)?;
        let mut w = std::io::BufWriter::new(file);
        for &k in &chosen {
            let pos = frame("position", k, 2)?;
            let rot = frame("rotation", k, 0)?;
            let vel = if velocities {
                Some((frame("velocity", k, 2)?, frame("angular_velocity", k, 0)?))
            } else {
                None
            };
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            let mut rmax: f64 = 0.0;
            for q in 0..n {
                for a in 0..2 {
                    lo[a] = lo[a].min(pos[2 * q + a] - radius[q]);
                    hi[a] = hi[a].max(pos[2 * q + a] + radius[q]);
                }
                rmax = rmax.max(radius[q]);
            }
            writeln!(w, "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{n}", step[k]).map_err(&io)?;
            writeln!(w, "ITEM: BOX BOUNDS ff ff pp").map_err(&io)?;
            writeln!(
                w,
                "{} {}\n{} {}\n{} {}",
                lo[0], hi[0], lo[1], hi[1], -rmax, rmax
            )
            .map_err(&io)?;
            let extra = if velocities { " vx vy vz omegaz" } else { "" };
            writeln!(w, "ITEM: ATOMS id type x y z radius mass rotation{extra}").map_err(&io)?;
            for q in 0..n {
                write!(
                    w,
                    "{} {} {} {} 0 {} {} {}",
                    id[q] as u64 + 1,
                    group[q] as u32 + 1,
                    pos[2 * q],
                    pos[2 * q + 1],
                    radius[q],
                    mass[q],
                    rot[q]
                )
                .map_err(&io)?;
                if let Some((v, om)) = &vel {
                    write!(w, " {} {} 0 {}", v[2 * q], v[2 * q + 1], om[q]).map_err(&io)?;
                }
                writeln!(w).map_err(&io)?;
            }
        }
        w.flush().map_err(&io)
    })?;
    Ok(Written {
        frames: chosen.len(),
        particles: n,
    })
}
