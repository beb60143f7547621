//! Optional `run.mcap` stream: JSON messages with JSON schemas (viewable in Foxglove): `/particles`
//! per frame, `/bonds` when bonds break, `/scalars` per series row.

use super::{ArchiveError, SCHEMA_VERSION};
use mcap::{records::MessageHeader, Schema, Writer};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub struct McapStream {
    path: PathBuf,
    writer: Writer<BufWriter<std::fs::File>>,
    particles: u16,
    bonds: u16,
    scalars: u16,
    seq: u32,
}

fn schema(name: &str, required: &[&str]) -> Arc<Schema<'static>> {
    let props: serde_json::Map<String, serde_json::Value> = required
        .iter()
        .map(|k| (k.to_string(), serde_json::json!({})))
        .collect();
    let s = serde_json::json!({"type": "object", "properties": props, "required": required});
    Arc::new(Schema {
        id: 0,
        name: name.to_string(),
        encoding: "jsonschema".into(),
        data: Cow::Owned(s.to_string().into_bytes()),
    })
}

impl McapStream {
    pub fn create(path: &Path) -> Result<McapStream, ArchiveError> {
        let fmt = |e: mcap::McapError| ArchiveError::Format {
            path: path.into(),
            message: e.to_string(),
        };
        let file = std::fs::File::create(path).map_err(ArchiveError::io(path))?;
        let mut writer = Writer::new(BufWriter::new(file)).map_err(fmt)?;
        let mut channel = |topic: &str, s: Arc<Schema<'static>>| -> Result<u16, ArchiveError> {
            let sid = writer
                .add_schema(&s.name, &s.encoding, &s.data)
                .map_err(fmt)?;
            writer
                .add_channel(sid, topic, "json", &BTreeMap::new())
                .map_err(fmt)
        };
        let particles = channel(
            "/particles",
            schema("dempipe.Particles", &["step", "time", "x", "y", "radius"]),
        )?;
        let bonds = channel("/bonds", schema("dempipe.BrokenBonds", &["step", "i", "j"]))?;
        let scalars = channel("/scalars", schema("dempipe.Scalars", &["step", "time"]))?;
        let mut meta = BTreeMap::new();
        meta.insert("schema_version".to_string(), SCHEMA_VERSION.to_string());
        meta.insert(
            "dempipe_version".to_string(),
            super::DEMPIPE_VERSION.to_string(),
        );
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "dempipe".into(),
                metadata: meta,
            })
            .map_err(fmt)?;
        Ok(McapStream {
            path: path.into(),
            writer,
            particles,
            bonds,
            scalars,
            seq: 0,
        })
    }

    fn send(
        &mut self,
        channel: u16,
        time: f64,
        value: serde_json::Value,
    ) -> Result<(), ArchiveError> {
        let ns = (time * 1e9).round().max(0.0) as u64;
        self.seq += 1;
        let header = MessageHeader {
            channel_id: channel,
            sequence: self.seq,
            log_time: ns,
            publish_time: ns,
        };
        let data = value.to_string();
        self.writer
            .write_to_known_channel(&header, data.as_bytes())
            .map_err(|e| ArchiveError::Format {
                path: self.path.clone(),
                message: e.to_string(),
            })
    }

    pub fn particles(
        &mut self,
        step: u64,
        time: f64,
        pos: &[[f64; 2]],
        radius: &[f64],
    ) -> Result<(), ArchiveError> {
        let x: Vec<f64> = pos.iter().map(|p| p[0]).collect();
        let y: Vec<f64> = pos.iter().map(|p| p[1]).collect();
        let v = serde_json::json!({"step": step, "time": time, "x": x, "y": y, "radius": radius});
        self.send(self.particles, time, v)
    }

    pub fn broken_bonds(
        &mut self,
        step: u64,
        time: f64,
        pairs: &[[u32; 2]],
    ) -> Result<(), ArchiveError> {
        let i: Vec<u32> = pairs.iter().map(|p| p[0]).collect();
        let j: Vec<u32> = pairs.iter().map(|p| p[1]).collect();
        self.send(
            self.bonds,
            time,
            serde_json::json!({"step": step, "i": i, "j": j}),
        )
    }

    pub fn scalars(
        &mut self,
        step: u64,
        time: f64,
        names: &[&str],
        values: &[f64],
    ) -> Result<(), ArchiveError> {
        let mut m = serde_json::Map::new();
        m.insert("step".into(), step.into());
        m.insert("time".into(), time.into());
        for (n, v) in names.iter().zip(values) {
            m.insert(n.to_string(), serde_json::json!(v));
        }
        self.send(self.scalars, time, serde_json::Value::Object(m))
    }

    pub fn finish(mut self) -> Result<(), ArchiveError> {
        self.writer.finish().map_err(|e| ArchiveError::Format {
            path: self.path.clone(),
            message: e.to_string(),
        })?;
        Ok(())
    }
}
