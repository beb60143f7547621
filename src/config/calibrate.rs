//! The `calibrate` section of a calibration file: the macro-properties to match (targets with
//! tolerances), the micro-parameters free to move (with bounds), the seeds each trial averages over
//! and the budget of trials. The trial specimen is the file's own `specimen`, with the keys of
//! `calibrate.specimen` laid over it. What the section names is checked here; how the fit moves
//! the parameters is `crate::calibrate`'s.

use super::keys::DefaultValue;
use super::units::Dim;
use super::{rule, At, FluidParams, MaterialParams, Range, RawSpecimen, Resolver, SceneKind, Q, U};
use schemars::JsonSchema;
use serde::Deserialize;

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCalibrate {
    /// The macro-properties to match, each `{value, tolerance}`: young_modulus, poisson_ratio, ucs,
    /// brazilian_strength, tensile_strength, permeability, friction_angle, cohesion.
    pub targets: Option<At<RawTargets>>,
    /// The micro-parameters free to move, each with its bounds [lower, upper]: young_modulus,
    /// stiffness_ratio, tensile_strength, shear_strength, initial_aperture, friction,
    /// bond_max_stress.
    pub free: Option<At<RawFree>>,
    /// Packing seeds each trial runs every test with (the results are averaged).
    pub seeds: Option<At<Vec<u64>>>,
    /// Trials at most (each trial is one set of parameters).
    pub max_trials: U,
    /// Runs at the same time.
    pub jobs: U,
    /// Keys laid over the file's own `specimen` for the trial specimens.
    pub specimen: Option<RawSpecimen>,
    /// The biaxial pair's confining stresses [low, high] (friction angle and cohesion targets)
    /// [Pa].
    pub confining: Bounds,
}

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawTargets {
    pub young_modulus: Option<At<RawTarget>>,
    pub poisson_ratio: Option<At<RawTarget>>,
    pub ucs: Option<At<RawTarget>>,
    pub brazilian_strength: Option<At<RawTarget>>,
    pub tensile_strength: Option<At<RawTarget>>,
    pub permeability: Option<At<RawTarget>>,
    pub friction_angle: Option<At<RawTarget>>,
    pub cohesion: Option<At<RawTarget>>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawTarget {
    /// The target value.
    pub value: Q,
    /// How close a trial must come: a fraction of the value, or in the value's units for
    /// poisson_ratio, friction_angle and cohesion.
    pub tolerance: Q,
}

type Bounds = Option<At<Vec<At<super::units::Quantity>>>>;

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawFree {
    pub young_modulus: Bounds,
    pub stiffness_ratio: Bounds,
    pub tensile_strength: Bounds,
    pub shear_strength: Bounds,
    pub initial_aperture: Bounds,
    pub friction: Bounds,
    pub bond_max_stress: Bounds,
}

/// A macro-property a calibration can match.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Target {
    /// Young's modulus E of the UCS test (secant, thesis eq 2.26) [Pa].
    YoungModulus,
    /// Poisson's ratio nu of the UCS test [1].
    PoissonRatio,
    /// Uniaxial compressive strength [Pa].
    Ucs,
    /// Tensile strength by the Brazilian test, T = 2F/(pi d) [Pa].
    BrazilianStrength,
    /// Tensile strength by direct tension [Pa].
    TensileStrength,
    /// Permeability of the permeameter test (eq 5.12) [m2].
    Permeability,
    /// Friction angle of the Mohr-Coulomb line through the peaks of the biaxial pair [rad].
    FrictionAngle,
    /// Cohesion of that line [Pa].
    Cohesion,
}

/// [`Target::default_tolerance`] in words.
const TOLERANCE_RULE: &str =
    "0.05 of the value (nu: 0.02; friction angle: 1 deg; cohesion: 0.1 of the value, at least 10 kPa)";

/// A laboratory test a trial runs (once per seed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Test {
    Ucs,
    Brazilian,
    Tension,
    Permeability,
    /// The biaxial test at the lower confining stress of `calibrate.confining`.
    BiaxialLow,
    /// The biaxial test at the higher one.
    BiaxialHigh,
}

