//! Reading a run directory: the event and series tables, the run file's particles, frames,
//! recorded interaction forces and results, and the provenance needed to say what was analysed.
//! Reads through `archive` only; refuses a schema major version it does not know.

use super::AnalyseError;
use crate::archive::{self, h5, ArchiveError};
use arrow_array::{
    Array, Float64Array, LargeStringArray, RecordBatch, StringArray, StringViewArray, UInt32Array,
    UInt64Array,
};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Source mechanism of an AE event as the archive names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    Tensile,
    Shear,
    Slip,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Tensile => "tensile",
            Kind::Shear => "shear",
            Kind::Slip => "slip",
        }
    }
    pub fn is_crack(self) -> bool {
        self != Kind::Slip
    }
    fn parse(s: &str) -> Option<Kind> {
        match s {
            "tensile" => Some(Kind::Tensile),
            "shear" => Some(Kind::Shear),
            "slip" => Some(Kind::Slip),
            _ => None,
        }
    }
}

/// One row of `events.parquet`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    pub step: u64,
    /// [s]
    pub time: f64,
    pub kind: Kind,
    /// Location [m].
    pub x: f64,
    pub y: f64,
    /// Released energy [J/m].
    pub energy: f64,
    pub i: u32,
    pub j: Option<u32>,
}

/// `series.parquet` as named f64 columns (counts converted), in file order.
#[derive(Debug, Clone, Default)]
pub struct Series {
    pub names: Vec<String>,
    pub units: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

impl Series {
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|k| self.columns[k].as_slice())
    }
    /// A column, empty when the series has none of that name.
    pub fn column(&self, name: &str) -> &[f64] {
        self.get(name).unwrap_or(&[])
    }
    /// A column of pascals in MPa (for figures), empty when the series has none of that name.
    pub fn mpa(&self, name: &str) -> Vec<f64> {
        self.column(name).iter().map(|v| v / 1e6).collect()
    }
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, |c| c.len())
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The scene's main stress column (UCS axial, tension, Brazilian), if any.
    pub fn stress_column(&self) -> Option<(&str, &[f64])> {
        const NAMES: [&str; 3] = [
            "axial_stress_pa",
            "tensile_stress_pa",
            "indirect_tensile_stress_pa",
        ];
        NAMES.iter().find_map(|n| self.get(n).map(|c| (*n, c)))
    }
    /// Value of a column at `time`, by linear interpolation between rows (clamped at the ends).
    pub fn at_time(&self, name: &str, t: f64) -> Option<f64> {
        let col = self.get(name)?;
        let time = self.get("time")?;
        if time.is_empty() {
            return None;
        }
        let k = time.partition_point(|&x| x <= t);
        if k == 0 {
            return Some(col[0]);
        }
        if k >= time.len() {
            return Some(col[time.len() - 1]);
        }
        let (t0, t1) = (time[k - 1], time[k]);
        let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
        Some(col[k - 1] + w * (col[k] - col[k - 1]))
    }
}

pub use crate::archive::h5::FrameInteractions as Interactions;

/// Everything the analyses read from a run directory.
#[derive(Debug, Clone)]
pub struct Archive {
    pub dir: PathBuf,
    pub events: Vec<Event>,
    pub series: Series,
    pub radius: Vec<f64>,
    pub group: Vec<u8>,
    /// Steps and times of the frames.
    pub frame_step: Vec<u64>,
    pub frame_time: Vec<f64>,
    /// Whether `/frames/interactions` exists.
    pub has_interactions: bool,
    /// Whether `/flow` (the pore network per frame) exists.
    pub has_flow: bool,
    /// `/results` numbers and texts.
    pub results: BTreeMap<String, f64>,
    pub result_texts: BTreeMap<String, String>,
    /// Root attributes of run.h5 (schema_version, pipeline_sha256, created_utc, ...).
    pub attrs: BTreeMap<String, String>,
    /// Pipeline text stored in the run file.
    pub pipeline_yaml: String,
    /// Porosity of the packing (pack.h5 when present, else from the particle area in the
    /// bounding box of the first frame).
    pub porosity: f64,
    /// SHA-256 of the files read.
    pub inputs_sha256: BTreeMap<String, String>,
}

impl Archive {
    pub fn rmax(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }
    pub fn run_h5(&self) -> PathBuf {
        self.dir.join("run.h5")
    }
}

