//! A YAML value tree that keeps the order of map keys, for editing a base pipeline structurally:
//! parse, set a dotted key, write back. Comments and anchors are not kept (cell files are made,
//! not edited by hand).

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, SerializeSeq, Serializer};
use serde::{Deserialize, Serialize};
use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    Null,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    Seq(Vec<Node>),
    /// Keys in file order.
    Map(Vec<(String, Node)>),
}

impl Node {
    /// A number as written in a pipeline: integral values without a decimal point, so that
    /// integer keys (`seed`, `loading.max_steps`) accept them.
    pub fn number(v: f64) -> Node {
        if v.fract() == 0.0 && v.abs() < 9e15 {
            Node::Int(v as i64)
        } else {
            Node::Float(v)
        }
    }

    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Node::Int(i) => Some(*i as f64),
            Node::Float(f) => Some(*f),
            _ => None,
        }
    }

    /// Set `dotted` (`fluid.viscosity`) to `value`, creating maps on the way. Fails when a
    /// step of the path exists and is not a map.
    pub fn set(&mut self, dotted: &str, value: Node) -> Result<(), String> {
        let mut node = self;
        let parts: Vec<&str> = dotted.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(format!(
                "'{dotted}' is not a dotted key such as fluid.viscosity"
            ));
        }
        for (k, part) in parts.iter().enumerate() {
            let Node::Map(entries) = node else {
                return Err(format!(
                    "'{}' is not a map in the base pipeline",
                    parts[..k].join(".")
                ));
            };
            let pos = match entries.iter().position(|(key, _)| key == part) {
                Some(p) => p,
                None => {
                    let fresh = if k + 1 == parts.len() {
                        Node::Null
                    } else {
                        Node::Map(Vec::new())
                    };
                    entries.push((part.to_string(), fresh));
                    entries.len() - 1
                }
            };
            if k + 1 == parts.len() {
                entries[pos].1 = value;
                return Ok(());
            }
            if matches!(entries[pos].1, Node::Null) {
                entries[pos].1 = Node::Map(Vec::new());
            }
            node = &mut entries[pos].1;
        }
        unreachable!("the loop returns at the last part")
    }

    /// Remove a top-level key (nothing when absent).
    pub fn remove(&mut self, key: &str) {
        if let Node::Map(entries) = self {
            entries.retain(|(k, _)| k != key);
        }
    }

    pub fn get(&self, dotted: &str) -> Option<&Node> {
        let mut node = self;
        for part in dotted.split('.') {
            let Node::Map(entries) = node else {
                return None;
            };
            node = &entries.iter().find(|(k, _)| k == part)?.1;
        }
        Some(node)
    }
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Node, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Node;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("any YAML value")
            }
            fn visit_unit<E: de::Error>(self) -> Result<Node, E> {
                Ok(Node::Null)
            }
            fn visit_none<E: de::Error>(self) -> Result<Node, E> {
                Ok(Node::Null)
            }
            fn visit_some<D2: Deserializer<'de>>(self, d: D2) -> Result<Node, D2::Error> {
                Node::deserialize(d)
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<Node, E> {
                Ok(Node::Bool(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Node, E> {
                Ok(Node::Int(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Node, E> {
                Ok(i64::try_from(v).map_or(Node::Float(v as f64), Node::Int))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Node, E> {
                Ok(Node::Float(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Node, E> {
                Ok(Node::Str(v.to_string()))
            }
            fn visit_string<E: de::Error>(self, v: String) -> Result<Node, E> {
                Ok(Node::Str(v))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<Node, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = a.next_element::<Node>()? {
                    v.push(x);
                }
                Ok(Node::Seq(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<Node, A::Error> {
                let mut v: Vec<(String, Node)> = Vec::new();
                while let Some(k) = a.next_key::<Node>()? {
                    let key = match k {
                        Node::Str(s) => s,
                        Node::Int(i) => i.to_string(),
                        Node::Float(f) => f.to_string(),
                        Node::Bool(b) => b.to_string(),
                        _ => return Err(de::Error::custom("map keys must be scalars")),
                    };
                    let val = a.next_value::<Node>()?;
                    if let Some(e) = v.iter_mut().find(|(k, _)| *k == key) {
                        e.1 = val;
                    } else {
                        v.push((key, val));
                    }
                }
                Ok(Node::Map(v))
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for Node {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Node::Null => s.serialize_unit(),
            Node::Bool(b) => s.serialize_bool(*b),
            Node::Int(i) => s.serialize_i64(*i),
            Node::Float(f) => s.serialize_f64(*f),
            Node::Str(t) => s.serialize_str(t),
            Node::Seq(v) => {
                let mut q = s.serialize_seq(Some(v.len()))?;
                for x in v {
                    q.serialize_element(x)?;
                }
                q.end()
            }
            Node::Map(v) => {
                let mut m = s.serialize_map(Some(v.len()))?;
                for (k, x) in v {
                    m.serialize_entry(k, x)?;
                }
                m.end()
            }
        }
    }
}

pub fn parse(text: &str) -> Result<Node, String> {
    serde_saphyr::from_str::<Node>(text).map_err(|e| e.to_string())
}

pub fn to_text(node: &Node) -> Result<String, String> {
    serde_saphyr::to_string(node).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str =
        "name: base\nseed: 3\nscene: ucs\nloading:\n  velocity: 0.5 m/s\n  max_steps: 3000\n";

    #[test]
    fn round_trip_keeps_order_and_values() {
        let n = parse(BASE).unwrap();
        let back = parse(&to_text(&n).unwrap()).unwrap();
        assert_eq!(n, back);
        let Node::Map(m) = &n else { panic!() };
        let keys: Vec<&str> = m.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(keys, ["name", "seed", "scene", "loading"]);
    }

    #[test]
    fn set_replaces_creates_and_refuses_scalars() {
        let mut n = parse(BASE).unwrap();
        n.set("loading.velocity", Node::Str("2 m/s".into()))
            .unwrap();
        n.set("fluid.viscosity", Node::Str("10 mPa.s".into()))
            .unwrap();
        n.set("seed", Node::number(7.0)).unwrap();
        assert_eq!(n.get("loading.velocity"), Some(&Node::Str("2 m/s".into())));
        assert_eq!(n.get("loading.max_steps"), Some(&Node::Int(3000)));
        assert_eq!(
            n.get("fluid.viscosity"),
            Some(&Node::Str("10 mPa.s".into()))
        );
        assert_eq!(n.get("seed"), Some(&Node::Int(7)));
        let e = n.set("scene.kind", Node::Null).unwrap_err();
        assert!(e.contains("'scene' is not a map"), "{e}");
        // The edited text is a valid pipeline with the new values.
        let mut n = parse(BASE).unwrap();
        n.set("loading.velocity", Node::Str("2 m/s".into()))
            .unwrap();
        n.set("seed", Node::number(7.0)).unwrap();
        let pl =
            crate::config::parse(&to_text(&n).unwrap(), std::path::Path::new("c.yaml")).unwrap();
        assert_eq!(pl.loading.velocity, 2.0);
        assert_eq!(pl.seed, 7);
        assert_eq!(pl.loading.max_steps, 3000);
    }
}