impl Test {
    pub fn scene(self) -> SceneKind {
        match self {
            Test::Ucs => SceneKind::Ucs,
            Test::Brazilian => SceneKind::Brazilian,
            Test::Tension => SceneKind::Tension,
            Test::Permeability => SceneKind::Permeability,
            Test::BiaxialLow | Test::BiaxialHigh => SceneKind::Biaxial,
        }
    }
    /// The name of its runs (`t01_<name>_s1`) and of its rows in calibrate.h5.
    pub fn name(self) -> &'static str {
        match self {
            Test::BiaxialLow => "biaxial_low",
            Test::BiaxialHigh => "biaxial_high",
            t => t.scene().name(),
        }
    }
}

/// How a target's tolerance is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tolerance {
    /// A fraction of the target value.
    Relative,
    /// In the target's own units.
    Absolute,
}

impl Target {
    pub const ALL: [Target; 8] = [
        Target::YoungModulus,
        Target::PoissonRatio,
        Target::Ucs,
        Target::BrazilianStrength,
        Target::TensileStrength,
        Target::Permeability,
        Target::FrictionAngle,
        Target::Cohesion,
    ];
    /// The key in `calibrate.targets`.
    pub fn key(self) -> &'static str {
        match self {
            Target::YoungModulus => "young_modulus",
            Target::PoissonRatio => "poisson_ratio",
            Target::Ucs => "ucs",
            Target::BrazilianStrength => "brazilian_strength",
            Target::TensileStrength => "tensile_strength",
            Target::Permeability => "permeability",
            Target::FrictionAngle => "friction_angle",
            Target::Cohesion => "cohesion",
        }
    }
    /// The number in a run's `/results` that measures it; `None` for the two read from the
    /// biaxial pair's peaks together (`peak_axial_stress_pa`, `confining_at_peak_pa`).
    pub fn result(self) -> Option<&'static str> {
        match self {
            Target::YoungModulus => Some("young_modulus_pa"),
            Target::PoissonRatio => Some("poisson_ratio"),
            Target::Ucs => Some("ucs_pa"),
            Target::BrazilianStrength => Some("brazilian_strength_pa"),
            Target::TensileStrength => Some("tensile_strength_pa"),
            Target::Permeability => Some("permeability_m2"),
            Target::FrictionAngle | Target::Cohesion => None,
        }
    }
    /// The tests that measure it. A granular material (sand bonds) has no uniaxial strength, so
    /// its E and nu come from the biaxial test at the lower confining stress (thesis 6.4.1).
    pub fn tests(self, granular: bool) -> &'static [Test] {
        match self {
            Target::YoungModulus | Target::PoissonRatio if granular => &[Test::BiaxialLow],
            Target::YoungModulus | Target::PoissonRatio | Target::Ucs => &[Test::Ucs],
            Target::BrazilianStrength => &[Test::Brazilian],
            Target::TensileStrength => &[Test::Tension],
            Target::Permeability => &[Test::Permeability],
            Target::FrictionAngle | Target::Cohesion => &[Test::BiaxialLow, Test::BiaxialHigh],
        }
    }
    pub fn dim(self) -> Dim {
        match self {
            Target::PoissonRatio => Dim::Dimensionless,
            Target::Permeability => Dim::Permeability,
            Target::FrictionAngle => Dim::Angle,
            _ => Dim::Pressure,
        }
    }
    /// SI units of the value, for archive attributes.
    pub fn units(self) -> &'static str {
        self.dim().si_name()
    }
    /// Poisson's ratio, the friction angle and the cohesion (which may be near zero) are
    /// matched to within an absolute difference, the rest to a fraction.
    pub fn tolerance_kind(self) -> Tolerance {
        match self {
            Target::PoissonRatio | Target::FrictionAngle | Target::Cohesion => Tolerance::Absolute,
            _ => Tolerance::Relative,
        }
    }
    /// Default tolerance for a target `value` ([`TOLERANCE_RULE`]): the laboratory scatter of
    /// these properties.
    pub fn default_tolerance(self, value: f64) -> f64 {
        match self {
            Target::PoissonRatio => 0.02,
            Target::FrictionAngle => 1f64.to_radians(),
            Target::Cohesion => (0.1 * value.abs()).max(1e4),
            _ => 0.05,
        }
    }
    /// The signed error of a measured value: relative or absolute as the target is read.
    pub fn error(self, measured: f64, target: f64) -> f64 {
        match self.tolerance_kind() {
            Tolerance::Relative => (measured - target) / target,
            Tolerance::Absolute => measured - target,
        }
    }
}