fn fmt_err(path: &Path, m: impl std::fmt::Display) -> AnalyseError {
    AnalyseError::Archive(ArchiveError::Format {
        path: path.into(),
        message: m.to_string(),
    })
}

/// Read a Parquet file: its batches and key-value metadata; checks `schema` and its version.
fn read_parquet(
    path: &Path,
    schema: &str,
) -> Result<(Vec<RecordBatch>, BTreeMap<String, String>), AnalyseError> {
    // The parquet crate asserts, rather than errs, on some damaged files (found by fuzzing):
    // its panic becomes an error naming the file.
    archive::guarded(|| read_parquet_unguarded(path, schema))
        .unwrap_or_else(|why| Err(fmt_err(path, format!("damaged Parquet file ({why})"))))
}

fn read_parquet_unguarded(
    path: &Path,
    schema: &str,
) -> Result<(Vec<RecordBatch>, BTreeMap<String, String>), AnalyseError> {
    let file = std::fs::File::open(path).map_err(ArchiveError::io(path))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| fmt_err(path, e))?;
    let mut kv = BTreeMap::new();
    if let Some(list) = builder.metadata().file_metadata().key_value_metadata() {
        for item in list {
            kv.insert(item.key.clone(), item.value.clone().unwrap_or_default());
        }
    }
    match kv.get("schema") {
        Some(s) if s == schema => {}
        other => {
            return Err(fmt_err(
                path,
                format!(
                    "is a '{}' table, expected '{schema}'",
                    other.map_or("", |s| s)
                ),
            ))
        }
    }
    let version = kv.get("schema_version").cloned().unwrap_or_default();
    archive::check_version(path, &version)?;
    let reader = builder.build().map_err(|e| fmt_err(path, e))?;
    let mut batches = Vec::new();
    for b in reader {
        batches.push(b.map_err(|e| fmt_err(path, e))?);
    }
    Ok((batches, kv))
}

fn col_f64(path: &Path, b: &RecordBatch, name: &str) -> Result<Vec<f64>, AnalyseError> {
    let c = b
        .column_by_name(name)
        .ok_or_else(|| fmt_err(path, format!("has no column '{name}'")))?;
    if let Some(a) = c.as_any().downcast_ref::<Float64Array>() {
        return Ok(a.iter().map(|v| v.unwrap_or(f64::NAN)).collect());
    }
    if let Some(a) = c.as_any().downcast_ref::<UInt64Array>() {
        return Ok(a.iter().map(|v| v.map_or(f64::NAN, |x| x as f64)).collect());
    }
    if let Some(a) = c.as_any().downcast_ref::<UInt32Array>() {
        return Ok(a.iter().map(|v| v.map_or(f64::NAN, |x| x as f64)).collect());
    }
    Err(fmt_err(
        path,
        format!("column '{name}' has type {}", c.data_type()),
    ))
}

fn col_str(path: &Path, b: &RecordBatch, name: &str) -> Result<Vec<String>, AnalyseError> {
    let c = b
        .column_by_name(name)
        .ok_or_else(|| fmt_err(path, format!("has no column '{name}'")))?;
    let any = c.as_any();
    let v: Vec<String> = if let Some(a) = any.downcast_ref::<StringArray>() {
        a.iter().map(|s| s.unwrap_or("").to_string()).collect()
    } else if let Some(a) = any.downcast_ref::<LargeStringArray>() {
        a.iter().map(|s| s.unwrap_or("").to_string()).collect()
    } else if let Some(a) = any.downcast_ref::<StringViewArray>() {
        a.iter().map(|s| s.unwrap_or("").to_string()).collect()
    } else {
        return Err(fmt_err(
            path,
            format!("column '{name}' has type {}", c.data_type()),
        ));
    };
    Ok(v)
}

/// Read `events.parquet`, ordered by step as written.
pub fn read_events(path: &Path) -> Result<Vec<Event>, AnalyseError> {
    let (batches, _) = read_parquet(path, "dempipe.events")?;
    let mut out = Vec::new();
    for b in &batches {
        let step = col_f64(path, b, "step")?;
        let time = col_f64(path, b, "time")?;
        let kind = col_str(path, b, "kind")?;
        let x = col_f64(path, b, "x")?;
        let y = col_f64(path, b, "y")?;
        let energy = col_f64(path, b, "energy_j")?;
        let i = col_f64(path, b, "i")?;
        let j = col_f64(path, b, "j")?;
        for k in 0..b.num_rows() {
            let kind = Kind::parse(&kind[k])
                .ok_or_else(|| fmt_err(path, format!("row {k}: unknown kind '{}'", kind[k])))?;
            out.push(Event {
                step: step[k] as u64,
                time: time[k],
                kind,
                x: x[k],
                y: y[k],
                energy: energy[k],
                i: i[k] as u32,
                j: if j[k].is_nan() {
                    None
                } else {
                    Some(j[k] as u32)
                },
            });
        }
    }
    Ok(out)
}

