//! Every pipeline key from one source. The `Raw*` types name the keys and carry their meaning (doc
//! comments); the resolver writes down the default and the range of each key as it applies them
//! ([`KeySpec`]). From the two come `schemas/pipeline.schema.json` (`dempipe validate --schema`)
//! and `docs/keys.md` (`dempipe validate --keys`); tests check that the shipped files are these.

use super::units::Dim;
use super::{Range, RawPipeline, SceneKind};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::fmt::Write;

/// One key as the resolver reads it.
#[derive(Debug, Clone)]
pub struct KeySpec {
    /// Dotted path in the file, `specimen.rmin`.
    pub path: String,
    pub kind: KeyKind,
    pub default: DefaultValue,
}

#[derive(Debug, Clone)]
pub enum KeyKind {
    /// A number in SI or a string with a unit of `dim`.
    Quantity {
        dim: Dim,
        range: Range,
    },
    /// A whole number of at least `lo`.
    Count {
        lo: u64,
    },
    /// One of the names.
    Choice {
        options: Vec<&'static str>,
    },
    Flag,
    /// A name, a path or a list.
    Other,
}

/// What a key is when the file leaves it out.
#[derive(Debug, Clone, PartialEq)]
pub enum DefaultValue {
    /// In SI.
    Number(f64),
    Name(&'static str),
    Flag(bool),
    Text(&'static str),
    /// A list, in SI.
    Numbers(Vec<f64>),
    /// Follows other keys or the archive, as the text says.
    Rule(String),
    /// The key is required.
    None,
}

/// Pipelines that between them reach every key: each scene with its natural bond and a fluid
/// when it has one, then the branches a choice opens (another injection, solver or window).
fn contexts() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for scene in SceneKind::ALL {
        let mut text = format!("scene: {}\nanalyse: {{pattern: {{}}}}\n", scene.name());
        if scene.has_fluid() {
            text.push_str("fluid: {}\n");
        }
        out.push((scene.name().to_string(), text));
    }
    let variants = [
        ("biaxial", "material: {bond: sand}\n", "biaxial, bond sand"),
        (
            "hydrofrac_rock",
            "fluid: {injection: flow_rate}\n",
            "hydrofrac_rock",
        ),
        (
            "hydrofrac_sand",
            "fluid: {thesis_rate: 1, compressed_rate: 100}\n",
            "hydrofrac_sand",
        ),
        (
            "permeability",
            "numerics: {fluid_solver: explicit}\n",
            "permeability",
        ),
        (
            "ucs",
            "analyse: {b_window: time, completeness: magnitude}\n",
            "ucs",
        ),
        (
            "ucs_radial_control",
            "loading: {control_method: rollback}\n",
            "ucs_radial_control",
        ),
    ];
    for (scene, extra, label) in variants {
        let base = out.iter().find(|(s, _)| s == scene).map(|(_, t)| t.clone());
        let base = base.expect("a variant of a listed scene");
        out.push((label.to_string(), merge_sections(&base, extra)));
    }
    out.push((
        "calibrate".to_string(),
        "calibrate:\n  targets: {ucs: {value: 200 MPa}}\n  free: {tensile_strength: [10 MPa, 40 MPa]}\n"
            .to_string(),
    ));
    out
}

/// `extra`'s one-line sections replace the same sections of `base`.
fn merge_sections(base: &str, extra: &str) -> String {
    let section = |l: &str| l.split(':').next().unwrap_or("").to_string();
    let replaced: Vec<String> = extra.lines().map(section).collect();
    let mut text: String = base
        .lines()
        .filter(|l| !replaced.contains(&section(l)))
        .map(|l| format!("{l}\n"))
        .collect();
    text.push_str(extra);
    text
}

/// Every key's specs over the contexts, by path, with the context each came from.
pub fn collect() -> BTreeMap<String, Vec<(String, KeySpec)>> {
    collect_from(&contexts())
}

/// The order in which the resolver first reads each key (the order of the file's sections).
fn reading_order() -> BTreeMap<String, usize> {
    let mut order = BTreeMap::new();
    for (_, text) in contexts() {
        for spec in super::key_specs(&text) {
            let next = order.len();
            order.entry(spec.path).or_insert(next);
        }
    }
    order
}

fn collect_from(contexts: &[(String, String)]) -> BTreeMap<String, Vec<(String, KeySpec)>> {
    let mut by_path: BTreeMap<String, Vec<(String, KeySpec)>> = BTreeMap::new();
    for (label, text) in contexts {
        for spec in super::key_specs(text) {
            by_path
                .entry(spec.path.clone())
                .or_default()
                .push((label.clone(), spec));
        }
    }
    by_path
}

/// A key's default over the contexts: the one most scenes have, and the others by scene.
struct Merged {
    usual: DefaultValue,
    except: Vec<(String, DefaultValue)>,
}

fn merge(specs: &[(String, KeySpec)]) -> Merged {
    // The calibration context stands for no scene of its own.
    let scenes: Vec<&(String, KeySpec)> = specs.iter().filter(|(l, _)| l != "calibrate").collect();
    let scenes = if scenes.is_empty() {
        specs.iter().collect()
    } else {
        scenes
    };
    let count = |d: &DefaultValue| scenes.iter().filter(|(_, s)| s.default == *d).count();
    let usual = scenes
        .iter()
        .map(|(_, s)| &s.default)
        .max_by_key(|d| count(d))
        .expect("a key has a spec")
        .clone();
    let mut except: Vec<(String, DefaultValue)> = Vec::new();
    for (label, s) in scenes {
        if s.default != usual && !except.iter().any(|(l, _)| l == label) {
            except.push((label.clone(), s.default.clone()));
        }
    }
    Merged { usual, except }
}

fn default_json(d: &DefaultValue) -> Option<Value> {
    match d {
        DefaultValue::Number(v) => Some(json!(v)),
        DefaultValue::Name(n) | DefaultValue::Text(n) => Some(json!(n)),
        DefaultValue::Flag(b) => Some(json!(b)),
        DefaultValue::Numbers(v) => Some(json!(v)),
        DefaultValue::Rule(_) | DefaultValue::None => None,
    }
}

/// The default as a person reads it: the number with its SI unit, or the rule.
fn default_text(d: &DefaultValue, kind: &KeyKind) -> String {
    match d {
        DefaultValue::Number(v) => match kind {
            KeyKind::Quantity { dim, .. } if dim.si_name() != "1" => {
                format!("{} {}", super::number(*v), dim.si_name())
            }
            KeyKind::Count { .. } => format!("{}", *v as u64),
            _ => super::number(*v),
        },
        DefaultValue::Name(n) | DefaultValue::Text(n) => n.to_string(),
        DefaultValue::Flag(b) => b.to_string(),
        DefaultValue::Numbers(v) => {
            let unit = match kind {
                KeyKind::Quantity { dim, .. } if dim.si_name() != "1" => {
                    format!(" {}", dim.si_name())
                }
                _ => String::new(),
            };
            let items: Vec<String> = v.iter().map(|x| super::number(*x)).collect();
            format!("[{}]{unit}", items.join(", "))
        }
        DefaultValue::Rule(r) => r.clone(),
        DefaultValue::None => "required".to_string(),
    }
}

fn allowed_text(kind: &KeyKind) -> String {
    match kind {
        KeyKind::Quantity { dim, range } => match range.rule {
            Some(r) => r.to_string(),
            None => range.describe(*dim),
        },
        KeyKind::Count { lo } => format!(">= {lo}"),
        KeyKind::Choice { options } => options.join(", "),
        KeyKind::Flag => "true, false".to_string(),
        KeyKind::Other => String::new(),
    }
}

/// The JSON pointer of the schema node that the node at `pointer` refers to (an optional
/// section is `anyOf` its type and null).
fn deref(root: &Value, pointer: String) -> String {
    let Some(node) = root.pointer(&pointer) else {
        return pointer;
    };
    if let Some(r) = node.get("$ref").and_then(Value::as_str) {
        return deref(root, r.trim_start_matches('#').to_string());
    }
    if let Some(Value::Array(alts)) = node.get("anyOf") {
        if let Some(i) = alts.iter().position(|a| a.get("$ref").is_some()) {
            return deref(root, format!("{pointer}/anyOf/{i}"));
        }
    }
    pointer
}

/// The pointer of key `path`'s property node, if the schema has the key.
#[cfg(test)]
fn pointer_of(root: &Value, path: &str) -> Option<String> {
    let mut pointer = String::new();
    for (i, part) in path.split('.').enumerate() {
        if i > 0 {
            pointer = deref(root, pointer);
        }
        pointer = format!("{pointer}/properties/{part}");
        root.pointer(&pointer)?;
    }
    Some(pointer)
}

/// Every leaf key of the schema (a value, not a section) by dotted path, in the schema's order.
fn leaf_keys(root: &Value) -> Vec<(String, String)> {
    fn walk(root: &Value, pointer: &str, prefix: &str, out: &mut Vec<(String, String)>) {
        let target = deref(root, pointer.to_string());
        // The calibration's targets and bounds are tables of their own, its specimen the
        // `specimen` keys again: each is one entry.
        let whole = ["calibrate.targets", "calibrate.free", "calibrate.specimen"];
        match root.pointer(&target).and_then(|n| n.get("properties")) {
            Some(Value::Object(props)) if !whole.contains(&prefix) => {
                for key in props.keys() {
                    let path = if prefix.is_empty() {
                        key.clone()
                    } else {
                        format!("{prefix}.{key}")
                    };
                    walk(root, &format!("{target}/properties/{key}"), &path, out);
                }
            }
            _ => out.push((prefix.to_string(), pointer.to_string())),
        }
    }
    let mut out = Vec::new();
    walk(root, "", "", &mut out);
    out
}

/// Specs of `path`: its own, or those of the key it stands for (`calibrate.specimen.rmin` is
/// `specimen.rmin` laid over the file's own).
fn specs_of<'a>(
    by_path: &'a BTreeMap<String, Vec<(String, KeySpec)>>,
    path: &str,
) -> Option<&'a Vec<(String, KeySpec)>> {
    by_path
        .get(path)
        .or_else(|| path.strip_prefix("calibrate.").and_then(|p| by_path.get(p)))
}