/// A micro-parameter a calibration can move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Param {
    /// Particle Young's modulus Ep [Pa].
    YoungModulus,
    /// alpha = ks / kn [1].
    StiffnessRatio,
    /// Bond tensile strength sigma_c [Pa].
    TensileStrength,
    /// Bond shear strength tau_c [Pa].
    ShearStrength,
    /// Channel aperture at rest w0 [m].
    InitialAperture,
    /// Particle friction coefficient mu [1].
    Friction,
    /// Sand bond tensile strength sigma_max [Pa].
    BondMaxStress,
}

impl Param {
    pub const ALL: [Param; 7] = [
        Param::YoungModulus,
        Param::StiffnessRatio,
        Param::TensileStrength,
        Param::ShearStrength,
        Param::InitialAperture,
        Param::Friction,
        Param::BondMaxStress,
    ];
    /// The key in `calibrate.free`.
    pub fn key(self) -> &'static str {
        match self {
            Param::YoungModulus => "young_modulus",
            Param::StiffnessRatio => "stiffness_ratio",
            Param::TensileStrength => "tensile_strength",
            Param::ShearStrength => "shear_strength",
            Param::InitialAperture => "initial_aperture",
            Param::Friction => "friction",
            Param::BondMaxStress => "bond_max_stress",
        }
    }
    /// The pipeline key it sets.
    pub fn pipeline_key(self) -> &'static str {
        match self {
            Param::YoungModulus => "material.young_modulus",
            Param::StiffnessRatio => "material.stiffness_ratio",
            Param::TensileStrength => "material.tensile_strength",
            Param::ShearStrength => "material.shear_strength",
            Param::InitialAperture => "fluid.initial_aperture",
            Param::Friction => "material.friction",
            Param::BondMaxStress => "material.bond_max_stress",
        }
    }
    /// The parameter a pipeline key sets (the inverse of [`Param::pipeline_key`]).
    pub fn from_pipeline_key(key: &str) -> Option<Param> {
        Param::ALL.into_iter().find(|p| p.pipeline_key() == key)
    }
    /// Its value in a resolved material and fluid (NaN for w0 without a fluid section).
    pub fn get(self, m: &MaterialParams, fluid: Option<&FluidParams>) -> f64 {
        match self {
            Param::YoungModulus => m.young_modulus,
            Param::StiffnessRatio => m.stiffness_ratio,
            Param::TensileStrength => m.tensile_strength,
            Param::ShearStrength => m.shear_strength,
            Param::Friction => m.friction,
            Param::BondMaxStress => m.bond_max_stress,
            Param::InitialAperture => fluid.map_or(f64::NAN, |f| f.initial_aperture),
        }
    }
    /// Set it (w0 only where there is a fluid section).
    pub fn set(self, m: &mut MaterialParams, fluid: Option<&mut FluidParams>, v: f64) {
        match self {
            Param::YoungModulus => m.young_modulus = v,
            Param::StiffnessRatio => m.stiffness_ratio = v,
            Param::TensileStrength => m.tensile_strength = v,
            Param::ShearStrength => m.shear_strength = v,
            Param::Friction => m.friction = v,
            Param::BondMaxStress => m.bond_max_stress = v,
            Param::InitialAperture => {
                if let Some(f) = fluid {
                    f.initial_aperture = v;
                }
            }
        }
    }
    pub fn dim(self) -> Dim {
        match self {
            Param::StiffnessRatio | Param::Friction => Dim::Dimensionless,
            Param::InitialAperture => Dim::Length,
            _ => Dim::Pressure,
        }
    }
    pub fn units(self) -> &'static str {
        self.dim().si_name()
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct TargetSpec {
    pub target: Target,
    /// SI.
    pub value: f64,
    /// Fraction of `value` or absolute, as [`Target::tolerance_kind`] says.
    pub tolerance: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct FreeSpec {
    pub param: Param,
    /// SI bounds, lo < hi.
    pub lo: f64,
    pub hi: f64,
}

/// A resolved `calibrate` section.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrateParams {
    /// In [`Target::ALL`] order.
    pub targets: Vec<TargetSpec>,
    /// In [`Param::ALL`] order.
    pub free: Vec<FreeSpec>,
    /// Each trial runs every test once per seed and averages.
    pub seeds: Vec<u64>,
    /// Trials at most (each trial is one set of parameters).
    pub max_trials: u64,
    /// Runs at the same time; `None`: one per core.
    pub jobs: Option<usize>,
    /// Confining stresses of the biaxial pair, low then high [Pa].
    pub confining: [f64; 2],
    /// The material has sand bonds: E and nu come from the biaxial test (see [`Target::tests`]).
    pub granular: bool,
}

