//! Parameter sweeps (DESIGN sections 2 and 9): a sweep file names a base pipeline and axes, each
//! axis a dotted pipeline key and the values it takes. The cells are the full grid (cartesian
//! product of the axes) plus extra cells given one by one; each cell is a pipeline file of its own,
//! run as a child `dempipe run`, and the sweep ends with a summary table of every cell. No physics
//! here: the cells are ordinary pipelines.

pub mod gather;
pub mod run;
pub mod snakemake;
pub mod summary;
pub mod yaml;

use crate::config::ConfigError;
use serde::Deserialize;
use serde_saphyr::{Location, Spanned};
use std::path::{Path, PathBuf};
use yaml::Node;

/// Summary columns a sweep's own names must not take.
const RESERVED: &[&str] = &[
    "cell",
    "status",
    "pattern",
    "pattern_rule",
    "breakdown_pressure_pa",
    "initiation_pressure_pa",
    "steps",
    "particles",
    "wall_seconds",
];

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    name: Option<Spanned<String>>,
    base: Option<Spanned<String>>,
    output: Option<Spanned<String>>,
    threads_per_run: Option<Spanned<u64>>,
    #[serde(default)]
    axes: Vec<RawAxis>,
    #[serde(default)]
    extra: Vec<Spanned<Node>>,
    derived: Option<Spanned<Node>>,
    map: Option<RawMap>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxis {
    name: Spanned<String>,
    key: Spanned<String>,
    values: Spanned<Vec<f64>>,
    set: Option<Spanned<Node>>,
    units: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMap {
    rows: Spanned<String>,
    columns: Spanned<String>,
    #[serde(default)]
    split: Vec<Spanned<String>>,
}

/// What an axis writes to its key for a value.
#[derive(Debug, Clone, PartialEq)]
pub enum SetRule {
    /// The value itself, as a number.
    Value,
    /// `{}` replaced by the value (a number again when the result is one).
    Template(String),
    /// One entry per axis value, in order.
    List(Vec<Node>),
}

#[derive(Debug, Clone)]
pub struct Axis {
    /// Column name in the summary, and part of the cell names.
    pub name: String,
    /// Dotted key of the pipeline it overrides.
    pub key: String,
    pub values: Vec<f64>,
    pub set: SetRule,
    /// Units of the axis value in the summary (the value, not what is written to the key).
    pub units: String,
    /// Line and column of the axis's key in the sweep file.
    pub line: u64,
    pub column: u64,
}

impl Axis {
    /// The YAML node written to `key` for `value`.
    pub fn node_for(&self, value: f64) -> Result<Node, String> {
        match &self.set {
            SetRule::Value => Ok(Node::number(value)),
            SetRule::Template(t) => {
                let text = t.replace("{}", &format_value(value));
                Ok(match text.trim().parse::<f64>() {
                    Ok(v) => Node::number(v),
                    Err(_) => Node::Str(text),
                })
            }
            SetRule::List(nodes) => self
                .values
                .iter()
                .position(|v| *v == value)
                .map(|k| nodes[k].clone())
                .ok_or_else(|| {
                    format!(
                        "{} is not among the values of axis {} and its `set` is a list",
                        format_value(value),
                        self.name
                    )
                }),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    Div,
    Mul,
}

/// A summary column computed from two axes (`mobility = permeability / viscosity`).
#[derive(Debug, Clone)]
pub struct Derived {
    pub name: String,
    pub left: usize,
    pub op: Op,
    pub right: usize,
    pub units: String,
}

/// Which columns of the summary form the pattern map (thesis table 6.7): one row per value of
/// `rows`, one column per value of `columns` (descending) and of the `split` axes behind it.
#[derive(Debug, Clone)]
pub struct MapSpec {
    pub rows: String,
    pub columns: String,
    pub split: Vec<String>,
}

/// One cell: a value for every axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    pub name: String,
    pub values: Vec<f64>,
}

/// A resolved sweep file.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub name: String,
    pub path: PathBuf,
    pub sha256: String,
    pub base: PathBuf,
    pub base_tree: Node,
    /// Output root (`--out` replaces it); `None` falls back to `out`.
    pub output: Option<PathBuf>,
    pub threads_per_run: usize,
    pub axes: Vec<Axis>,
    pub derived: Vec<Derived>,
    pub map: Option<MapSpec>,
    /// Grid cells first (last axis fastest), then the extra cells in file order.
    pub cells: Vec<Cell>,
}

/// Axis values in names and templates: shortest form, no trailing zeros (`5`, `0.05`, `22.5`),
/// exponent form when tiny or huge (`1e-9`, not nine zeros).
pub fn format_value(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-4..1e15).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn cell_name(axes: &[Axis], values: &[f64]) -> String {
    axes.iter()
        .zip(values)
        .map(|(a, v)| format!("{}-{}", a.name, format_value(*v)))
        .collect::<Vec<_>>()
        .join("_")
}

struct Errors {
    file: String,
    list: Vec<ConfigError>,
}

impl Errors {
    fn push(&mut self, path: &str, loc: Option<Location>, message: String) {
        let (line, column) = loc.map(|l| (l.line(), l.column())).unwrap_or((0, 0));
        self.list.push(ConfigError {
            file: self.file.clone(),
            path: path.to_string(),
            line,
            column,
            message,
        });
    }
}

fn plain_name(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Read and resolve a sweep file; every problem is reported with its key path and line.
pub fn load(path: &Path) -> Result<Sweep, Vec<ConfigError>> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        vec![ConfigError::whole_file(
            &file,
            format!("cannot read the sweep file: {e}"),
        )]
    })?;
    parse(&text, path)
}

