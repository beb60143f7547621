//! HDF5 archives: `pack.h5` (the packing) and `run.h5` (static particle data, frames appended and
//! flushed as they are recorded, bonds with `broken_step`, results, final checkpoint), plus the
//! checkpoint file that `run --resume` continues from.

use super::checkpoint::{columns, Checkpoint, RunScalars, CHECKPOINT_FORMAT};
use super::{check_version, ArchiveError, Provenance, SCHEMA_VERSION};
use hdf5::types::VarLenUnicode;
use hdf5::{File, Group, H5Type, Location};
use ndarray::{Array2, Array3};
use std::path::{Path, PathBuf};

type R<T> = Result<T, ArchiveError>;

pub(crate) fn vlu(s: &str) -> VarLenUnicode {
    // Only NUL bytes are refused; pipeline text never carries them.
    s.replace('\0', " ").parse().unwrap_or_default()
}

pub fn str_attr(loc: &Location, name: &str, value: &str) -> hdf5::Result<()> {
    loc.new_attr::<VarLenUnicode>()
        .create(name)?
        .write_scalar(&vlu(value))
}

pub fn num_attr<T: H5Type + Copy>(loc: &Location, name: &str, value: T) -> hdf5::Result<()> {
    loc.new_attr::<T>().create(name)?.write_scalar(&value)
}

pub fn read_str_attr(loc: &Location, name: &str) -> hdf5::Result<String> {
    text(&loc.attr(name)?.read_scalar::<VarLenUnicode>()?)
        .map_err(|m| hdf5::Error::from(format!("attribute {name}: {m}").as_str()))
}

/// The text of a string read from a file, checked: `VarLenUnicode::as_str` trusts the file to
/// hold UTF-8 (a damaged file gave the YAML parser an invalid `str`, found by fuzzing).
pub fn text(s: &VarLenUnicode) -> Result<String, String> {
    std::str::from_utf8(s.as_bytes())
        .map(str::to_string)
        .map_err(|e| format!("not UTF-8 text ({e})"))
}

pub(crate) fn annotate(ds: &hdf5::Dataset, units: &str, description: &str) -> hdf5::Result<()> {
    str_attr(ds, "units", units)?;
    str_attr(ds, "description", description)
}

pub(crate) fn write_provenance(file: &File, p: &Provenance) -> hdf5::Result<()> {
    str_attr(file, "schema", p.schema)?;
    str_attr(file, "schema_version", SCHEMA_VERSION)?;
    str_attr(file, "dempipe_version", super::DEMPIPE_VERSION)?;
    str_attr(file, "pipeline_yaml", &p.pipeline_yaml)?;
    str_attr(file, "pipeline_sha256", &p.pipeline_sha256)?;
    num_attr(file, "seed", p.seed)?;
    str_attr(file, "created_utc", &p.created_utc)?;
    str_attr(file, "inputs_sha256", &p.inputs_json())?;
    str_attr(file, "config_sha256", &p.config_sha256)
}

pub(crate) fn vec1<T: H5Type>(
    g: &Group,
    name: &str,
    data: &[T],
    units: &str,
    desc: &str,
) -> hdf5::Result<()> {
    let ds = g.new_dataset_builder().with_data(data).create(name)?;
    annotate(&ds, units, desc)
}

fn vec2<T: H5Type + Copy>(
    g: &Group,
    name: &str,
    data: &[[T; 2]],
    units: &str,
    desc: &str,
) -> hdf5::Result<()> {
    let flat: Vec<T> = data.iter().flat_map(|x| [x[0], x[1]]).collect();
    let arr = Array2::from_shape_vec((data.len(), 2), flat).expect("shape");
    let ds = g.new_dataset_builder().with_data(&arr).create(name)?;
    annotate(&ds, units, desc)
}

fn read_vec2(g: &Group, name: &str) -> hdf5::Result<Vec<[f64; 2]>> {
    let a: Array2<f64> = g.dataset(name)?.read_2d()?;
    Ok(a.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

/// Specimen description stored with the packing.
#[derive(Debug, Clone)]
pub struct SpecimenInfo {
    pub shape: String,
    pub width: f64,
    pub height: f64,
    pub rmin: f64,
    pub rmax: f64,
    /// Fill order of the advancing front (`specimen.fill`).
    pub fill: String,
}

/// A packing as `pack.h5` stores it: the particles and their touching pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct PackRecord {
    /// [m].
    pub radius: Vec<f64>,
    /// [m].
    pub position: Vec<[f64; 2]>,
    pub group: Vec<u8>,
    /// Touching pairs (i < j).
    pub bonds: Vec<[u32; 2]>,
    /// [1].
    pub porosity: f64,
    pub mean_coordination: f64,
}

/// What `pack.h5` also reports of a packing (computed by the packing stage from the record).
#[derive(Debug, Clone, PartialEq)]
pub struct PackMeasures<'a> {
    pub min_coordination: u32,
    /// Fabric tensor (xx, yy, xy) of the pairs, their count and the 15-degree rose.
    pub fabric_phi: [f64; 3],
    pub fabric_pairs: usize,
    pub fabric_rose: &'a [f64],
}

/// Write `pack.h5` atomically.
pub fn write_pack(
    path: &Path,
    pack: &PackRecord,
    measures: &PackMeasures,
    spec: &SpecimenInfo,
    prov: &Provenance,
) -> R<()> {
    super::write_atomic(path, |tmp| {
        let e = ArchiveError::h5(path);
        let f = File::create(tmp).map_err(&e)?;
        write_provenance(&f, prov).map_err(&e)?;
        let g = f.create_group("particles").map_err(&e)?;
        vec1(&g, "radius", &pack.radius, "m", "Particle radius").map_err(&e)?;
        vec1(
            &g,
            "group",
            &pack.group,
            "1",
            "0 interior, 1 boundary, 2 borehole lining",
        )
        .map_err(&e)?;
        vec2(&g, "position", &pack.position, "m", "Particle centre").map_err(&e)?;
        let b = f.create_group("bonds").map_err(&e)?;
        let bi: Vec<u32> = pack.bonds.iter().map(|p| p[0]).collect();
        let bj: Vec<u32> = pack.bonds.iter().map(|p| p[1]).collect();
        vec1(&b, "i", &bi, "1", "First particle of a touching pair").map_err(&e)?;
        vec1(&b, "j", &bj, "1", "Second particle of a touching pair").map_err(&e)?;
        let s = f.create_group("specimen").map_err(&e)?;
        str_attr(&s, "shape", &spec.shape).map_err(&e)?;
        num_attr(&s, "width", spec.width).map_err(&e)?;
        num_attr(&s, "height", spec.height).map_err(&e)?;
        num_attr(&s, "porosity", pack.porosity).map_err(&e)?;
        num_attr(&s, "rmin", spec.rmin).map_err(&e)?;
        num_attr(&s, "rmax", spec.rmax).map_err(&e)?;
        num_attr(&s, "n", pack.radius.len() as u64).map_err(&e)?;
        num_attr(&s, "mean_coordination", pack.mean_coordination).map_err(&e)?;
        num_attr(&s, "min_coordination", measures.min_coordination as u64).map_err(&e)?;
        str_attr(&s, "fill", &spec.fill).map_err(&e)?;
        let fb = f.create_group("fabric").map_err(&e)?;
        num_attr(&fb, "phi_xx", measures.fabric_phi[0]).map_err(&e)?;
        num_attr(&fb, "phi_yy", measures.fabric_phi[1]).map_err(&e)?;
        num_attr(&fb, "phi_xy", measures.fabric_phi[2]).map_err(&e)?;
        num_attr(&fb, "pairs", measures.fabric_pairs as u64).map_err(&e)?;
        vec1(
            &fb,
            "rose",
            measures.fabric_rose,
            "1",
            "Bonds per 15-degree direction bin over [0, 180) deg from +x, over the mean per bin",
        )
        .map_err(&e)?;
        f.flush().map_err(&e)?;
        Ok(())
    })
}

