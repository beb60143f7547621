//! Optional `run.mcap` stream for Foxglove: JSON messages whose JSON schemas type every field.
//!
//! - `/scene` (`foxglove.SceneUpdate`, the 3D panel): per frame the entity `particles`, one disc
//!   (a flat cylinder) per particle coloured by its group; whenever bonds break, an entity
//!   `cracks <step>` of short line segments along the cracks (red tensile, blue shear), kept for
//!   the rest of the replay;
//! - `/tf` (`foxglove.FrameTransform`): the frame `specimen` in `world`, once;
//! - `/scalars` (`dempipe.Scalars`, the Plot panel): each series row, every column a number;
//! - `/particles` (`dempipe.Particles`): per frame the positions and radii as arrays;
//! - `/bonds` (`dempipe.BrokenBonds`): the particle pairs of the bonds broken at a step.
//!
//! Log times advance `LOG_NS_PER_STEP` per solver step, so any run replays in seconds (50,000
//! steps per second of playback); each message carries its simulated time.

use super::{ArchiveError, SCHEMA_VERSION};
use mcap::{records::MessageHeader, Writer};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Log time per solver step [ns].
pub const LOG_NS_PER_STEP: u64 = 20_000;

/// Frame of the particle coordinates.
const FRAME: &str = "specimen";

pub struct McapStream {
    path: PathBuf,
    writer: Writer<BufWriter<std::fs::File>>,
    particles: u16,
    bonds: u16,
    scalars: u16,
    scene: u16,
    seq: u32,
    group: Vec<u8>,
    /// Drawn length of a crack [m]: the mean particle diameter.
    crack_length: f64,
}

/// JSON schema pieces (our own, typing the fields we write).
fn num() -> Value {
    json!({"type": "number"})
}
fn int() -> Value {
    json!({"type": "integer"})
}
fn text() -> Value {
    json!({"type": "string"})
}
fn array(items: Value) -> Value {
    json!({"type": "array", "items": items})
}
fn object(title: &str, props: &[(&str, Value)]) -> Value {
    let p: Map<String, Value> = props
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    let req: Vec<&str> = props.iter().map(|(k, _)| *k).collect();
    json!({"title": title, "type": "object", "properties": p, "required": req})
}
fn vec3() -> Value {
    object(
        "foxglove.Vector3",
        &[("x", num()), ("y", num()), ("z", num())],
    )
}
fn quat() -> Value {
    object(
        "foxglove.Quaternion",
        &[("x", num()), ("y", num()), ("z", num()), ("w", num())],
    )
}
fn time() -> Value {
    object("time", &[("sec", int()), ("nsec", int())])
}
fn pose() -> Value {
    object(
        "foxglove.Pose",
        &[("position", vec3()), ("orientation", quat())],
    )
}
fn color() -> Value {
    object(
        "foxglove.Color",
        &[("r", num()), ("g", num()), ("b", num()), ("a", num())],
    )
}

fn scene_schema() -> Value {
    let cylinder = object(
        "foxglove.CylinderPrimitive",
        &[
            ("pose", pose()),
            ("size", vec3()),
            ("bottom_scale", num()),
            ("top_scale", num()),
            ("color", color()),
        ],
    );
    let line = object(
        "foxglove.LinePrimitive",
        &[
            ("type", int()),
            ("pose", pose()),
            ("thickness", num()),
            ("scale_invariant", json!({"type": "boolean"})),
            (
                "points",
                array(object(
                    "foxglove.Point3",
                    &[("x", num()), ("y", num()), ("z", num())],
                )),
            ),
            ("color", color()),
            ("colors", array(color())),
            ("indices", array(int())),
        ],
    );
    let any = json!({"type": "array", "items": {"type": "object"}});
    let entity = object(
        "foxglove.SceneEntity",
        &[
            ("timestamp", time()),
            ("frame_id", text()),
            ("id", text()),
            (
                "lifetime",
                object("duration", &[("sec", int()), ("nsec", int())]),
            ),
            ("frame_locked", json!({"type": "boolean"})),
            (
                "metadata",
                array(object(
                    "foxglove.KeyValuePair",
                    &[("key", text()), ("value", text())],
                )),
            ),
            ("arrows", any.clone()),
            ("cubes", any.clone()),
            ("spheres", any.clone()),
            ("cylinders", array(cylinder)),
            ("lines", array(line)),
            ("triangles", any.clone()),
            ("texts", any.clone()),
            ("models", any.clone()),
        ],
    );
    object(
        "foxglove.SceneUpdate",
        &[("deletions", any), ("entities", array(entity))],
    )
}

