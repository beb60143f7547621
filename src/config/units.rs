//! Unit suffixes parsed at the input boundary: `"87 GPa"`, `"0.5 mm"`, `"2620 kg/m3"`, `"100 mPa.s"`,
//! `"5 mD"`. Everything inside dempipe is SI `f64`; this is the only place that knows other units.

use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;
use std::fmt;

/// What a quantity measures; decides which suffixes are accepted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dim {
    Dimensionless,
    Length,
    Pressure,
    Density,
    Velocity,
    Time,
    Viscosity,
    Permeability,
    Stiffness,
    Mass,
    /// Rate of pressure rise [Pa/s].
    PressureRate,
    /// Volumetric flow per metre of thickness [m^2/s = m^3/s per m].
    FlowRate,
    /// Force per metre of thickness [N/m].
    LineForce,
    /// Rate of strain [1/s].
    StrainRate,
    /// An angle [rad].
    Angle,
}

impl Dim {
    pub fn si_name(self) -> &'static str {
        match self {
            Dim::Dimensionless => "1",
            Dim::Length => "m",
            Dim::Pressure => "Pa",
            Dim::Density => "kg/m3",
            Dim::Velocity => "m/s",
            Dim::Time => "s",
            Dim::Viscosity => "Pa.s",
            Dim::Permeability => "m2",
            Dim::Stiffness => "N/m",
            Dim::Mass => "kg",
            Dim::PressureRate => "Pa/s",
            Dim::FlowRate => "m2/s",
            Dim::LineForce => "N/m",
            Dim::StrainRate => "1/s",
            Dim::Angle => "rad",
        }
    }

    pub(crate) fn name(self) -> &'static str {
        match self {
            Dim::Dimensionless => "a plain number",
            Dim::Length => "a length (m, mm, um, cm, km)",
            Dim::Pressure => "a pressure or stress (Pa, kPa, MPa, GPa)",
            Dim::Density => "a density (kg/m3, g/cm3)",
            Dim::Velocity => "a velocity (m/s, mm/s, um/s)",
            Dim::Time => "a time (s, ms, us, min, h)",
            Dim::Viscosity => "a viscosity (Pa.s, mPa.s, cP)",
            Dim::Permeability => "a permeability (m2, D, mD)",
            Dim::Stiffness => "a stiffness per unit thickness (N/m, kN/m, MN/m)",
            Dim::Mass => "a mass (kg, g)",
            Dim::PressureRate => "a pressurization rate (Pa/s, kPa/s, MPa/s)",
            Dim::FlowRate => "a flow rate per metre of thickness (m2/s, m3/s/m, mm2/s)",
            Dim::LineForce => "a force per metre of thickness (N/m, kN/m, MN/m)",
            Dim::StrainRate => "a strain rate (1/s)",
            Dim::Angle => "an angle (deg, rad)",
        }
    }
}

/// Known suffixes: (text, dimension, factor to SI).
const UNITS: &[(&str, Dim, f64)] = &[
    ("m", Dim::Length, 1.0),
    ("cm", Dim::Length, 1e-2),
    ("mm", Dim::Length, 1e-3),
    ("um", Dim::Length, 1e-6),
    ("km", Dim::Length, 1e3),
    ("Pa", Dim::Pressure, 1.0),
    ("kPa", Dim::Pressure, 1e3),
    ("MPa", Dim::Pressure, 1e6),
    ("GPa", Dim::Pressure, 1e9),
    ("kg/m3", Dim::Density, 1.0),
    ("g/cm3", Dim::Density, 1e3),
    ("m/s", Dim::Velocity, 1.0),
    ("mm/s", Dim::Velocity, 1e-3),
    ("um/s", Dim::Velocity, 1e-6),
    ("s", Dim::Time, 1.0),
    ("ms", Dim::Time, 1e-3),
    ("us", Dim::Time, 1e-6),
    ("min", Dim::Time, 60.0),
    ("h", Dim::Time, 3600.0),
    ("Pa.s", Dim::Viscosity, 1.0),
    ("mPa.s", Dim::Viscosity, 1e-3),
    ("cP", Dim::Viscosity, 1e-3),
    ("m2", Dim::Permeability, 1.0),
    ("D", Dim::Permeability, 9.869_233e-13),
    ("mD", Dim::Permeability, 9.869_233e-16),
    ("N/m", Dim::Stiffness, 1.0),
    ("kN/m", Dim::Stiffness, 1e3),
    ("MN/m", Dim::Stiffness, 1e6),
    ("kg", Dim::Mass, 1.0),
    ("g", Dim::Mass, 1e-3),
    ("Pa/s", Dim::PressureRate, 1.0),
    ("kPa/s", Dim::PressureRate, 1e3),
    ("MPa/s", Dim::PressureRate, 1e6),
    ("m2/s", Dim::FlowRate, 1.0),
    ("m3/s/m", Dim::FlowRate, 1.0),
    ("mm2/s", Dim::FlowRate, 1e-6),
    ("N/m", Dim::LineForce, 1.0),
    ("kN/m", Dim::LineForce, 1e3),
    ("MN/m", Dim::LineForce, 1e6),
    ("1/s", Dim::StrainRate, 1.0),
    ("%", Dim::Dimensionless, 0.01),
    ("rad", Dim::Angle, 1.0),
    ("deg", Dim::Angle, std::f64::consts::PI / 180.0),
];