/// Open an HDF5 file for reading, after checking that the HDF5 library can read it without
/// looping for ever (`heap_check`). Every reader of an existing file opens it here.
pub fn open_read(path: &Path) -> R<File> {
    super::heap_check::check(path)?;
    File::open(path).map_err(ArchiveError::h5(path))
}

/// Open an archive file and check its schema and version.
pub fn open_checked(path: &Path, schema: &str) -> R<File> {
    let e = ArchiveError::h5(path);
    let f = open_read(path)?;
    let found = read_str_attr(&f, "schema").map_err(&e)?;
    if found != schema {
        return Err(ArchiveError::Format {
            path: path.into(),
            message: format!("is a '{found}' file, expected '{schema}'"),
        });
    }
    check_version(path, &read_str_attr(&f, "schema_version").map_err(&e)?)?;
    Ok(f)
}

/// Read `pack.h5`: the packing and the config hash it was made with.
pub fn read_pack(path: &Path) -> R<(PackRecord, String)> {
    let f = open_checked(path, "dempipe.pack")?;
    let e = ArchiveError::h5(path);
    let g = f.group("particles").map_err(&e)?;
    let radius: Vec<f64> = g.dataset("radius").and_then(|d| d.read_raw()).map_err(&e)?;
    let group: Vec<u8> = g.dataset("group").and_then(|d| d.read_raw()).map_err(&e)?;
    let position = read_vec2(&g, "position").map_err(&e)?;
    let b = f.group("bonds").map_err(&e)?;
    let bi: Vec<u32> = b.dataset("i").and_then(|d| d.read_raw()).map_err(&e)?;
    let bj: Vec<u32> = b.dataset("j").and_then(|d| d.read_raw()).map_err(&e)?;
    let s = f.group("specimen").map_err(&e)?;
    let scalar = |name: &str| s.attr(name).and_then(|a| a.read_scalar::<f64>());
    let porosity = scalar("porosity").map_err(&e)?;
    let mean_coordination = scalar("mean_coordination").map_err(&e)?;
    let config = read_str_attr(&f, "config_sha256").map_err(&e)?;
    let bonds: Vec<[u32; 2]> = bi.iter().zip(&bj).map(|(&i, &j)| [i, j]).collect();
    let pack = PackRecord {
        radius,
        position,
        group,
        bonds,
        porosity,
        mean_coordination,
    };
    Ok((pack, config))
}

/// Read one string attribute of a file's root (for staleness checks and inspect).
pub fn root_attr(path: &Path, name: &str) -> R<String> {
    let f = open_read(path)?;
    read_str_attr(&f, name).map_err(ArchiveError::h5(path))
}

/// One string attribute of a run file's `/results` (present once the run has finished).
pub fn results_text(path: &Path, name: &str) -> R<String> {
    let f = open_read(path)?;
    let g = f.group("results").map_err(ArchiveError::h5(path))?;
    read_str_attr(&g, name).map_err(ArchiveError::h5(path))
}

/// The numeric attributes of a run file's `/results`, by name.
pub fn results_numbers(path: &Path) -> R<std::collections::BTreeMap<String, f64>> {
    let e = ArchiveError::h5(path);
    let f = open_read(path)?;
    let g = f.group("results").map_err(&e)?;
    let mut out = std::collections::BTreeMap::new();
    for name in g.attr_names().map_err(&e)? {
        if let Ok(v) = g.attr(&name).and_then(|a| a.read_scalar::<f64>()) {
            out.insert(name, v);
        }
    }
    Ok(out)
}

/// What `run.h5` stores once of the particles: what no frame changes.
pub struct ParticleTable<'a> {
    /// Stable ids (index in pack.h5).
    pub id: Vec<u32>,
    /// [m].
    pub radius: &'a [f64],
    /// Per metre of thickness [kg/m].
    pub mass: &'a [f64],
    pub group: &'a [u8],
}

/// One frame of the particles.
pub struct FrameState<'a> {
    /// [m].
    pub position: &'a [[f64; 2]],
    /// [rad].
    pub rotation: &'a [f64],
    /// [m/s].
    pub velocity: &'a [[f64; 2]],
    /// [rad/s].
    pub angular_velocity: &'a [f64],
}

/// The bonds as `run.h5` stores them at the end of a run.
pub struct BondTable<'a> {
    pub i: &'a [u32],
    pub j: &'a [u32],
    /// Step each broke at, -1 if intact.
    pub broken_step: Vec<i64>,
}

/// `run.h5`, open for appending frames.
pub struct RunFile {
    pub path: PathBuf,
    file: File,
    n: usize,
    frames: usize,
    velocities: bool,
    /// Whether `/frames/interactions` is written (record.interactions).
    interactions: bool,
}