fn stamp(step: u64) -> Value {
    let ns = step * LOG_NS_PER_STEP;
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

fn rgba(r: f64, g: f64, b: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": 1.0})
}

/// Disc colour by particle group (0 interior, 1 boundary, 2 lining, 3-4 grips, 5 casing).
fn group_color(g: u8) -> Value {
    match g {
        0 => rgba(0.80, 0.72, 0.55),
        1 => rgba(0.55, 0.50, 0.42),
        2 => rgba(0.35, 0.55, 0.75),
        3 | 4 => rgba(0.45, 0.45, 0.45),
        _ => rgba(0.25, 0.25, 0.30),
    }
}

fn identity() -> Value {
    json!({"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}})
}

/// An entity with every primitive list empty but those given.
fn entity(
    step: u64,
    id: &str,
    meta: &[(&str, String)],
    cylinders: Vec<Value>,
    lines: Vec<Value>,
) -> Value {
    let metadata: Vec<Value> = meta
        .iter()
        .map(|(k, v)| json!({"key": k, "value": v}))
        .collect();
    json!({
        "timestamp": stamp(step), "frame_id": FRAME, "id": id,
        "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": false, "metadata": metadata,
        "arrows": [], "cubes": [], "spheres": [], "cylinders": cylinders, "lines": lines,
        "triangles": [], "texts": [], "models": []
    })
}

impl McapStream {
    /// `group` and `radius` of the particles in storage order; `scalars` the series columns.
    pub fn create(
        path: &Path,
        group: &[u8],
        radius: &[f64],
        dt: f64,
        scalars: &[&str],
    ) -> Result<McapStream, ArchiveError> {
        let fmt = |e: mcap::McapError| ArchiveError::Format {
            path: path.into(),
            message: e.to_string(),
        };
        let file = std::fs::File::create(path).map_err(ArchiveError::io(path))?;
        let mut writer = Writer::new(BufWriter::new(file)).map_err(fmt)?;
        let mut channel = |topic: &str, schema: Value| -> Result<u16, ArchiveError> {
            let name = schema["title"].as_str().unwrap_or("").to_string();
            let sid = writer
                .add_schema(&name, "jsonschema", schema.to_string().as_bytes())
                .map_err(fmt)?;
            writer
                .add_channel(sid, topic, "json", &BTreeMap::new())
                .map_err(fmt)
        };
        let particles = channel(
            "/particles",
            object(
                "dempipe.Particles",
                &[
                    ("step", int()),
                    ("time", num()),
                    ("x", array(num())),
                    ("y", array(num())),
                    ("radius", array(num())),
                ],
            ),
        )?;
        let bonds = channel(
            "/bonds",
            object(
                "dempipe.BrokenBonds",
                &[("step", int()), ("i", array(int())), ("j", array(int()))],
            ),
        )?;
        let mut cols: Vec<(&str, Value)> = vec![("step", int()), ("time", num())];
        // NaN (a column a scene does not use at this row) is written as null.
        cols.extend(
            scalars
                .iter()
                .map(|n| (*n, json!({"type": ["number", "null"]}))),
        );
        let scalars = channel("/scalars", object("dempipe.Scalars", &cols))?;
        let scene = channel("/scene", scene_schema())?;
        let tf = channel(
            "/tf",
            object(
                "foxglove.FrameTransform",
                &[
                    ("timestamp", time()),
                    ("parent_frame_id", text()),
                    ("child_frame_id", text()),
                    ("translation", vec3()),
                    ("rotation", quat()),
                ],
            ),
        )?;
        let meta = BTreeMap::from([
            ("schema_version".to_string(), SCHEMA_VERSION.to_string()),
            ("dempipe_version".to_string(), super::DEMPIPE_VERSION.to_string()),
            ("log_ns_per_step".to_string(), LOG_NS_PER_STEP.to_string()),
            ("dt_s".to_string(), format!("{dt:e}")),
            (
                "playback".to_string(),
                format!(
                    "log time = step x {LOG_NS_PER_STEP} ns: one second of playback is {:e} s simulated",
                    dt * 1e9 / LOG_NS_PER_STEP as f64
                ),
            ),
        ]);
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "dempipe".into(),
                metadata: meta,
            })
            .map_err(fmt)?;
        let crack_length = 2.0 * radius.iter().sum::<f64>() / radius.len().max(1) as f64;
        let mut s = McapStream {
            path: path.into(),
            writer,
            particles,
            bonds,
            scalars,
            scene,
            seq: 0,
            group: group.to_vec(),
            crack_length,
        };
        s.send(
            tf,
            0,
            json!({
                "timestamp": stamp(0), "parent_frame_id": "world", "child_frame_id": FRAME,
                "translation": {"x": 0.0, "y": 0.0, "z": 0.0},
                "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
            }),
        )?;
        Ok(s)
    }

    fn send(&mut self, channel: u16, step: u64, value: Value) -> Result<(), ArchiveError> {
        let ns = step * LOG_NS_PER_STEP;
        self.seq += 1;
        let header = MessageHeader {
            channel_id: channel,
            sequence: self.seq,
            log_time: ns,
            publish_time: ns,
        };
        self.writer
            .write_to_known_channel(&header, value.to_string().as_bytes())
            .map_err(|e| ArchiveError::Format {
                path: self.path.clone(),
                message: e.to_string(),
            })
    }

    /// One frame: the raw arrays and the discs of the 3D scene.
    pub fn particles(
        &mut self,
        step: u64,
        time: f64,
        pos: &[[f64; 2]],
        radius: &[f64],
    ) -> Result<(), ArchiveError> {
        let x: Vec<f64> = pos.iter().map(|p| p[0]).collect();
        let y: Vec<f64> = pos.iter().map(|p| p[1]).collect();
        let v = json!({"step": step, "time": time, "x": x, "y": y, "radius": radius});
        self.send(self.particles, step, v)?;
        let discs: Vec<Value> = pos
            .iter()
            .zip(radius)
            .zip(&self.group)
            .map(|((p, &r), &g)| {
                json!({
                    "pose": {"position": {"x": p[0], "y": p[1], "z": 0.0},
                             "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
                    "size": {"x": 2.0 * r, "y": 2.0 * r, "z": 0.2 * r},
                    "bottom_scale": 1.0, "top_scale": 1.0, "color": group_color(g)
                })
            })
            .collect();
        let meta = [("step", step.to_string()), ("time_s", format!("{time:e}"))];
        let e = entity(step, "particles", &meta, discs, vec![]);
        self.send(self.scene, step, json!({"deletions": [], "entities": [e]}))
    }

    /// The bonds broken at a step: their pairs, and their cracks as line segments at the crack
    /// points, along the crack (`angle` from +x; `tensile` picks the colour).
    pub fn cracks(
        &mut self,
        step: u64,
        pairs: &[[u32; 2]],
        cracks: &[([f64; 2], f64, bool)],
    ) -> Result<(), ArchiveError> {
        let i: Vec<u32> = pairs.iter().map(|p| p[0]).collect();
        let j: Vec<u32> = pairs.iter().map(|p| p[1]).collect();
        self.send(self.bonds, step, json!({"step": step, "i": i, "j": j}))?;
        let h = 0.5 * self.crack_length;
        let mut points = Vec::with_capacity(2 * cracks.len());
        let mut colors = Vec::with_capacity(2 * cracks.len());
        for &(c, angle, tensile) in cracks {
            let (s, co) = angle.sin_cos();
            let color = if tensile {
                rgba(0.85, 0.1, 0.1)
            } else {
                rgba(0.1, 0.3, 0.9)
            };
            for sign in [-1.0, 1.0] {
                points.push(json!({"x": c[0] + sign * h * co, "y": c[1] + sign * h * s, "z": 0.0}));
                colors.push(color.clone());
            }
        }
        let line = json!({
            "type": 2, "pose": identity(), "thickness": 3.0, "scale_invariant": true,
            "points": points, "color": rgba(0.85, 0.1, 0.1), "colors": colors, "indices": []
        });
        let id = format!("cracks {step}");
        let e = entity(
            step,
            &id,
            &[("cracks", cracks.len().to_string())],
            vec![],
            vec![line],
        );
        self.send(self.scene, step, json!({"deletions": [], "entities": [e]}))
    }

    pub fn scalars(
        &mut self,
        step: u64,
        time: f64,
        names: &[&str],
        values: &[f64],
    ) -> Result<(), ArchiveError> {
        let mut m = Map::new();
        m.insert("step".into(), step.into());
        m.insert("time".into(), time.into());
        for (n, v) in names.iter().zip(values) {
            m.insert(n.to_string(), json!(v));
        }
        self.send(self.scalars, step, Value::Object(m))
    }

    pub fn finish(mut self) -> Result<(), ArchiveError> {
        self.writer.finish().map_err(|e| ArchiveError::Format {
            path: self.path.clone(),
            message: e.to_string(),
        })?;
        Ok(())
    }
}
