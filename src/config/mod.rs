//! Pipeline configuration: the serde mirror of the YAML (`Raw*`), then one resolve step that applies
//! defaults, converts units to SI and checks ranges, producing [`Pipeline`]. Sits first in the flow
//! (cli -> **config** -> scene); imports nothing of the physics.
//!
//! Every error names the file, the key path, the line and column, the value and the allowed range.

pub mod analyse;
pub mod units;

pub use analyse::{AnalyseParams, BWindow, Completeness, StressMethod};
use serde::Deserialize;
use serde_saphyr::Spanned;
use std::fmt;
use std::path::{Path, PathBuf};
use units::{Dim, Quantity};

/// A problem with a pipeline file.
#[derive(Debug, Clone)]
pub struct ConfigError {
    pub file: String,
    /// Key path such as `material.tensile_strength`; empty for syntax errors.
    pub path: String,
    pub line: u64,
    pub column: u64,
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}: {}", self.file, self.message)
        } else if self.line > 0 {
            write!(
                f,
                "{}:{}:{}: {}: {}",
                self.file, self.line, self.column, self.path, self.message
            )
        } else {
            write!(f, "{}: {}: {}", self.file, self.path, self.message)
        }
    }
}

impl std::error::Error for ConfigError {}

type Q = Option<Spanned<Quantity>>;
type S = Option<Spanned<String>>;
type U = Option<Spanned<u64>>;
type B = Option<Spanned<bool>>;

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawPipeline {
    pub name: S,
    pub seed: U,
    pub output: S,
    #[serde(default)]
    pub specimen: RawSpecimen,
    #[serde(default)]
    pub material: RawMaterial,
    #[serde(default)]
    pub platen: RawPlaten,
    pub scene: S,
    #[serde(default)]
    pub loading: RawLoading,
    #[serde(default)]
    pub numerics: RawNumerics,
    #[serde(default)]
    pub record: RawRecord,
    pub analyse: Option<analyse::RawAnalyse>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawSpecimen {
    pub shape: S,
    pub width: Q,
    pub height: Q,
    pub diameter: Q,
    pub borehole_radius: Q,
    pub lining_radius: Q,
    pub rmin: Q,
    pub rmax: Q,
    pub touch_tolerance: Q,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawMaterial {
    pub density: Q,
    pub young_modulus: Q,
    pub stiffness_ratio: Q,
    pub shear_strength: Q,
    pub tensile_strength: Q,
    pub friction: Q,
    pub poisson_ratio: Q,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawPlaten {
    pub young_modulus: Q,
    pub poisson_ratio: Q,
    pub friction: Q,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawLoading {
    pub velocity: Q,
    pub stop_below_peak: Q,
    pub max_strain: Q,
    pub max_steps: U,
    pub grip_depth: Q,
    pub min_cracks_after_peak: U,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawNumerics {
    pub safety: Q,
    pub damping: Q,
    pub skin: Q,
    pub contact_law: S,
    pub linear_kn: Q,
    pub linear_ks_ratio: Q,
    pub guard_every: U,
    pub dt: Q,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawRecord {
    pub series_every: U,
    pub frame_every: U,
    pub checkpoint_every: U,
    pub frames: B,
    pub velocities: B,
    pub mcap: B,
    pub interactions: B,
}

/// Which specimen outline the packing fills.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeKind {
    Rectangle,
    Disc,
    Borehole,
}

/// The test or process a run simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SceneKind {
    /// Uniaxial compression by a platen at constant velocity (axial strain control, fig 2.6a).
    Ucs,
    /// Uniaxial tension by moving grip particles (fig 2.6b).
    Tension,
    /// Brazilian disc between two platens (fig 2.6c).
    Brazilian,
    /// No loading: the specimen is left to itself (relaxation, benchmarks, energy checks).
    Relax,
}

impl SceneKind {
    pub fn name(self) -> &'static str {
        match self {
            SceneKind::Ucs => "ucs",
            SceneKind::Tension => "tension",
            SceneKind::Brazilian => "brazilian",
            SceneKind::Relax => "relax",
        }
    }
}

/// Unbonded contact law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactLaw {
    /// Hertz cylinder contact in total form (thesis eqs 2.17-2.22).
    Hertz,
    /// Linear spring `kn`, `ks = ratio kn` (benchmark comparisons with other codes).
    Linear,
}

/// Specimen geometry and packing [m].
#[derive(Debug, Clone, PartialEq)]
pub struct SpecimenParams {
    pub shape: ShapeKind,
    /// Width [m] (rectangle, borehole). Default: 100 mm (thesis table 3.1).
    pub width: f64,
    /// Height [m]. Default: 200 mm.
    pub height: f64,
    /// Disc diameter [m] (Brazilian). Default: 100 mm.
    pub diameter: f64,
    /// Borehole radius [m]. Default: 10 mm.
    pub borehole_radius: f64,
    /// Radius of the equal particles lining the borehole [m]. Default: rmin.
    pub lining_radius: f64,
    /// Particle radii are uniform in [rmin, rmax] [m]. Default: 0.5 mm and 1.0 mm.
    pub rmin: f64,
    pub rmax: f64,
    /// Gap counted as touching, relative to rmin. Default: 1e-6.
    pub touch_tolerance: f64,
}

/// Micro-parameters of the particles and their bonds (thesis table 3.1).
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialParams {
    /// Particle density [kg/m3]. Default: 2620.
    pub density: f64,
    /// Young's modulus of particles and bonds, Ep [Pa]. Default: 87 GPa.
    pub young_modulus: f64,
    /// Shear/normal bond stiffness ratio alpha. Default: 0.54.
    pub stiffness_ratio: f64,
    /// Bond shear strength tau_c [Pa]. Default: 235 MPa.
    pub shear_strength: f64,
    /// Bond tensile strength sigma_c [Pa]. Default: 26 MPa.
    pub tensile_strength: f64,
    /// Particle friction coefficient tan(phi_p). Default: 0.3.
    pub friction: f64,
    /// Particle Poisson's ratio nu_p. Default: 0.3.
    pub poisson_ratio: f64,
}

/// Loading platens (thesis table 3.1: steel).
#[derive(Debug, Clone, PartialEq)]
pub struct PlatenParams {
    /// Ew [Pa]. Default: 200 GPa.
    pub young_modulus: f64,
    /// nu_w. Default: 0.3.
    pub poisson_ratio: f64,
    /// Platen friction tan(phi_w). Default: 0.5. Zero computes no friction at all.
    pub friction: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LoadingParams {
    /// Platen (or grip) speed [m/s]. Default: 0.05 m/s.
    pub velocity: f64,
    /// Stop once the stress falls below this fraction of its peak. Default: 0.5.
    pub stop_below_peak: f64,
    /// Stop at this axial strain. Default: 0.02.
    pub max_strain: f64,
    /// Hard limit on steps. Default: 10,000,000.
    pub max_steps: u64,
    /// Depth of the grip layers in the tension test [m]. Default: 3 rmax.
    pub grip_depth: f64,
    /// Bonds that must break after the peak before a drop below `stop_below_peak` ends the test.
    /// Default: 20.
    pub min_cracks_after_peak: u64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct NumericsParams {
    /// Fraction of the critical time step. Default: 0.8.
    pub safety: f64,
    /// Multiplier of the thesis dashpots C = 2 sqrt(m_ij k) (eqs 2.6, 2.23). Default: 1.0.
    pub damping: f64,
    /// Neighbour-list skin, relative to rmin. Default: 0.2.
    pub skin: f64,
    pub contact_law: ContactLaw,
    /// Linear contact normal stiffness [N/m] (contact_law: linear). Default: 1e5 N/m.
    pub linear_kn: f64,
    /// Linear contact ks/kn. Default: 1.0.
    pub linear_ks_ratio: f64,
    /// Steps between stability checks. Default: 100.
    pub guard_every: u64,
    /// Fixed time step [s] overriding the computed one (must not exceed it unless `safety` > 1). Default: none.
    pub dt: Option<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct RecordParams {
    /// Steps between rows of series.parquet. Default: 200.
    pub series_every: u64,
    /// Steps between frames in run.h5. Default: 20,000.
    pub frame_every: u64,
    /// Steps between checkpoints (for --resume). Default: 100,000.
    pub checkpoint_every: u64,
    /// Write frames at all. Default: true.
    pub frames: bool,
    /// Include velocities in frames. Default: true.
    pub velocities: bool,
    /// Also stream run.mcap. Default: false.
    pub mcap: bool,
    /// Store each frame's bond and contact forces (`/frames/interactions`, for stress fields).
    /// Default: false.
    pub interactions: bool,
}

/// A resolved pipeline: SI values, defaults applied, ranges checked.
#[derive(Debug, Clone)]
pub struct Pipeline {
    pub name: String,
    pub seed: u64,
    pub output: PathBuf,
    pub specimen: SpecimenParams,
    pub material: MaterialParams,
    pub platen: PlatenParams,
    pub scene: SceneKind,
    pub loading: LoadingParams,
    pub numerics: NumericsParams,
    pub record: RecordParams,
    /// Analyses run at the end of `run` (and by `analyse`); `None` when the section is absent.
    pub analyse: Option<AnalyseParams>,
    /// The YAML text as read.
    pub source_text: String,
    pub source_path: PathBuf,
}

impl Pipeline {
    /// Canonical text of what decides the packing (for staleness hashes).
    pub fn pack_config_text(&self) -> String {
        format!("seed={}\n{:?}", self.seed, self.specimen)
    }
    /// Canonical text of everything that decides the run.
    pub fn run_config_text(&self) -> String {
        format!(
            "{}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}",
            self.pack_config_text(),
            self.material,
            self.platen,
            self.scene,
            self.loading,
            self.numerics,
            self.record
        )
    }
    /// Canonical text of the analysis settings (for the provenance of analysis outputs).
    pub fn analyse_config_text(&self) -> String {
        format!("{:?}", self.analyse.clone().unwrap_or_default())
    }
    /// Directory of this pipeline's archives: `<output>/<name>/`.
    pub fn run_dir(&self) -> PathBuf {
        self.output.join(&self.name)
    }
}

/// Collects every problem instead of stopping at the first.
struct Resolver<'a> {
    file: &'a str,
    errors: Vec<ConfigError>,
}

/// Allowed range of a value, inclusive or exclusive at each end.
#[derive(Clone, Copy)]
pub struct Range {
    lo: f64,
    lo_open: bool,
    hi: f64,
    hi_open: bool,
}

impl Range {
    const fn new(lo: f64, lo_open: bool, hi: f64, hi_open: bool) -> Range {
        Range {
            lo,
            lo_open,
            hi,
            hi_open,
        }
    }
    fn contains(&self, v: f64) -> bool {
        let lo_ok = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        let hi_ok = if self.hi_open {
            v < self.hi
        } else {
            v <= self.hi
        };
        v.is_finite() && lo_ok && hi_ok
    }
    fn describe(&self, dim: Dim) -> String {
        let u = dim.si_name();
        let u = if u == "1" {
            String::new()
        } else {
            format!(" {u}")
        };
        let l = if self.lo_open { "(" } else { "[" };
        let h = if self.hi_open { ")" } else { "]" };
        let hi = if self.hi.is_infinite() {
            "inf".to_string()
        } else {
            format!("{:e}", self.hi)
        };
        format!("{l}{:e}, {hi}{h}{u}", self.lo)
    }
}

const POSITIVE: Range = Range::new(0.0, true, f64::INFINITY, true);
const NON_NEGATIVE: Range = Range::new(0.0, false, f64::INFINITY, true);
const FRACTION_OPEN: Range = Range::new(0.0, true, 1.0, true);
const POISSON: Range = Range::new(-1.0, true, 0.5, true);

impl<'a> Resolver<'a> {
    fn err(&mut self, path: &str, loc: Option<serde_saphyr::Location>, message: String) {
        let (line, column) = loc.map(|l| (l.line(), l.column())).unwrap_or((0, 0));
        self.errors.push(ConfigError {
            file: self.file.to_string(),
            path: path.to_string(),
            line,
            column,
            message,
        });
    }

    fn q(&mut self, raw: &Q, path: &str, dim: Dim, default: f64, range: Range) -> f64 {
        match raw {
            None => default,
            Some(sp) => match sp.value.to_si(dim) {
                Ok(v) if range.contains(v) => v,
                Ok(v) => {
                    let m = format!(
                        "value {} (= {v:e} {}) is outside the allowed range {}",
                        sp.value.text,
                        dim.si_name(),
                        range.describe(dim)
                    );
                    self.err(path, Some(sp.referenced), m);
                    default
                }
                Err(e) => {
                    self.err(path, Some(sp.referenced), format!("{}: {e}", sp.value.text));
                    default
                }
            },
        }
    }

    fn u(&mut self, raw: &U, path: &str, default: u64, lo: u64) -> u64 {
        match raw {
            None => default,
            Some(sp) if sp.value >= lo => sp.value,
            Some(sp) => {
                let m = format!(
                    "value {} is outside the allowed range [{lo}, inf)",
                    sp.value
                );
                self.err(path, Some(sp.referenced), m);
                default
            }
        }
    }

    fn choice<T: Copy>(&mut self, raw: &S, path: &str, default: T, options: &[(&str, T)]) -> T {
        match raw {
            None => default,
            Some(sp) => match options.iter().find(|(n, _)| *n == sp.value) {
                Some((_, v)) => *v,
                None => {
                    let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
                    let m = format!("'{}' is not one of: {}", sp.value, names.join(", "));
                    self.err(path, Some(sp.referenced), m);
                    default
                }
            },
        }
    }
}

/// Read, parse and resolve a pipeline file.
pub fn load(path: &Path) -> Result<Pipeline, Vec<ConfigError>> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        vec![ConfigError {
            file: file.clone(),
            path: String::new(),
            line: 0,
            column: 0,
            message: format!("cannot read the pipeline: {e}"),
        }]
    })?;
    parse(&text, path)
}

/// Parse and resolve pipeline text (`path` is used for messages and relative outputs).
pub fn parse(text: &str, path: &Path) -> Result<Pipeline, Vec<ConfigError>> {
    let file = path.display().to_string();
    let raw: RawPipeline = serde_saphyr::from_str(text).map_err(|e| {
        vec![ConfigError {
            file: file.clone(),
            path: String::new(),
            line: 0,
            column: 0,
            message: e.to_string(),
        }]
    })?;
    resolve(raw, text, path)
}

fn resolve(raw: RawPipeline, text: &str, path: &Path) -> Result<Pipeline, Vec<ConfigError>> {
    let file = path.display().to_string();
    let mut r = Resolver {
        file: &file,
        errors: Vec::new(),
    };
    let default_name = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "pipeline".into());
    let name = raw
        .name
        .as_ref()
        .map(|s| s.value.clone())
        .unwrap_or(default_name);
    if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
        let loc = raw.name.as_ref().map(|s| s.referenced);
        r.err(
            "name",
            loc,
            format!("'{name}' must be a plain file name (no '/', not empty)"),
        );
    }
    let seed = raw.seed.as_ref().map(|s| s.value).unwrap_or(1);
    let output = PathBuf::from(
        raw.output
            .as_ref()
            .map(|s| s.value.clone())
            .unwrap_or("out".into()),
    );

    let scene = match &raw.scene {
        None => {
            r.err(
                "scene",
                None,
                "is required: one of ucs, tension, brazilian, relax".into(),
            );
            SceneKind::Ucs
        }
        Some(_) => r.choice(
            &raw.scene,
            "scene",
            SceneKind::Ucs,
            &[
                ("ucs", SceneKind::Ucs),
                ("tension", SceneKind::Tension),
                ("brazilian", SceneKind::Brazilian),
                ("relax", SceneKind::Relax),
            ],
        ),
    };

    let sp = &raw.specimen;
    let default_shape = if scene == SceneKind::Brazilian {
        ShapeKind::Disc
    } else {
        ShapeKind::Rectangle
    };
    let shape = r.choice(
        &sp.shape,
        "specimen.shape",
        default_shape,
        &[
            ("rectangle", ShapeKind::Rectangle),
            ("disc", ShapeKind::Disc),
            ("borehole", ShapeKind::Borehole),
        ],
    );
    let rmin = r.q(&sp.rmin, "specimen.rmin", Dim::Length, 0.5e-3, POSITIVE);
    let rmax = r.q(&sp.rmax, "specimen.rmax", Dim::Length, 1.0e-3, POSITIVE);
    if rmax < rmin {
        let loc = sp.rmax.as_ref().map(|s| s.referenced);
        r.err(
            "specimen.rmax",
            loc,
            format!("rmax ({rmax:e} m) must be >= rmin ({rmin:e} m)"),
        );
    }
    // The packing needs room for corner particles, boundary rows and fill on every side.
    let size_range = Range::new(10.0 * rmax, false, f64::INFINITY, true);
    let specimen = SpecimenParams {
        shape,
        width: r.q(&sp.width, "specimen.width", Dim::Length, 0.1, size_range),
        height: r.q(&sp.height, "specimen.height", Dim::Length, 0.2, size_range),
        diameter: r.q(
            &sp.diameter,
            "specimen.diameter",
            Dim::Length,
            0.1,
            size_range,
        ),
        borehole_radius: r.q(
            &sp.borehole_radius,
            "specimen.borehole_radius",
            Dim::Length,
            0.01,
            POSITIVE,
        ),
        lining_radius: r.q(
            &sp.lining_radius,
            "specimen.lining_radius",
            Dim::Length,
            rmin,
            POSITIVE,
        ),
        rmin,
        rmax,
        touch_tolerance: r.q(
            &sp.touch_tolerance,
            "specimen.touch_tolerance",
            Dim::Dimensionless,
            1e-6,
            Range::new(1e-9, false, 0.1, false),
        ),
    };

    let m = &raw.material;
    let material = MaterialParams {
        density: r.q(
            &m.density,
            "material.density",
            Dim::Density,
            2620.0,
            POSITIVE,
        ),
        young_modulus: r.q(
            &m.young_modulus,
            "material.young_modulus",
            Dim::Pressure,
            87e9,
            POSITIVE,
        ),
        stiffness_ratio: r.q(
            &m.stiffness_ratio,
            "material.stiffness_ratio",
            Dim::Dimensionless,
            0.54,
            POSITIVE,
        ),
        shear_strength: r.q(
            &m.shear_strength,
            "material.shear_strength",
            Dim::Pressure,
            235e6,
            POSITIVE,
        ),
        tensile_strength: r.q(
            &m.tensile_strength,
            "material.tensile_strength",
            Dim::Pressure,
            26e6,
            POSITIVE,
        ),
        friction: r.q(
            &m.friction,
            "material.friction",
            Dim::Dimensionless,
            0.3,
            NON_NEGATIVE,
        ),
        poisson_ratio: r.q(
            &m.poisson_ratio,
            "material.poisson_ratio",
            Dim::Dimensionless,
            0.3,
            POISSON,
        ),
    };
    let p = &raw.platen;
    let platen = PlatenParams {
        young_modulus: r.q(
            &p.young_modulus,
            "platen.young_modulus",
            Dim::Pressure,
            200e9,
            POSITIVE,
        ),
        poisson_ratio: r.q(
            &p.poisson_ratio,
            "platen.poisson_ratio",
            Dim::Dimensionless,
            0.3,
            POISSON,
        ),
        friction: r.q(
            &p.friction,
            "platen.friction",
            Dim::Dimensionless,
            0.5,
            NON_NEGATIVE,
        ),
    };
    let l = &raw.loading;
    let loading = LoadingParams {
        velocity: r.q(
            &l.velocity,
            "loading.velocity",
            Dim::Velocity,
            0.05,
            Range::new(0.0, false, 100.0, false),
        ),
        stop_below_peak: r.q(
            &l.stop_below_peak,
            "loading.stop_below_peak",
            Dim::Dimensionless,
            0.5,
            FRACTION_OPEN,
        ),
        max_strain: r.q(
            &l.max_strain,
            "loading.max_strain",
            Dim::Dimensionless,
            0.02,
            FRACTION_OPEN,
        ),
        max_steps: r.u(&l.max_steps, "loading.max_steps", 10_000_000, 1),
        grip_depth: r.q(
            &l.grip_depth,
            "loading.grip_depth",
            Dim::Length,
            3.0 * rmax,
            POSITIVE,
        ),
        min_cracks_after_peak: r.u(
            &l.min_cracks_after_peak,
            "loading.min_cracks_after_peak",
            20,
            0,
        ),
    };
    let n = &raw.numerics;
    let numerics = NumericsParams {
        safety: r.q(
            &n.safety,
            "numerics.safety",
            Dim::Dimensionless,
            0.8,
            Range::new(0.0, true, 10.0, false),
        ),
        damping: r.q(
            &n.damping,
            "numerics.damping",
            Dim::Dimensionless,
            1.0,
            Range::new(0.0, false, 10.0, false),
        ),
        skin: r.q(
            &n.skin,
            "numerics.skin",
            Dim::Dimensionless,
            0.2,
            Range::new(0.0, true, 2.0, false),
        ),
        contact_law: r.choice(
            &n.contact_law,
            "numerics.contact_law",
            ContactLaw::Hertz,
            &[("hertz", ContactLaw::Hertz), ("linear", ContactLaw::Linear)],
        ),
        linear_kn: r.q(
            &n.linear_kn,
            "numerics.linear_kn",
            Dim::Stiffness,
            1e5,
            POSITIVE,
        ),
        linear_ks_ratio: r.q(
            &n.linear_ks_ratio,
            "numerics.linear_ks_ratio",
            Dim::Dimensionless,
            1.0,
            NON_NEGATIVE,
        ),
        guard_every: r.u(&n.guard_every, "numerics.guard_every", 100, 1),
        dt: n
            .dt
            .as_ref()
            .map(|_| r.q(&n.dt, "numerics.dt", Dim::Time, 0.0, POSITIVE)),
    };
    let rc = &raw.record;
    let record = RecordParams {
        series_every: r.u(&rc.series_every, "record.series_every", 200, 1),
        frame_every: r.u(&rc.frame_every, "record.frame_every", 20_000, 1),
        checkpoint_every: r.u(&rc.checkpoint_every, "record.checkpoint_every", 100_000, 1),
        frames: rc.frames.as_ref().map(|b| b.value).unwrap_or(true),
        velocities: rc.velocities.as_ref().map(|b| b.value).unwrap_or(true),
        mcap: rc.mcap.as_ref().map(|b| b.value).unwrap_or(false),
        interactions: rc.interactions.as_ref().map(|b| b.value).unwrap_or(false),
    };
    let analyse = raw.analyse.as_ref().map(|a| analyse::resolve(&mut r, a));
    if record.checkpoint_every % record.series_every != 0 {
        let loc = rc.checkpoint_every.as_ref().map(|s| s.referenced);
        r.err(
            "record.checkpoint_every",
            loc,
            format!(
                "{} must be a multiple of record.series_every ({}) so a resumed run records the same rows",
                record.checkpoint_every, record.series_every
            ),
        );
    }
    if scene == SceneKind::Brazilian && shape != ShapeKind::Disc {
        let loc = sp.shape.as_ref().map(|s| s.referenced);
        r.err(
            "specimen.shape",
            loc,
            "the brazilian scene needs shape: disc".into(),
        );
    }
    if matches!(scene, SceneKind::Ucs | SceneKind::Tension) && shape == ShapeKind::Disc {
        let loc = sp.shape.as_ref().map(|s| s.referenced);
        r.err(
            "specimen.shape",
            loc,
            format!("the {} scene needs a rectangle specimen", scene.name()),
        );
    }
    if !r.errors.is_empty() {
        return Err(r.errors);
    }
    Ok(Pipeline {
        name,
        seed,
        output,
        specimen,
        material,
        platen,
        scene,
        loading,
        numerics,
        record,
        analyse,
        source_text: text.to_string(),
        source_path: path.to_path_buf(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(s: &str) -> Result<Pipeline, Vec<ConfigError>> {
        parse(s, Path::new("t.yaml"))
    }

    #[test]
    fn defaults_are_thesis_table_3_1() {
        let p = parse_str("scene: ucs\n").unwrap();
        assert_eq!(p.material.young_modulus, 87e9);
        assert_eq!(p.material.tensile_strength, 26e6);
        assert_eq!(p.platen.young_modulus, 200e9);
        assert_eq!(p.specimen.width, 0.1);
    }

    #[test]
    fn range_error_names_key_line_and_range() {
        let e = parse_str("scene: ucs\nmaterial:\n  young_modulus: -3 GPa\n").unwrap_err();
        let msg = e[0].to_string();
        assert!(msg.contains("t.yaml:3:"), "{msg}");
        assert!(msg.contains("material.young_modulus"), "{msg}");
        assert!(
            msg.contains("-3 GPa") && msg.contains("(0e0, inf) Pa"),
            "{msg}"
        );
    }

    #[test]
    fn unknown_key_is_rejected_with_position() {
        let e = parse_str("scene: ucs\nmaterial:\n  youngs: 3 GPa\n").unwrap_err();
        let msg = e[0].to_string();
        assert!(msg.contains("youngs") && msg.contains("line 3"), "{msg}");
    }

    #[test]
    fn all_errors_are_reported_at_once() {
        let e = parse_str("scene: ucs\nmaterial:\n  density: 0\n  friction: -1\n").unwrap_err();
        assert_eq!(e.len(), 2);
    }
}