impl RunFile {
    /// Create `run.h5` (to be renamed into place by the caller when the run ends).
    pub fn create(
        path: &Path,
        prov: &Provenance,
        p: &ParticleTable,
        frames: bool,
        velocities: bool,
    ) -> R<RunFile> {
        let e = ArchiveError::h5(path);
        let file = File::create(path).map_err(&e)?;
        write_provenance(&file, prov).map_err(&e)?;
        let g = file.create_group("particles").map_err(&e)?;
        vec1(
            &g,
            "id",
            &p.id,
            "1",
            "Stable particle id (index in pack.h5)",
        )
        .map_err(&e)?;
        vec1(&g, "radius", p.radius, "m", "Particle radius").map_err(&e)?;
        vec1(
            &g,
            "mass",
            p.mass,
            "kg",
            "Particle mass per metre of thickness",
        )
        .map_err(&e)?;
        vec1(
            &g,
            "group",
            p.group,
            "1",
            "0 interior, 1 boundary, 2 lining, 3 bottom grip, 4 top grip",
        )
        .map_err(&e)?;
        let n = p.id.len();
        if frames {
            let fr = file.create_group("frames").map_err(&e)?;
            // One frame per chunk: a frame written later never rewrites an earlier one.
            let chunk_f = 1;
            let mk1 = |name: &str, units: &str, desc: &str, is_u64: bool| -> hdf5::Result<()> {
                let ds = if is_u64 {
                    fr.new_dataset::<u64>()
                        .chunk((64,))
                        .shape((0..,))
                        .create(name)?
                } else {
                    fr.new_dataset::<f64>()
                        .chunk((64,))
                        .shape((0..,))
                        .create(name)?
                };
                annotate(&ds, units, desc)
            };
            mk1("step", "1", "Step of the frame", true).map_err(&e)?;
            mk1("time", "s", "Simulated time of the frame", false).map_err(&e)?;
            let mk = |name: &str, cols: usize, units: &str, desc: &str| -> hdf5::Result<()> {
                let ds = if cols == 0 {
                    fr.new_dataset::<f64>()
                        .chunk((chunk_f, n))
                        .shape((0.., n))
                        .deflate(4)
                        .create(name)?
                } else {
                    fr.new_dataset::<f64>()
                        .chunk((chunk_f, n, cols))
                        .shape((0.., n, cols))
                        .deflate(4)
                        .create(name)?
                };
                annotate(&ds, units, desc)
            };
            mk("position", 2, "m", "Particle centres").map_err(&e)?;
            mk("rotation", 0, "rad", "Particle rotation angle").map_err(&e)?;
            if velocities {
                mk("velocity", 2, "m/s", "Particle velocity (half step)").map_err(&e)?;
                mk(
                    "angular_velocity",
                    0,
                    "rad/s",
                    "Particle angular velocity (half step)",
                )
                .map_err(&e)?;
            }
        }
        file.flush().map_err(&e)?;
        Ok(RunFile {
            path: path.into(),
            file,
            n,
            frames: 0,
            velocities,
            interactions: false,
        })
    }

    /// Continue an interrupted run: write a fresh `run.h5` holding the old file's first frames
    /// (those recorded up to the checkpoint, with their steps from the checkpoint) and replace the
    /// old one. The old file is only read, so a frame cut off by the interruption cannot spoil the
    /// frames before it (each frame is its own chunk).
    #[allow(clippy::too_many_arguments)]
    pub fn rebuild(
        path: &Path,
        prov: &Provenance,
        p: &ParticleTable,
        frame_steps: &[u64],
        dt: f64,
        frames: bool,
        velocities: bool,
        interactions: bool,
        flow: bool,
    ) -> R<RunFile> {
        let tmp = super::tmp_path(path);
        let _ = std::fs::remove_file(&tmp);
        let mut new = RunFile::create(&tmp, prov, p, frames, velocities)?;
        if frames && !frame_steps.is_empty() {
            let e = ArchiveError::h5(path);
            let old = open_read(path)?;
            let fr = old.group("frames").map_err(&e)?;
            let damaged = |k: usize, err: hdf5::Error| {
                ArchiveError::Format {
                path: path.into(),
                message: format!("frame {k} before the checkpoint cannot be read ({err}); run again without --resume"),
            }
            };
            let read2 = |name: &str, k: usize| -> hdf5::Result<Vec<[f64; 2]>> {
                let a: Array3<f64> = fr.dataset(name)?.read_slice((k..k + 1, .., ..))?;
                Ok(a.as_slice()
                    .unwrap_or(&[])
                    .chunks_exact(2)
                    .map(|c| [c[0], c[1]])
                    .collect())
            };
            let read1 = |name: &str, k: usize| -> hdf5::Result<Vec<f64>> {
                let a: Array2<f64> = fr.dataset(name)?.read_slice((k..k + 1, ..))?;
                Ok(a.iter().copied().collect())
            };
            for (k, &step) in frame_steps.iter().enumerate() {
                let pos = read2("position", k).map_err(|x| damaged(k, x))?;
                let rot = read1("rotation", k).map_err(|x| damaged(k, x))?;
                let (vel, omega) = if velocities {
                    (
                        read2("velocity", k).map_err(|x| damaged(k, x))?,
                        read1("angular_velocity", k).map_err(|x| damaged(k, x))?,
                    )
                } else {
                    (Vec::new(), Vec::new())
                };
                new.append_raw(step, step as f64 * dt, &pos, &rot, &vel, &omega)?;
            }
            if interactions {
                new.enable_interactions()?;
                let have = fr.group("interactions").is_ok();
                for k in 0..frame_steps.len() {
                    let it = if have {
                        read_interactions(path, k).map_err(|x| match x {
                            ArchiveError::Hdf5 { error, .. } => damaged(k, error),
                            other => other,
                        })?
                    } else {
                        FrameInteractions::default()
                    };
                    new.append_interactions(&it)?;
                }
            }
        } else if interactions && frames {
            new.enable_interactions()?;
        }
        if flow && frames {
            new.create_flow()?;
            if !frame_steps.is_empty() {
                let old = open_read(path)?;
                new.copy_flow(&old, frame_steps.len())
                    .map_err(|x| ArchiveError::Format {
                        path: path.into(),
                        message: format!("flow frames before the checkpoint cannot be read ({x}); run again without --resume"),
                    })?;
            }
        }
        std::fs::rename(&tmp, path).map_err(ArchiveError::io(path))?;
        new.path = path.into();
        Ok(new)
    }

    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Create `/frames/interactions`: per frame the bond and contact forces, in CSR form
    /// (`count[F]`, then `i`, `j`, `bonded`, `force[M, 2]` appended frame after frame).
    pub fn enable_interactions(&mut self) -> R<()> {
        let e = ArchiveError::h5(&self.path);
        let fr = self.file.group("frames").map_err(&e)?;
        let g = fr.create_group("interactions").map_err(&e)?;
        str_attr(
            &g,
            "description",
            "Bond and contact forces per frame; frame k holds rows sum(count[..k]) .. sum(count[..=k]). Wall contacts are not included.",
        )
        .map_err(&e)?;
        let ds = g
            .new_dataset::<u64>()
            .chunk((64,))
            .shape((0..,))
            .create("count")
            .map_err(&e)?;
        annotate(&ds, "1", "Interactions stored for each frame").map_err(&e)?;
        // Uncompressed: a chunk holds rows of several frames and is rewritten as frames are
        // appended; a compressed chunk moves when it grows, and a run killed before the next
        // flush would leave the file pointing at the old place (frames already flushed lost).
        // An uncompressed chunk is rewritten where it is, with the earlier rows unchanged.
        let rows = 4096;
        let ds = g
            .new_dataset::<u32>()
            .chunk((rows,))
            .shape((0..,))
            .create("i")
            .map_err(&e)?;
        annotate(&ds, "1", "First particle (storage index = id)").map_err(&e)?;
        let ds = g
            .new_dataset::<u32>()
            .chunk((rows,))
            .shape((0..,))
            .create("j")
            .map_err(&e)?;
        annotate(&ds, "1", "Second particle").map_err(&e)?;
        let ds = g
            .new_dataset::<u8>()
            .chunk((rows,))
            .shape((0..,))
            .create("bonded")
            .map_err(&e)?;
        annotate(&ds, "1", "1 for an intact bond, 0 for an unbonded contact").map_err(&e)?;
        let ds = g
            .new_dataset::<f64>()
            .chunk((rows, 2))
            .shape((0.., 2))
            .create("force")
            .map_err(&e)?;
        annotate(
            &ds,
            "N/m",
            "Force on particle i from j (fx, fy), dashpot included; j receives the opposite",
        )
        .map_err(&e)?;
        self.interactions = true;
        Ok(())
    }

