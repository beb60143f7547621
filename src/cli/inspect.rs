//! `dempipe inspect`: what an archive holds (groups, shapes, provenance, key results), for people
//! or, with `--json`, for scripts. Dtypes in plain words (`f64`, `u32`, `string`), integers as
//! integers.

use anyhow::{Context, Result};
use hdf5::types::{FloatSize, IntSize, TypeDescriptor, VarLenUnicode};
use serde_json::{json, Map, Value};
use std::path::Path;

pub fn inspect(path: &Path, as_json: bool) -> Result<()> {
    let files: Vec<Value> = if path.is_dir() {
        super::stages::RUN_FILES
            .iter()
            .map(|name| path.join(name))
            .filter(|p| p.exists())
            .map(|p| describe(&p))
            .collect::<Result<_>>()?
    } else {
        vec![describe(path)?]
    };
    if as_json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({ "files": files }))?
        );
    } else {
        for f in &files {
            print_human(f);
        }
    }
    Ok(())
}

/// One file of an archive described as JSON (what `inspect --json` prints for it).
pub fn describe(path: &Path) -> Result<Value> {
    let bytes = std::fs::metadata(path)
        .with_context(|| format!("cannot read {}", path.display()))?
        .len();
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let mut v = match ext {
        "h5" => describe_h5(path).with_context(|| format!("cannot read {}", path.display()))?,
        // The parquet crate asserts on some damaged files: its panic becomes the error.
        "parquet" => crate::archive::guarded(|| describe_parquet(path))
            .unwrap_or_else(|why| Err(anyhow::anyhow!("damaged Parquet file ({why})")))
            .with_context(|| format!("cannot read {}", path.display()))?,
        "mcap" => json!({ "format": "mcap" }),
        "xdmf" => json!({ "format": "xdmf" }),
        _ => anyhow::bail!(
            "{}: not an archive file; inspect takes a run directory or one of its files ({})",
            path.display(),
            super::stages::RUN_FILES.join(", ")
        ),
    };
    v["path"] = json!(path.display().to_string());
    v["bytes"] = json!(bytes);
    Ok(v)
}

/// A dtype as the archive schema spells it.
fn dtype_name(t: &TypeDescriptor) -> String {
    let bits = |s: &IntSize| match s {
        IntSize::U1 => 8,
        IntSize::U2 => 16,
        IntSize::U4 => 32,
        IntSize::U8 => 64,
    };
    match t {
        TypeDescriptor::Integer(s) => format!("i{}", bits(s)),
        TypeDescriptor::Unsigned(s) => format!("u{}", bits(s)),
        TypeDescriptor::Float(FloatSize::U4) => "f32".into(),
        TypeDescriptor::Float(FloatSize::U8) => "f64".into(),
        TypeDescriptor::Boolean => "bool".into(),
        TypeDescriptor::VarLenUnicode | TypeDescriptor::VarLenAscii => "string".into(),
        TypeDescriptor::FixedUnicode(_) | TypeDescriptor::FixedAscii(_) => "string".into(),
        other => format!("{other}"),
    }
}

fn attr_value(a: &hdf5::Attribute) -> Value {
    let t = a.dtype().and_then(|t| t.to_descriptor());
    match t {
        Ok(TypeDescriptor::Unsigned(_)) => a.read_scalar::<u64>().map(Value::from),
        Ok(TypeDescriptor::Integer(_)) => a.read_scalar::<i64>().map(Value::from),
        Ok(TypeDescriptor::Float(_)) => a
            .read_scalar::<f64>()
            .map(|x| serde_json::Number::from_f64(x).map_or(json!(x.to_string()), Value::Number)),
        _ => {
            return a
                .read_scalar::<VarLenUnicode>()
                .ok()
                .and_then(|s| crate::archive::h5::text(&s).ok())
                .map_or(Value::Null, Value::from)
        }
    }
    .unwrap_or(Value::Null)
}

fn attrs(loc: &hdf5::Location) -> Result<Map<String, Value>> {
    let mut m = Map::new();
    for name in loc.attr_names()? {
        m.insert(name.clone(), attr_value(&loc.attr(&name)?));
    }
    Ok(m)
}