/// Parse and resolve sweep text; `path` places the base pipeline (relative to its directory).
pub fn parse(text: &str, path: &Path) -> Result<Sweep, Vec<ConfigError>> {
    let mut e = Errors {
        file: path.display().to_string(),
        list: Vec::new(),
    };
    let raw: RawSweep = serde_saphyr::from_str(text).map_err(|err| {
        vec![ConfigError {
            file: e.file.clone(),
            path: String::new(),
            line: 0,
            column: 0,
            message: err.to_string(),
        }]
    })?;
    let name = raw
        .name
        .as_ref()
        .map(|s| s.value.clone())
        .unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_else(|| "sweep".into())
        });
    if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
        e.push(
            "name",
            raw.name.as_ref().map(|s| s.referenced),
            format!("'{name}' must be a plain file name (no '/', not empty)"),
        );
    }
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut base = PathBuf::new();
    let mut base_tree = Node::Map(Vec::new());
    match &raw.base {
        None => e.push(
            "base",
            None,
            "is required: the pipeline the cells start from, relative to the sweep file".into(),
        ),
        Some(b) => {
            base = dir.join(&b.value);
            match std::fs::read_to_string(&base) {
                Err(err) => e.push(
                    "base",
                    Some(b.referenced),
                    format!("cannot read {}: {err}", base.display()),
                ),
                Ok(t) => match yaml::parse(&t) {
                    Ok(n @ Node::Map(_)) => base_tree = n,
                    Ok(_) => e.push(
                        "base",
                        Some(b.referenced),
                        format!("{} is not a YAML map", base.display()),
                    ),
                    Err(err) => e.push(
                        "base",
                        Some(b.referenced),
                        format!("{}: {err}", base.display()),
                    ),
                },
            }
        }
    }
    let threads_per_run = match &raw.threads_per_run {
        None => 1,
        Some(t) if t.value >= 1 => t.value as usize,
        Some(t) => {
            e.push(
                "threads_per_run",
                Some(t.referenced),
                format!("value {} is outside the allowed range [1, inf)", t.value),
            );
            1
        }
    };

    let mut axes: Vec<Axis> = Vec::new();
    if raw.axes.is_empty() {
        e.push("axes", None, "is required: at least one axis".into());
    }
    for (k, a) in raw.axes.iter().enumerate() {
        let at = format!("axes[{k}]");
        let an = &a.name.value;
        if !plain_name(an) {
            e.push(
                &format!("{at}.name"),
                Some(a.name.referenced),
                format!("'{an}' must be letters, digits and '_' only (it names columns and cells)"),
            );
        }
        if RESERVED.contains(&an.as_str()) || axes.iter().any(|x| x.name == *an) {
            e.push(
                &format!("{at}.name"),
                Some(a.name.referenced),
                format!("'{an}' is taken (by another axis or a summary column)"),
            );
        }
        let key = &a.key.value;
        if key.is_empty() || key.split('.').any(|p| p.is_empty()) || key == "name" {
            e.push(
                &format!("{at}.key"),
                Some(a.key.referenced),
                format!("'{key}' must be a dotted pipeline key such as fluid.viscosity (not name)"),
            );
        }
        if axes.iter().any(|x| x.key == *key) {
            e.push(
                &format!("{at}.key"),
                Some(a.key.referenced),
                format!("'{key}' is already set by another axis"),
            );
        }
        let values = a.values.value.clone();
        if values.is_empty() {
            e.push(
                &format!("{at}.values"),
                Some(a.values.referenced),
                "needs at least one value".into(),
            );
        }
        for (i, v) in values.iter().enumerate() {
            if !v.is_finite() {
                e.push(
                    &format!("{at}.values"),
                    Some(a.values.referenced),
                    format!("value {v} is not finite"),
                );
            } else if values[..i].contains(v) {
                e.push(
                    &format!("{at}.values"),
                    Some(a.values.referenced),
                    format!("value {} appears twice", format_value(*v)),
                );
            }
        }
        let set = match &a.set {
            None => SetRule::Value,
            Some(s) => match &s.value {
                Node::Str(t) if t.contains("{}") => SetRule::Template(t.clone()),
                Node::Str(t) => {
                    e.push(
                        &format!("{at}.set"),
                        Some(s.referenced),
                        format!("template '{t}' has no '{{}}' for the value"),
                    );
                    SetRule::Value
                }
                Node::Seq(list) => {
                    if list.len() != values.len() {
                        e.push(
                            &format!("{at}.set"),
                            Some(s.referenced),
                            format!(
                                "has {} entries but values has {}: give one per value, or a template such as \"{{}} mPa.s\"",
                                list.len(),
                                values.len()
                            ),
                        );
                    }
                    if list
                        .iter()
                        .any(|n| matches!(n, Node::Seq(_) | Node::Map(_) | Node::Null))
                    {
                        e.push(
                            &format!("{at}.set"),
                            Some(s.referenced),
                            "entries must be scalars (numbers or strings such as \"11.83 um\")"
                                .into(),
                        );
                    }
                    SetRule::List(list.clone())
                }
                _ => {
                    e.push(
                        &format!("{at}.set"),
                        Some(s.referenced),
                        "must be a template string (\"{} mPa.s\") or a list with one entry per value"
                            .into(),
                    );
                    SetRule::Value
                }
            },
        };
        axes.push(Axis {
            name: an.clone(),
            key: key.clone(),
            values,
            set,
            units: a.units.clone().unwrap_or_else(|| "1".into()),
            line: a.key.referenced.line(),
            column: a.key.referenced.column(),
        });
    }
    let axis_index = |n: &str| axes.iter().position(|a| a.name == n);

    let mut derived: Vec<Derived> = Vec::new();
    if let Some(d) = &raw.derived {
        match &d.value {
            Node::Map(entries) => {
                for (dn, expr) in entries {
                    let at = format!("derived.{dn}");
                    if !plain_name(dn)
                        || RESERVED.contains(&dn.as_str())
                        || axis_index(dn).is_some()
                        || derived.iter().any(|x| x.name == *dn)
                    {
                        e.push(
                            &at,
                            Some(d.referenced),
                            format!("'{dn}' must be a new name of letters, digits and '_'"),
                        );
                        continue;
                    }
                    let parsed = match expr {
                        Node::Str(s) => {
                            let op = if s.contains('/') { Op::Div } else { Op::Mul };
                            let sep = if op == Op::Div { '/' } else { '*' };
                            let parts: Vec<&str> = s.split(sep).map(str::trim).collect();
                            match parts[..] {
                                [l, r] => match (axis_index(l), axis_index(r)) {
                                    (Some(l), Some(r)) => Some((l, op, r)),
                                    _ => None,
                                },
                                _ => None,
                            }
                        }
                        _ => None,
                    };
                    match parsed {
                        Some((left, op, right)) => {
                            let sym = if op == Op::Div { "/" } else { "*" };
                            let units = format!("{}{sym}{}", axes[left].units, axes[right].units);
                            derived.push(Derived {
                                name: dn.clone(),
                                left,
                                op,
                                right,
                                units,
                            });
                        }
                        None => e.push(
                            &at,
                            Some(d.referenced),
                            "must be 'AXIS / AXIS' or 'AXIS * AXIS' with two axis names".into(),
                        ),
                    }
                }
            }
            _ => e.push(
                "derived",
                Some(d.referenced),
                "must be a map: column name -> 'AXIS / AXIS'".into(),
            ),
        }
    }

    let map = raw.map.as_ref().map(|m| {
        let known = |n: &str| axis_index(n).is_some() || derived.iter().any(|d| d.name == n);
        for (k, s) in [("rows", &m.rows), ("columns", &m.columns)] {
            if !known(&s.value) {
                e.push(
                    &format!("map.{k}"),
                    Some(s.referenced),
                    format!("'{}' is not an axis or derived column", s.value),
                );
            }
        }
        for s in &m.split {
            if axis_index(&s.value).is_none() {
                e.push(
                    "map.split",
                    Some(s.referenced),
                    format!("'{}' is not an axis", s.value),
                );
            }
        }
        MapSpec {
            rows: m.rows.value.clone(),
            columns: m.columns.value.clone(),
            split: m.split.iter().map(|s| s.value.clone()).collect(),
        }
    });

    // The grid, last axis fastest.
    let mut cells: Vec<Cell> = Vec::new();
    if !axes.is_empty() && axes.iter().all(|a| !a.values.is_empty()) {
        let mut idx = vec![0usize; axes.len()];
        'grid: loop {
            let values: Vec<f64> = axes.iter().zip(&idx).map(|(a, &i)| a.values[i]).collect();
            cells.push(Cell {
                name: cell_name(&axes, &values),
                values,
            });
            for d in (0..axes.len()).rev() {
                idx[d] += 1;
                if idx[d] < axes[d].values.len() {
                    continue 'grid;
                }
                idx[d] = 0;
            }
            break;
        }
    }
    for (k, x) in raw.extra.iter().enumerate() {
        let at = format!("extra[{k}]");
        let Node::Map(entries) = &x.value else {
            e.push(
                &at,
                Some(x.referenced),
                "must be a map: axis name -> value (or list of values)".into(),
            );
            continue;
        };
        let mut choices: Vec<Vec<f64>> = Vec::new();
        let mut ok = true;
        for (name, _) in entries {
            if axis_index(name).is_none() {
                e.push(
                    &format!("{at}.{name}"),
                    Some(x.referenced),
                    format!("'{name}' is not an axis"),
                );
                ok = false;
            }
        }
        for a in &axes {
            let vals = match entries.iter().find(|(n, _)| *n == a.name).map(|(_, v)| v) {
                None => {
                    e.push(
                        &at,
                        Some(x.referenced),
                        format!(
                            "has no value for axis {} (an extra cell names every axis)",
                            a.name
                        ),
                    );
                    ok = false;
                    continue;
                }
                Some(Node::Seq(list)) => list.iter().map(Node::as_f64).collect::<Option<Vec<_>>>(),
                Some(n) => n.as_f64().map(|v| vec![v]),
            };
            match vals {
                Some(v) if !v.is_empty() => {
                    for value in &v {
                        if let Err(m) = a.node_for(*value) {
                            e.push(&format!("{at}.{}", a.name), Some(x.referenced), m);
                            ok = false;
                        }
                    }
                    choices.push(v);
                }
                _ => {
                    e.push(
                        &format!("{at}.{}", a.name),
                        Some(x.referenced),
                        "must be a number or a list of numbers".into(),
                    );
                    ok = false;
                }
            }
        }
        if !ok {
            continue;
        }
        let mut combos: Vec<Vec<f64>> = vec![Vec::new()];
        for c in &choices {
            combos = combos
                .iter()
                .flat_map(|p| {
                    c.iter().map(move |v| {
                        let mut q = p.clone();
                        q.push(*v);
                        q
                    })
                })
                .collect();
        }
        for values in combos {
            let name = cell_name(&axes, &values);
            if cells.iter().any(|c| c.name == name) {
                e.push(
                    &at,
                    Some(x.referenced),
                    format!("cell {name} is already in the sweep"),
                );
            } else {
                cells.push(Cell { name, values });
            }
        }
    }

    if !e.list.is_empty() {
        return Err(e.list);
    }
    Ok(Sweep {
        name,
        path: path.to_path_buf(),
        sha256: crate::archive::sha256_hex(text.as_bytes()),
        base,
        base_tree,
        output: raw.output.map(|o| PathBuf::from(o.value)),
        threads_per_run,
        axes,
        derived,
        map,
        cells,
    })
}

