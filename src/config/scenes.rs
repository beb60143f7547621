//! What the pipeline needs to know of each scene, in one table: its name, the specimen shapes it
//! holds and the defaults it gives other keys. The scene's behaviour (boundaries, series, stop,
//! results) is its file in `crate::scenes`; this half stays here because `config` is read by
//! `analyse`, which never compiles against the simulation.
//!
//! Adding a scene: a `SceneKind` variant and its row in [`SPECS`] here, its file in
//! `crate::scenes` and the line in `scenes::of`.

use super::{BondKind, ShapeKind, WallSupport};

/// The test or process a run simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SceneKind {
    /// Uniaxial compression by a platen at constant velocity (axial strain control, fig 2.6a).
    Ucs,
    /// Uniaxial compression whose platen follows a set rate of radial strain (thesis chapter 4,
    /// fig 4.4): `scene: ucs_radial_control`, or `scene: ucs` with `loading.control: radial`.
    UcsRadialControl,
    /// Uniaxial tension by moving grip particles (fig 2.6b).
    Tension,
    /// Uniaxial-strain compression in a rigid, lubricated cell: K0 and the constrained modulus.
    Oedometer,
    /// Brazilian disc between two platens (fig 2.6c).
    Brazilian,
    /// No loading: the specimen is left to itself (relaxation, benchmarks, energy checks).
    Relax,
    /// Steady flow across a specimen at rest, P_in left, P_out right (fig 5.10, eq 5.12).
    Permeability,
    /// Fluid injection into a borehole of a confined rock specimen (fig 5.7).
    HydrofracRock,
    /// Biaxial compression between platens with servo side walls (fig 6.8).
    Biaxial,
    /// Fluid injection through the slit of a cased borehole in unconsolidated sand (fig 6.12).
    HydrofracSand,
}

/// What a scene does with a pore network.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FluidUse {
    /// None: a `fluid` section is refused.
    None,
    /// A permeameter: the specimen at rest, inlet and outlet pressures on the x sides.
    Permeameter,
    /// Injection into the borehole.
    Injection,
}

/// A scene's row: the shapes it holds and the defaults it gives.
#[derive(Debug, Clone, Copy)]
pub struct SceneSpec {
    pub kind: SceneKind,
    /// The `scene:` value.
    pub name: &'static str,
    /// Default `specimen.shape`.
    pub shape: ShapeKind,
    /// The shapes the test can hold.
    pub shapes: &'static [ShapeKind],
    pub fluid: FluidUse,
    /// Default `specimen.width` [m].
    pub width: f64,
    /// Default `material.bond`.
    pub bond: BondKind,
    /// Default `loading.confining_x`, `loading.confining_y` [Pa].
    pub confining: [f64; 2],
    /// Default `loading.confine_velocity` [m/s].
    pub confine_velocity: f64,
    /// Default `loading.servo_gain`.
    pub servo_gain: f64,
    /// Default `loading.settle_steps`.
    pub settle_steps: u64,
    /// Default `loading.wall_support`.
    pub wall_support: WallSupport,
    /// Default `loading.plateau_steps`.
    pub plateau_steps: u64,
    /// The pore fluid and network defaults of the sand model (table 6.2) instead of the
    /// granite's (tables 5.1-5.2).
    pub sand_fluid: bool,
    /// The platen follows the radial strain (`loading.control: radial`) by default.
    pub radial_control: bool,
}

const ALL_SHAPES: &[ShapeKind] = &[
    ShapeKind::Rectangle,
    ShapeKind::Disc,
    ShapeKind::Borehole,
    ShapeKind::Casing,
];
/// Platens on the top and bottom rows: anything but a disc.
const PLATEN_SHAPES: &[ShapeKind] = &[ShapeKind::Rectangle, ShapeKind::Borehole, ShapeKind::Casing];

/// A granite specimen of 0.1 x 0.2 m held by servo walls (chapters 2-5); the rows below say how
/// each scene differs.
const ROCK: SceneSpec = SceneSpec {
    kind: SceneKind::Ucs,
    name: "ucs",
    shape: ShapeKind::Rectangle,
    shapes: PLATEN_SHAPES,
    fluid: FluidUse::None,
    width: 0.1,
    bond: BondKind::Rock,
    confining: [10e6, 5e6],
    confine_velocity: 0.5,
    servo_gain: 1.0,
    settle_steps: 0,
    wall_support: WallSupport::Servo,
    plateau_steps: 0,
    sand_fluid: false,
    radial_control: false,
};

