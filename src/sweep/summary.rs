//! The sweep's summary: `summary.parquet` (one row per cell: axis values, derived columns, status,
//! the run's results and the failure pattern with its features), `summary.md` with the pattern
//! map of thesis table 6.7, and the figure `mobility_map` (PNG and SVG).

use super::run::{Layout, Prepared};
use super::Sweep;
use crate::analyse::table::Table;
use crate::archive::h5;
use anyhow::{Context, Result};
use arrow_array::cast::AsArray;
use arrow_array::types::{Float32Type, Float64Type, Int32Type, Int64Type, UInt32Type, UInt64Type};
use arrow_array::{Array, ArrayRef};
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Numbers taken from a run file's `/results`, with their units.
const RESULTS: &[(&str, &str)] = &[
    ("breakdown_pressure_pa", "Pa"),
    ("initiation_pressure_pa", "Pa"),
    ("fracture_orientation_deg", "deg"),
    ("cracks_tensile", "1"),
    ("cracks_shear", "1"),
    ("steps", "1"),
    ("particles", "1"),
    ("wall_seconds", "s"),
];

/// What a cell's run left behind.
#[derive(Debug, Clone, Default)]
pub struct Row {
    pub cell: String,
    /// finished, failed or missing.
    pub status: &'static str,
    pub pattern: Option<String>,
    pub pattern_rule: Option<String>,
    pub results: BTreeMap<String, f64>,
    /// Feature name (without the prefix) -> (value, units).
    pub features: BTreeMap<String, (f64, String)>,
}

/// Status of a cell: finished (run fresh, with a stop reason), failed (the last attempt left a
/// stderr.txt), else missing (never run, stale, or interrupted). Also returns notes on files
/// that could not be read.
pub fn collect(cells: &[Prepared]) -> (Vec<Row>, Vec<String>) {
    let mut notes = Vec::new();
    let rows = cells
        .iter()
        .map(|p| {
            let dir = p.run_dir();
            let mut row = Row {
                cell: p.cell.name.clone(),
                status: "missing",
                ..Row::default()
            };
            if crate::run::stages::run_is_finished(&p.pipeline) {
                row.status = "finished";
                row.results = h5::results_numbers(&dir.join("run.h5")).unwrap_or_default();
                let path = dir.join("analysis/pattern.parquet");
                if let Err(e) = read_pattern(&path, &mut row) {
                    notes.push(format!("cannot read {}: {e}", path.display()));
                }
            } else if dir.join("stderr.txt").exists() {
                row.status = "failed";
            }
            row
        })
        .collect();
    (rows, notes)
}

/// One-row `pattern.parquet`: string columns `pattern` and `rule`, every numeric column a
/// feature. A file that cannot be read leaves the row without a pattern and says why.
fn read_pattern(path: &Path, row: &mut Row) -> Result<(), String> {
    let file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e.to_string()),
    };
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .and_then(|b| b.build())
        .map_err(|e| e.to_string())?;
    let batch = match reader.into_iter().next() {
        None => return Ok(()),
        Some(b) => b.map_err(|e| e.to_string())?,
    };
    if batch.num_rows() == 0 {
        return Ok(());
    }
    let schema = batch.schema();
    for (field, col) in schema.fields().iter().zip(batch.columns()) {
        let name = field.name().as_str();
        if let Some(s) = first_text(col) {
            match name {
                "pattern" => row.pattern = Some(s),
                "rule" => row.pattern_rule = Some(s),
                _ => {}
            }
        } else if let Some(v) = first_number(col) {
            let units = field
                .metadata()
                .get("units")
                .cloned()
                .unwrap_or_else(|| "1".into());
            row.features.insert(name.to_string(), (v, units));
        }
    }
    Ok(())
}

fn first_text(a: &ArrayRef) -> Option<String> {
    if a.is_null(0) {
        return None;
    }
    match a.data_type() {
        DataType::Utf8 => Some(a.as_string::<i32>().value(0).to_string()),
        DataType::LargeUtf8 => Some(a.as_string::<i64>().value(0).to_string()),
        DataType::Utf8View => Some(a.as_string_view().value(0).to_string()),
        _ => None,
    }
}

