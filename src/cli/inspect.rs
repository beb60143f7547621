//! `dempipe inspect`: what an archive holds (groups, shapes, provenance, key results).

use anyhow::{Context, Result};
use hdf5::types::VarLenUnicode;
use std::path::Path;

pub fn inspect(path: &Path) -> Result<()> {
    if path.is_dir() {
        for name in [
            "pack.h5",
            "run.h5",
            "events.parquet",
            "series.parquet",
            "run.mcap",
        ] {
            let p = path.join(name);
            if p.exists() {
                inspect_file(&p)?;
            }
        }
        return Ok(());
    }
    inspect_file(path)
}

fn inspect_file(path: &Path) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "h5" => inspect_h5(path),
        "parquet" => inspect_parquet(path),
        _ => {
            let len = std::fs::metadata(path)?.len();
            println!("== {} ({len} bytes)", path.display());
            Ok(())
        }
    }
}

fn attr_text(a: &hdf5::Attribute) -> String {
    if let Ok(s) = a.read_scalar::<VarLenUnicode>() {
        let s = s.as_str();
        let first = s.lines().next().unwrap_or("");
        if s.len() > first.len() || first.len() > 80 {
            format!("{}... ({} chars)", &first[..first.len().min(60)], s.len())
        } else {
            s.to_string()
        }
    } else if let Ok(v) = a.read_scalar::<f64>() {
        format!("{v:.6e}")
    } else if let Ok(v) = a.read_scalar::<u64>() {
        v.to_string()
    } else {
        "?".into()
    }
}

fn inspect_h5(path: &Path) -> Result<()> {
    let f = hdf5::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    println!("== {}", path.display());
    for name in f.attr_names()? {
        println!("  @{name} = {}", attr_text(&f.attr(&name)?));
    }
    fn walk(g: &hdf5::Group, prefix: &str) -> Result<()> {
        for name in g.member_names()? {
            let full = format!("{prefix}/{name}");
            if let Ok(sub) = g.group(&name) {
                println!("  {full}/");
                for a in sub.attr_names()? {
                    println!("    @{a} = {}", attr_text(&sub.attr(&a)?));
                }
                if name != "checkpoint" {
                    walk(&sub, &full)?;
                }
            } else if let Ok(ds) = g.dataset(&name) {
                let units = ds
                    .attr("units")
                    .ok()
                    .map(|a| attr_text(&a))
                    .unwrap_or_default();
                println!(
                    "  {full} {:?} {} [{}]",
                    ds.shape(),
                    ds.dtype()
                        .map(|t| format!("{:?}", t.to_descriptor()))
                        .unwrap_or_default(),
                    units
                );
            }
        }
        Ok(())
    }
    walk(&f, "")?;
    crate::archive::check_version(
        path,
        &crate::archive::h5::root_attr(path, "schema_version")?,
    )?;
    Ok(())
}

fn inspect_parquet(path: &Path) -> Result<()> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let file = std::fs::File::open(path)?;
    let r = SerializedFileReader::new(file)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let md = r.metadata().file_metadata();
    println!("== {} ({} rows)", path.display(), md.num_rows());
    if let Some(kv) = md.key_value_metadata() {
        for k in kv {
            if k.key != "ARROW:schema" {
                println!("  {} = {}", k.key, k.value.as_deref().unwrap_or(""));
            }
        }
    }
    for c in md.schema_descr().columns() {
        println!("  column {} ({:?})", c.name(), c.physical_type());
    }
    Ok(())
}