impl CalibrateParams {
    pub fn targets_of(&self, t: Target) -> Option<&TargetSpec> {
        self.targets.iter().find(|s| s.target == t)
    }
    pub fn is_free(&self, p: Param) -> bool {
        self.free.iter().any(|f| f.param == p)
    }
    /// The tests a trial runs, each once per seed, in a fixed order.
    pub fn tests(&self) -> Vec<Test> {
        let mut v: Vec<Test> = Vec::new();
        for t in &self.targets {
            for test in t.target.tests(self.granular) {
                if !v.contains(test) {
                    v.push(*test);
                }
            }
        }
        v
    }
    /// The confining stress of a biaxial test of the pair [Pa].
    pub fn confining_of(&self, t: Test) -> Option<f64> {
        match t {
            Test::BiaxialLow => Some(self.confining[0]),
            Test::BiaxialHigh => Some(self.confining[1]),
            _ => None,
        }
    }
}

const POSITIVE: Range = Range::new(0.0, true, f64::INFINITY, true);

/// The keys of `calibrate.targets` or `calibrate.free`, for messages.
fn keys_of<T: Copy>(all: &[T], key: fn(T) -> &'static str) -> String {
    let k: Vec<&str> = all.iter().map(|t| key(*t)).collect();
    k.join(", ")
}