    /// Append the interactions of the frame just appended (no-op unless enabled).
    pub fn append_interactions(&mut self, it: &FrameInteractions) -> R<()> {
        if !self.interactions {
            return Ok(());
        }
        let e = ArchiveError::h5(&self.path);
        let g = self.file.group("frames/interactions").map_err(&e)?;
        let count = g.dataset("count").map_err(&e)?;
        let f = count.size();
        let m0: u64 = if f == 0 {
            0
        } else {
            count.read_raw::<u64>().map_err(&e)?.iter().sum()
        };
        let (m0, m) = (m0 as usize, it.i.len());
        count.resize((f + 1,)).map_err(&e)?;
        count.write_slice(&[m as u64], f..f + 1).map_err(&e)?;
        let put = |name: &str| -> hdf5::Result<hdf5::Dataset> {
            let ds = g.dataset(name)?;
            ds.resize((m0 + m,))?;
            Ok(ds)
        };
        if m > 0 {
            put("i")
                .and_then(|d| d.write_slice(&it.i, m0..m0 + m))
                .map_err(&e)?;
            put("j")
                .and_then(|d| d.write_slice(&it.j, m0..m0 + m))
                .map_err(&e)?;
            put("bonded")
                .and_then(|d| d.write_slice(&it.bonded, m0..m0 + m))
                .map_err(&e)?;
            let ds = g.dataset("force").map_err(&e)?;
            ds.resize((m0 + m, 2)).map_err(&e)?;
            let flat: Vec<f64> = it.force.iter().flat_map(|x| [x[0], x[1]]).collect();
            let a = Array2::from_shape_vec((m, 2), flat).expect("shape");
            ds.write_slice(&a, (m0..m0 + m, ..)).map_err(&e)?;
        }
        self.file.flush().map_err(&e)
    }

    /// Create the `/flow` group (fluid scenes only): per-frame network states, concatenated over
    /// frames, with CSR offsets per frame (`frame_*_offset[k]..frame_*_offset[k+1]`).
    pub fn create_flow(&mut self) -> R<()> {
        let e = ArchiveError::h5(&self.path);
        let g = self.file.create_group("flow").map_err(&e)?;
        str_attr(
            &g,
            "layout",
            "frame k: domains frame_domain_offset[k]..[k+1] (domain/*), their bounding particles \
             frame_vertex_offset[k]..[k+1] (domain/vertices, split by domain/vertex_count), \
             channels frame_channel_offset[k]..[k+1] (channel/*)",
        )
        .map_err(&e)?;
        // Uncompressed for the reason given in `enable_interactions`.
        let mk =
            |g: &hdf5::Group, name: &str, kind: u8, units: &str, desc: &str| -> hdf5::Result<()> {
                let ds = match kind {
                    0 => g
                        .new_dataset::<f64>()
                        .chunk(4096)
                        .shape((0..,))
                        .create(name)?,
                    1 => g
                        .new_dataset::<u32>()
                        .chunk(4096)
                        .shape((0..,))
                        .create(name)?,
                    _ => g
                        .new_dataset::<u64>()
                        .chunk(64)
                        .shape((0..,))
                        .create(name)?,
                };
                annotate(&ds, units, desc)
            };
        let run = || -> hdf5::Result<()> {
            mk(&g, "step", 2, "1", "Step of each flow frame")?;
            for (name, desc) in [
                (
                    "frame_domain_offset",
                    "Start of each frame's domains; one more entry than frames",
                ),
                (
                    "frame_vertex_offset",
                    "Start of each frame's domain vertices",
                ),
                ("frame_channel_offset", "Start of each frame's channels"),
            ] {
                let ds = g
                    .new_dataset::<u64>()
                    .chunk(64)
                    .shape((1..,))
                    .create(name)?;
                ds.write_slice(&[0u64], 0..1)?;
                annotate(&ds, "1", desc)?;
            }
            let d = g.create_group("domain")?;
            mk(&d, "pressure", 0, "Pa", "Fluid pressure of the domain")?;
            mk(
                &d,
                "saturation",
                0,
                "1",
                "Saturation Vf/(po V) (eq 5.10; 1 for held domains)",
            )?;
            mk(
                &d,
                "volume",
                0,
                "m2",
                "Apparent domain volume V per metre of thickness",
            )?;
            let c = d
                .new_dataset::<f64>()
                .chunk((4096, 2))
                .shape((0.., 2))
                .create("centroid")?;
            annotate(
                &c,
                "m",
                "Domain centroid: mean centre of its bounding particles (x, y)",
            )?;
            mk(
                &d,
                "vertex_count",
                1,
                "1",
                "Number of particles bounding the domain",
            )?;
            mk(
                &d,
                "vertices",
                1,
                "1",
                "Particle ids bounding each domain (corners of its triangles)",
            )?;
            let c = g.create_group("channel")?;
            mk(&c, "i", 1, "1", "First particle id of the channel")?;
            mk(&c, "j", 1, "1", "Second particle id of the channel")?;
            mk(
                &c,
                "aperture",
                0,
                "m",
                "Channel aperture w (eq 5.3, or w0 + gap)",
            )?;
            mk(
                &c,
                "flow_rate",
                0,
                "m2/s",
                "Flow across the channel in the last step, per metre of thickness",
            )?;
            Ok(())
        };
        run().map_err(&e)?;
        self.file.flush().map_err(&e)
    }

    /// Append one network state and flush it.
    pub fn append_flow(&mut self, step: u64, fr: &super::frames::FlowFrame) -> R<()> {
        let e = ArchiveError::h5(&self.path);
        let g = self.file.group("flow").map_err(&e)?;
        let run = || -> hdf5::Result<()> {
            let d = g.group("domain")?;
            let nd = push(&d, "pressure", &fr.pressure)?;
            push(&d, "saturation", &fr.saturation)?;
            push(&d, "volume", &fr.volume)?;
            push2(&d, "centroid", &fr.centroid)?;
            push(&d, "vertex_count", &fr.vertex_count)?;
            let nv = push(&d, "vertices", &fr.vertices)?;
            let c = g.group("channel")?;
            let nc = push(&c, "i", &fr.channel_i)?;
            push(&c, "j", &fr.channel_j)?;
            push(&c, "aperture", &fr.aperture)?;
            push(&c, "flow_rate", &fr.flow_rate)?;
            // Offsets last: a frame cut off before this line is simply not there for readers.
            push(&g, "frame_domain_offset", &[nd])?;
            push(&g, "frame_vertex_offset", &[nv])?;
            push(&g, "frame_channel_offset", &[nc])?;
            push(&g, "step", &[step])?;
            Ok(())
        };
        run().map_err(&e)?;
        self.file.flush().map_err(&e)
    }