/// The pipeline schema (JSON Schema 2020-12).
pub fn schema() -> Value {
    let settings = schemars::generate::SchemaSettings::draft2020_12();
    let root = settings
        .into_generator()
        .into_root_schema_for::<RawPipeline>();
    let mut root = serde_json::to_value(root).expect("a schema is JSON");
    let by_path = collect();
    for (path, pointer) in leaf_keys(&root) {
        let Some(specs) = specs_of(&by_path, &path) else {
            continue;
        };
        let kind = specs[0].1.kind.clone();
        let mut extra = Map::new();
        let merged = merge(specs);
        if let Some(v) = default_json(&merged.usual) {
            extra.insert("default".into(), v);
        }
        if let DefaultValue::Rule(r) = &merged.usual {
            extra.insert("x-default-rule".into(), json!(r));
        }
        if !merged.except.is_empty() {
            let map: Map<String, Value> = merged
                .except
                .iter()
                .map(|(l, d)| (l.clone(), json!(default_text(d, &kind))))
                .collect();
            extra.insert("x-default-by-scene".into(), Value::Object(map));
        }
        match &kind {
            KeyKind::Quantity { dim, range } => {
                extra.insert("x-unit".into(), json!(dim.si_name()));
                match range.rule {
                    Some(r) => {
                        extra.insert("x-range".into(), json!(r));
                    }
                    None => bounds(&mut extra, range),
                }
            }
            KeyKind::Count { lo } => {
                extra.insert("minimum".into(), json!(lo));
            }
            KeyKind::Choice { options } => {
                extra.insert("enum".into(), json!(options));
            }
            KeyKind::Flag | KeyKind::Other => {}
        }
        if let Some(Value::Object(node)) = root.pointer_mut(&pointer) {
            node.extend(extra);
        }
    }
    let top = root.as_object_mut().expect("the root schema is an object");
    top.insert(
        "$id".into(),
        json!("https://dempipe.example/schemas/pipeline.schema.json"),
    );
    top.insert("title".into(), json!("dempipe pipeline"));
    top.insert(
        "description".into(),
        json!(
            "Generated by `dempipe validate --schema` from the pipeline types and the defaults \
             they are resolved with. Quantities accept a number in SI or a string with a unit \
             suffix, e.g. '87 GPa', '0.5 mm'; minimum and maximum apply to SI numbers. Unknown \
             keys are errors."
        ),
    );
    // A pipeline names its scene; a calibration file has targets instead.
    top.insert(
        "oneOf".into(),
        json!([
            {"required": ["scene"], "not": {"required": ["calibrate"]}},
            {"required": ["calibrate"], "not": {"required": ["scene"]}}
        ]),
    );
    root
}