fn first_number(a: &ArrayRef) -> Option<f64> {
    if a.is_null(0) {
        return None;
    }
    Some(match a.data_type() {
        DataType::Float64 => a.as_primitive::<Float64Type>().value(0),
        DataType::Float32 => a.as_primitive::<Float32Type>().value(0) as f64,
        DataType::Int64 => a.as_primitive::<Int64Type>().value(0) as f64,
        DataType::Int32 => a.as_primitive::<Int32Type>().value(0) as f64,
        DataType::UInt64 => a.as_primitive::<UInt64Type>().value(0) as f64,
        DataType::UInt32 => a.as_primitive::<UInt32Type>().value(0) as f64,
        DataType::Boolean => f64::from(u8::from(a.as_boolean().value(0))),
        _ => return None,
    })
}

/// Write `summary.parquet`, `summary.md` and the map figure; returns notes for the user.
pub fn write(sweep: &Sweep, layout: &Layout, cells: &[Prepared]) -> Result<Vec<String>> {
    let (rows, mut notes) = collect(cells);
    std::fs::create_dir_all(&layout.dir)
        .with_context(|| format!("cannot create {}", layout.dir.display()))?;
    write_parquet(sweep, &layout.dir.join("summary.parquet"), cells, &rows)?;
    notes.extend(super::gather::write(sweep, &layout.dir, cells, &rows)?);
    let md = markdown(sweep, cells, &rows);
    crate::archive::write_atomic(&layout.dir.join("summary.md"), |tmp| {
        std::fs::write(tmp, &md).map_err(crate::archive::ArchiveError::io(tmp))
    })?;
    if let Some(m) = &sweep.map {
        if let Err(e) = map_figure(sweep, cells, &rows, m, &layout.dir) {
            notes.push(format!("mobility_map not drawn: {e}"));
        }
    }
    Ok(notes)
}

fn write_parquet(sweep: &Sweep, path: &Path, cells: &[Prepared], rows: &[Row]) -> Result<()> {
    let mut t = Table::default().str("cell", rows.iter().map(|r| &r.cell));
    t = t.str("status", rows.iter().map(|r| r.status));
    for (k, a) in sweep.axes.iter().enumerate() {
        t = t.f64(&a.name, &a.units, cells.iter().map(|p| p.cell.values[k]));
    }
    for d in &sweep.derived {
        t = t.f64(&d.name, &d.units, cells.iter().map(|p| d.value(&p.cell)));
    }
    t = t.opt_str("pattern", rows.iter().map(|r| r.pattern.as_deref()));
    t = t.opt_str(
        "pattern_rule",
        rows.iter().map(|r| r.pattern_rule.as_deref()),
    );
    for (name, units) in RESULTS {
        t = t.opt_f64(
            name,
            units,
            rows.iter().map(|r| r.results.get(*name).copied()),
        );
    }
    let mut features: BTreeMap<&str, &str> = BTreeMap::new();
    for r in rows {
        for (k, (_, u)) in &r.features {
            features.entry(k.as_str()).or_insert(u.as_str());
        }
    }
    for (name, units) in features {
        t = t.opt_f64(
            &format!("feature_{name}"),
            units,
            rows.iter().map(|r| r.features.get(name).map(|f| f.0)),
        );
    }
    let meta = BTreeMap::from([
        ("sweep_name".to_string(), sweep.name.clone()),
        ("sweep_sha256".to_string(), sweep.sha256.clone()),
        ("cells".to_string(), rows.len().to_string()),
    ]);
    t.write_schema(path, "dempipe.sweep.summary", &meta)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

fn num(v: Option<f64>, scale: f64, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{:.*}", digits, x * scale))
}

/// What a map cell shows: the pattern, `-` when the run is missing.
fn shown(r: &Row) -> String {
    match (r.status, &r.pattern) {
        (_, Some(p)) => p.clone(),
        ("finished", None) => "?".into(),
        ("failed", None) => "failed".into(),
        _ => "-".into(),
    }
}

fn markdown(sweep: &Sweep, cells: &[Prepared], rows: &[Row]) -> String {
    let mut s = String::new();
    let count = |st: &str| rows.iter().filter(|r| r.status == st).count();
    let _ = writeln!(s, "# Sweep {}\n", sweep.name);
    let _ = writeln!(
        s,
        "{} cells: {} finished, {} failed, {} missing. Sweep file SHA-256 `{}`.\n",
        rows.len(),
        count("finished"),
        count("failed"),
        count("missing"),
        sweep.sha256
    );
    if let Some(m) = &sweep.map {
        let _ = writeln!(
            s,
            "## Pattern map\n\nRows: {}; columns: {} (descending){}. `-`: no run, `?`: no pattern \
             recorded.\n",
            m.rows,
            m.columns,
            if m.split.is_empty() {
                String::new()
            } else {
                format!(", from {}", m.split.join(", "))
            }
        );
        let grid = map_grid(sweep, cells, rows, m);
        let _ = write!(s, "| {} \\ {} |", m.rows, m.columns);
        for c in &grid.columns {
            let _ = write!(s, " {} |", super::format_value(c.0));
        }
        s.push_str("\n|---|");
        s.push_str(&"---|".repeat(grid.columns.len()));
        s.push('\n');
        if !m.split.is_empty() {
            s.push_str("| |");
            for c in &grid.columns {
                let parts: Vec<String> = m
                    .split
                    .iter()
                    .zip(&c.1)
                    .map(|(n, v)| format!("{n} {}", super::format_value(*v)))
                    .collect();
                let _ = write!(s, " *{}* |", parts.join(", "));
            }
            s.push('\n');
        }
        for (ri, rv) in grid.rows.iter().enumerate() {
            let _ = write!(s, "| {} |", super::format_value(*rv));
            for ci in 0..grid.columns.len() {
                let _ = write!(s, " {} |", grid.text[ri][ci]);
            }
            s.push('\n');
        }
        s.push('\n');
    }
    let _ = writeln!(s, "## Cells\n");
    s.push_str(
        "| cell | status | pattern | breakdown [MPa] | initiation [MPa] | steps | wall [s] |\n",
    );
    s.push_str("|---|---|---|---|---|---|---|\n");
    for r in rows {
        let g = |k: &str| r.results.get(k).copied();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.cell,
            r.status,
            r.pattern.as_deref().unwrap_or("-"),
            num(g("breakdown_pressure_pa"), 1e-6, 3),
            num(g("initiation_pressure_pa"), 1e-6, 3),
            num(g("steps"), 1.0, 0),
            num(g("wall_seconds"), 1.0, 1),
        );
    }
    s
}