    /// Copy the first `k` flow frames of `old` (a resumed run keeps those before its checkpoint).
    fn copy_flow(&mut self, old: &File, k: usize) -> hdf5::Result<()> {
        let src = old.group("flow")?;
        let dst = self.file.group("flow")?;
        let offsets = |name: &str| -> hdf5::Result<Vec<u64>> {
            let v: Vec<u64> = src.dataset(name)?.read_raw()?;
            if v.len() < k + 1 {
                return Err(hdf5::Error::from(
                    format!(
                        "/flow/{name} holds {} frames, {k} expected",
                        v.len().saturating_sub(1)
                    )
                    .as_str(),
                ));
            }
            Ok(v[1..=k].to_vec())
        };
        let nd = offsets("frame_domain_offset")?;
        let nv = offsets("frame_vertex_offset")?;
        let nc = offsets("frame_channel_offset")?;
        let steps: Vec<u64> = src.dataset("step")?.read_slice_1d(0..k)?.to_vec();
        fn copy<T: H5Type + Copy>(s: &Group, d: &Group, name: &str, n: u64) -> hdf5::Result<()> {
            let v: Vec<T> = s.dataset(name)?.read_slice_1d(0..n as usize)?.to_vec();
            push(d, name, &v).map(|_| ())
        }
        let last = |v: &[u64]| v.last().copied().unwrap_or(0);
        let (sd, dd) = (src.group("domain")?, dst.group("domain")?);
        for name in ["pressure", "saturation", "volume"] {
            copy::<f64>(&sd, &dd, name, last(&nd))?;
        }
        let c: Vec<f64> = sd
            .dataset("centroid")?
            .read_slice_2d::<f64, _>(ndarray::s![0..last(&nd) as usize, ..])?
            .iter()
            .copied()
            .collect();
        let c: Vec<[f64; 2]> = c.chunks_exact(2).map(|x| [x[0], x[1]]).collect();
        push2(&dd, "centroid", &c)?;
        copy::<u32>(&sd, &dd, "vertex_count", last(&nd))?;
        copy::<u32>(&sd, &dd, "vertices", last(&nv))?;
        let (sc, dc) = (src.group("channel")?, dst.group("channel")?);
        copy::<u32>(&sc, &dc, "i", last(&nc))?;
        copy::<u32>(&sc, &dc, "j", last(&nc))?;
        copy::<f64>(&sc, &dc, "aperture", last(&nc))?;
        copy::<f64>(&sc, &dc, "flow_rate", last(&nc))?;
        push(&dst, "frame_domain_offset", &nd)?;
        push(&dst, "frame_vertex_offset", &nv)?;
        push(&dst, "frame_channel_offset", &nc)?;
        push(&dst, "step", &steps)?;
        Ok(())
    }

    /// Append one frame and flush it to disk.
    pub fn append_frame(&mut self, step: u64, time: f64, p: &FrameState) -> R<()> {
        self.append_raw(
            step,
            time,
            p.position,
            p.rotation,
            p.velocity,
            p.angular_velocity,
        )
    }

    fn append_raw(
        &mut self,
        step: u64,
        time: f64,
        pos: &[[f64; 2]],
        rot: &[f64],
        vel: &[[f64; 2]],
        omega: &[f64],
    ) -> R<()> {
        let e = ArchiveError::h5(&self.path);
        let fr = self.file.group("frames").map_err(&e)?;
        let f = self.frames;
        let n = self.n;
        let put1 = |name: &str| -> hdf5::Result<hdf5::Dataset> {
            let ds = fr.dataset(name)?;
            ds.resize((f + 1,))?;
            Ok(ds)
        };
        put1("step")
            .and_then(|d| d.write_slice(&[step], f..f + 1))
            .map_err(&e)?;
        put1("time")
            .and_then(|d| d.write_slice(&[time], f..f + 1))
            .map_err(&e)?;
        let put3 = |name: &str, data: &[[f64; 2]]| -> hdf5::Result<()> {
            let ds = fr.dataset(name)?;
            ds.resize((f + 1, n, 2))?;
            let flat: Vec<f64> = data.iter().flat_map(|x| [x[0], x[1]]).collect();
            let a = Array3::from_shape_vec((1, n, 2), flat).expect("shape");
            ds.write_slice(&a, (f..f + 1, .., ..))
        };
        let put2 = |name: &str, data: &[f64]| -> hdf5::Result<()> {
            let ds = fr.dataset(name)?;
            ds.resize((f + 1, n))?;
            let a = Array2::from_shape_vec((1, n), data.to_vec()).expect("shape");
            ds.write_slice(&a, (f..f + 1, ..))
        };
        put3("position", pos).map_err(&e)?;
        put2("rotation", rot).map_err(&e)?;
        if self.velocities {
            put3("velocity", vel).map_err(&e)?;
            put2("angular_velocity", omega).map_err(&e)?;
        }
        self.frames += 1;
        self.file.flush().map_err(&e)
    }

    /// Bonds with the step each broke at (-1 = intact).
    pub fn write_bonds(&self, bonds: &BondTable) -> R<()> {
        let e = ArchiveError::h5(&self.path);
        if let Ok(g) = self.file.group("bonds") {
            drop(g);
            self.file.unlink("bonds").map_err(&e)?;
        }
        let g = self.file.create_group("bonds").map_err(&e)?;
        vec1(
            &g,
            "i",
            bonds.i,
            "1",
            "First particle of the bond (storage index = id)",
        )
        .map_err(&e)?;
        vec1(&g, "j", bonds.j, "1", "Second particle of the bond").map_err(&e)?;
        let broken = &bonds.broken_step;
        vec1(
            &g,
            "broken_step",
            broken,
            "1",
            "Step at which the bond broke, -1 if intact",
        )
        .map_err(&e)?;
        // The bonds intact at any step are a prefix of this list (viewers read frame k's bonds
        // as its first rows; run.xdmf does).
        let mut order: Vec<usize> = (0..broken.len()).collect();
        order.sort_by_key(|&b| std::cmp::Reverse(if broken[b] < 0 { i64::MAX } else { broken[b] }));
        let pairs: Vec<[u32; 2]> = order.iter().map(|&b| [bonds.i[b], bonds.j[b]]).collect();
        vec2(
            &g,
            "by_break",
            &pairs,
            "1",
            "Bond particles (i, j) ordered intact first, then by the step they broke, latest \
             first: the bonds intact at a step are the first rows",
        )
        .map_err(&e)?;
        Ok(())
    }

    /// Scalar results as attributes of `/results` (numbers and strings).
    pub fn write_results(&self, nums: &[(&str, f64)], strs: &[(&str, String)]) -> R<()> {
        let e = ArchiveError::h5(&self.path);
        if self.file.group("results").is_ok() {
            self.file.unlink("results").map_err(&e)?;
        }
        let g = self.file.create_group("results").map_err(&e)?;
        for (k, v) in nums {
            num_attr(&g, k, *v).map_err(&e)?;
        }
        for (k, v) in strs {
            str_attr(&g, k, v).map_err(&e)?;
        }
        Ok(())
    }