/// A number with an optional unit suffix, as written in the YAML.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    pub value: f64,
    pub unit: Option<String>,
    /// The text as written, for error messages.
    pub text: String,
}

impl schemars::JsonSchema for Quantity {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "quantity".into()
    }
    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "description": "A number in SI, or a string with a unit suffix, e.g. '87 GPa', '0.5 mm'.",
            "oneOf": [
                { "type": "number" },
                { "type": "string", "pattern": "^\\s*[-+0-9.eE]+\\s*[A-Za-z/.0-9]*\\s*$" }
            ]
        })
    }
}

impl Quantity {
    /// Convert to SI for the expected dimension, or say why not.
    pub fn to_si(&self, dim: Dim) -> Result<f64, String> {
        match &self.unit {
            None => Ok(self.value),
            Some(u) => {
                // A suffix may name several dimensions (N/m: a stiffness or a line force).
                let found = UNITS
                    .iter()
                    .find(|(s, d, _)| s == u && *d == dim)
                    .or_else(|| UNITS.iter().find(|(s, _, _)| s == u));
                match found {
                    Some((_, d, f)) if *d == dim => Ok(self.value * f),
                    Some((_, d, _)) => Err(format!(
                        "unit '{u}' is {}, expected {}",
                        d.name(),
                        dim.name()
                    )),
                    None if dim == Dim::Dimensionless => {
                        Err(format!("unknown unit '{u}', expected {}", dim.name()))
                    }
                    None => Err(format!("unknown unit '{u}', expected {}", dim.name())),
                }
            }
        }
    }

    pub fn parse(text: &str) -> Result<Quantity, String> {
        let t = text.trim();
        let split = t
            .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
            .unwrap_or(t.len());
        // A bare 'e' inside a unit (no digits after) would be mis-split; numbers come first.
        let (num, unit) = t.split_at(split);
        let value: f64 = num
            .trim()
            .parse()
            .map_err(|_| format!("'{t}' is not a number with an optional unit, like '26 MPa'"))?;
        let unit = unit.trim();
        Ok(Quantity {
            value,
            unit: if unit.is_empty() {
                None
            } else {
                Some(unit.to_string())
            },
            text: t.to_string(),
        })
    }
}

impl<'de> Deserialize<'de> for Quantity {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Quantity;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number with an optional unit, like 26 MPa or 0.5 mm")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Quantity, E> {
                Ok(Quantity {
                    value: v,
                    unit: None,
                    text: v.to_string(),
                })
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Quantity, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Quantity, E> {
                self.visit_f64(v as f64)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Quantity, E> {
                Quantity::parse(v).map_err(E::custom)
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_suffixes_into_si() {
        let q = Quantity::parse("87 GPa").unwrap();
        assert_eq!(q.to_si(Dim::Pressure).unwrap(), 87e9);
        assert!(
            (Quantity::parse("0.5 mm")
                .unwrap()
                .to_si(Dim::Length)
                .unwrap()
                - 5e-4)
                .abs()
                < 1e-18
        );
        assert_eq!(
            Quantity::parse("2620 kg/m3")
                .unwrap()
                .to_si(Dim::Density)
                .unwrap(),
            2620.0
        );
        assert!(
            (Quantity::parse("100 mPa.s")
                .unwrap()
                .to_si(Dim::Viscosity)
                .unwrap()
                - 0.1)
                .abs()
                < 1e-15
        );
        assert!(
            (Quantity::parse("5 mD")
                .unwrap()
                .to_si(Dim::Permeability)
                .unwrap()
                - 4.9346165e-15)
                .abs()
                < 1e-22
        );
        assert_eq!(
            Quantity::parse("1e-3").unwrap().to_si(Dim::Length).unwrap(),
            1e-3
        );
        assert_eq!(
            Quantity::parse("-2.5e2 Pa")
                .unwrap()
                .to_si(Dim::Pressure)
                .unwrap(),
            -250.0
        );
    }

    #[test]
    fn wrong_dimension_is_named() {
        let e = Quantity::parse("3 mm")
            .unwrap()
            .to_si(Dim::Pressure)
            .unwrap_err();
        assert!(e.contains("length") && e.contains("pressure"), "{e}");
        assert!(Quantity::parse("3 furlongs")
            .unwrap()
            .to_si(Dim::Length)
            .is_err());
        assert!(Quantity::parse("MPa 3").is_err());
    }
}