impl Sweep {
    /// The output root: `--out`, else the sweep's `output`, else `out`.
    pub fn root(&self, out: Option<&Path>) -> PathBuf {
        out.map(Path::to_path_buf)
            .or_else(|| self.output.clone())
            .unwrap_or_else(|| PathBuf::from("out"))
    }

    /// `<root>/<sweep name>/`.
    pub fn dir(&self, out: Option<&Path>) -> PathBuf {
        self.root(out).join(&self.name)
    }

    /// The pipeline text of a cell: the base with every axis key set and `name` = the cell name.
    pub fn cell_text(&self, cell: &Cell) -> Result<String, String> {
        let mut tree = self.base_tree.clone();
        tree.set("name", Node::Str(cell.name.clone()))?;
        for (a, v) in self.axes.iter().zip(&cell.values) {
            tree.set(&a.key, a.node_for(*v)?)
                .map_err(|m| format!("axis {} (key {}): {m}", a.name, a.key))?;
        }
        let body = yaml::to_text(&tree)?;
        let file = self
            .path
            .file_name()
            .map(|f| f.to_string_lossy().to_string())
            .unwrap_or_default();
        Ok(format!(
            "# Cell {} of sweep {} ({file}); made by `dempipe sweep`, which overwrites it.\n{body}",
            cell.name, self.name
        ))
    }

