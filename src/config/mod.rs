//! Pipeline configuration: the serde mirror of the YAML (`Raw*`), then one resolve step that applies
//! defaults, converts units to SI and checks ranges, producing [`Pipeline`]. Sits first in the flow
//! (cli -> **config** -> scene); imports nothing of the physics.
//!
//! Every error names the file, the key path, the line and column, the value and the allowed range.

pub mod analyse;
pub mod calibrate;
pub mod keys;
pub mod scenes;
pub mod units;

pub use analyse::{AnalyseParams, BWindow, Completeness, StressMethod};
pub use calibrate::{CalibrateParams, Param, Target};
pub use scenes::{FluidUse, SceneKind, SceneSpec};
use schemars::JsonSchema;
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

impl ConfigError {
    /// A problem with the file as a whole (unreadable, not YAML): no key, no position.
    pub fn whole_file(file: &str, message: String) -> ConfigError {
        ConfigError {
            file: file.to_string(),
            path: String::new(),
            line: 0,
            column: 0,
            message,
        }
    }
}

/// A value read from the file with where it stood (for error messages). The schema sees the value
/// alone.
#[derive(Debug, Clone)]
pub struct At<T>(Spanned<T>);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for At<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Spanned::deserialize(d).map(At)
    }
}

impl<T> std::ops::Deref for At<T> {
    type Target = Spanned<T>;
    fn deref(&self) -> &Spanned<T> {
        &self.0
    }
}

impl<T: JsonSchema> JsonSchema for At<T> {
    fn inline_schema() -> bool {
        T::inline_schema()
    }
    fn schema_name() -> std::borrow::Cow<'static, str> {
        T::schema_name()
    }
    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        T::json_schema(generator)
    }
}

type Q = Option<At<Quantity>>;
type S = Option<At<String>>;
type U = Option<At<u64>>;
type B = Option<At<bool>>;

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawPipeline {
    /// Name of the run: its directory under `output`.
    pub name: S,
    /// Seed of the packing's random numbers; the same pipeline and seed give bit-identical
    /// archives.
    pub seed: U,
    /// Directory the run directories go in, relative to the working directory.
    pub output: S,
    #[serde(default)]
    /// Specimen geometry and packing.
    pub specimen: RawSpecimen,
    #[serde(default)]
    /// Micro-parameters of the particles and their bonds (thesis table 3.1; sand: table 6.2).
    pub material: RawMaterial,
    #[serde(default)]
    /// The loading platens (thesis table 3.1: steel).
    pub platen: RawPlaten,
    /// The test to run.
    pub scene: S,
    #[serde(default)]
    /// How the scene loads the specimen and when it stops.
    pub loading: RawLoading,
    #[serde(default)]
    /// Time step, damping, neighbour lists, the fluid solver and the blow-up guards.
    pub numerics: RawNumerics,
    #[serde(default)]
    /// What the run archives and how often.
    pub record: RawRecord,
    /// Analyses run at the end of `run` (and by `analyse`).
    pub analyse: Option<analyse::RawAnalyse>,
    /// The pore-network fluid (thesis chapter 5); scenes with a pore network only.
    pub fluid: Option<RawFluid>,
    /// A calibration file's targets and free parameters (`dempipe calibrate`); such a file has no
    /// scene.
    pub calibrate: Option<calibrate::RawCalibrate>,
}

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawSpecimen {
    /// rectangle, disc (Brazilian), borehole (a rectangle with a central borehole lined by equal
    /// particles) or casing (a borehole with a slotted casing ring, thesis 6.2.1).
    pub shape: S,
    /// Width of a rectangle, borehole or casing specimen [m].
    pub width: Q,
    /// Height [m].
    pub height: Q,
    /// Disc diameter [m] (Brazilian).
    pub diameter: Q,
    /// Borehole radius [m] (shapes borehole and casing).
    pub borehole_radius: Q,
    /// Radius of the equal particles lining the borehole [m].
    pub lining_radius: Q,
    /// Casing wall thickness = diameter of its equal ring particles [m] (shape casing).
    pub casing_thickness: Q,
    /// Clear width of the casing slit facing +x [m] (thesis 6.2.1).
    pub slit_width: Q,
    /// Borehole (or casing) centre relative to the specimen centre, x [m].
    pub borehole_offset_x: Q,
    /// Borehole (or casing) centre relative to the specimen centre, y [m].
    pub borehole_offset_y: Q,
    /// Smallest particle radius [m]: radii are uniform in [rmin, rmax].
    pub rmin: Q,
    /// Largest particle radius [m], >= rmin.
    pub rmax: Q,
    /// Gap counted as touching when the packing bonds, relative to rmin.
    pub touch_tolerance: Q,
    /// Which open pocket the advancing front fills next: random (statistically isotropic),
    /// deposition (lowest first, as grains settle: a vertical fabric) or radial (nearest the centre
    /// first).
    pub fill: S,
    /// How the packing is laid relative to the specimen, for invariance checks: as_packed; turned
    /// (packed for the specimen turned by 90 deg, then turned back, (x, y) -> (W - y, x)); mirrored
    /// (packed mirrored in y, then mirrored back). Not turned for shape casing.
    pub orientation: S,
}

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawMaterial {
    /// Particle density [kg/m3].
    pub density: Q,
    /// Young's modulus of particles and bonds, Ep [Pa].
    pub young_modulus: Q,
    /// Shear/normal bond stiffness ratio alpha = ks / kn.
    pub stiffness_ratio: Q,
    /// Bond shear strength tau_c [Pa].
    pub shear_strength: Q,
    /// Bond tensile strength sigma_c [Pa].
    pub tensile_strength: Q,
    /// Particle friction coefficient tan(phi_p).
    pub friction: Q,
    /// Particle Poisson's ratio nu_p.
    pub poisson_ratio: Q,
    /// Bond model: rock (normal, shear and rotational springs that break for good, eqs 2.1-2.13) or
    /// sand (one tensile spring per touching pair that breaks at `bond_max_strain` and forms again
    /// on contact, eqs 6.1-6.7). Sand's defaults are table 6.2's.
    pub bond: S,
    /// Sand bond: tensile strength sigma_max [Pa] (eq 6.7).
    pub bond_max_stress: Q,
    /// Sand bond: breaking strain eps_max (eq 6.2).
    pub bond_max_strain: Q,
    /// Rock bond: the width over which fn and fs are averaged into sigma and tau: diameter (D of eq
    /// 2.5, eqs 2.12-2.13 as written) or radius (D / 2, the prose of 2.2.1; doubles both stresses).
    pub bond_section: S,
    /// Rock bond: the forces the break criterion judges: spring (the elastic forces of eqs 2.1-2.2)
    /// or spring_and_dashpot (adding the dashpots of eqs 2.6-2.7).
    pub bond_break_force: S,
    /// A calibration file (`dempipe calibrate`), relative to this file: the run uses that file's
    /// material with the fitted values (and its fitted `fluid.initial_aperture`), refreshing a
    /// missing or stale calibrate.h5 first. No other material key may be given with it.
    pub calibration: S,
}

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawPlaten {
    /// Platen Young's modulus Ew [Pa].
    pub young_modulus: Q,
    /// Platen Poisson's ratio nu_w.
    pub poisson_ratio: Q,
    /// Platen friction tan(phi_w); zero computes no friction at all.
    pub friction: Q,
}

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawLoading {
    /// Platen (or relative grip) speed [m/s].
    pub velocity: Q,
    /// Stop once the load falls below this fraction of its peak.
    pub stop_below_peak: Q,
    /// Stop at this axial strain.
    pub max_strain: Q,
    /// Hard limit on steps.
    pub max_steps: U,
    /// Depth of the grip layers in the tension test [m].
    pub grip_depth: Q,
    /// Bonds that must break after the peak before a drop below `stop_below_peak` ends the test.
    pub min_cracks_after_peak: U,
    /// Confining stress held by the x walls [Pa].
    pub confining_x: Q,
    /// Confining stress held by the y walls [Pa] (biaxial: by the top platen until axial loading).
    pub confining_y: Q,
    /// Speed limit of the servo walls [m/s].
    pub confine_velocity: Q,
    /// Injection (or axial loading) starts when both confining stresses are within this fraction of
    /// their targets.
    pub confine_tolerance: Q,
    /// Friction of the confining walls (thesis 5.3.1: none).
    pub wall_friction: Q,
    /// Permeability test: steady when |Q_in - Q_out| <= this fraction of Q_in.
    pub steady_tolerance: Q,
    /// Servo gain as a multiple of 1/sqrt(Ep rho) [m/(s Pa)].
    pub servo_gain: Q,
    /// How confining walls are held once the confining stresses are reached: servo (the stress is
    /// held) or spring (each wall backed by a spring, thesis 6.4.2).
    pub wall_support: S,
    /// Spring walls: modulus of the material that backs each wall [Pa]; a wall's spring is this
    /// modulus times its length over the specimen's extent normal to it (default: the sand's
    /// Young's modulus, table 6.2).
    pub wall_support_modulus: Q,
    /// Steps the confined specimen settles on its walls before injection or axial loading.
    pub settle_steps: U,
    /// hydrofrac_sand: the run ends at equilibrium, when over the last `plateau_steps` steps the
    /// borehole pressure moved by less than `plateau_share` of what a closed borehole would have
    /// gained at the injection rate (nearly all the injected fluid leaks off: the NF plateau, or
    /// the plateau after a breakdown). 0 turns it off.
    pub plateau_steps: U,
    /// See `plateau_steps`.
    pub plateau_share: Q,
    /// What the UCS platen follows: axial (a constant speed) or radial (a set rate of radial
    /// strain; the scene ucs_radial_control, thesis chapter 4).
    pub control: S,
    /// Radial control: the set rate of lateral expansion at the gauges [1/s].
    pub radial_strain_rate: Q,
    /// Radial control: servo (a PI servo every `control_interval` steps) or rollback (the thesis's
    /// method, fig 4.4: an interval is repeated from its start with a corrected speed).
    pub control_method: S,
    /// Radial control: steps between adjustments of the platen speed (by default, servo: one
    /// elastic wave's transit of the specimen's height, which a change of speed needs to reach
    /// the gauges; rollback: three transits; the thesis used 20,000 steps on 9,457 particles).
    pub control_interval: U,
    /// Rollback: an interval is repeated while its final radial strain (under `continuous` checks,
    /// its radial strain at any step from one transit in) is off its ideal value by
    /// more than this fraction (of the ideal value, or of one interval's set change if that is
    /// larger; thesis 4.2.2).
    pub control_tolerance: Q,
    /// Servo: the proportional gain (the integral gain is a quarter of it), as speed change per
    /// `velocity` per interval of lag; unstable from about 4 on the test specimens.
    pub control_gain: Q,
    /// Rollback: repeats of one interval before it is run once more at its best attempt's speed
    /// and accepted (a miss).
    pub control_attempts: U,
    /// Rollback: when the radial strain is judged: `end` (at the interval's end only) or
    /// `continuous` (at every step from one wave transit into the interval, when the platen's
    /// speed has reached the gauges, to its end; thesis 4.2.2 "calculated every loading step").
    pub control_check: S,
    /// Radial control: the platen's speed limit either way [m/s].
    pub control_max_velocity: Q,
}

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawNumerics {
    /// Fraction of the critical time step of the stiffest spring.
    pub safety: Q,
    /// Multiplier of the thesis dashpots C = 2 sqrt(m_ij k) (eqs 2.6, 2.23).
    pub damping: Q,
    /// Neighbour-list skin, relative to rmin.
    pub skin: Q,
    /// Contact law between touching particles: hertz (Hertz-Mindlin, eqs 2.14-2.22) or linear
    /// (constant `linear_kn`, for tests).
    pub contact_law: S,
    /// Linear contact normal stiffness [N/m] (contact_law linear).
    pub linear_kn: Q,
    /// Linear contact ks / kn.
    pub linear_ks_ratio: Q,
    /// Steps between stability checks.
    pub guard_every: U,
    /// Fixed time step [s] in place of the computed one; it must not exceed the critical step
    /// unless `safety` > 1.
    pub dt: Q,
    /// Pressure solver: implicit (backward Euler with Jacobi-preconditioned CG) or explicit (eq 5.4
    /// forward in time).
    pub fluid_solver: S,
    /// Explicit solver: sub-step to dt_f <= 0.9 V/(Kf sum C). Off, the explicit scheme runs at the
    /// mechanical step and the guard catches it if that is unstable.
    pub fluid_substeps: B,
    /// Relative residual of the conjugate-gradient solve.
    pub fluid_tolerance: Q,
    /// The pore network advances once every this many mechanical steps, over all of them (its
    /// forces on the particles, computed as it advances, are held in between). The implicit
    /// solver is stable for any such step; the error it costs is measured in docs/results.md
    /// ("Flow solvers").
    pub fluid_every: U,
    /// Time step of a scene without mechanics (permeability) [s].
    pub fluid_dt: Q,
    /// A domain pressure above this stops the run as a blow-up [Pa].
    pub max_pressure: Q,
    /// An overlap beyond this fraction of the smaller radius stops the run (the Hertz law's own
    /// monotone range is checked too).
    pub max_overlap: Q,
}

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawFluid {
    /// Dynamic viscosity mu [Pa s].
    pub viscosity: Q,
    /// Fluid bulk modulus Kf [Pa].
    pub bulk_modulus: Q,
    /// Aperture w0 of a just-touching pair [m] (eq 5.3; table 5.1, model B).
    pub initial_aperture: Q,
    /// Normal force F0 that halves the aperture [N/m] (eq 5.3, force per metre of thickness).
    pub half_aperture_force: Q,
    /// Assumed porosity po of a domain (eq 5.10).
    pub assumed_porosity: Q,
    /// Initial saturation of the rock's domains (the borehole starts full).
    pub initial_saturation: Q,
    /// Separated neighbours keep a channel while their gap is below this [m].
    pub gap_max: Q,
    /// How fluid enters the borehole: pressure_rate (a rate of pressurization of the closed
    /// borehole) or flow_rate (a constant volume rate).
    pub injection: S,
    /// Injection Q = q V_b / Kf, the rate that would pressurize the closed borehole by q [Pa/s];
    /// exclusive with `thesis_rate`.
    pub pressurization_rate: Q,
    /// Constant injection per metre of thickness [m2/s] (injection flow_rate).
    pub flow_rate: Q,
    /// The outer edges of a hydrofrac specimen: sealed (no flow) or drained (held at zero
    /// pressure).
    pub boundary: S,
    /// Permeability test: pressure held at the left edge [Pa].
    pub inlet_pressure: Q,
    /// Permeability test: pressure held at the right edge [Pa].
    pub outlet_pressure: Q,
    /// Physical-time compression c >= 1 (DESIGN section 6): injection rate x c and viscosity / c,
    /// so that injection against leak-off and mobility keep their ratios; recorded in run.h5
    /// /results.
    pub time_compression: Q,
    /// Pressurization rate in the thesis's unit, MPa per 1e7 thesis steps (chapter 6): q MPa / (1e7
    /// `thesis_step`); exclusive with `pressurization_rate`.
    pub thesis_rate: Q,
    /// Length of one thesis time step [s], the unit of `thesis_rate` (the stable step of the
    /// thesis's sand model, table 6.2, by our time-step rule).
    pub thesis_step: Q,
    /// With `thesis_rate`: time_compression = compressed_rate / thesis_rate, so that every cell of
    /// a rate sweep loads the mechanics equally fast; exclusive with `time_compression`.
    pub compressed_rate: Q,
}

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRecord {
    /// Steps between rows of series.parquet.
    pub series_every: U,
    /// Steps between frames in run.h5.
    pub frame_every: U,
    /// Steps between checkpoints (for --resume); a multiple of `series_every`.
    pub checkpoint_every: U,
    /// Write frames at all.
    pub frames: B,
    /// Include velocities in frames.
    pub velocities: B,
    /// Also stream run.mcap (Foxglove).
    pub mcap: B,
    /// Store each frame's bond and contact forces in /frames/interactions (needed for stress
    /// fields).
    pub interactions: B,
}