/// Resolve and check the section. `granular`: the file's material has sand bonds.
pub(super) fn resolve(
    r: &mut Resolver,
    c: &RawCalibrate,
    seed: u64,
    has_fluid: bool,
    granular: bool,
) -> CalibrateParams {
    let mut targets = Vec::new();
    match &c.targets {
        None => r.err(
            "calibrate.targets",
            None,
            format!(
                "is required: at least one of {}",
                keys_of(&Target::ALL, Target::key)
            ),
        ),
        Some(sp) => {
            let t = &sp.value;
            let given = [
                (Target::YoungModulus, &t.young_modulus),
                (Target::PoissonRatio, &t.poisson_ratio),
                (Target::Ucs, &t.ucs),
                (Target::BrazilianStrength, &t.brazilian_strength),
                (Target::TensileStrength, &t.tensile_strength),
                (Target::Permeability, &t.permeability),
                (Target::FrictionAngle, &t.friction_angle),
                (Target::Cohesion, &t.cohesion),
            ];
            for (target, raw) in given {
                let Some(raw) = raw else { continue };
                let path = format!("calibrate.targets.{}", target.key());
                let value = match &raw.value.value {
                    None => {
                        r.err(
                            &format!("{path}.value"),
                            Some(raw.referenced),
                            "is required".into(),
                        );
                        continue;
                    }
                    Some(_) => {
                        let range = match target {
                            Target::PoissonRatio => Range::new(-1.0, true, 0.5, true),
                            Target::FrictionAngle => {
                                Range::new(0.0, true, std::f64::consts::FRAC_PI_2, true)
                            }
                            Target::Cohesion => Range::new(0.0, false, f64::INFINITY, true),
                            _ => POSITIVE,
                        };
                        r.q(
                            &raw.value.value,
                            &format!("{path}.value"),
                            target.dim(),
                            f64::NAN,
                            range,
                        )
                    }
                };
                let (tol_dim, tol_range) = match target.tolerance_kind() {
                    Tolerance::Relative => (Dim::Dimensionless, Range::new(0.0, true, 1.0, true)),
                    Tolerance::Absolute => (target.dim(), POSITIVE),
                };
                let tolerance = r.q(
                    &raw.value.tolerance,
                    &format!("{path}.tolerance"),
                    tol_dim,
                    rule(target.default_tolerance(value), TOLERANCE_RULE),
                    tol_range,
                );
                if value.is_finite() {
                    targets.push(TargetSpec {
                        target,
                        value,
                        tolerance,
                    });
                }
            }
            if targets.is_empty() && r.errors.is_empty() {
                r.err(
                    "calibrate.targets",
                    Some(sp.referenced),
                    "names no target".into(),
                );
            }
        }
    }
    let mut free = Vec::new();
    let mut free_given = false;
    let free_loc = c.free.as_ref().map(|f| f.referenced);
    if let Some(sp) = &c.free {
        let f = &sp.value;
        let given = [
            (Param::YoungModulus, &f.young_modulus),
            (Param::StiffnessRatio, &f.stiffness_ratio),
            (Param::TensileStrength, &f.tensile_strength),
            (Param::ShearStrength, &f.shear_strength),
            (Param::InitialAperture, &f.initial_aperture),
            (Param::Friction, &f.friction),
            (Param::BondMaxStress, &f.bond_max_stress),
        ];
        for (param, raw) in given {
            let Some(b) = raw else { continue };
            free_given = true;
            let path = format!("calibrate.free.{}", param.key());
            if b.value.len() != 2 {
                r.err(
                    &path,
                    Some(b.referenced),
                    format!(
                        "give the bounds as [lower, upper], not {} value{}",
                        b.value.len(),
                        if b.value.len() == 1 { "" } else { "s" }
                    ),
                );
                continue;
            }
            let q = |i: usize| Some(b.value[i].clone());
            let lo = r.q_checked(&q(0), &path, param.dim(), f64::NAN, POSITIVE);
            let hi = r.q_checked(&q(1), &path, param.dim(), f64::NAN, POSITIVE);
            if !(lo.is_finite() && hi.is_finite()) {
                continue;
            }
            if lo >= hi {
                r.err(
                    &path,
                    Some(b.referenced),
                    format!(
                        "bounds reversed or empty: lower {} is not below upper {}",
                        b.value[0].value.text, b.value[1].value.text
                    ),
                );
                continue;
            }
            free.push(FreeSpec { param, lo, hi });
        }
    }
    if !free_given && !targets.is_empty() {
        r.err(
            "calibrate.free",
            free_loc,
            format!(
                "no free parameter: give at least one of {} with [lower, upper] bounds",
                keys_of(&Param::ALL, Param::key)
            ),
        );
    }
    let is_free = |p: Param| free.iter().any(|f| f.param == p);
    let has = |t: Target| targets.iter().any(|s| s.target == t);
    // Every target needs a parameter that moves it, and every free parameter a target that
    // steers it: the fit pairs them by what is known about the model.
    let strength_targets = [
        Target::Ucs,
        Target::BrazilianStrength,
        Target::TensileStrength,
    ];
    let mut needs: Vec<(Target, &str, bool)> = vec![
        (
            Target::YoungModulus,
            "young_modulus (E scales with Ep)",
            is_free(Param::YoungModulus),
        ),
        (
            Target::PoissonRatio,
            "stiffness_ratio (nu depends on it and the packing alone)",
            is_free(Param::StiffnessRatio),
        ),
        (
            Target::Permeability,
            "initial_aperture (k grows as w0^3)",
            is_free(Param::InitialAperture),
        ),
        (
            Target::FrictionAngle,
            "friction (the particles' friction sets the assembly's)",
            is_free(Param::Friction),
        ),
        (
            Target::Cohesion,
            "friction, bond_max_stress, tensile_strength or shear_strength",
            is_free(Param::Friction)
                || is_free(Param::BondMaxStress)
                || is_free(Param::TensileStrength)
                || is_free(Param::ShearStrength),
        ),
    ];
    for t in strength_targets {
        needs.push((
            t,
            "tensile_strength or shear_strength (the strengths scale with them)",
            is_free(Param::TensileStrength) || is_free(Param::ShearStrength),
        ));
    }
    for (t, what, ok) in needs {
        if has(t) && !ok && !free.is_empty() {
            r.err(
                &format!("calibrate.targets.{}", t.key()),
                None,
                format!("needs {what} in calibrate.free"),
            );
        }
    }
    let n_strength = strength_targets.iter().filter(|t| has(**t)).count();
    if n_strength > 2 {
        r.err(
            "calibrate.targets",
            None,
            "give at most two strength targets (ucs and one tensile strength): two strength \
             parameters cannot match three strengths"
                .into(),
        );
    }
    if n_strength == 2 && !(is_free(Param::TensileStrength) && is_free(Param::ShearStrength)) {
        r.err(
            "calibrate.free",
            free_loc,
            "two strength targets need both tensile_strength and shear_strength free (their \
             ratio sets the ratio of the strengths)"
                .into(),
        );
    }
    let steers = |p: Param| match p {
        Param::YoungModulus => has(Target::YoungModulus),
        Param::StiffnessRatio => has(Target::PoissonRatio),
        Param::TensileStrength | Param::ShearStrength => n_strength > 0 || has(Target::Cohesion),
        Param::InitialAperture => has(Target::Permeability),
        Param::Friction => has(Target::FrictionAngle) || has(Target::Cohesion) || n_strength > 0,
        Param::BondMaxStress => has(Target::Cohesion),
    };
    for f in &free {
        if !steers(f.param) {
            r.err(
                &format!("calibrate.free.{}", f.param.key()),
                free_loc,
                "no target depends on it: remove it or add the target it moves".into(),
            );
        }
    }
    if has(Target::Permeability) && !has_fluid {
        r.err(
            "calibrate.targets.permeability",
            None,
            "needs a fluid section (viscosity, initial_aperture) for the permeameter".into(),
        );
    }
    r.other(
        "calibrate.seeds",
        DefaultValue::Rule("the pipeline's seed".into()),
    );
    let seeds = match &c.seeds {
        None => vec![seed],
        Some(sp) if sp.value.is_empty() => {
            r.err("calibrate.seeds", Some(sp.referenced), "is empty".into());
            vec![seed]
        }
        Some(sp) => {
            let mut s = sp.value.clone();
            s.dedup();
            s
        }
    };
    let max_trials = r.u(&c.max_trials, "calibrate.max_trials", 30, 1);
    let jobs = r
        .opt_u(&c.jobs, "calibrate.jobs", "one per core", 1)
        .map(|j| j as usize);
    // The sand pipelines' pair (thesis 6.4.1).
    let mut confining = [3e6, 6e6];
    r.other(
        "calibrate.confining",
        DefaultValue::Numbers(confining.to_vec()),
    );
    if let Some(b) = &c.confining {
        let path = "calibrate.confining";
        if b.value.len() != 2 {
            r.err(
                path,
                Some(b.referenced),
                format!(
                    "give the biaxial pair's confining stresses as [low, high], not {} value{}",
                    b.value.len(),
                    if b.value.len() == 1 { "" } else { "s" }
                ),
            );
        } else {
            let q = |i: usize| Some(b.value[i].clone());
            let lo = r.q_checked(&q(0), path, Dim::Pressure, f64::NAN, POSITIVE);
            let hi = r.q_checked(&q(1), path, Dim::Pressure, f64::NAN, POSITIVE);
            if lo.is_finite() && hi.is_finite() {
                if lo >= hi {
                    r.err(
                        path,
                        Some(b.referenced),
                        format!(
                            "the low confining stress {} is not below the high one {}: two \
                             distinct stresses give the Mohr-Coulomb line",
                            b.value[0].value.text, b.value[1].value.text
                        ),
                    );
                } else {
                    confining = [lo, hi];
                }
            }
        }
    }
    CalibrateParams {
        targets,
        free,
        seeds,
        max_trials,
        jobs,
        confining,
        granular,
    }
}