    /// Value of a summary column (axis or derived) for a cell.
    pub fn column_value(&self, cell: &Cell, column: &str) -> Option<f64> {
        if let Some(k) = self.axes.iter().position(|a| a.name == column) {
            return Some(cell.values[k]);
        }
        self.derived
            .iter()
            .find(|d| d.name == column)
            .map(|d| d.value(cell))
    }

    /// The axis whose key a pipeline error names, for pointing back into the sweep file.
    pub fn axis_of_key(&self, key: &str) -> Option<&Axis> {
        self.axes.iter().find(|a| a.key == key)
    }
}

impl Derived {
    pub fn value(&self, cell: &Cell) -> f64 {
        let (l, r) = (cell.values[self.left], cell.values[self.right]);
        match self.op {
            Op::Div => l / r,
            Op::Mul => l * r,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep_in(dir: &Path, text: &str) -> Result<Sweep, Vec<ConfigError>> {
        std::fs::write(
            dir.join("base.yaml"),
            "name: base\nseed: 3\nscene: ucs\nloading:\n  velocity: 0.5 m/s\n",
        )
        .unwrap();
        parse(text, &dir.join("s.yaml"))
    }

    const GRID: &str = "name: g
base: base.yaml
axes:
  - name: seed
    key: seed
    values: [1, 2]
  - name: velocity_mm_s
    key: loading.velocity
    values: [500, 2000.5]
    set: \"{} mm/s\"
    units: mm/s
extra:
  - {seed: 9, velocity_mm_s: [10, 20]}
derived:
  speed_per_seed: velocity_mm_s / seed
map: {rows: seed, columns: speed_per_seed, split: [velocity_mm_s]}
";

    #[test]
    fn grid_is_the_cartesian_product_then_the_extras() {
        let tmp = tempfile::tempdir().unwrap();
        let s = sweep_in(tmp.path(), GRID).unwrap();
        let names: Vec<&str> = s.cells.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "seed-1_velocity_mm_s-500",
                "seed-1_velocity_mm_s-2000.5",
                "seed-2_velocity_mm_s-500",
                "seed-2_velocity_mm_s-2000.5",
                "seed-9_velocity_mm_s-10",
                "seed-9_velocity_mm_s-20",
            ]
        );
        assert_eq!(s.column_value(&s.cells[3], "speed_per_seed"), Some(1000.25));
        assert_eq!(s.derived[0].units, "mm/s/1");
    }