/// Read `series.parquet` (every column as f64, units from the field metadata).
pub fn read_series(path: &Path) -> Result<Series, AnalyseError> {
    let (batches, _) = read_parquet(path, "dempipe.series")?;
    let mut s = Series::default();
    let Some(first) = batches.first() else {
        return Ok(s);
    };
    for f in first.schema().fields() {
        s.names.push(f.name().clone());
        s.units
            .push(f.metadata().get("units").cloned().unwrap_or_default());
        s.columns.push(Vec::new());
    }
    for b in &batches {
        for (k, name) in s.names.iter().enumerate() {
            s.columns[k].extend(col_f64(path, b, name)?);
        }
    }
    Ok(s)
}

type H5R<T> = Result<T, AnalyseError>;

/// Open a run directory: read the tables and the run file's metadata (frames are read on demand).
pub fn open(dir: &Path) -> H5R<Archive> {
    let events_path = dir.join("events.parquet");
    let series_path = dir.join("series.parquet");
    let run_path = dir.join("run.h5");
    for p in [&events_path, &series_path, &run_path] {
        if !p.exists() {
            return Err(AnalyseError::Missing(p.clone()));
        }
    }
    let events = read_events(&events_path)?;
    let series = read_series(&series_path)?;
    let file = h5::open_checked(&run_path, "dempipe.run")?;
    let e = ArchiveError::h5(&run_path);
    let mut attrs = BTreeMap::new();
    for name in file.attr_names().map_err(&e)? {
        if let Ok(v) = h5::read_str_attr(&file, &name) {
            attrs.insert(name, v);
        }
    }
    let pipeline_yaml = attrs.get("pipeline_yaml").cloned().unwrap_or_default();
    let pg = file.group("particles").map_err(&e)?;
    let radius: Vec<f64> = pg
        .dataset("radius")
        .and_then(|d| d.read_raw())
        .map_err(&e)?;
    let group: Vec<u8> = pg
        .dataset("group")
        .and_then(|d| d.read_raw())
        .unwrap_or_else(|_| vec![0; radius.len()]);
    let (frame_step, frame_time, has_interactions) = match file.group("frames") {
        Ok(fr) => (
            fr.dataset("step").and_then(|d| d.read_raw()).map_err(&e)?,
            fr.dataset("time").and_then(|d| d.read_raw()).map_err(&e)?,
            fr.group("interactions").is_ok(),
        ),
        Err(_) => (Vec::new(), Vec::new(), false),
    };
    let has_flow = file.group("flow").is_ok();
    let mut results = BTreeMap::new();
    let mut result_texts = BTreeMap::new();
    if let Ok(g) = file.group("results") {
        for name in g.attr_names().map_err(&e)? {
            let a = g.attr(&name).map_err(&e)?;
            if let Ok(v) = a.read_scalar::<f64>() {
                results.insert(name, v);
            } else if let Ok(v) = h5::read_str_attr(&g, &name) {
                result_texts.insert(name, v);
            }
        }
    }
    drop(file);
    let mut inputs_sha256 = BTreeMap::new();
    for (name, p) in [
        ("events.parquet", &events_path),
        ("series.parquet", &series_path),
        ("run.h5", &run_path),
    ] {
        inputs_sha256.insert(name.to_string(), archive::file_sha256(p)?);
    }
    let mut a = Archive {
        dir: dir.to_path_buf(),
        events,
        series,
        radius,
        group,
        frame_step,
        frame_time,
        has_interactions,
        has_flow,
        results,
        result_texts,
        attrs,
        pipeline_yaml,
        porosity: f64::NAN,
        inputs_sha256,
    };
    a.porosity = porosity(&a)?;
    Ok(a)
}