/// Order in which the packing's advancing front fills its open pockets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FillOrder {
    /// A random open pocket: the front advances everywhere at once; statistically isotropic.
    Random,
    /// The lowest open pocket: sequential deposition, with a vertical fabric (kept to compare).
    Deposition,
    /// The open pocket nearest the specimen (or borehole) centre: a closed front growing outward.
    Radial,
}

/// How a packing is laid relative to its specimen (`specimen.orientation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PackOrientation {
    AsPacked,
    Turned,
    Mirrored,
}

/// Which specimen outline the packing fills.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeKind {
    Rectangle,
    Disc,
    Borehole,
    /// Rectangle with a borehole held open by a rigid casing ring with a slit facing +x (fig 6.12).
    Casing,
}

/// Pressure solver of the pore network.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FluidSolver {
    /// The thesis scheme (eq 5.4 forward in time), sub-stepped to its stability limit.
    Explicit,
    /// Backward Euler: a sparse SPD system per step, preconditioned conjugate gradients.
    Implicit,
}

/// How fluid enters the borehole.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Injection {
    /// Constant flow Q = q V_b / Kf, the rate that would raise the pressure of the closed
    /// borehole (volume V_b) by q [Pa/s].
    PressureRate(f64),
    /// Constant flow [m^2/s] (m^3/s per metre of thickness).
    FlowRate(f64),
}

/// What the specimen's outer edges do to the fluid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FluidBoundary {
    /// No flow across the edges (jacketed specimen).
    Sealed,
    /// The edges are held at zero pressure.
    Drained,
}