    #[test]
    fn cell_text_overrides_the_keys_and_is_a_valid_pipeline() {
        let tmp = tempfile::tempdir().unwrap();
        let s = sweep_in(tmp.path(), GRID).unwrap();
        let text = s.cell_text(&s.cells[1]).unwrap();
        let pl = crate::config::parse(&text, Path::new("c.yaml")).unwrap();
        assert_eq!(pl.name, "seed-1_velocity_mm_s-2000.5");
        assert_eq!(pl.seed, 1);
        assert!((pl.loading.velocity - 2.0005).abs() < 1e-12);
    }

    #[test]
    fn list_set_picks_by_value_and_template_numbers_stay_numbers() {
        let a = Axis {
            name: "k".into(),
            key: "fluid.initial_aperture".into(),
            values: vec![5.0, 100.0],
            set: SetRule::List(vec![
                Node::Str("11.83 um".into()),
                Node::Str("22.02 um".into()),
            ]),
            units: "mD".into(),
            line: 0,
            column: 0,
        };
        assert_eq!(a.node_for(100.0).unwrap(), Node::Str("22.02 um".into()));
        assert!(a.node_for(7.0).is_err());
        let t = Axis {
            set: SetRule::Template("{}".into()),
            ..a
        };
        assert_eq!(t.node_for(30.0).unwrap(), Node::Int(30));
        assert_eq!(t.node_for(0.05).unwrap(), Node::Float(0.05));
        assert_eq!(format_value(0.05), "0.05");
        assert_eq!(format_value(22.0), "22");
        assert_eq!(format_value(1e-9), "1e-9");
        assert_eq!(format_value(-2.5e-7), "-2.5e-7");
        assert_eq!(format_value(0.0), "0");
    }

    #[test]
    fn bad_sweeps_name_the_key_and_line() {
        let tmp = tempfile::tempdir().unwrap();
        let e = sweep_in(tmp.path(), "base: base.yaml\naxes: []\nbogus: 1\n").unwrap_err();
        assert!(e[0].to_string().contains("bogus"), "{}", e[0]);
        let e = sweep_in(
            tmp.path(),
            "base: base.yaml\naxes:\n  - name: k\n    key: fluid.initial_aperture\n    values: [5, 100]\n    set: [\"11.83 um\"]\n",
        )
        .unwrap_err();
        let m = e[0].to_string();
        assert!(m.contains("s.yaml:6:") && m.contains("axes[0].set"), "{m}");
        let e = sweep_in(
            tmp.path(),
            "base: base.yaml\naxes:\n  - {name: seed, key: seed, values: [1]}\nextra:\n  - {seed: 1}\n  - {rate: 2}\n",
        )
        .unwrap_err();
        let all: Vec<String> = e.iter().map(|x| x.to_string()).collect();
        assert!(
            all.iter().any(|m| m.contains("already in the sweep")),
            "{all:?}"
        );
        assert!(all.iter().any(|m| m.contains("extra[1].rate")), "{all:?}");
    }
}