/// A range's finite ends as JSON Schema bounds (of SI numbers).
fn bounds(extra: &mut Map<String, Value>, range: &Range) {
    let ends = [
        (range.lo, range.lo_open, "minimum", "exclusiveMinimum"),
        (range.hi, range.hi_open, "maximum", "exclusiveMaximum"),
    ];
    for (v, open, closed_key, open_key) in ends {
        if v.is_finite() {
            let key = if open { open_key } else { closed_key };
            extra.insert(key.into(), json!(v));
        }
    }
}

/// The schema as the shipped file holds it.
pub fn schema_text() -> String {
    let mut text = serde_json::to_string_pretty(&schema()).expect("a schema is JSON");
    text.push('\n');
    text
}

/// `docs/keys.md`: one table per section, every key with its default, unit, range and meaning.
pub fn key_table() -> String {
    let root = schema();
    let by_path = collect();
    let mut out = String::from(
        "# Pipeline keys\n\n\
         Generated by `dempipe validate --keys` from the pipeline types and the defaults they are \
         resolved with (the same source as `schemas/pipeline.schema.json`); do not edit by hand. \
         Quantities take a number in SI or a string with a unit (`0.5 mm`, `87 GPa`); defaults \
         are shown in SI.\n",
    );
    // Sections and keys in the order the resolver reads them; keys it does not read last.
    let order = reading_order();
    let rank = |p: &str| order.get(p).copied().unwrap_or(usize::MAX);
    let head_of = |p: &str| {
        p.rsplit_once('.')
            .map_or(String::new(), |(h, _)| h.to_string())
    };
    let mut leaves = leaf_keys(&root);
    let mut section_rank: BTreeMap<String, usize> = BTreeMap::new();
    for (path, _) in &leaves {
        let r = section_rank.entry(head_of(path)).or_insert(usize::MAX);
        *r = (*r).min(rank(path));
    }
    leaves.sort_by_key(|(p, _)| (section_rank[&head_of(p)], rank(p), p.clone()));
    let mut section = String::from("\u{0}");
    for (path, pointer) in leaves {
        let head = match path.rsplit_once('.') {
            Some((h, _)) => h.to_string(),
            None => String::new(),
        };
        if head != section {
            section = head.clone();
            let title = if head.is_empty() { "top level" } else { &head };
            let _ = write!(
                out,
                "\n## `{title}`\n\n| key | default | allowed | meaning |\n|---|---|---|---|\n"
            );
        }
        let node = root.pointer(&pointer).cloned().unwrap_or(Value::Null);
        let meaning = node
            .get("description")
            .and_then(Value::as_str)
            .unwrap_or("")
            .replace('\n', " ")
            .replace('|', "\\|");
        let (default, allowed) = match specs_of(&by_path, &path) {
            None => (String::new(), String::new()),
            Some(specs) => {
                let kind = &specs[0].1.kind;
                let merged = merge(specs);
                let mut d = default_text(&merged.usual, kind);
                for (l, v) in &merged.except {
                    let _ = write!(d, "; {l}: {}", default_text(v, kind));
                }
                (d, allowed_text(kind))
            }
        };
        let key = path.rsplit('.').next().unwrap_or(&path);
        let _ = writeln!(
            out,
            "| `{key}` | {} | {} | {meaning} |",
            default.replace('|', "\\|"),
            allowed.replace('|', "\\|")
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Keys without a spec: the calibration's targets and bounds (listed by name, with no
    /// default) and its specimen (the `specimen` keys again).
    fn has_no_spec(path: &str) -> bool {
        ["calibrate.targets", "calibrate.free", "calibrate.specimen"].contains(&path)
    }

    #[test]
    fn every_key_has_a_spec() {
        let root = schema();
        let by_path = collect();
        let missing: Vec<String> = leaf_keys(&root)
            .into_iter()
            .map(|(p, _)| p)
            .filter(|p| !has_no_spec(p) && specs_of(&by_path, p).is_none())
            .collect();
        assert!(missing.is_empty(), "keys no context reaches: {missing:?}");
        // And every spec names a key the file can hold.
        let stray: Vec<&String> = by_path
            .keys()
            .filter(|p| pointer_of(&root, p).is_none())
            .collect();
        assert!(
            stray.is_empty(),
            "specs of keys the schema lacks: {stray:?}"
        );
    }

    /// The keys the second set of contexts changes.
    const CHANGED: [&str; 8] = [
        "specimen.rmin",
        "specimen.rmax",
        "specimen.width",
        "specimen.height",
        "specimen.diameter",
        "material.young_modulus",
        "material.density",
        "loading.velocity",
    ];

    /// A default that follows rmin, rmax, the specimen's size, the loading speed or the material
    /// must say so by a rule: the same contexts with those changed must give the same numbers.
    #[test]
    fn numeric_defaults_do_not_follow_other_keys_unannounced() {
        let base = contexts();
        let changed: Vec<(String, String)> = base
            .iter()
            .filter(|(l, _)| l != "calibrate")
            .map(|(l, t)| {
                let mut t = t.clone();
                let sections = [
                    (
                        "specimen",
                        "rmin: 0.4 mm, rmax: 1.3 mm, width: 0.13, height: 0.23, diameter: 0.11",
                    ),
                    ("material", "young_modulus: 50 GPa, density: 2000"),
                    ("loading", "velocity: 0.03"),
                ];
                for (section, keys) in sections {
                    let open = format!("{section}: {{");
                    if t.contains(&open) {
                        t = t.replace(&open, &format!("{open}{keys}, "));
                    } else {
                        t.push_str(&format!("{section}: {{{keys}}}\n"));
                    }
                }
                (l.clone(), t)
            })
            .collect();
        let a = collect_from(&base);
        let b = collect_from(&changed);
        let mut moved = Vec::new();
        for (path, specs) in &b {
            if CHANGED.contains(&path.as_str()) {
                continue;
            }
            for (label, s) in specs {
                let before = a.get(path).and_then(|v| v.iter().find(|(l, _)| l == label));
                if let Some((_, s0)) = before {
                    if s0.default != s.default {
                        moved.push(format!(
                            "{path} ({label}): {:?} -> {:?}",
                            s0.default, s.default
                        ));
                    }
                    if let (
                        KeyKind::Quantity { range: r0, .. },
                        KeyKind::Quantity { range: r1, .. },
                    ) = (&s0.kind, &s.kind)
                    {
                        let same = r0.lo == r1.lo && r0.hi == r1.hi;
                        if !same && r1.rule.is_none() {
                            moved.push(format!("{path} ({label}): range moved"));
                        }
                    }
                }
            }
        }
        moved.sort();
        moved.dedup();
        assert!(
            moved.is_empty(),
            "defaults that follow other keys without a rule: {moved:#?}"
        );
    }
}