    pub fn write_checkpoint(&self, cp: &Checkpoint) -> R<()> {
        let e = ArchiveError::h5(&self.path);
        if self.file.group("checkpoint").is_ok() {
            self.file.unlink("checkpoint").map_err(&e)?;
        }
        let g = self.file.create_group("checkpoint").map_err(&e)?;
        cp.write(&g).map_err(&e)?;
        self.file.flush().map_err(&e)
    }

    pub fn flush(&self) -> R<()> {
        self.file.flush().map_err(ArchiveError::h5(&self.path))
    }
}

/// Append to an extendable 1-D dataset; returns its new length.
fn push<T: H5Type + Copy>(g: &Group, name: &str, data: &[T]) -> hdf5::Result<u64> {
    let ds = g.dataset(name)?;
    let n = ds.shape()[0];
    let m = n + data.len();
    ds.resize((m,))?;
    if !data.is_empty() {
        ds.write_slice(data, n..m)?;
    }
    Ok(m as u64)
}

/// Append rows to an extendable `[rows, 2]` dataset; returns the new row count.
fn push2(g: &Group, name: &str, data: &[[f64; 2]]) -> hdf5::Result<u64> {
    let ds = g.dataset(name)?;
    let n = ds.shape()[0];
    let m = n + data.len();
    ds.resize((m, 2))?;
    if !data.is_empty() {
        let flat: Vec<f64> = data.iter().flat_map(|x| [x[0], x[1]]).collect();
        let arr = Array2::from_shape_vec((data.len(), 2), flat).expect("shape");
        ds.write_slice(&arr, (n..m, ..))?;
    }
    Ok(m as u64)
}

fn put<T: H5Type>(g: &Group, name: &str, data: &[T]) -> hdf5::Result<()> {
    g.new_dataset_builder()
        .with_data(data)
        .create(name)
        .map(|_| ())
}

fn put_rows<const K: usize>(g: &Group, name: &str, rows: &[[f64; K]]) -> hdf5::Result<()> {
    let flat: Vec<f64> = rows.iter().flat_map(|r| r.iter().copied()).collect();
    let a = Array2::from_shape_vec((rows.len(), K), flat).expect("shape");
    g.new_dataset_builder()
        .with_data(&a)
        .create(name)
        .map(|_| ())
}

/// A table whose columns are named in its `columns` attribute.
fn put_named<const K: usize>(
    g: &Group,
    name: &str,
    rows: &[[f64; K]],
    cols: &[&str; K],
) -> hdf5::Result<()> {
    put_rows(g, name, rows)?;
    let ds = g.dataset(name)?;
    str_attr(&ds, "columns", &cols.join(","))
}

/// A 1-D dataset whose entries are named in its `columns` attribute.
fn put_named_list<T: H5Type>(
    g: &Group,
    name: &str,
    values: &[T],
    cols: &[&str],
) -> hdf5::Result<()> {
    put(g, name, values)?;
    let ds = g.dataset(name)?;
    str_attr(&ds, "columns", &cols.join(","))
}

/// The columns a table was written with must be those this build reads.
fn check_columns(g: &Group, name: &str, cols: &[&str]) -> hdf5::Result<()> {
    let ds = g.dataset(name)?;
    let found = read_str_attr(&ds, "columns")?;
    if found != cols.join(",") {
        return Err(hdf5::Error::from(
            format!(
                "checkpoint table {name} has columns '{found}', this dempipe reads '{}'",
                cols.join(",")
            )
            .as_str(),
        ));
    }
    Ok(())
}

fn get_named<const K: usize>(
    g: &Group,
    name: &str,
    cols: &[&str; K],
) -> hdf5::Result<Vec<[f64; K]>> {
    check_columns(g, name, cols)?;
    get_rows(g, name)
}

fn get_named_list<T: H5Type>(g: &Group, name: &str, cols: &[&str]) -> hdf5::Result<Vec<T>> {
    check_columns(g, name, cols)?;
    get(g, name)
}