/// The map's rows (ascending), columns (value descending, then the split values) and texts.
struct Grid {
    rows: Vec<f64>,
    columns: Vec<(f64, Vec<f64>)>,
    text: Vec<Vec<String>>,
}

fn map_grid(sweep: &Sweep, cells: &[Prepared], rows: &[Row], m: &super::MapSpec) -> Grid {
    let rv = |p: &Prepared| sweep.column_value(&p.cell, &m.rows).unwrap_or(f64::NAN);
    let cv = |p: &Prepared| {
        let split: Vec<f64> = m
            .split
            .iter()
            .filter_map(|n| sweep.column_value(&p.cell, n))
            .collect();
        (
            sweep.column_value(&p.cell, &m.columns).unwrap_or(f64::NAN),
            split,
        )
    };
    let mut row_values: Vec<f64> = cells.iter().map(rv).collect();
    row_values.sort_by(f64::total_cmp);
    row_values.dedup();
    let mut columns: Vec<(f64, Vec<f64>)> = cells.iter().map(cv).collect();
    columns.sort_by(|a, b| {
        b.0.total_cmp(&a.0).then_with(|| {
            a.1.iter()
                .zip(&b.1)
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        })
    });
    columns.dedup();
    let mut text = vec![vec![Vec::<String>::new(); columns.len()]; row_values.len()];
    for (p, r) in cells.iter().zip(rows) {
        let ri = row_values.iter().position(|v| v.total_cmp(&rv(p)).is_eq());
        let c = cv(p);
        let ci = columns.iter().position(|x| *x == c);
        if let (Some(ri), Some(ci)) = (ri, ci) {
            let t = shown(r);
            if !text[ri][ci].contains(&t) {
                text[ri][ci].push(t);
            }
        }
    }
    let text = text
        .into_iter()
        .map(|row| {
            row.into_iter()
                .map(|v| {
                    if v.is_empty() {
                        "-".into()
                    } else {
                        v.join(", ")
                    }
                })
                .collect()
        })
        .collect();
    Grid {
        rows: row_values,
        columns,
        text,
    }
}

const PALETTE: [plotters::style::RGBColor; 8] = [
    plotters::style::RGBColor(200, 30, 30),
    plotters::style::RGBColor(30, 60, 200),
    plotters::style::RGBColor(20, 140, 60),
    plotters::style::RGBColor(220, 140, 0),
    plotters::style::RGBColor(130, 40, 160),
    plotters::style::RGBColor(0, 150, 160),
    plotters::style::RGBColor(120, 80, 40),
    plotters::style::RGBColor(230, 60, 160),
];