/// The pore-network fluid (thesis chapter 5, DESIGN section 6).
#[derive(Debug, Clone, PartialEq)]
pub struct FluidParams {
    /// Dynamic viscosity mu [Pa s].
    pub viscosity: f64,
    /// Fluid bulk modulus Kf [Pa].
    pub bulk_modulus: f64,
    /// Aperture w0 of a just-touching pair [m] (eq 5.3).
    pub initial_aperture: f64,
    /// Normal force F0 that halves the aperture [N/m] (eq 5.3).
    pub half_aperture_force: f64,
    /// Assumed porosity po of a domain (eq 5.10).
    pub assumed_porosity: f64,
    /// Initial saturation of the rock's domains (the borehole starts full).
    pub initial_saturation: f64,
    /// Separated neighbours keep a channel while their gap is below this [m].
    pub gap_max: f64,
    pub injection: Injection,
    pub boundary: FluidBoundary,
    /// Permeability test: pressure held at the left and right edges [Pa].
    pub inlet_pressure: f64,
    pub outlet_pressure: f64,
    /// Physical-time compression c (DESIGN section 6): injection rate x c and viscosity / c, so
    /// that injection against leak-off and mobility keep their ratios.
    pub time_compression: f64,
    /// Length of one thesis time step [s], for rates given in MPa per 1e7 steps (chapter 6):
    /// `fluid.thesis_rate` q means a pressurization rate of q MPa / (1e7 thesis_step).
    /// `fluid.compressed_rate` Q sets time_compression = Q / thesis_rate, so that every cell of a
    /// rate sweep loads the mechanics equally fast.
    pub thesis_step: f64,
}

/// How touching particles are bonded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BondKind {
    /// Rock: normal, shear and rotational springs that break for good (eqs 2.1-2.13).
    Rock,
    /// Unconsolidated sand: one tensile spring per touching pair that breaks at a strain and
    /// forms again whenever the pair touches (eqs 6.1-6.7); no rotational springs.
    Sand,
}

/// What the UCS test's top platen follows (thesis chapter 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// A constant platen velocity (axial strain control): Class I past the peak.
    Axial,
    /// A constant rate of radial (lateral) strain at the gauges, the platen's velocity adjusted
    /// to it: follows a Class II curve back.
    Radial,
}

/// How radial control adjusts the platen (thesis 4.2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlMethod {
    /// A proportional-integral servo on the radial strain, every `control_interval` steps.
    Servo,
    /// The thesis's method (fig 4.4): each interval is repeated from its start with a corrected
    /// velocity until the radial strain ends it within `control_tolerance` of its ideal value.
    Rollback,
}

/// When roll-back control judges the radial strain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlCheck {
    /// At the end of each interval only.
    End,
    /// At every step from one wave transit into the interval to its end: a miss inside the
    /// interval repeats it at once.
    Continuous,
}

impl ControlCheck {
    /// The key's value for this check (`loading.control_check`, and `/results/control_check`).
    pub fn name(self) -> &'static str {
        match self {
            ControlCheck::End => "end",
            ControlCheck::Continuous => "continuous",
        }
    }
}

/// How the confining walls are held once the confining stresses are reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallSupport {
    /// Servo control keeps the set stress whatever the specimen does (thesis 5.3.1).
    Servo,
    /// Springs: the wall gives way in proportion to the extra force (thesis 6.4.2).
    Spring,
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
    /// Width [m] (rectangle, borehole).
    pub width: f64,
    /// Height [m].
    pub height: f64,
    /// Disc diameter [m] (Brazilian).
    pub diameter: f64,
    /// Borehole radius [m].
    pub borehole_radius: f64,
    /// Radius of the equal particles lining the borehole [m].
    pub lining_radius: f64,
    /// Casing wall thickness = diameter of its equal particles [m] (shape casing).
    pub casing_thickness: f64,
    /// Clear width of the casing slit facing +x [m].
    pub slit_width: f64,
    /// Borehole centre relative to the specimen centre [m].
    pub borehole_offset: [f64; 2],
    /// Particle radii are uniform in [rmin, rmax] [m].
    pub rmin: f64,
    pub rmax: f64,
    /// Gap counted as touching, relative to rmin.
    pub touch_tolerance: f64,
    /// Which open pocket the advancing front fills next.
    pub fill: FillOrder,
    /// How the packing is laid relative to the specimen: as_packed, turned (packed for the specimen
    /// turned by 90 deg and turned back) or mirrored (packed mirrored in y and mirrored back), to
    /// check that a result does not depend on the packing.
    pub orientation: PackOrientation,
}

/// Permeability scene, explicit solver: its time step as a share of the stability limit.
pub const FLUID_DT_EXPLICIT_SHARE: f64 = 0.9;
/// Permeability scene, implicit solver: a step [s] far beyond any diffusion time of a laboratory
/// specimen, so that backward Euler lands on the steady state in a few steps.
pub const FLUID_DT_IMPLICIT: f64 = 1e4;

fn fluid_dt_rule() -> String {
    format!(
        "explicit: {FLUID_DT_EXPLICIT_SHARE} of the stability limit; implicit: {} s",
        number(FLUID_DT_IMPLICIT)
    )
}

/// Most particles a packing may have: beyond this a run needs more than a few GB and hours.
pub const MAX_PARTICLES: f64 = 2e6;

impl SpecimenParams {
    /// About how many particles the fill lays [1]. The fill goes on until no particle of radius
    /// rmin fits, so small particles fill the gaps between large ones and the count grows with
    /// the radius ratio: measured on 50 x 100 mm with rmax = 1 mm, 0.62 to 0.72 times
    /// (rmax / rmin) A / (pi rmax^2) for ratios 2 to 20 (docs/physics.md, "Packing").
    pub fn estimated_particles(&self) -> f64 {
        use std::f64::consts::PI;
        let area = match self.shape {
            ShapeKind::Disc => 0.25 * PI * self.diameter * self.diameter,
            ShapeKind::Rectangle => self.width * self.height,
            ShapeKind::Borehole | ShapeKind::Casing => {
                self.width * self.height - PI * self.borehole_radius * self.borehole_radius
            }
        };
        0.75 * (self.rmax / self.rmin) * area / (PI * self.rmax * self.rmax)
    }

    /// About how long the packing takes [s]: each particle costs about 15 us at rmax / rmin = 2
    /// and more in proportion to (rmax / rmin)^2 (the front holds more pockets per particle);
    /// measured on 50 x 100 mm for ratios 2 to 20 on a 2-core machine of 2026.
    pub fn estimated_pack_seconds(&self) -> f64 {
        let ratio = self.rmax / self.rmin;
        self.estimated_particles() * 15e-6 * (0.5 * ratio).powi(2).max(1.0)
    }
}

/// Longest packing accepted [s]: beyond it a radius range is refused before it starts.
pub const MAX_PACK_SECONDS: f64 = 3600.0;

/// Micro-parameters of the particles and their bonds (thesis table 3.1).
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialParams {
    /// Particle density [kg/m3].
    pub density: f64,
    /// Young's modulus of particles and bonds, Ep [Pa].
    pub young_modulus: f64,
    /// Shear/normal bond stiffness ratio alpha.
    pub stiffness_ratio: f64,
    /// Bond shear strength tau_c [Pa].
    pub shear_strength: f64,
    /// Bond tensile strength sigma_c [Pa].
    pub tensile_strength: f64,
    /// Particle friction coefficient tan(phi_p).
    pub friction: f64,
    /// Particle Poisson's ratio nu_p.
    pub poisson_ratio: f64,
    /// Bond model.
    pub bond: BondKind,
    /// Sand bond: tensile strength sigma_max [Pa] and breaking strain eps_max (eqs 6.1-6.7).
    pub bond_max_stress: f64,
    pub bond_max_strain: f64,
    /// Rock bond: the width over which fn and fs are averaged into sigma and tau.
    pub bond_section: BondSection,
    /// Rock bond: the forces the break criterion judges.
    pub bond_break_force: BondBreakForce,
}

/// Cross-section width of a rock bond in its stresses (`material.bond_section`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BondSection {
    /// sigma = fn / D with D of eq 2.5.
    Diameter,
    /// sigma = fn / (D / 2): D read as a radius, doubling both stresses.
    Radius,
}

impl BondSection {
    /// The width as a fraction of D.
    pub fn fraction(self) -> f64 {
        match self {
            BondSection::Diameter => 1.0,
            BondSection::Radius => 0.5,
        }
    }
}

/// Forces judged by the rock bond's break criterion (`material.bond_break_force`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BondBreakForce {
    Spring,
    SpringAndDashpot,
}

