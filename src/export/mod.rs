//! `dempipe export`: a run's frames in the formats particle viewers read natively. Reads the
//! archive only (like `analyse`), never the simulation.
//!
//! - `lammps-dump`: LAMMPS text dump (`run.lammpstrj`), read by OVITO, VMD, ASE and LAMMPS's own
//!   `read_dump`;
//! - `xdmf`: (re)writes `run.xdmf` beside `run.h5` (`archive::xdmf`; a run writes it itself when
//!   it ends or stops).

pub mod lammps;

use crate::archive::ArchiveError;
use std::path::Path;

/// Frames chosen by `--frames`: `all`, `last`, indices `K`, ranges `A:B` (B excluded, either end
/// may be left out) and `A:B:S`, separated by commas; in the order given.
pub fn select_frames(spec: &str, count: usize, path: &Path) -> Result<Vec<usize>, ArchiveError> {
    let bad = |message: String| ArchiveError::Format {
        path: path.to_path_buf(),
        message,
    };
    let index = |s: &str, what: &str| -> Result<usize, ArchiveError> {
        s.trim().parse::<usize>().map_err(|_| {
            bad(format!(
                "--frames: '{s}' is not a frame {what} (a whole number from 0)"
            ))
        })
    };
    let mut out = Vec::new();
    for part in spec.split(',').map(str::trim) {
        match part {
            "all" => out.extend(0..count),
            "last" if count > 0 => out.push(count - 1),
            "last" => {}
            _ if part.contains(':') => {
                let f: Vec<&str> = part.split(':').collect();
                if f.len() > 3 {
                    return Err(bad(format!("--frames: '{part}' is not A:B or A:B:S")));
                }
                let a = if f[0].trim().is_empty() {
                    0
                } else {
                    index(f[0], "index")?
                };
                let b = if f[1].trim().is_empty() {
                    count
                } else {
                    index(f[1], "index")?
                };
                let s = match f.get(2) {
                    Some(s) if !s.trim().is_empty() => index(s, "stride")?,
                    _ => 1,
                };
                if s == 0 {
                    return Err(bad(format!("--frames: '{part}' has stride 0")));
                }
                out.extend((a..b.min(count)).step_by(s));
            }
            _ => {
                let k = index(part, "index")?;
                if k >= count {
                    return Err(bad(format!(
                        "--frames: frame {k} does not exist (the run has {count} frames, 0 to {})",
                        count.saturating_sub(1)
                    )));
                }
                out.push(k);
            }
        }
    }
    if out.is_empty() {
        return Err(bad(format!(
            "--frames '{spec}' selects no frame (the run has {count})"
        )));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_selections() {
        let p = Path::new("run.h5");
        assert_eq!(select_frames("all", 3, p).unwrap(), vec![0, 1, 2]);
        assert_eq!(select_frames("last", 3, p).unwrap(), vec![2]);
        assert_eq!(select_frames("0, 2", 3, p).unwrap(), vec![0, 2]);
        assert_eq!(select_frames("1:", 4, p).unwrap(), vec![1, 2, 3]);
        assert_eq!(select_frames("::2", 5, p).unwrap(), vec![0, 2, 4]);
        assert_eq!(select_frames(":10", 2, p).unwrap(), vec![0, 1]);
        let e = select_frames("7", 3, p).unwrap_err().to_string();
        assert!(
            e.contains("frame 7 does not exist (the run has 3 frames, 0 to 2)"),
            "{e}"
        );
        assert!(select_frames("x", 3, p)
            .unwrap_err()
            .to_string()
            .contains("'x'"));
        assert!(select_frames("::0", 3, p).is_err());
        assert!(select_frames("5:", 3, p).is_err());
    }
}
