//! The `calibrate` section of a calibration file: the macro-properties to match (targets with
//! tolerances), the micro-parameters free to move (with bounds), the seeds each trial averages over
//! and the budget of trials. The trial specimen is the file's own `specimen`, with the keys of
//! `calibrate.specimen` laid over it. What the section names is checked here; how the fit moves
//! the parameters is `crate::calibrate`'s.

use super::units::Dim;
use super::{Range, RawSpecimen, Resolver, SceneKind, Q, U};
use serde::Deserialize;
use serde_saphyr::Spanned;

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawCalibrate {
    pub targets: Option<Spanned<RawTargets>>,
    pub free: Option<Spanned<RawFree>>,
    pub seeds: Option<Spanned<Vec<u64>>>,
    pub max_trials: U,
    pub jobs: U,
    pub specimen: Option<RawSpecimen>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawTargets {
    pub young_modulus: Option<Spanned<RawTarget>>,
    pub poisson_ratio: Option<Spanned<RawTarget>>,
    pub ucs: Option<Spanned<RawTarget>>,
    pub brazilian_strength: Option<Spanned<RawTarget>>,
    pub tensile_strength: Option<Spanned<RawTarget>>,
    pub permeability: Option<Spanned<RawTarget>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTarget {
    pub value: Q,
    pub tolerance: Q,
}

type Bounds = Option<Spanned<Vec<Spanned<super::units::Quantity>>>>;

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawFree {
    pub young_modulus: Bounds,
    pub stiffness_ratio: Bounds,
    pub tensile_strength: Bounds,
    pub shear_strength: Bounds,
    pub initial_aperture: Bounds,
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
    pub const ALL: [Target; 6] = [
        Target::YoungModulus,
        Target::PoissonRatio,
        Target::Ucs,
        Target::BrazilianStrength,
        Target::TensileStrength,
        Target::Permeability,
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
        }
    }
    /// The number in a run's `/results` that measures it.
    pub fn result(self) -> &'static str {
        match self {
            Target::YoungModulus => "young_modulus_pa",
            Target::PoissonRatio => "poisson_ratio",
            Target::Ucs => "ucs_pa",
            Target::BrazilianStrength => "brazilian_strength_pa",
            Target::TensileStrength => "tensile_strength_pa",
            Target::Permeability => "permeability_m2",
        }
    }
    /// The laboratory test that measures it.
    pub fn scene(self) -> SceneKind {
        match self {
            Target::YoungModulus | Target::PoissonRatio | Target::Ucs => SceneKind::Ucs,
            Target::BrazilianStrength => SceneKind::Brazilian,
            Target::TensileStrength => SceneKind::Tension,
            Target::Permeability => SceneKind::Permeability,
        }
    }
    pub fn dim(self) -> Dim {
        match self {
            Target::PoissonRatio => Dim::Dimensionless,
            Target::Permeability => Dim::Permeability,
            _ => Dim::Pressure,
        }
    }
    /// SI units of the value, for archive attributes.
    pub fn units(self) -> &'static str {
        self.dim().si_name()
    }
    /// Poisson's ratio is matched to within an absolute difference, the rest to a fraction.
    pub fn tolerance_kind(self) -> Tolerance {
        match self {
            Target::PoissonRatio => Tolerance::Absolute,
            _ => Tolerance::Relative,
        }
    }
    /// Default tolerance: 5% (0.02 for nu), the laboratory scatter of these properties.
    pub fn default_tolerance(self) -> f64 {
        match self {
            Target::PoissonRatio => 0.02,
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
}

impl Param {
    pub const ALL: [Param; 5] = [
        Param::YoungModulus,
        Param::StiffnessRatio,
        Param::TensileStrength,
        Param::ShearStrength,
        Param::InitialAperture,
    ];
    /// The key in `calibrate.free`.
    pub fn key(self) -> &'static str {
        match self {
            Param::YoungModulus => "young_modulus",
            Param::StiffnessRatio => "stiffness_ratio",
            Param::TensileStrength => "tensile_strength",
            Param::ShearStrength => "shear_strength",
            Param::InitialAperture => "initial_aperture",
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
        }
    }
    pub fn dim(self) -> Dim {
        match self {
            Param::StiffnessRatio => Dim::Dimensionless,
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
    /// Each trial runs every test once per seed and averages. Default: the pipeline's seed.
    pub seeds: Vec<u64>,
    /// Trials at most (each trial is one set of parameters). Default 30.
    pub max_trials: u64,
    /// Runs at the same time; `None`: one per core.
    pub jobs: Option<usize>,
}

impl CalibrateParams {
    pub fn targets_of(&self, t: Target) -> Option<&TargetSpec> {
        self.targets.iter().find(|s| s.target == t)
    }
    pub fn is_free(&self, p: Param) -> bool {
        self.free.iter().any(|f| f.param == p)
    }
    /// The tests a trial runs, each once per seed, in a fixed order.
    pub fn scenes(&self) -> Vec<SceneKind> {
        let mut v: Vec<SceneKind> = Vec::new();
        for t in &self.targets {
            if !v.contains(&t.target.scene()) {
                v.push(t.target.scene());
            }
        }
        v
    }
}

const POSITIVE: Range = Range::new(0.0, true, f64::INFINITY, true);

/// Resolve and check the section. `scene_given` says whether the file also names a scene (a
/// calibration file does not: its trials choose theirs).
pub(super) fn resolve(
    r: &mut Resolver,
    c: &RawCalibrate,
    seed: u64,
    has_fluid: bool,
) -> CalibrateParams {
    let mut targets = Vec::new();
    match &c.targets {
        None => r.err(
            "calibrate.targets",
            None,
            "is required: at least one of young_modulus, poisson_ratio, ucs, \
             brazilian_strength, tensile_strength, permeability"
                .into(),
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
                        let range = if target == Target::PoissonRatio {
                            Range::new(-1.0, true, 0.5, true)
                        } else {
                            POSITIVE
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
                    target.default_tolerance(),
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
            let lo = r.q(&q(0), &path, param.dim(), f64::NAN, POSITIVE);
            let hi = r.q(&q(1), &path, param.dim(), f64::NAN, POSITIVE);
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
            "no free parameter: give at least one of young_modulus, stiffness_ratio, \
             tensile_strength, shear_strength, initial_aperture with [lower, upper] bounds"
                .into(),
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
        Param::TensileStrength | Param::ShearStrength => n_strength > 0,
        Param::InitialAperture => has(Target::Permeability),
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
    let jobs = c
        .jobs
        .as_ref()
        .map(|_| r.u(&c.jobs, "calibrate.jobs", 1, 1) as usize);
    CalibrateParams {
        targets,
        free,
        seeds,
        max_trials,
        jobs,
    }
}