fn put_scalars(g: &Group, named: &[(&'static str, f64)]) -> hdf5::Result<()> {
    for &(k, v) in named {
        num_attr(g, k, v)?;
    }
    Ok(())
}

fn get_scalar(g: &Group, name: &str) -> hdf5::Result<f64> {
    g.attr(name)
        .and_then(|a| a.read_scalar())
        .map_err(|e| hdf5::Error::from(format!("checkpoint value {name}: {e}").as_str()))
}

fn get<T: H5Type>(g: &Group, name: &str) -> hdf5::Result<Vec<T>> {
    g.dataset(name)?.read_raw()
}

fn get_rows<const K: usize>(g: &Group, name: &str) -> hdf5::Result<Vec<[f64; K]>> {
    let flat: Vec<f64> = g.dataset(name)?.read_raw()?;
    Ok(flat
        .chunks_exact(K)
        .map(|c| c.try_into().expect("row"))
        .collect())
}

impl Checkpoint {
    fn write(&self, g: &Group) -> hdf5::Result<()> {
        use super::checkpoint::{flow as fc, protocol as pc};
        num_attr(g, "format", CHECKPOINT_FORMAT)?;
        num_attr(g, "step", self.step)?;
        num_attr(g, "dt", self.dt)?;
        num_attr(g, "neighbor_builds", self.neighbor_builds)?;
        num_attr(g, "series_cols", self.series_cols as u64)?;
        num_attr(g, "frames", self.frames)?;
        str_attr(g, "resume_key", &self.resume_key)?;
        put_scalars(g, &self.run.named())?;
        put_named(g, "pos", &self.pos, &columns::XY)?;
        put_named(g, "vel", &self.vel, &columns::VELOCITY)?;
        put(g, "rot", &self.rot)?;
        put(g, "omega", &self.omega)?;
        put_named(g, "bond_f", &self.bond_f, &columns::BOND)?;
        put(g, "bond_broken", &self.bond_broken)?;
        let ij: Vec<u32> = self.contact_ij.iter().flat_map(|p| [p[0], p[1]]).collect();
        put(g, "contact_ij", &ij)?;
        put_named(g, "contact_h", &self.contact_h, &columns::HISTORY)?;
        put(g, "contact_slip", &self.contact_slip)?;
        put_named(g, "wall_point", &self.wall_point, &columns::XY)?;
        put(g, "wall_work", &self.wall_work)?;
        for (w, cand) in self.wall_cand.iter().enumerate() {
            put(g, &format!("wall{w}_cand"), cand)?;
            put_named(g, &format!("wall{w}_h"), &self.wall_h[w], &columns::HISTORY)?;
            put(g, &format!("wall{w}_slip"), &self.wall_slip[w])?;
        }
        put_named(g, "ref_pos", &self.ref_pos, &columns::XY)?;
        put_named(g, "ref_wall", &self.ref_wall, &columns::XY)?;
        put(g, "series", &self.series)?;
        put_named(g, "events", &self.events, &columns::EVENT)?;
        put(g, "frame_steps", &self.frame_steps)?;
        let pr = g.create_group("protocol")?;
        let ps = &self.protocol;
        put_scalars(&pr, &ps.scalars.named())?;
        put_named(&pr, "walls", &ps.walls, &pc::WALL)?;
        put_named(&pr, "servo", &ps.servo, &pc::SERVO)?;
        put_named(&pr, "gauges", &ps.gauges, &pc::GAUGE)?;
        put_named(&pr, "plateau", &ps.plateau, &pc::PLATEAU)?;
        put_named_list(&pr, "casing", &ps.casing, &pc::CASING)?;
        if !ps.control.is_empty() {
            put_named_list(&pr, "control", &ps.control, &pc::CONTROL)?;
        }
        if let Some(fs) = &self.flow {
            let fl = g.create_group("flow")?;
            put_named(&fl, "tri_ref", &fs.tri_ref, &columns::XY)?;
            put_named(&fl, "edge_values", &fs.edge_values, &fc::EDGE)?;
            put(&fl, "edge_flags", &fs.edge_flags)?;
            put(&fl, "edge_kind", &fs.edge_kind)?;
            put(&fl, "moved", &fs.moved)?;
            put(&fl, "tri_domain", &fs.tri_domain)?;
            put_named(&fl, "domain_values", &fs.domain_values, &fc::DOMAIN)?;
            put(&fl, "flux_p", &fs.flux_p)?;
            put(&fl, "flux_set", &fs.flux_set)?;
            put_named_list(&fl, "scalars", &fs.scalars, &fc::SCALARS)?;
            put_named_list(&fl, "counts", &fs.counts, &fc::COUNTS)?;
            put_named(&fl, "force", &fs.force, &fc::FORCE)?;
        }
        Ok(())
    }

    fn read(g: &Group) -> hdf5::Result<Checkpoint> {
        use super::checkpoint::{flow as fc, protocol as pc};
        // Layout 1 stored its scalars by position, layout 2 a fluid network's triangles in
        // another order; other layouts are refused, not misread.
        let format: u64 = g.attr("format").and_then(|a| a.read_scalar()).unwrap_or(1);
        if format != CHECKPOINT_FORMAT {
            return Err(hdf5::Error::from(
                format!(
                    "checkpoint layout {format} (written by an older dempipe); \
                     this dempipe continues layout {CHECKPOINT_FORMAT} only: run again without --resume"
                )
                .as_str(),
            ));
        }
        let nwalls = g.dataset("wall_work")?.size();
        let ij: Vec<u32> = get(g, "contact_ij")?;
        let mut cp = Checkpoint {
            step: g.attr("step")?.read_scalar()?,
            dt: g.attr("dt")?.read_scalar()?,
            neighbor_builds: g.attr("neighbor_builds")?.read_scalar()?,
            series_cols: g.attr("series_cols")?.read_scalar::<u64>()? as usize,
            frames: g.attr("frames")?.read_scalar()?,
            run: RunScalars::from_named(|k| get_scalar(g, k))?,
            pos: get_named(g, "pos", &columns::XY)?,
            vel: get_named(g, "vel", &columns::VELOCITY)?,
            rot: get(g, "rot")?,
            omega: get(g, "omega")?,
            bond_f: get_named(g, "bond_f", &columns::BOND)?,
            bond_broken: get(g, "bond_broken")?,
            contact_ij: ij.chunks_exact(2).map(|c| [c[0], c[1]]).collect(),
            contact_h: get_named(g, "contact_h", &columns::HISTORY)?,
            contact_slip: get(g, "contact_slip")?,
            wall_point: get_named(g, "wall_point", &columns::XY)?,
            wall_work: get(g, "wall_work")?,
            ref_pos: get_named(g, "ref_pos", &columns::XY)?,
            ref_wall: get_named(g, "ref_wall", &columns::XY)?,
            series: get(g, "series")?,
            events: get_named(g, "events", &columns::EVENT)?,
            frame_steps: get(g, "frame_steps")?,
            resume_key: read_str_attr(g, "resume_key")?,
            ..Default::default()
        };
        for w in 0..nwalls {
            cp.wall_cand.push(get(g, &format!("wall{w}_cand"))?);
            cp.wall_h
                .push(get_named(g, &format!("wall{w}_h"), &columns::HISTORY)?);
            cp.wall_slip.push(get(g, &format!("wall{w}_slip"))?);
        }
        let pr = g.group("protocol")?;
        cp.protocol = super::checkpoint::ProtocolState {
            scalars: super::checkpoint::ProtocolScalars::from_named(|k| get_scalar(&pr, k))?,
            walls: get_named(&pr, "walls", &pc::WALL)?,
            servo: get_named(&pr, "servo", &pc::SERVO)?,
            gauges: get_named(&pr, "gauges", &pc::GAUGE)?,
            plateau: get_named(&pr, "plateau", &pc::PLATEAU)?,
            casing: get_named_list(&pr, "casing", &pc::CASING)?,
            // Written by radial control only.
            control: if pr.link_exists("control") {
                get_named_list(&pr, "control", &pc::CONTROL)?
            } else {
                Vec::new()
            },
        };
        if let Ok(fl) = g.group("flow") {
            // An older dempipe computed the fluid forces at every step and did not keep them:
            // its network state continues no run of this one bit for bit.
            if !fl.link_exists("force") {
                return Err(hdf5::Error::from(
                    "checkpoint/flow holds no held fluid forces (written by an older dempipe); \
                     run again without --resume",
                ));
            }
            let scalars: Vec<f64> = get_named_list(&fl, "scalars", &fc::SCALARS)?;
            let counts: Vec<u64> = get_named_list(&fl, "counts", &fc::COUNTS)?;
            let wrong = |what: &str| {
                hdf5::Error::from(format!("checkpoint/flow/{what}: wrong length").as_str())
            };
            cp.flow = Some(super::checkpoint::FlowState {
                tri_ref: get_named(&fl, "tri_ref", &columns::XY)?,
                edge_values: get_named(&fl, "edge_values", &fc::EDGE)?,
                edge_flags: get(&fl, "edge_flags")?,
                edge_kind: get(&fl, "edge_kind")?,
                moved: get(&fl, "moved")?,
                tri_domain: get(&fl, "tri_domain")?,
                domain_values: get_named(&fl, "domain_values", &fc::DOMAIN)?,
                flux_p: get(&fl, "flux_p")?,
                flux_set: get(&fl, "flux_set")?,
                scalars: scalars.try_into().map_err(|_| wrong("scalars"))?,
                counts: counts.try_into().map_err(|_| wrong("counts"))?,
                force: get_named(&fl, "force", &fc::FORCE)?,
            });
        }
        Ok(cp)
    }
}

/// Write a stand-alone checkpoint file atomically.
pub fn write_checkpoint_file(path: &Path, cp: &Checkpoint, prov: &Provenance) -> R<()> {
    super::write_atomic(path, |tmp| {
        let e = ArchiveError::h5(path);
        let f = File::create(tmp).map_err(&e)?;
        write_provenance(&f, prov).map_err(&e)?;
        let g = f.create_group("checkpoint").map_err(&e)?;
        cp.write(&g).map_err(&e)?;
        f.flush().map_err(&e)
    })
}

/// Read a checkpoint from a checkpoint file or from `run.h5`.
pub fn read_checkpoint(path: &Path, schema: &str) -> R<Checkpoint> {
    let f = open_checked(path, schema)?;
    let e = ArchiveError::h5(path);
    let g = f.group("checkpoint").map_err(&e)?;
    Checkpoint::read(&g).map_err(&e)
}

/// Bond and contact forces of one frame (`/frames/interactions`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FrameInteractions {
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    pub bonded: Vec<u8>,
    /// Force on i from j [N/m].
    pub force: Vec<[f64; 2]>,
}

/// Read the interactions of frame `k` from `run.h5`.
pub fn read_interactions(path: &Path, k: usize) -> R<FrameInteractions> {
    let e = ArchiveError::h5(path);
    let f = open_read(path)?;
    let g = f.group("frames/interactions").map_err(&e)?;
    let count: Vec<u64> = g.dataset("count").and_then(|d| d.read_raw()).map_err(&e)?;
    if k >= count.len() {
        return Err(ArchiveError::Format {
            path: path.into(),
            message: format!(
                "/frames/interactions holds {} frames, frame {k} asked for",
                count.len()
            ),
        });
    }
    // Counts from a damaged file may overflow: checked, and the rows must exist.
    let rows = g.dataset("i").map_err(&e)?.size() as u64;
    let a = count[..k].iter().try_fold(0u64, |s, &c| s.checked_add(c));
    let b = a.and_then(|a| a.checked_add(count[k]));
    let (a, b) = match (a, b) {
        (Some(a), Some(b)) if b <= rows => (a as usize, b as usize),
        _ => {
            return Err(ArchiveError::Format {
                path: path.into(),
                message: format!(
                    "/frames/interactions/count does not fit its {rows} rows at frame {k}"
                ),
            })
        }
    };
    if a == b {
        return Ok(FrameInteractions::default());
    }
    let i: Vec<u32> = g
        .dataset("i")
        .and_then(|d| d.read_slice_1d(a..b))
        .map_err(&e)?
        .to_vec();
    let j: Vec<u32> = g
        .dataset("j")
        .and_then(|d| d.read_slice_1d(a..b))
        .map_err(&e)?
        .to_vec();
    let bonded: Vec<u8> = g
        .dataset("bonded")
        .and_then(|d| d.read_slice_1d(a..b))
        .map_err(&e)?
        .to_vec();
    let fa: Array2<f64> = g
        .dataset("force")
        .and_then(|d| d.read_slice((a..b, ..)))
        .map_err(&e)?;
    let force = fa.rows().into_iter().map(|r| [r[0], r[1]]).collect();
    Ok(FrameInteractions {
        i,
        j,
        bonded,
        force,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn provenance() -> Provenance {
        Provenance::new("dempipe.run", "name: t\n", 1, "t")
    }

    #[test]
    fn a_checkpoint_reads_back_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("checkpoint.h5");
        let cp = Checkpoint {
            step: 7,
            dt: 1e-9,
            pos: vec![[1.0, 2.0]],
            vel: vec![[3.0, 4.0]],
            rot: vec![0.5],
            omega: vec![0.25],
            run: RunScalars {
                energy_initial: 1.5,
                peak_step: 5.0,
                slips: 3.0,
                ..Default::default()
            },
            events: vec![[7.0, 1.0, 0.1, 0.2, 1e-3, 0.0, -1.0, 1e6, 2e6, 0.3]],
            resume_key: "k".into(),
            ..Default::default()
        };
        write_checkpoint_file(&path, &cp, &provenance()).unwrap();
        let back = read_checkpoint(&path, "dempipe.run").unwrap();
        assert_eq!(back.run, cp.run);
        assert_eq!(
            (back.step, back.pos.clone(), back.events.clone()),
            (7, cp.pos.clone(), cp.events.clone())
        );
        assert_eq!(back.protocol.scalars, cp.protocol.scalars);
    }

    /// The error reading the checkpoint at `path` gives (it must be refused).
    fn refusal(path: &Path) -> String {
        read_checkpoint(path, "dempipe.run")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_checkpoint_of_the_positional_layout_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("checkpoint.h5");
        // As a dempipe before schema 1.6.0 wrote it: no format, scalars by position.
        let f = File::create(&path).unwrap();
        write_provenance(&f, &provenance()).unwrap();
        let g = f.create_group("checkpoint").unwrap();
        num_attr(&g, "step", 7u64).unwrap();
        put(&g, "scalars", &[1.0f64; 9]).unwrap();
        drop(g);
        drop(f);
        let message = refusal(&path);
        assert!(
            message.contains("checkpoint.h5") && message.contains("layout 1"),
            "{message}"
        );
        assert!(message.contains("run again without --resume"), "{message}");
        // Layout 2: a pore network's triangles in the order before this one.
        let f = File::create(&path).unwrap();
        write_provenance(&f, &provenance()).unwrap();
        let g = f.create_group("checkpoint").unwrap();
        num_attr(&g, "format", 2u64).unwrap();
        drop(g);
        drop(f);
        let message = refusal(&path);
        assert!(message.contains("layout 2"), "{message}");
    }

    #[test]
    fn a_fluid_checkpoint_without_its_held_forces_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("checkpoint.h5");
        let cp = Checkpoint {
            step: 7,
            flow: Some(super::super::checkpoint::FlowState {
                force: vec![[1.0, -2.0]],
                ..Default::default()
            }),
            ..Default::default()
        };
        write_checkpoint_file(&path, &cp, &provenance()).unwrap();
        let back = read_checkpoint(&path, "dempipe.run").unwrap();
        assert_eq!(back.flow.unwrap().force, vec![[1.0, -2.0]]);
        // As the build before the held forces wrote it.
        let f = File::open_rw(&path).unwrap();
        f.group("checkpoint/flow").unwrap().unlink("force").unwrap();
        drop(f);
        let message = refusal(&path);
        assert!(
            message.contains("no held fluid forces") && message.contains("without --resume"),
            "{message}"
        );
    }

    #[test]
    fn a_table_with_other_columns_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let f = File::create(dir.path().join("t.h5")).unwrap();
        let g = f.create_group("g").unwrap();
        put_named(&g, "rows", &[[1.0, 2.0]], &["y_m", "x_m"]).unwrap();
        let e = get_named(&g, "rows", &columns::XY).unwrap_err().to_string();
        assert!(e.contains("columns 'y_m,x_m'"), "{e}");
        assert_eq!(
            get_named(&g, "rows", &["y_m", "x_m"]).unwrap(),
            vec![[1.0, 2.0]]
        );
    }
}
