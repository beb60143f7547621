//! Parquet event and series tables: units in each field's metadata, provenance in the file's
//! key-value metadata (where Polars and pyarrow both see it). Written atomically.

use super::{ArchiveError, Provenance, SCHEMA_VERSION};
use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

fn field(name: &str, dt: DataType, nullable: bool, units: &str) -> Field {
    Field::new(name, dt, nullable)
        .with_metadata(HashMap::from([("units".to_string(), units.to_string())]))
}

/// The key-value metadata every dempipe Parquet file starts with.
pub fn base_metadata(schema: &str) -> Vec<(String, String)> {
    vec![
        ("schema".into(), schema.to_string()),
        ("schema_version".into(), SCHEMA_VERSION.to_string()),
        ("dempipe_version".into(), super::DEMPIPE_VERSION.to_string()),
    ]
}

/// The one Parquet writer of the project: zstd, the file-level metadata given, written through
/// a temporary file and a rename.
pub fn write_parquet(
    path: &Path,
    schema: Arc<Schema>,
    batches: &[RecordBatch],
    meta: Vec<(String, String)>,
) -> Result<(), ArchiveError> {
    let kv = meta.into_iter().map(|(k, v)| KeyValue::new(k, v)).collect();
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::default()))
        .set_key_value_metadata(Some(kv))
        .build();
    super::write_atomic(path, |tmp| {
        let fmt = |m: String| ArchiveError::Format {
            path: path.into(),
            message: m,
        };
        let file = std::fs::File::create(tmp).map_err(ArchiveError::io(path))?;
        let mut w =
            ArrowWriter::try_new(file, schema, Some(props)).map_err(|e| fmt(e.to_string()))?;
        for b in batches {
            w.write(b).map_err(|e| fmt(e.to_string()))?;
        }
        w.close().map_err(|e| fmt(e.to_string()))?;
        Ok(())
    })
}

fn write_batch(path: &Path, batch: RecordBatch, prov: &Provenance) -> Result<(), ArchiveError> {
    let mut meta = base_metadata(prov.schema);
    meta.push(("pipeline_sha256".into(), prov.pipeline_sha256.clone()));
    meta.push(("seed".into(), prov.seed.to_string()));
    meta.push(("created_utc".into(), prov.created_utc.clone()));
    write_parquet(path, batch.schema(), &[batch], meta)
}

/// One crack or slip as `events.parquet` stores it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventRow {
    pub step: u64,
    /// tensile, shear or slip.
    pub kind: &'static str,
    /// Contact point [m].
    pub x: f64,
    pub y: f64,
    /// Released strain energy [J/m].
    pub energy: f64,
    /// Particle ids; `j = None` for a slip against a wall.
    pub i: u32,
    pub j: Option<u32>,
    /// Bond normal and shear stress at breakage [Pa]; 0 for slips.
    pub sigma: f64,
    pub tau: f64,
    /// Orientation of the crack [rad].
    pub angle: f64,
}

/// `events.parquet`: one row per crack or slip, in the order given (the run's: by step, then
/// kind, i, j).
pub fn write_events(
    path: &Path,
    ev: &[EventRow],
    dt: f64,
    prov: &Provenance,
) -> Result<(), ArchiveError> {
    let schema = Arc::new(Schema::new(vec![
        field("step", DataType::UInt64, false, "1"),
        field("time", DataType::Float64, false, "s"),
        field("kind", DataType::Utf8, false, "1"),
        field("x", DataType::Float64, false, "m"),
        field("y", DataType::Float64, false, "m"),
        field("energy_j", DataType::Float64, false, "J/m"),
        field("magnitude", DataType::Float64, false, "1"),
        field("i", DataType::UInt32, false, "1"),
        field("j", DataType::UInt32, true, "1"),
        field("sigma_pa", DataType::Float64, false, "Pa"),
        field("tau_pa", DataType::Float64, false, "Pa"),
        field("angle_rad", DataType::Float64, false, "rad"),
    ]));
    let f = |g: &dyn Fn(&EventRow) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter_values(ev.iter().map(g)))
    };
    // A slip that released nothing measurable still gets a finite magnitude.
    let magnitude = |e: &EventRow| e.energy.max(f64::MIN_POSITIVE).log10();
    let cols: Vec<ArrayRef> = vec![
        Arc::new(UInt64Array::from_iter_values(ev.iter().map(|e| e.step))),
        f(&|e| e.step as f64 * dt),
        Arc::new(StringArray::from_iter_values(ev.iter().map(|e| e.kind))),
        f(&|e| e.x),
        f(&|e| e.y),
        f(&|e| e.energy),
        f(&magnitude),
        Arc::new(UInt32Array::from_iter_values(ev.iter().map(|e| e.i))),
        Arc::new(UInt32Array::from(
            ev.iter().map(|e| e.j).collect::<Vec<_>>(),
        )),
        f(&|e| e.sigma),
        f(&|e| e.tau),
        f(&|e| e.angle),
    ];
    let batch = RecordBatch::try_new(schema, cols).map_err(|e| ArchiveError::Format {
        path: path.into(),
        message: e.to_string(),
    })?;
    write_batch(path, batch, &prov.with_schema("dempipe.events"))
}

/// A series column: name, units, and whether it is a count (written as u64).
#[derive(Debug, Clone, Copy)]
pub struct Column {
    pub name: &'static str,
    pub units: &'static str,
    pub count: bool,
}

/// `series.parquet`: `step`, `time`, then the scene's columns, one row per record interval.
pub fn write_series(
    path: &Path,
    cols: &[Column],
    rows: &[Vec<f64>],
    steps: &[u64],
    dt: f64,
    prov: &Provenance,
) -> Result<(), ArchiveError> {
    let mut fields = vec![
        field("step", DataType::UInt64, false, "1"),
        field("time", DataType::Float64, false, "s"),
    ];
    let mut arrays: Vec<ArrayRef> = vec![
        Arc::new(UInt64Array::from_iter_values(steps.iter().copied())),
        Arc::new(Float64Array::from_iter_values(
            steps.iter().map(|&s| s as f64 * dt),
        )),
    ];
    for (c, col) in cols.iter().enumerate() {
        if col.count {
            fields.push(field(col.name, DataType::UInt64, false, col.units));
            arrays.push(Arc::new(UInt64Array::from_iter_values(
                rows.iter().map(|r| r[c] as u64),
            )));
        } else {
            fields.push(field(col.name, DataType::Float64, false, col.units));
            arrays.push(Arc::new(Float64Array::from_iter_values(
                rows.iter().map(|r| r[c]),
            )));
        }
    }
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays).map_err(|e| {
        ArchiveError::Format {
            path: path.into(),
            message: e.to_string(),
        }
    })?;
    write_batch(path, batch, &prov.with_schema("dempipe.series"))
}
