//! Writing the analysis tables: Parquet with units in each field's metadata and the provenance of
//! the analysed archive (plus the rule or settings of the table) in the file's key-value metadata.
//! No wall-clock time is written, so analysing the same archive twice gives the same bytes.

use super::AnalyseError;
use crate::archive::ArchiveError;
use arrow_array::{
    ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray, UInt64Array,
};
use arrow_schema::{DataType, Field, Schema};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use std::sync::Arc;

/// A table being built column by column.
#[derive(Default)]
pub struct Table {
    fields: Vec<Field>,
    arrays: Vec<ArrayRef>,
}

fn field(name: &str, dt: DataType, nullable: bool, units: &str) -> Field {
    Field::new(name, dt, nullable)
        .with_metadata(HashMap::from([("units".to_string(), units.to_string())]))
}

impl Table {
    pub fn f64(mut self, name: &str, units: &str, v: impl IntoIterator<Item = f64>) -> Self {
        self.fields
            .push(field(name, DataType::Float64, false, units));
        self.arrays
            .push(Arc::new(Float64Array::from_iter_values(v)));
        self
    }
    /// A float column where a missing value is null.
    pub fn opt_f64(
        mut self,
        name: &str,
        units: &str,
        v: impl IntoIterator<Item = Option<f64>>,
    ) -> Self {
        self.fields
            .push(field(name, DataType::Float64, true, units));
        self.arrays
            .push(Arc::new(v.into_iter().collect::<Float64Array>()));
        self
    }
    pub fn u64(mut self, name: &str, units: &str, v: impl IntoIterator<Item = u64>) -> Self {
        self.fields
            .push(field(name, DataType::UInt64, false, units));
        self.arrays.push(Arc::new(UInt64Array::from_iter_values(v)));
        self
    }
    pub fn i64(mut self, name: &str, units: &str, v: impl IntoIterator<Item = i64>) -> Self {
        self.fields.push(field(name, DataType::Int64, false, units));
        self.arrays.push(Arc::new(Int64Array::from_iter_values(v)));
        self
    }
    pub fn bool(mut self, name: &str, v: impl IntoIterator<Item = bool>) -> Self {
        self.fields.push(field(name, DataType::Boolean, false, "1"));
        let a: BooleanArray = v.into_iter().map(Some).collect();
        self.arrays.push(Arc::new(a));
        self
    }
    pub fn str<S: AsRef<str>>(mut self, name: &str, v: impl IntoIterator<Item = S>) -> Self {
        self.fields.push(field(name, DataType::Utf8, false, "1"));
        self.arrays.push(Arc::new(StringArray::from_iter_values(v)));
        self
    }

    /// A string column where a missing value is null.
    pub fn opt_str<S: AsRef<str>>(
        mut self,
        name: &str,
        v: impl IntoIterator<Item = Option<S>>,
    ) -> Self {
        self.fields.push(field(name, DataType::Utf8, true, "1"));
        self.arrays
            .push(Arc::new(v.into_iter().collect::<StringArray>()));
        self
    }

    /// Write atomically with `schema` = `dempipe.analysis.<name>` and the metadata given.
    pub fn write(
        self,
        path: &Path,
        name: &str,
        meta: &BTreeMap<String, String>,
    ) -> Result<(), AnalyseError> {
        self.write_schema(path, &format!("dempipe.analysis.{name}"), meta)
    }

    /// Write atomically with the full `schema` name given (tables outside the analysis).
    pub fn write_schema(
        self,
        path: &Path,
        schema: &str,
        meta: &BTreeMap<String, String>,
    ) -> Result<(), AnalyseError> {
        let fmt = |m: String| {
            AnalyseError::Archive(ArchiveError::Format {
                path: path.into(),
                message: m,
            })
        };
        let batch = RecordBatch::try_new(Arc::new(Schema::new(self.fields)), self.arrays)
            .map_err(|e| fmt(e.to_string()))?;
        let mut kv = crate::archive::tables::base_metadata(schema);
        kv.extend(meta.iter().map(|(k, v)| (k.clone(), v.clone())));
        crate::archive::tables::write_parquet(path, batch.schema(), &[batch], kv)?;
        Ok(())
    }
}