/// Loading platens (thesis table 3.1: steel).
#[derive(Debug, Clone, PartialEq)]
pub struct PlatenParams {
    /// Ew [Pa].
    pub young_modulus: f64,
    /// nu_w.
    pub poisson_ratio: f64,
    /// Platen friction tan(phi_w). Zero computes no friction at all.
    pub friction: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LoadingParams {
    /// Platen (or grip) speed [m/s].
    pub velocity: f64,
    /// Stop once the stress falls below this fraction of its peak.
    pub stop_below_peak: f64,
    /// Stop at this axial strain.
    pub max_strain: f64,
    /// Hard limit on steps.
    pub max_steps: u64,
    /// Depth of the grip layers in the tension test [m].
    pub grip_depth: f64,
    /// Bonds that must break after the peak before a drop below `stop_below_peak` ends the test.
    pub min_cracks_after_peak: u64,
    /// Confining stresses held by servo walls (hydrofrac_rock) [Pa].
    pub confining_x: f64,
    pub confining_y: f64,
    /// Speed limit of the servo walls [m/s].
    pub confine_velocity: f64,
    /// Injection starts when both confining stresses are within this fraction of their targets.
    pub confine_tolerance: f64,
    /// Friction of the confining walls.
    pub wall_friction: f64,
    /// Servo gain as a multiple of 1/sqrt(Ep rho) [m/(s Pa)].
    pub servo_gain: f64,
    /// Permeability test: steady when |Q_in - Q_out| <= this fraction of Q_in.
    pub steady_tolerance: f64,
    /// How confining walls are held after the confining stresses are reached.
    pub wall_support: WallSupport,
    /// Spring walls: modulus of the material that backs each wall [Pa]; a wall's spring is this
    /// modulus times its length over the specimen's extent normal to it.
    pub wall_support_modulus: f64,
    /// Steps the confined specimen settles on its walls before injection or axial loading.
    pub settle_steps: u64,
    /// hydrofrac_sand: the run ends at equilibrium, when over the last `plateau_steps` steps the
    /// borehole pressure moved by less than `plateau_share` of what a closed borehole would have
    /// gained at the injection rate (so nearly all the injected fluid leaks off: the NF plateau, or
    /// the plateau after a breakdown). 0 turns it off.
    pub plateau_steps: u64,
    pub plateau_share: f64,
    /// Radial control (`ucs_radial_control`): the set rate of lateral expansion at the gauges
    /// [1/s].
    pub radial_strain_rate: f64,
    /// Radial control: servo or rollback.
    pub control_method: ControlMethod,
    /// Radial control: steps between adjustments of the platen velocity.
    pub control_interval: Option<u64>,
    /// Rollback: an interval is repeated while its final radial strain (under `continuous` checks,
    /// its radial strain at any step from one transit in) is off its ideal value by
    /// more than this fraction (of the ideal value, or of one interval's set change if that is
    /// larger).
    pub control_tolerance: f64,
    /// Servo: the proportional gain (the integral gain is a quarter of it), as velocity change per
    /// `velocity` per interval of lag.
    pub control_gain: f64,
    /// Rollback: repeats of one interval before it is run once more at its best attempt's speed
    /// and accepted (a miss).
    pub control_attempts: u64,
    /// Rollback: at the interval's end only, or at every step from one wave transit into it.
    pub control_check: ControlCheck,
    /// Radial control: the platen's speed limit either way [m/s].
    pub control_max_velocity: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct NumericsParams {
    /// Fraction of the critical time step.
    pub safety: f64,
    /// Multiplier of the thesis dashpots C = 2 sqrt(m_ij k) (eqs 2.6, 2.23).
    pub damping: f64,
    /// Neighbour-list skin, relative to rmin.
    pub skin: f64,
    pub contact_law: ContactLaw,
    /// Linear contact normal stiffness [N/m] (contact_law: linear).
    pub linear_kn: f64,
    /// Linear contact ks/kn.
    pub linear_ks_ratio: f64,
    /// Steps between stability checks.
    pub guard_every: u64,
    /// Fixed time step [s] overriding the computed one (must not exceed it unless `safety` > 1).
    pub dt: Option<f64>,
    /// Pressure solver.
    pub fluid_solver: FluidSolver,
    /// Explicit solver: sub-step to dt_f <= V/(Kf sum C). Off, the explicit scheme runs at the
    /// mechanical step and the guard catches it if that is unstable.
    pub fluid_substeps: bool,
    /// Relative residual of the conjugate-gradient solve.
    pub fluid_tolerance: f64,
    /// The pore network advances once every this many mechanical steps, over all of them (its
    /// forces on the particles, computed as it advances, are held in between). The implicit
    /// solver is stable for any such step; the error it costs is measured in docs/results.md
    /// ("Flow solvers").
    pub fluid_every: u64,
    /// Time step of a scene without mechanics (permeability) [s].
    pub fluid_dt: Option<f64>,
    /// A domain pressure above this stops the run as a blow-up [Pa].
    pub max_pressure: f64,
    /// An overlap beyond this fraction of the smaller radius stops the run.
    pub max_overlap: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct RecordParams {
    /// Steps between rows of series.parquet.
    pub series_every: u64,
    /// Steps between frames in run.h5.
    pub frame_every: u64,
    /// Steps between checkpoints (for --resume).
    pub checkpoint_every: u64,
    /// Write frames at all.
    pub frames: bool,
    /// Include velocities in frames.
    pub velocities: bool,
    /// Also stream run.mcap.
    pub mcap: bool,
    /// Store each frame's bond and contact forces (`/frames/interactions`, for stress fields).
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
    /// The fluid; present exactly when the scene has a pore network.
    pub fluid: Option<FluidParams>,
    /// Present in a calibration file (`dempipe calibrate`).
    pub calibrate: Option<CalibrateParams>,
    /// `material.calibration`: the calibration file whose fitted material the run uses (resolved
    /// against this file's folder). `material` holds defaults until the run stage applies it.
    pub calibration: Option<PathBuf>,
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
        self.config_text_with(&self.loading)
    }
    fn config_text_with(&self, loading: &LoadingParams) -> String {
        format!(
            "{}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}",
            self.pack_config_text(),
            self.material,
            self.platen,
            self.scene,
            loading,
            self.numerics,
            self.record,
            self.fluid
        )
    }
    /// What a checkpoint must agree with to be resumed: the run's settings but the step cap
    /// (a run may be continued past its old cap).
    pub fn resume_config_text(&self) -> String {
        let mut loading = self.loading.clone();
        loading.max_steps = 0;
        self.config_text_with(&loading)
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
/// Every key it reads is written down with its default and range ([`keys::KeySpec`]), so that the
/// schema and the key table come from the code that applies them.
struct Resolver<'a> {
    file: &'a str,
    errors: Vec<ConfigError>,
    specs: Vec<keys::KeySpec>,
}

impl<'a> Resolver<'a> {
    fn new(file: &'a str) -> Resolver<'a> {
        Resolver {
            file,
            errors: Vec::new(),
            specs: Vec::new(),
        }
    }
}

/// Allowed range of a value, inclusive or exclusive at each end.
#[derive(Debug, Clone, Copy)]
pub struct Range {
    lo: f64,
    lo_open: bool,
    hi: f64,
    hi_open: bool,
    /// The range in words when its ends follow other keys ("(0, 2 rmin)").
    rule: Option<&'static str>,
}

impl Range {
    const fn new(lo: f64, lo_open: bool, hi: f64, hi_open: bool) -> Range {
        Range {
            lo,
            lo_open,
            hi,
            hi_open,
            rule: None,
        }
    }
    /// The same range, described in the schema by `text` because its ends follow other keys.
    const fn rule(self, text: &'static str) -> Range {
        Range {
            rule: Some(text),
            ..self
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
            number(self.hi)
        };
        format!("{l}{}, {hi}{h}{u}", number(self.lo))
    }
}

/// A number as people write it: plain between 1e-3 and 1e6, else in exponent form.
fn number(v: f64) -> String {
    if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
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

    fn spec(&mut self, path: &str, kind: keys::KeyKind, default: keys::DefaultValue) {
        self.specs.push(keys::KeySpec {
            path: path.to_string(),
            kind,
            default,
        });
    }

    /// A quantity: its SI value, or `default` when absent.
    fn q(&mut self, raw: &Q, path: &str, dim: Dim, default: impl Into<Def>, range: Range) -> f64 {
        let default = default.into();
        let value = match default {
            // NaN: the key is required.
            Def::Value(v) if v.is_nan() => {
                self.spec(
                    path,
                    keys::KeyKind::Quantity { dim, range },
                    keys::DefaultValue::None,
                );
                v
            }
            Def::Value(v) => {
                self.spec(
                    path,
                    keys::KeyKind::Quantity { dim, range },
                    keys::DefaultValue::Number(v),
                );
                v
            }
            Def::Rule(v, text) => {
                let rule = keys::DefaultValue::Rule(text.into());
                self.spec(path, keys::KeyKind::Quantity { dim, range }, rule);
                v
            }
        };
        self.q_checked(raw, path, dim, value, range)
    }

    /// A quantity with no value of its own when absent: `rule` says what is used then.
    fn opt_q(&mut self, raw: &Q, path: &str, dim: Dim, rule: &str, range: Range) -> Option<f64> {
        let rule = keys::DefaultValue::Rule(rule.into());
        self.spec(path, keys::KeyKind::Quantity { dim, range }, rule);
        raw.as_ref()
            .map(|_| self.q_checked(raw, path, dim, 0.0, range))
    }

    fn q_checked(&mut self, raw: &Q, path: &str, dim: Dim, default: f64, range: Range) -> f64 {
        match raw {
            None => default,
            Some(sp) => match sp.value.to_si(dim) {
                Ok(v) if range.contains(v) => v,
                Ok(v) => {
                    // Quantities with units also show the SI value the range applies to.
                    let si = if dim.si_name() == "1" {
                        String::new()
                    } else {
                        format!(" (= {} {})", number(v), dim.si_name())
                    };
                    let m = format!(
                        "value {}{si} is outside the allowed range {}",
                        sp.value.text,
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

    /// A count of at least `lo`.
    fn u(&mut self, raw: &U, path: &str, default: u64, lo: u64) -> u64 {
        self.spec(
            path,
            keys::KeyKind::Count { lo },
            keys::DefaultValue::Number(default as f64),
        );
        self.u_checked(raw, path, default, lo)
    }

    fn u_checked(&mut self, raw: &U, path: &str, default: u64, lo: u64) -> u64 {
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

    /// A count with no value of its own when absent: `rule` says what is used then.
    fn opt_u(&mut self, raw: &U, path: &str, rule: &str, lo: u64) -> Option<u64> {
        self.spec(
            path,
            keys::KeyKind::Count { lo },
            keys::DefaultValue::Rule(rule.into()),
        );
        raw.as_ref().map(|_| self.u_checked(raw, path, lo, lo))
    }

    /// The key just read has no default: the file must give it.
    fn mark_required(&mut self) {
        if let Some(last) = self.specs.last_mut() {
            last.default = keys::DefaultValue::None;
        }
    }

    /// A yes/no key.
    fn flag(&mut self, raw: &B, path: &str, default: bool) -> bool {
        self.spec(path, keys::KeyKind::Flag, keys::DefaultValue::Flag(default));
        raw.as_ref().map_or(default, |s| s.value)
    }

    /// A key without a range of its own (a name, a path, a list): written down for the schema.
    fn other(&mut self, path: &str, default: keys::DefaultValue) {
        self.spec(path, keys::KeyKind::Other, default);
    }

    fn choice<T: Copy + PartialEq>(
        &mut self,
        raw: &S,
        path: &str,
        default: T,
        options: &[(&'static str, T)],
    ) -> T {
        let names: Vec<&'static str> = options.iter().map(|(n, _)| *n).collect();
        let default_name = options
            .iter()
            .find(|(_, v)| *v == default)
            .map_or(keys::DefaultValue::None, |(n, _)| {
                keys::DefaultValue::Name(n)
            });
        self.spec(
            path,
            keys::KeyKind::Choice {
                options: names.clone(),
            },
            default_name,
        );
        match raw {
            None => default,
            Some(sp) => match options.iter().find(|(n, _)| *n == sp.value) {
                Some((_, v)) => *v,
                None => {
                    let m = format!("'{}' is not one of: {}", sp.value, names.join(", "));
                    self.err(path, Some(sp.referenced), m);
                    default
                }
            },
        }
    }
}

/// A default: a number, or a number that follows other keys and is described by a rule.
#[derive(Clone, Copy)]
enum Def {
    Value(f64),
    Rule(f64, &'static str),
}

impl From<f64> for Def {
    fn from(v: f64) -> Def {
        Def::Value(v)
    }
}

/// A default `value` that follows other keys as `text` says ("rmin", "3 rmax").
fn rule(value: impl Into<Def>, text: &'static str) -> Def {
    match value.into() {
        Def::Value(v) | Def::Rule(v, _) => Def::Rule(v, text),
    }
}

/// Read, parse and resolve a pipeline file.
pub fn load(path: &Path) -> Result<Pipeline, Vec<ConfigError>> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        vec![ConfigError::whole_file(
            &file,
            format!("cannot read the pipeline: {e}"),
        )]
    })?;
    parse(&text, path)
}

/// Parse and resolve pipeline text (`path` is used for messages and relative outputs).
pub fn parse(text: &str, path: &Path) -> Result<Pipeline, Vec<ConfigError>> {
    let file = path.display().to_string();
    let raw: RawPipeline =
        serde_saphyr::from_str(text).map_err(|e| vec![syntax_error(&file, text, &e)])?;
    resolve(raw, text, path)
}

/// A parse error with the key path it happened at (found from its line) and, for a value of the
/// wrong type, what is expected instead.
fn syntax_error(file: &str, text: &str, e: &serde_saphyr::Error) -> ConfigError {
    let (line, column) = e.location().map_or((0, 0), |l| (l.line(), l.column()));
    let path = key_path_at(text, line as usize).unwrap_or_default();
    let message = e.to_string();
    let expected = [
        (
            "invalid u64",
            "a whole number from 0 to 18446744073709551615",
        ),
        ("invalid u32", "a whole number from 0 to 4294967295"),
        ("invalid bool", "true or false"),
    ]
    .iter()
    .find(|(k, _)| message.contains(k))
    .map(|(_, v)| *v);
    let message = match (expected, value_at(text, line as usize)) {
        (Some(want), Some(got)) => format!("'{got}' is not {want}"),
        (Some(want), None) => format!("expected {want}"),
        (None, _) => message,
    };
    ConfigError {
        file: file.to_string(),
        path,
        line,
        column,
        message,
    }
}

/// The dotted key path of the mapping entry on 1-based `line` of block-style YAML: the key on
/// that line and the keys of the less indented lines above it.
fn key_path_at(text: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let key_of = |l: &str| -> Option<(usize, String)> {
        let body = l.trim_start();
        if body.is_empty() || body.starts_with('#') {
            return None;
        }
        let indent = l.len() - body.len();
        let body = body.strip_prefix("- ").unwrap_or(body);
        let key = body.split_once(':')?.0.trim();
        (!key.is_empty() && !key.contains(' ')).then(|| (indent, key.to_string()))
    };
    let (mut indent, key) = key_of(lines.get(line.checked_sub(1)?)?)?;
    let mut path = vec![key];
    for l in lines[..line - 1].iter().rev() {
        if indent == 0 {
            break;
        }
        if let Some((i, k)) = key_of(l) {
            if i < indent {
                path.push(k);
                indent = i;
            }
        }
    }
    path.reverse();
    Some(path.join("."))
}

/// The scalar after the key on 1-based `line`, without a trailing comment.
fn value_at(text: &str, line: usize) -> Option<String> {
    let l = text.lines().nth(line.checked_sub(1)?)?;
    let v = l.split_once(':')?.1;
    let v = v.split(" #").next().unwrap_or(v).trim();
    (!v.is_empty()).then(|| v.to_string())
}

fn resolve(raw: RawPipeline, text: &str, path: &Path) -> Result<Pipeline, Vec<ConfigError>> {
    let file = path.display().to_string();
    let mut r = Resolver::new(&file);
    resolve_with(&mut r, raw, text, path)
}

/// The keys that resolving `text` reads, with their defaults and ranges (errors are ignored: a
/// context only has to reach the keys).
fn key_specs(text: &str) -> Vec<keys::KeySpec> {
    let path = Path::new("keys.yaml");
    let raw: RawPipeline = serde_saphyr::from_str(text).expect("a context pipeline parses");
    let mut r = Resolver::new("keys.yaml");
    let _ = resolve_with(&mut r, raw, text, path);
    r.specs
}

fn resolve_with(
    r: &mut Resolver,
    raw: RawPipeline,
    text: &str,
    path: &Path,
) -> Result<Pipeline, Vec<ConfigError>> {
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
    r.other(
        "name",
        keys::DefaultValue::Rule("the file's name without its extension".into()),
    );
    let seed = r.u(&raw.seed, "seed", 1, 0);
    r.other("output", keys::DefaultValue::Text("out"));
    let output = PathBuf::from(
        raw.output
            .as_ref()
            .map(|s| s.value.clone())
            .unwrap_or("out".into()),
    );

    let calibrate = raw.calibrate.as_ref().map(|c| {
        let granular = raw
            .material
            .bond
            .as_ref()
            .is_some_and(|b| b.value == "sand");
        calibrate::resolve(r, c, seed, raw.fluid.is_some(), granular)
    });
    let scene = match &raw.scene {
        // A calibration file has no scene of its own: its trials choose theirs.
        None if calibrate.is_some() => calibrate
            .as_ref()
            .and_then(|c| c.tests().first().map(|t| t.scene()))
            .unwrap_or(SceneKind::Ucs),
        Some(sp) if calibrate.is_some() => {
            r.err(
                "scene",
                Some(sp.referenced),
                "a calibration file has no scene: its targets choose the tests its trials run"
                    .into(),
            );
            SceneKind::Ucs
        }
        None => {
            let names: Vec<&str> = SceneKind::ALL.iter().map(|k| k.name()).collect();
            r.other("scene", keys::DefaultValue::None);
            r.err(
                "scene",
                None,
                format!("is required: one of {}", names.join(", ")),
            );
            SceneKind::Ucs
        }
        Some(_) => {
            let kind = r.choice(
                &raw.scene,
                "scene",
                SceneKind::Ucs,
                &SceneKind::ALL.map(|k| (k.name(), k)),
            );
            r.mark_required();
            kind
        }
    };
    let spec = scene.spec();

    let sp = &raw.specimen;
    let shape = r.choice(
        &sp.shape,
        "specimen.shape",
        spec.shape,
        &[
            ShapeKind::Rectangle,
            ShapeKind::Disc,
            ShapeKind::Borehole,
            ShapeKind::Casing,
        ]
        .map(|s| (scenes::shape_name(s), s)),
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
    let size_range = Range::new(10.0 * rmax, false, f64::INFINITY, true).rule(">= 10 rmax");
    let specimen = SpecimenParams {
        shape,
        width: r.q(
            &sp.width,
            "specimen.width",
            Dim::Length,
            spec.width,
            size_range,
        ),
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
            rule(rmin, "rmin"),
            POSITIVE,
        ),
        casing_thickness: r.q(
            &sp.casing_thickness,
            "specimen.casing_thickness",
            Dim::Length,
            2e-3,
            POSITIVE,
        ),
        slit_width: r.q(
            &sp.slit_width,
            "specimen.slit_width",
            Dim::Length,
            0.5e-3,
            Range::new(0.0, true, 2.0 * rmin, true).rule("(0, 2 rmin)"),
        ),
        borehole_offset: [
            r.q(
                &sp.borehole_offset_x,
                "specimen.borehole_offset_x",
                Dim::Length,
                0.0,
                Range::new(f64::NEG_INFINITY, true, f64::INFINITY, true),
            ),
            r.q(
                &sp.borehole_offset_y,
                "specimen.borehole_offset_y",
                Dim::Length,
                0.0,
                Range::new(f64::NEG_INFINITY, true, f64::INFINITY, true),
            ),
        ],
        rmin,
        rmax,
        touch_tolerance: r.q(
            &sp.touch_tolerance,
            "specimen.touch_tolerance",
            Dim::Dimensionless,
            1e-6,
            Range::new(1e-9, false, 0.1, false),
        ),
        fill: r.choice(
            &sp.fill,
            "specimen.fill",
            FillOrder::Random,
            &[
                ("random", FillOrder::Random),
                ("deposition", FillOrder::Deposition),
                ("radial", FillOrder::Radial),
            ],
        ),
        orientation: r.choice(
            &sp.orientation,
            "specimen.orientation",
            PackOrientation::AsPacked,
            &[
                ("as_packed", PackOrientation::AsPacked),
                ("turned", PackOrientation::Turned),
                ("mirrored", PackOrientation::Mirrored),
            ],
        ),
    };
    if shape == ShapeKind::Casing && specimen.orientation == PackOrientation::Turned {
        let loc = sp.orientation.as_ref().map(|s| s.referenced);
        r.err(
            "specimen.orientation",
            loc,
            "'turned' is not available for shape casing (its slit must face +x); use mirrored"
                .into(),
        );
    }
    let estimate = specimen.estimated_particles();
    let seconds = specimen.estimated_pack_seconds();
    if estimate <= MAX_PARTICLES && seconds > MAX_PACK_SECONDS {
        let loc = sp.rmin.as_ref().map(|s| s.referenced);
        r.err(
            "specimen.rmin",
            loc,
            format!(
                "radius ratio {:.0} would take the packing about {:.0} h for about {estimate:.1e} \
                 particles (the work per particle grows with (rmax / rmin)^2); at most {:.0} h is \
                 accepted: raise rmin, lower rmax or pack a smaller specimen",
                specimen.rmax / specimen.rmin,
                seconds / 3600.0,
                MAX_PACK_SECONDS / 3600.0
            ),
        );
    }
    if estimate > MAX_PARTICLES {
        let loc = sp.rmin.as_ref().map(|s| s.referenced);
        let said = |q: &Q, v: f64| {
            q.as_ref()
                .map_or_else(|| format!("{} m", number(v)), |s| s.value.text.clone())
        };
        let (rmin, rmax) = (said(&sp.rmin, rmin), said(&sp.rmax, rmax));
        r.err(
            "specimen.rmin",
            loc,
            format!(
                "rmin {rmin} with rmax {rmax} (radius ratio {:.0}) would fill this \
                 specimen with about {estimate:.1e} particles, more than the {MAX_PARTICLES:.0e} \
                 a packing may have (the fill goes on until no particle of radius rmin fits, so \
                 the count grows with rmax / rmin); raise rmin or lower rmax",
                specimen.rmax / specimen.rmin
            ),
        );
    }

    let m = &raw.material;
    let bond = r.choice(
        &m.bond,
        "material.bond",
        spec.bond,
        &[("rock", BondKind::Rock), ("sand", BondKind::Sand)],
    );
    // Sand defaults are the thesis's sand model (table 6.2), rock defaults its granite (table 3.1).
    let sand = bond == BondKind::Sand;
    let material = MaterialParams {
        density: r.q(
            &m.density,
            "material.density",
            Dim::Density,
            if sand { 2660.0 } else { 2620.0 },
            POSITIVE,
        ),
        young_modulus: r.q(
            &m.young_modulus,
            "material.young_modulus",
            Dim::Pressure,
            if sand { 500e6 } else { 87e9 },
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
            if sand { 2.5 } else { 0.3 },
            NON_NEGATIVE,
        ),
        poisson_ratio: r.q(
            &m.poisson_ratio,
            "material.poisson_ratio",
            Dim::Dimensionless,
            if sand { 0.2 } else { 0.3 },
            POISSON,
        ),
        bond,
        bond_max_stress: r.q(
            &m.bond_max_stress,
            "material.bond_max_stress",
            Dim::Pressure,
            0.3e6,
            NON_NEGATIVE,
        ),
        bond_max_strain: r.q(
            &m.bond_max_strain,
            "material.bond_max_strain",
            Dim::Dimensionless,
            0.01,
            Range::new(0.0, true, 0.5, false),
        ),
        bond_section: r.choice(
            &m.bond_section,
            "material.bond_section",
            BondSection::Diameter,
            &[
                ("diameter", BondSection::Diameter),
                ("radius", BondSection::Radius),
            ],
        ),
        bond_break_force: r.choice(
            &m.bond_break_force,
            "material.bond_break_force",
            BondBreakForce::Spring,
            &[
                ("spring", BondBreakForce::Spring),
                ("spring_and_dashpot", BondBreakForce::SpringAndDashpot),
            ],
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
            rule(3.0 * rmax, "3 rmax"),
            POSITIVE,
        ),
        min_cracks_after_peak: r.u(
            &l.min_cracks_after_peak,
            "loading.min_cracks_after_peak",
            20,
            0,
        ),
        confining_x: r.q(
            &l.confining_x,
            "loading.confining_x",
            Dim::Pressure,
            spec.confining[0],
            NON_NEGATIVE,
        ),
        confining_y: r.q(
            &l.confining_y,
            "loading.confining_y",
            Dim::Pressure,
            spec.confining[1],
            NON_NEGATIVE,
        ),
        confine_velocity: r.q(
            &l.confine_velocity,
            "loading.confine_velocity",
            Dim::Velocity,
            spec.confine_velocity,
            Range::new(0.0, true, 100.0, false),
        ),
        confine_tolerance: r.q(
            &l.confine_tolerance,
            "loading.confine_tolerance",
            Dim::Dimensionless,
            0.02,
            FRACTION_OPEN,
        ),
        wall_friction: r.q(
            &l.wall_friction,
            "loading.wall_friction",
            Dim::Dimensionless,
            0.0,
            NON_NEGATIVE,
        ),
        servo_gain: r.q(
            &l.servo_gain,
            "loading.servo_gain",
            Dim::Dimensionless,
            spec.servo_gain,
            Range::new(0.0, true, 1e3, false),
        ),
        steady_tolerance: r.q(
            &l.steady_tolerance,
            "loading.steady_tolerance",
            Dim::Dimensionless,
            1e-6,
            FRACTION_OPEN,
        ),
        wall_support: r.choice(
            &l.wall_support,
            "loading.wall_support",
            spec.wall_support,
            &[
                ("servo", WallSupport::Servo),
                ("spring", WallSupport::Spring),
            ],
        ),
        wall_support_modulus: r.q(
            &l.wall_support_modulus,
            "loading.wall_support_modulus",
            Dim::Pressure,
            100e6,
            POSITIVE,
        ),
        settle_steps: r.u(
            &l.settle_steps,
            "loading.settle_steps",
            spec.settle_steps,
            0,
        ),
        plateau_steps: r.u(
            &l.plateau_steps,
            "loading.plateau_steps",
            spec.plateau_steps,
            0,
        ),
        plateau_share: r.q(
            &l.plateau_share,
            "loading.plateau_share",
            Dim::Dimensionless,
            0.05,
            FRACTION_OPEN,
        ),
        radial_strain_rate: 0.0,
        control_method: r.choice(
            &l.control_method,
            "loading.control_method",
            ControlMethod::Servo,
            &[
                ("servo", ControlMethod::Servo),
                ("rollback", ControlMethod::Rollback),
            ],
        ),
        control_interval: None,
        control_tolerance: r.q(
            &l.control_tolerance,
            "loading.control_tolerance",
            Dim::Dimensionless,
            0.05,
            FRACTION_OPEN,
        ),
        control_gain: r.q(
            &l.control_gain,
            "loading.control_gain",
            Dim::Dimensionless,
            1.0,
            Range::new(0.0, true, 100.0, false),
        ),
        control_attempts: r.u(&l.control_attempts, "loading.control_attempts", 20, 1),
        control_check: r.choice(
            &l.control_check,
            "loading.control_check",
            ControlCheck::End,
            &[ControlCheck::End, ControlCheck::Continuous].map(|c| (c.name(), c)),
        ),
        control_max_velocity: 0.0,
    };
    let mut loading = loading;
    loading.radial_strain_rate = r.q(
        &l.radial_strain_rate,
        "loading.radial_strain_rate",
        Dim::StrainRate,
        rule(
            0.25 * loading.velocity / specimen.height,
            "a quarter of the axial strain rate, velocity / specimen.height",
        ),
        Range::new(0.0, false, 1e6, false),
    );
    loading.control_interval = r.opt_u(
        &l.control_interval,
        "loading.control_interval",
        "servo: the steps of one elastic wave's transit of the specimen's height, H / sqrt(Ep / rho); rollback: three transits",
        1,
    );
    loading.control_max_velocity = r.q(
        &l.control_max_velocity,
        "loading.control_max_velocity",
        Dim::Velocity,
        rule(10.0 * loading.velocity, "10 velocity"),
        Range::new(0.0, false, 1e3, false),
    );
    // `scene: ucs` with `loading.control: radial` is the radial-control scene.
    let control = r.choice(
        &l.control,
        "loading.control",
        if spec.radial_control {
            Control::Radial
        } else {
            Control::Axial
        },
        &[("axial", Control::Axial), ("radial", Control::Radial)],
    );
    let scene = match (scene, control) {
        (SceneKind::Ucs, Control::Radial) => SceneKind::UcsRadialControl,
        (SceneKind::UcsRadialControl, Control::Axial) => {
            let loc = l.control.as_ref().map(|s| s.referenced);
            r.err(
                "loading.control",
                loc,
                "the ucs_radial_control scene is radially controlled; use scene: ucs for axial control".into(),
            );
            scene
        }
        (SceneKind::Ucs | SceneKind::UcsRadialControl, _) => scene,
        (_, Control::Radial) => {
            let loc = l.control.as_ref().map(|s| s.referenced);
            r.err(
                "loading.control",
                loc,
                format!(
                    "radial control applies to the ucs scene, not {}",
                    scene.name()
                ),
            );
            scene
        }
        (_, Control::Axial) => scene,
    };
    // The range is shared with the scenes that ignore the key; radial control needs a rate.
    if scene == SceneKind::UcsRadialControl
        && (loading.radial_strain_rate.is_nan() || loading.radial_strain_rate <= 0.0)
    {
        let loc = l.radial_strain_rate.as_ref().map(|s| s.referenced);
        r.err(
            "loading.radial_strain_rate",
            loc,
            "radial control needs a rate of lateral expansion above 0 (allowed: above 0 to 1e6 1/s; \
             by default a quarter of velocity / specimen.height)"
                .into(),
        );
    }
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
        dt: r.opt_q(
            &n.dt,
            "numerics.dt",
            Dim::Time,
            "safety x the critical step of the stiffest spring, contact and channel",
            POSITIVE,
        ),
        fluid_solver: r.choice(
            &n.fluid_solver,
            "numerics.fluid_solver",
            FluidSolver::Implicit,
            &[
                ("implicit", FluidSolver::Implicit),
                ("explicit", FluidSolver::Explicit),
            ],
        ),
        fluid_substeps: r.flag(&n.fluid_substeps, "numerics.fluid_substeps", true),
        fluid_tolerance: r.q(
            &n.fluid_tolerance,
            "numerics.fluid_tolerance",
            Dim::Dimensionless,
            1e-10,
            Range::new(1e-15, false, 1e-2, false),
        ),
        fluid_every: r.u(&n.fluid_every, "numerics.fluid_every", 1, 1),
        fluid_dt: r.opt_q(
            &n.fluid_dt,
            "numerics.fluid_dt",
            Dim::Time,
            &fluid_dt_rule(),
            POSITIVE,
        ),
        max_pressure: r.q(
            &n.max_pressure,
            "numerics.max_pressure",
            Dim::Pressure,
            1e9,
            POSITIVE,
        ),
        max_overlap: r.q(
            &n.max_overlap,
            "numerics.max_overlap",
            Dim::Dimensionless,
            0.25,
            Range::new(0.0, true, 0.5, false),
        ),
    };
    // A calibration's fluid section serves its permeameter trials.
    let fluid_scene = if calibrate.is_some() && raw.fluid.is_some() {
        SceneKind::Permeability
    } else {
        scene
    };
    let fluid = resolve_fluid(r, raw.fluid.as_ref(), fluid_scene, rmin);
    let calibration = resolve_calibration_ref(r, m, path);
    if let Some(c) = &calibrate {
        // A material from another calibration is known only once that one is read
        // (`crate::calibrate::Calibration::load` checks it then).
        check_start_values(r, c, &material, fluid.as_ref(), calibration.is_none());
    }
    let holds = scene.spec().shapes;
    if !holds.contains(&shape) {
        let names: Vec<&str> = holds.iter().map(|s| scenes::shape_name(*s)).collect();
        let list = match names.split_last() {
            Some((last, [])) => last.to_string(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        };
        r.err(
            "specimen.shape",
            sp.shape.as_ref().map(|s| s.referenced),
            format!("the {} scene needs shape: {list}", scene.name()),
        );
    }
    let rc = &raw.record;
    let record = RecordParams {
        series_every: r.u(&rc.series_every, "record.series_every", 200, 1),
        frame_every: r.u(&rc.frame_every, "record.frame_every", 20_000, 1),
        checkpoint_every: r.u(&rc.checkpoint_every, "record.checkpoint_every", 100_000, 1),
        frames: r.flag(&rc.frames, "record.frames", true),
        velocities: r.flag(&rc.velocities, "record.velocities", true),
        mcap: r.flag(&rc.mcap, "record.mcap", false),
        interactions: r.flag(&rc.interactions, "record.interactions", false),
    };
    let analyse = raw.analyse.as_ref().map(|a| analyse::resolve(r, a));
    if !record.checkpoint_every.is_multiple_of(record.series_every) {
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
    // A stream cannot take back a repeated interval.
    let rollback = loading.control_method == ControlMethod::Rollback;
    if scene == SceneKind::UcsRadialControl && rollback && record.mcap {
        r.err(
            "record.mcap",
            rc.mcap.as_ref().map(|s| s.referenced),
            "true is not available under roll-back control (a stream cannot take back a repeated interval); use control_method: servo or leave it off".into(),
        );
    }
    // The check inside an interval repeats it, which only roll-back does.
    if scene == SceneKind::UcsRadialControl
        && !rollback
        && loading.control_check == ControlCheck::Continuous
    {
        r.err(
            "loading.control_check",
            raw.loading.control_check.as_ref().map(|s| s.referenced),
            "continuous is available under roll-back control only (control_method: rollback); the servo adjusts every control_interval steps".into(),
        );
    }
    if !r.errors.is_empty() {
        return Err(std::mem::take(&mut r.errors));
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
        fluid,
        calibrate,
        calibration,
        source_text: text.to_string(),
        source_path: path.to_path_buf(),
    })
}

/// The start of a calibration is the file's own material: it must lie within the bounds.
fn check_start_values(
    r: &mut Resolver,
    c: &CalibrateParams,
    m: &MaterialParams,
    fluid: Option<&FluidParams>,
    own_material: bool,
) {
    for f in &c.free {
        if !own_material && f.param.pipeline_key().starts_with("material.") {
            continue;
        }
        let v = f.param.get(m, fluid);
        if v.is_finite() && !(f.lo..=f.hi).contains(&v) {
            let u = f.param.units();
            r.err(
                f.param.pipeline_key(),
                None,
                format!(
                    "the calibration starts from this value, {} {u}, which is outside the \
                     bounds of calibrate.free.{} [{}, {}] {u}",
                    number(v),
                    f.param.key(),
                    number(f.lo),
                    number(f.hi)
                ),
            );
        }
    }
}

/// `material.calibration`: the path of a calibration file, alone in the material section (the
/// calibration's own material, with its fitted values, is the one the run uses). A calibration
/// file may name one too: it then starts from that calibration's fitted material.
fn resolve_calibration_ref(r: &mut Resolver, m: &RawMaterial, path: &Path) -> Option<PathBuf> {
    let own = keys::DefaultValue::Rule("none: the material keys of this file".into());
    r.other("material.calibration", own);
    let sp = m.calibration.as_ref()?;
    let given: [(&str, bool); 11] = [
        ("density", m.density.is_some()),
        ("young_modulus", m.young_modulus.is_some()),
        ("stiffness_ratio", m.stiffness_ratio.is_some()),
        ("shear_strength", m.shear_strength.is_some()),
        ("tensile_strength", m.tensile_strength.is_some()),
        ("friction", m.friction.is_some()),
        ("poisson_ratio", m.poisson_ratio.is_some()),
        ("bond", m.bond.is_some()),
        ("bond_max_stress", m.bond_max_stress.is_some()),
        ("bond_max_strain", m.bond_max_strain.is_some()),
        (
            "bond_section",
            m.bond_section.is_some() || m.bond_break_force.is_some(),
        ),
    ];
    for (key, present) in given {
        if present {
            r.err(
                &format!("material.{key}"),
                None,
                format!(
                    "the material comes from the calibration {} (its material with the fitted \
                     values); remove material.{key} or the calibration",
                    sp.value
                ),
            );
        }
    }
    let base = path.parent().unwrap_or(Path::new("."));
    let file = base.join(&sp.value);
    if !file.is_file() {
        r.err(
            "material.calibration",
            Some(sp.referenced),
            format!(
                "calibration file {} not found (the path is taken from this file's folder)",
                file.display()
            ),
        );
    }
    Some(file)
}

/// Default length of one thesis time step [s] (see [`FluidParams::thesis_step`]).
pub const THESIS_STEP: f64 = 3.6e-8;

fn resolve_fluid(
    r: &mut Resolver,
    raw: Option<&RawFluid>,
    scene: SceneKind,
    rmin: f64,
) -> Option<FluidParams> {
    if !scene.has_fluid() {
        if raw.is_some() {
            r.err(
                "fluid",
                None,
                format!(
                    "the {} scene has no pore network; remove the fluid section (fluid scenes: {})",
                    scene.name(),
                    SceneKind::ALL
                        .iter()
                        .filter(|k| k.has_fluid())
                        .map(|k| k.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
        }
        return None;
    }
    let empty = RawFluid::default();
    let f = raw.unwrap_or(&empty);
    // Sand defaults: table 6.2 (Kf 0.02 GPa, po 35%, w0 of the 5 mD model, drained edges).
    let sand = scene.spec().sand_fluid;
    let thesis_step = r.q(
        &f.thesis_step,
        "fluid.thesis_step",
        Dim::Time,
        THESIS_STEP,
        POSITIVE,
    );
    if f.thesis_rate.is_some() && f.pressurization_rate.is_some() {
        let loc = f.thesis_rate.as_ref().map(|s| s.referenced);
        r.err(
            "fluid.thesis_rate",
            loc,
            "give either fluid.thesis_rate (MPa per 1e7 thesis steps) or fluid.pressurization_rate (a physical rate), not both".into(),
        );
    }
    let injection = r.choice(
        &f.injection,
        "fluid.injection",
        "pressure_rate",
        &[
            ("pressure_rate", "pressure_rate"),
            ("flow_rate", "flow_rate"),
        ],
    );
    let thesis_rate = (injection == "pressure_rate" && f.thesis_rate.is_some()).then(|| {
        r.q(
            &f.thesis_rate,
            "fluid.thesis_rate",
            Dim::Dimensionless,
            1.0,
            POSITIVE,
        )
    });
    let injection = if let Some(q) = thesis_rate {
        Injection::PressureRate(q * 1e6 / (1e7 * thesis_step))
    } else if injection == "pressure_rate" {
        Injection::PressureRate(r.q(
            &f.pressurization_rate,
            "fluid.pressurization_rate",
            Dim::PressureRate,
            if sand {
                rule(10e6 / (1e7 * thesis_step), "10 MPa per 1e7 thesis_step")
            } else {
                Def::Value(1e9)
            },
            POSITIVE,
        ))
    } else {
        Injection::FlowRate(r.q(
            &f.flow_rate,
            "fluid.flow_rate",
            Dim::FlowRate,
            1e-6,
            POSITIVE,
        ))
    };
    let inlet_pressure = r.q(
        &f.inlet_pressure,
        "fluid.inlet_pressure",
        Dim::Pressure,
        0.2e6,
        NON_NEGATIVE,
    );
    let outlet_pressure = r.q(
        &f.outlet_pressure,
        "fluid.outlet_pressure",
        Dim::Pressure,
        0.1e6,
        NON_NEGATIVE,
    );
    if scene.spec().fluid == FluidUse::Permeameter && inlet_pressure <= outlet_pressure {
        let loc = f.inlet_pressure.as_ref().map(|s| s.referenced);
        r.err(
            "fluid.inlet_pressure",
            loc,
            format!(
                "{inlet_pressure:e} Pa must exceed fluid.outlet_pressure ({outlet_pressure:e} Pa)"
            ),
        );
    }
    Some(FluidParams {
        viscosity: r.q(
            &f.viscosity,
            "fluid.viscosity",
            Dim::Viscosity,
            if sand { 0.1 } else { 1e-4 },
            Range::new(1e-6, false, 1e3, false),
        ),
        bulk_modulus: r.q(
            &f.bulk_modulus,
            "fluid.bulk_modulus",
            Dim::Pressure,
            if sand { 0.02e9 } else { 2e9 },
            Range::new(1e3, false, 1e11, false),
        ),
        initial_aperture: r.q(
            &f.initial_aperture,
            "fluid.initial_aperture",
            Dim::Length,
            if sand { 11.83e-6 } else { 5.775e-7 },
            Range::new(0.0, true, rmin, false).rule("(0, rmin]"),
        ),
        half_aperture_force: r.q(
            &f.half_aperture_force,
            "fluid.half_aperture_force",
            Dim::LineForce,
            1e4,
            POSITIVE,
        ),
        assumed_porosity: r.q(
            &f.assumed_porosity,
            "fluid.assumed_porosity",
            Dim::Dimensionless,
            if sand { 0.35 } else { 0.002 },
            Range::new(0.0, true, 1.0, false),
        ),
        initial_saturation: r.q(
            &f.initial_saturation,
            "fluid.initial_saturation",
            Dim::Dimensionless,
            0.1,
            Range::new(0.0, false, 1.0, false),
        ),
        gap_max: r.q(
            &f.gap_max,
            "fluid.gap_max",
            Dim::Length,
            rule(rmin, "rmin"),
            Range::new(0.0, false, 10.0 * rmin, false).rule("[0, 10 rmin]"),
        ),
        injection,
        boundary: r.choice(
            &f.boundary,
            "fluid.boundary",
            if sand {
                FluidBoundary::Drained
            } else {
                FluidBoundary::Sealed
            },
            &[
                ("sealed", FluidBoundary::Sealed),
                ("drained", FluidBoundary::Drained),
            ],
        ),
        inlet_pressure,
        outlet_pressure,
        time_compression: match (&f.compressed_rate, thesis_rate) {
            (Some(sp), Some(q)) => {
                if f.time_compression.is_some() {
                    r.err(
                        "fluid.compressed_rate",
                        Some(sp.referenced),
                        "give either fluid.compressed_rate or fluid.time_compression, not both"
                            .into(),
                    );
                }
                let c = r.q(
                    &f.compressed_rate,
                    "fluid.compressed_rate",
                    Dim::Dimensionless,
                    rule(q, "thesis_rate (no compression)"),
                    Range::new(q, false, 1e9 * q, false).rule("[thesis_rate, 1e9 thesis_rate]"),
                );
                c / q
            }
            (Some(sp), None) => {
                r.err(
                    "fluid.compressed_rate",
                    Some(sp.referenced),
                    "needs fluid.thesis_rate (it sets time_compression = compressed_rate / thesis_rate)"
                        .into(),
                );
                1.0
            }
            (None, _) => r.q(
                &f.time_compression,
                "fluid.time_compression",
                Dim::Dimensionless,
                1.0,
                Range::new(1.0, false, 1e9, false),
            ),
        },
        thesis_step,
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
            msg.contains("-3 GPa") && msg.contains("(0, inf) Pa"),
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

    #[test]
    fn a_shape_the_scene_cannot_hold_names_the_shapes_it_can() {
        for (text, says) in [
            (
                "scene: ucs\nspecimen: {shape: disc}\n",
                "the ucs scene needs shape: rectangle, borehole or casing",
            ),
            (
                "scene: brazilian\nspecimen: {shape: rectangle}\n",
                "the brazilian scene needs shape: disc",
            ),
            (
                "scene: hydrofrac_sand\nspecimen: {shape: borehole}\nfluid: {}\n",
                "the hydrofrac_sand scene needs shape: casing",
            ),
        ] {
            let e = parse_str(text).unwrap_err();
            let msg = e[0].to_string();
            assert!(
                msg.contains("specimen.shape") && msg.contains(says),
                "{msg}"
            );
        }
        for scene in SceneKind::ALL {
            let fluid = if scene.has_fluid() { "fluid: {}\n" } else { "" };
            let p = parse_str(&format!("scene: {}\n{fluid}", scene.name())).unwrap();
            assert_eq!(p.specimen.shape, scene.spec().shape, "{}", scene.name());
        }
    }
}