fn describe_h5(path: &Path) -> Result<Value> {
    let f = crate::archive::h5::open_read(path).map_err(|e| anyhow::anyhow!(e.detail()))?;
    let mut items = Vec::new();
    fn walk(g: &hdf5::Group, prefix: &str, items: &mut Vec<Value>) -> Result<()> {
        for name in g.member_names()? {
            let full = format!("{prefix}/{name}");
            if let Ok(sub) = g.group(&name) {
                items.push(json!({ "path": full, "kind": "group", "attributes": attrs(&sub)? }));
                // The checkpoint is opaque restart state.
                if name != "checkpoint" {
                    walk(&sub, &full, items)?;
                }
            } else if let Ok(ds) = g.dataset(&name) {
                let dtype = ds.dtype().and_then(|t| t.to_descriptor());
                let units = ds.attr("units").ok().map(|a| attr_value(&a));
                items.push(json!({
                    "path": full,
                    "kind": "dataset",
                    "shape": ds.shape(),
                    "dtype": dtype.map_or("unknown".into(), |t| dtype_name(&t)),
                    "units": units,
                }));
            }
        }
        Ok(())
    }
    let root = attrs(&f)?;
    walk(&f, "", &mut items)?;
    crate::archive::check_version(
        path,
        &crate::archive::h5::root_attr(path, "schema_version")?,
    )?;
    Ok(json!({ "format": "hdf5", "attributes": root, "items": items }))
}

fn describe_parquet(path: &Path) -> Result<Value> {
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let file = std::fs::File::open(path)?;
    let b = ParquetRecordBatchReaderBuilder::try_new(file)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let md = b.metadata().file_metadata();
    let mut meta = Map::new();
    for k in md.key_value_metadata().into_iter().flatten() {
        if k.key != "ARROW:schema" {
            meta.insert(k.key.clone(), json!(k.value.clone().unwrap_or_default()));
        }
    }
    let columns: Vec<Value> = b
        .schema()
        .fields()
        .iter()
        .map(|f| {
            use arrow_schema::DataType as D;
            let dtype = match f.data_type() {
                D::UInt8 => "u8".into(),
                D::UInt32 => "u32".into(),
                D::UInt64 => "u64".into(),
                D::Int32 => "i32".into(),
                D::Int64 => "i64".into(),
                D::Float32 => "f32".into(),
                D::Float64 => "f64".into(),
                D::Boolean => "bool".into(),
                D::Utf8 | D::LargeUtf8 | D::Utf8View => "string".into(),
                other => other.to_string(),
            };
            json!({ "name": f.name(), "dtype": dtype, "units": f.metadata().get("units") })
        })
        .collect();
    Ok(json!({ "format": "parquet", "rows": md.num_rows(), "metadata": meta, "columns": columns }))
}

/// One line of an attribute's value: long or multi-line text is cut.
fn short(v: &Value) -> String {
    match v {
        Value::String(s) => {
            let first = s.lines().next().unwrap_or("");
            if s.len() > first.len() || first.len() > 80 {
                let cut: String = first.chars().take(60).collect();
                format!("{cut}... ({} chars)", s.chars().count())
            } else {
                s.clone()
            }
        }
        Value::Null => "?".into(),
        // Counts stored as f64 (in /results) read as the whole numbers they are.
        Value::Number(x)
            if x.as_f64()
                .is_some_and(|f| f.fract() == 0.0 && f.abs() < 1e15) =>
        {
            format!("{}", x.as_f64().unwrap_or(0.0) as i64)
        }
        other => other.to_string(),
    }
}

fn print_human(f: &Value) {
    let path = f["path"].as_str().unwrap_or("");
    match f["format"].as_str() {
        Some("parquet") => println!("== {path} ({} rows)", f["rows"]),
        _ => println!("== {path} ({} bytes)", f["bytes"]),
    }
    for (k, v) in f["attributes"].as_object().into_iter().flatten() {
        println!("  @{k} = {}", short(v));
    }
    // The archives a file was made from, one per line (a run's packing and calibration).
    let inputs = f["attributes"]["inputs_sha256"]
        .as_str()
        .and_then(|t| serde_json::from_str::<Map<String, Value>>(t).ok());
    for (name, sha) in inputs.iter().flatten() {
        let what = if name.ends_with("calibrate.h5") {
            "calibration"
        } else {
            "input"
        };
        println!("  {what}: {name} (sha256 {})", sha.as_str().unwrap_or("?"));
    }
    for (k, v) in f["metadata"].as_object().into_iter().flatten() {
        println!("  {k} = {}", short(v));
    }
    for it in f["items"].as_array().into_iter().flatten() {
        let p = it["path"].as_str().unwrap_or("");
        if it["kind"] == "group" {
            println!("  {p}/");
            for (k, v) in it["attributes"].as_object().into_iter().flatten() {
                println!("    @{k} = {}", short(v));
            }
        } else {
            let shape: Vec<String> = it["shape"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|d| d.to_string())
                .collect();
            println!(
                "  {p} [{}] {} [{}]",
                shape.join(", "),
                it["dtype"].as_str().unwrap_or(""),
                short(&it["units"])
            );
        }
    }
    for c in f["columns"].as_array().into_iter().flatten() {
        println!(
            "  column {} {} [{}]",
            c["name"].as_str().unwrap_or(""),
            c["dtype"].as_str().unwrap_or(""),
            c["units"].as_str().unwrap_or("")
        );
    }
}