/// Loose sand is far softer than its grains: its servo walls may move faster (the gain is scaled
/// by the grains' modulus) without outrunning the specimen's response, and it settles on its
/// walls before the test proper.
const CONFINED_SAND: SceneSpec = SceneSpec {
    confining: [3e6, 3e6],
    confine_velocity: 1.0,
    servo_gain: 4.0,
    settle_steps: 2000,
    ..ROCK
};

/// Every scene, in the order the documentation lists them.
pub const SPECS: &[SceneSpec] = &[
    ROCK,
    SceneSpec {
        kind: SceneKind::UcsRadialControl,
        name: "ucs_radial_control",
        radial_control: true,
        ..ROCK
    },
    SceneSpec {
        kind: SceneKind::Tension,
        name: "tension",
        ..ROCK
    },
    SceneSpec {
        kind: SceneKind::Oedometer,
        name: "oedometer",
        shapes: &[ShapeKind::Rectangle],
        ..ROCK
    },
    SceneSpec {
        kind: SceneKind::Brazilian,
        name: "brazilian",
        shape: ShapeKind::Disc,
        shapes: &[ShapeKind::Disc],
        ..ROCK
    },
    SceneSpec {
        kind: SceneKind::Relax,
        name: "relax",
        shapes: ALL_SHAPES,
        ..ROCK
    },
    SceneSpec {
        kind: SceneKind::Permeability,
        name: "permeability",
        shapes: ALL_SHAPES,
        fluid: FluidUse::Permeameter,
        ..ROCK
    },
    SceneSpec {
        kind: SceneKind::HydrofracRock,
        name: "hydrofrac_rock",
        shape: ShapeKind::Borehole,
        shapes: &[ShapeKind::Borehole],
        fluid: FluidUse::Injection,
        ..ROCK
    },
    SceneSpec {
        kind: SceneKind::Biaxial,
        name: "biaxial",
        shapes: &[ShapeKind::Rectangle],
        ..CONFINED_SAND
    },
    // The thesis's sand model (chapter 6): a 0.2 x 0.2 m cased specimen, springs behind the walls
    // (6.4.2) and a plateau of the confined state before injection.
    SceneSpec {
        kind: SceneKind::HydrofracSand,
        name: "hydrofrac_sand",
        shape: ShapeKind::Casing,
        shapes: &[ShapeKind::Casing],
        fluid: FluidUse::Injection,
        width: 0.2,
        bond: BondKind::Sand,
        confining: [3e6, 2e6],
        wall_support: WallSupport::Spring,
        plateau_steps: 50_000,
        sand_fluid: true,
        ..CONFINED_SAND
    },
];

impl SceneKind {
    /// Every scene, in the order the documentation lists them.
    pub const ALL: [SceneKind; SPECS.len()] = {
        let mut all = [SceneKind::Ucs; SPECS.len()];
        let mut k = 0;
        while k < SPECS.len() {
            all[k] = SPECS[k].kind;
            k += 1;
        }
        all
    };

    /// This scene's row of [`SPECS`].
    pub fn spec(self) -> &'static SceneSpec {
        SPECS
            .iter()
            .find(|s| s.kind == self)
            .expect("every scene has its row in SPECS (unit test)")
    }

    pub fn name(self) -> &'static str {
        self.spec().name
    }
    /// Whether the scene has a pore network.
    pub fn has_fluid(self) -> bool {
        self.spec().fluid != FluidUse::None
    }
    /// Whether fluid is injected into a borehole.
    pub fn injects(self) -> bool {
        self.spec().fluid == FluidUse::Injection
    }
}

/// A shape's `specimen.shape` value.
pub fn shape_name(s: ShapeKind) -> &'static str {
    match s {
        ShapeKind::Rectangle => "rectangle",
        ShapeKind::Disc => "disc",
        ShapeKind::Borehole => "borehole",
        ShapeKind::Casing => "casing",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scene_has_one_row_and_holds_its_default_shape() {
        for (k, spec) in SPECS.iter().enumerate() {
            assert_eq!(SPECS.iter().filter(|s| s.kind == spec.kind).count(), 1);
            assert_eq!(SPECS.iter().filter(|s| s.name == spec.name).count(), 1);
            assert_eq!(SceneKind::ALL[k], spec.kind);
            assert!(spec.shapes.contains(&spec.shape), "{}", spec.name);
        }
    }
}