fn porosity(a: &Archive) -> H5R<f64> {
    let pack = a.dir.join("pack.h5");
    if pack.exists() {
        if let Ok(f) = crate::archive::h5::open_read(&pack) {
            if let Ok(v) = f
                .group("specimen")
                .and_then(|s| s.attr("porosity"))
                .and_then(|x| x.read_scalar::<f64>())
            {
                return Ok(v);
            }
        }
    }
    if a.frame_step.is_empty() {
        return Ok(0.0);
    }
    let pos = read_positions(a, 0)?;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (p, r) in pos.iter().zip(&a.radius) {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d] - r);
            hi[d] = hi[d].max(p[d] + r);
        }
    }
    let solid: f64 = a.radius.iter().map(|r| std::f64::consts::PI * r * r).sum();
    let area = (hi[0] - lo[0]) * (hi[1] - lo[1]);
    Ok(if area > 0.0 {
        (1.0 - solid / area).clamp(0.0, 0.9)
    } else {
        0.0
    })
}

/// Particle centres of frame `k` [m].
pub fn read_positions(a: &Archive, k: usize) -> H5R<Vec<[f64; 2]>> {
    let path = a.run_h5();
    let e = ArchiveError::h5(&path);
    let f = crate::archive::h5::open_read(&path)?;
    let ds = f.dataset("frames/position").map_err(&e)?;
    let arr: ndarray::Array3<f64> = ds.read_slice((k..k + 1, .., ..)).map_err(&e)?;
    Ok(arr
        .as_slice()
        .unwrap_or(&[])
        .chunks_exact(2)
        .map(|c| [c[0], c[1]])
        .collect())
}

/// Interaction forces of frame `k` (requires `record.interactions`).
pub fn read_interactions(a: &Archive, k: usize) -> H5R<Interactions> {
    let path = a.run_h5();
    h5::read_interactions(&path, k).map_err(AnalyseError::Archive)
}

/// The pore network of one frame: per domain its centroid (mean of its bounding particles'
/// centres) [m], pressure [Pa], saturation and volume [m2 per metre].
#[derive(Debug, Clone, Default)]
pub struct FlowFrame {
    pub centroid: Vec<[f64; 2]>,
    pub pressure: Vec<f64>,
    pub saturation: Vec<f64>,
    pub volume: Vec<f64>,
}

/// Read `/flow` at frame `k` (flow frames are written with the particle frames).
pub fn read_flow(a: &Archive, k: usize, pos: &[[f64; 2]]) -> H5R<FlowFrame> {
    let path = a.run_h5();
    let e = ArchiveError::h5(&path);
    let f = crate::archive::h5::open_read(&path)?;
    let g = f.group("flow").map_err(&e)?;
    let off = |name: &str| -> Result<(usize, usize), AnalyseError> {
        let v: Vec<u64> = g.dataset(name).and_then(|d| d.read_raw()).map_err(&e)?;
        if k + 1 >= v.len() {
            return Err(fmt_err(&path, format!("/flow/{name} holds no frame {k}")));
        }
        Ok((v[k] as usize, v[k + 1] as usize))
    };
    let (d0, d1) = off("frame_domain_offset")?;
    let (v0, v1) = off("frame_vertex_offset")?;
    let d = g.group("domain").map_err(&e)?;
    let f64s = |name: &str| -> Result<Vec<f64>, AnalyseError> {
        Ok(d.dataset(name)
            .and_then(|x| x.read_slice_1d::<f64, _>(d0..d1))
            .map_err(&e)?
            .to_vec())
    };
    let count: Vec<u32> = d
        .dataset("vertex_count")
        .and_then(|x| x.read_slice_1d::<u32, _>(d0..d1))
        .map_err(&e)?
        .to_vec();
    let vertices: Vec<u32> = d
        .dataset("vertices")
        .and_then(|x| x.read_slice_1d::<u32, _>(v0..v1))
        .map_err(&e)?
        .to_vec();
    let mut centroid = Vec::with_capacity(count.len());
    let mut at = 0usize;
    for &c in &count {
        let (mut x, mut y, mut n) = (0.0, 0.0, 0.0);
        for &v in vertices.get(at..at + c as usize).unwrap_or(&[]) {
            if let Some(p) = pos.get(v as usize) {
                x += p[0];
                y += p[1];
                n += 1.0;
            }
        }
        at += c as usize;
        centroid.push(if n > 0.0 {
            [x / n, y / n]
        } else {
            [f64::NAN; 2]
        });
    }
    Ok(FlowFrame {
        centroid,
        pressure: f64s("pressure")?,
        saturation: f64s("saturation")?,
        volume: f64s("volume")?,
    })
}
