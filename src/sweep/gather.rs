//! A sweep as one dataset: `events.parquet` and `series.parquet` in the sweep's directory hold the
//! rows of every finished cell, each row led by its `cell` and the cell's axis values, so one
//! Polars query answers a question across the whole sweep (join with `summary.parquet` on `cell`
//! for the patterns and results). Rewritten with the summary.

use super::run::Prepared;
use super::summary::Row;
use super::Sweep;
use anyhow::{Context, Result};
use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// The per-run tables gathered.
pub const TABLES: [&str; 2] = ["events", "series"];

/// Write `<dir>/<table>.parquet` for each of `TABLES`; returns notes on cells left out.
pub fn write(sweep: &Sweep, dir: &Path, cells: &[Prepared], rows: &[Row]) -> Result<Vec<String>> {
    let mut notes = Vec::new();
    for table in TABLES {
        notes.extend(gather(sweep, dir, cells, rows, table)?);
    }
    Ok(notes)
}

fn units(name: &str, units: &str) -> Field {
    let f = Field::new(name, DataType::Float64, false);
    f.with_metadata(HashMap::from([("units".to_string(), units.to_string())]))
}

fn gather(
    sweep: &Sweep,
    dir: &Path,
    cells: &[Prepared],
    rows: &[Row],
    table: &str,
) -> Result<Vec<String>> {
    let mut notes = Vec::new();
    let mut lead = vec![Field::new("cell", DataType::Utf8, false)
        .with_metadata(HashMap::from([("units".to_string(), String::new())]))];
    lead.extend(sweep.axes.iter().map(|a| units(&a.name, &a.units)));
    let mut schema: Option<Arc<Schema>> = None;
    let mut batches: Vec<RecordBatch> = Vec::new();
    let mut gathered = 0usize;
    for (p, row) in cells.iter().zip(rows) {
        if row.status != "finished" {
            continue;
        }
        let path = p.run_dir().join(format!("{table}.parquet"));
        let read = || -> Result<(Arc<Schema>, Vec<RecordBatch>)> {
            let file = std::fs::File::open(&path)?;
            let b = ParquetRecordBatchReaderBuilder::try_new(file)?;
            let s = b.schema().clone();
            let batches = b.build()?.collect::<Result<Vec<_>, _>>()?;
            Ok((s, batches))
        };
        let (own, cell_batches) = match read() {
            Ok(x) => x,
            Err(e) => {
                notes.push(format!(
                    "{table}: cell {} left out: cannot read {} ({e})",
                    p.cell.name,
                    path.display()
                ));
                continue;
            }
        };
        let out = schema.get_or_insert_with(|| {
            let mut fields = lead.clone();
            fields.extend(own.fields().iter().map(|f| f.as_ref().clone()));
            Arc::new(Schema::new(fields))
        });
        if out.fields().len() != lead.len() + own.fields().len()
            || out.fields()[lead.len()..]
                .iter()
                .zip(own.fields())
                .any(|(a, b)| a.name() != b.name() || a.data_type() != b.data_type())
        {
            notes.push(format!(
                "{table}: cell {} left out: its columns differ from the first cell's",
                p.cell.name
            ));
            continue;
        }
        for b in cell_batches {
            let n = b.num_rows();
            let mut cols: Vec<ArrayRef> =
                vec![Arc::new(StringArray::from(vec![p.cell.name.as_str(); n]))];
            for v in &p.cell.values {
                cols.push(Arc::new(Float64Array::from(vec![*v; n])));
            }
            cols.extend(b.columns().iter().cloned());
            batches.push(RecordBatch::try_new(out.clone(), cols)?);
        }
        gathered += 1;
    }
    let path = dir.join(format!("{table}.parquet"));
    let Some(schema) = schema else {
        let _ = std::fs::remove_file(&path);
        return Ok(notes);
    };
    let mut meta = crate::archive::tables::base_metadata(&format!("dempipe.sweep.{table}"));
    meta.push(("sweep_name".into(), sweep.name.clone()));
    meta.push(("sweep_sha256".into(), sweep.sha256.clone()));
    meta.push(("cells".into(), gathered.to_string()));
    crate::archive::tables::write_parquet(&path, schema, &batches, meta)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(notes)
}