/// What the map figure shows: points (x, y, label) and which labels are patterns.
struct MapData {
    pts: Vec<(f64, f64, String)>,
    labels: Vec<(String, bool)>,
    caption: String,
    x_desc: String,
    y_desc: String,
    x: (f64, f64),
    y: (f64, f64),
    log: bool,
}

/// x = the map's column value (log scale when all positive), y = its row value, one marker
/// colour per pattern; cells without a pattern are grey crosses.
fn map_figure(
    sweep: &Sweep,
    cells: &[Prepared],
    rows: &[Row],
    m: &super::MapSpec,
    dir: &Path,
) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    if !crate::analyse::figures::font_ready() {
        return Err("no TrueType font found (install fonts-dejavu-core)".into());
    }
    let pts: Vec<(f64, f64, String)> = cells
        .iter()
        .zip(rows)
        .filter_map(|(p, r)| {
            let x = sweep.column_value(&p.cell, &m.columns)?;
            let y = sweep.column_value(&p.cell, &m.rows)?;
            let label = match (&r.pattern, r.status) {
                (Some(p), _) => p.clone(),
                (None, "finished") => "no pattern recorded".into(),
                (None, st) => st.to_string(),
            };
            Some((x, y, label))
        })
        .collect();
    let mut labels: Vec<String> = pts.iter().map(|p| p.2.clone()).collect();
    labels.sort();
    labels.dedup();
    let labels = labels
        .into_iter()
        .map(|l| {
            let named = rows
                .iter()
                .any(|r| r.pattern.as_deref() == Some(l.as_str()));
            (l, named)
        })
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y, _) in &pts {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    if pts.is_empty() {
        (x0, x1, y0, y1) = (1.0, 10.0, 0.0, 1.0);
    }
    let dy = if y1 > y0 { 0.08 * (y1 - y0) } else { 0.5 };
    let log = x0 > 0.0;
    let x = if log {
        (x0 / 2.0, x1 * 2.0)
    } else {
        let dx = if x1 > x0 { 0.08 * (x1 - x0) } else { 0.5 };
        (x0 - dx, x1 + dx)
    };
    let data = MapData {
        pts,
        labels,
        caption: format!("{}: pattern by {} and {}", sweep.name, m.columns, m.rows),
        x_desc: m.columns.clone(),
        y_desc: m.rows.clone(),
        x,
        y: (y0 - dy, y1 + dy),
        log,
    };
    let size = (1000, 700);
    let png = dir.join("mobility_map.png");
    let tmp = dir.join(".mobility_map.tmp.png");
    draw_map(BitMapBackend::new(&tmp, size).into_drawing_area(), &data)?;
    std::fs::rename(&tmp, &png)?;
    let svg = dir.join("mobility_map.svg");
    let tmp = dir.join(".mobility_map.tmp.svg");
    draw_map(SVGBackend::new(&tmp, size).into_drawing_area(), &data)?;
    std::fs::rename(&tmp, &svg)?;
    Ok(())
}

fn draw_map<DB: plotters::prelude::DrawingBackend>(
    root: plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    d: &MapData,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    root.fill(&WHITE)?;
    let mut b = ChartBuilder::on(&root);
    b.caption(&d.caption, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60);
    // The two axis kinds are different chart types; the drawing is the same.
    macro_rules! plot {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(d.x_desc.as_str())
                .y_desc(d.y_desc.as_str())
                .draw()?;
            for (k, (label, named)) in d.labels.iter().enumerate() {
                let pts = d.pts.iter().filter(|p| p.2 == *label).map(|p| (p.0, p.1));
                if *named {
                    let c = PALETTE[k % PALETTE.len()];
                    chart
                        .draw_series(pts.map(|xy| Circle::new(xy, 7, c.filled())))?
                        .label(label.as_str())
                        .legend(move |(a, b)| Circle::new((a + 8, b), 5, c.filled()));
                } else {
                    let c = RGBColor(140, 140, 140);
                    chart
                        .draw_series(pts.map(|xy| Cross::new(xy, 6, c.stroke_width(2))))?
                        .label(label.as_str())
                        .legend(move |(a, b)| Cross::new((a + 8, b), 5, c.stroke_width(2)));
                }
            }
            chart
                .configure_series_labels()
                .border_style(BLACK)
                .background_style(WHITE.mix(0.8))
                .draw()?;
        }};
    }
    if d.log {
        plot!(b.build_cartesian_2d((d.x.0..d.x.1).log_scale(), d.y.0..d.y.1)?);
    } else {
        plot!(b.build_cartesian_2d(d.x.0..d.x.1, d.y.0..d.y.1)?);
    }
    root.present()?;
    Ok(())
}
