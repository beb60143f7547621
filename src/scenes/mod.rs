//! One module per scene (DESIGN section 4): each laboratory test says, in one file, how its
//! specimen is held and loaded, what it measures, which series columns it records (each column
//! with its getter), when it is over and what it reports. The mechanisms several tests share
//! (platens, servo walls, gauges, the casing, peak and secant measures) live in `protocol`.
//! Sits beside scene: the scene builder asks its test for the boundaries, the run loop for the
//! readings, the stop and the results.
//!
//! Adding a test: a file here with a type implementing [`LabTest`] and its line in [`of`], and
//! in `config::scenes` its `SceneKind` variant and its row of names, shapes and defaults.

mod biaxial;
mod brazilian;
mod hydrofrac_rock;
mod hydrofrac_sand;
mod oedometer;
mod permeability;
mod relax;
mod tension;
mod ucs;
pub mod ucs_radial_control;

use crate::archive::tables::Column;
use crate::config::{Pipeline, SceneKind, SpecimenParams};
use crate::flow::Flow;
use crate::physics::Event;
use crate::protocol::{Protocol, Reading, Stop};
use crate::state::{Particles, Walls};

/// Results for `/results`: numbers (SI, the unit in the name) and texts.
pub type Numbers = Vec<(&'static str, f64)>;
pub type Texts = Vec<(&'static str, String)>;

/// A laboratory test: boundaries, measurements, series, stop rule and results.
pub trait LabTest: Sync {
    /// The outline's width and height [m] (a disc: its diameter both ways).
    fn size(&self, sp: &SpecimenParams) -> (f64, f64) {
        (sp.width, sp.height)
    }

    /// Walls, grips, gauges, servos and pre-strain; the specimen occupies [0, w] x [0, h].
    fn boundaries(&self, pl: &Pipeline, p: &mut Particles, walls: &mut Walls, proto: &mut Protocol);

    /// The confining stresses are reached and the specimen has settled (`Protocol::ready`):
    /// start the test proper (injection, axial loading). Called before every step from then on.
    fn settled(
        &self,
        _proto: &mut Protocol,
        _walls: &mut Walls,
        _p: &Particles,
        _flow: Option<&mut Flow>,
        _step: u64,
    ) {
    }

    /// Boundary motion before each step at `step` (time step `dt` [s]): a controlled platen.
    fn drive(
        &self,
        _proto: &mut Protocol,
        _walls: &mut Walls,
        _p: &Particles,
        _step: u64,
        _dt: f64,
    ) {
    }

    /// This test's measurements, added to the gauge strains already in `r`.
    fn read(
        &self,
        proto: &Protocol,
        p: &Particles,
        walls: &Walls,
        flow: Option<&Flow>,
        time: f64,
        r: &mut Reading,
    );

    /// The test's series columns (after `step` and `time`; the fluid and common columns follow).
    fn series(&self) -> &'static [Series];

    /// Why the test is over, if it is; called at every series row, after the peak is updated.
    fn stop(&self, proto: &mut Protocol, r: &Reading, step: u64, cracks: u64) -> Option<Stop>;

    /// The test's results.
    fn results(&self, rec: &Recorded, numbers: &mut Numbers, texts: &mut Texts);
}

/// The test of a scene kind.
pub fn of(kind: SceneKind) -> &'static dyn LabTest {
    match kind {
        SceneKind::Ucs => &ucs::Ucs,
        SceneKind::UcsRadialControl => &ucs_radial_control::UcsRadialControl,
        SceneKind::Tension => &tension::Tension,
        SceneKind::Oedometer => &oedometer::Oedometer,
        SceneKind::Brazilian => &brazilian::Brazilian,
        SceneKind::Biaxial => &biaxial::Biaxial,
        SceneKind::Permeability => &permeability::Permeability,
        SceneKind::HydrofracRock => &hydrofrac_rock::HydrofracRock,
        SceneKind::HydrofracSand => &hydrofrac_sand::HydrofracSand,
        SceneKind::Relax => &relax::Relax,
    }
}

/// A series column and the reading it takes its value from.
#[derive(Debug, Clone, Copy)]
pub struct Series {
    pub column: Column,
    pub get: fn(&Reading) -> f64,
}

/// A column of real values.
const fn real(name: &'static str, units: &'static str, get: fn(&Reading) -> f64) -> Series {
    Series {
        column: Column {
            name,
            units,
            count: false,
        },
        get,
    }
}

/// A column of counts or flags (written as integers).
const fn count(name: &'static str, get: fn(&Reading) -> f64) -> Series {
    Series {
        column: Column {
            name,
            units: "1",
            count: true,
        },
        get,
    }
}

/// The reading of a test at `time`: gauges first, then the test's own measurements.
pub fn reading(
    test: &dyn LabTest,
    proto: &Protocol,
    p: &Particles,
    walls: &Walls,
    flow: Option<&Flow>,
    time: f64,
) -> Reading {
    let mut r = Reading::default();
    if let Some(g) = &proto.gauges {
        let (e1, e2) = g.strains(p);
        r.axial_strain = e1;
        r.radial_strain = e2;
    }
    test.read(proto, p, walls, flow, time, &mut r);
    r
}

/// What a run recorded, for the results.
pub struct Recorded<'a> {
    pub columns: &'a [Column],
    pub steps: &'a [u64],
    pub rows: &'a [Vec<f64>],
    pub events: &'a [Event],
    pub protocol: &'a Protocol,
    /// The time step [s] (a row's time is its step times it).
    pub dt: f64,
}

impl Recorded<'_> {
    /// One series column by name (empty if the scene has no such column).
    pub fn column(&self, name: &str) -> Vec<f64> {
        match self.columns.iter().position(|c| c.name == name) {
            Some(k) => self.rows.iter().map(|r| r[k]).collect(),
            None => Vec::new(),
        }
    }
}

/// The platen tests' end (ucs, tension, oedometer, brazilian, biaxial once loading): a load
/// drop, or the platen strain reached `loading.max_strain`.
fn load_drop_or_strain_limit(
    proto: &Protocol,
    r: &Reading,
    step: u64,
    cracks: u64,
) -> Option<Stop> {
    load_drop(proto, r, step, cracks).or_else(|| {
        (r.platen_strain >= proto.max_strain).then_some(Stop::PlatenStrain {
            limit: proto.max_strain,
        })
    })
}

/// The load fell below `loading.stop_below_peak` of its peak with
/// `loading.min_cracks_after_peak` bonds broken since.
fn load_drop(proto: &Protocol, r: &Reading, step: u64, cracks: u64) -> Option<Stop> {
    (proto.peak > 0.0
        && r.stress < proto.stop_below_peak * proto.peak
        && step > proto.peak_step
        && cracks >= proto.cracks_at_peak + proto.min_cracks_after_peak)
        .then_some(Stop::LoadDrop {
            share: proto.stop_below_peak,
            peak: proto.peak,
        })
}

/// Start injecting (the hydraulic fracturing tests): cracks from now on count towards
/// initiation, and the peak is the borehole's.
fn start_injection(proto: &mut Protocol, flow: Option<&mut Flow>, step: u64) {
    if proto.injection_step.is_none() {
        proto.injection_step = Some(step);
        proto.peak = 0.0;
        if let Some(f) = flow {
            f.ledger.injecting = true;
        }
    }
}

/// The gauge strains (eqs 2.26-2.27) and the plane-strain volumetric strain from them
/// (compression positive).
const AXIAL_STRAIN: Series = real("axial_strain", "1", |r| r.axial_strain);
const RADIAL_STRAIN: Series = real("radial_strain", "1", |r| r.radial_strain);
const VOLUMETRIC_STRAIN: Series = real("volumetric_strain", "1", |r| {
    r.axial_strain + r.radial_strain
});

/// The platen tests' platen strain (its displacement over the height) and the load on it.
const PLATEN_STRAIN: Series = real("platen_strain", "1", |r| r.platen_strain);
const PLATEN_FORCE: Series = real("platen_force_n_per_m", "N/m", |r| r.load);

/// The hydraulic fracturing tests' series: borehole pressure, confining stresses, injecting.
const HYDROFRAC: [Series; 4] = [
    real("borehole_pressure_pa", "Pa", |r| r.pressure),
    real("confining_x_pa", "Pa", |r| r.confining_x),
    real("confining_y_pa", "Pa", |r| r.confining_y),
    count("injecting", |r| f64::from(u8::from(r.injecting))),
];

/// Breakdown and initiation results of the hydraulic fracturing tests.
fn hydrofrac_results(rec: &Recorded, numbers: &mut Numbers) {
    let p = rec.column("borehole_pressure_pa");
    let inj = rec.column("injecting");
    let after: Vec<f64> = p
        .iter()
        .zip(&inj)
        .map(|(p, i)| if *i > 0.0 { *p } else { 0.0 })
        .collect();
    if let Some((pk, k)) = crate::protocol::measure::peak(&after) {
        numbers.push(("breakdown_pressure_pa", pk));
        numbers.push(("breakdown_step", rec.steps[k] as f64));
    }
    if let Some(st) = rec.protocol.injection_step {
        use crate::physics::EventKind;
        numbers.push(("injection_start_step", st as f64));
        let cracks: Vec<&Event> = rec
            .events
            .iter()
            .filter(|e| e.kind != EventKind::Slip && e.step >= st)
            .collect();
        let tensile = cracks
            .iter()
            .filter(|e| e.kind == EventKind::Tensile)
            .count();
        numbers.push(("injection_cracks_tensile", tensile as f64));
        numbers.push(("injection_cracks_shear", (cracks.len() - tensile) as f64));
        let pts: Vec<[f64; 2]> = cracks.iter().map(|e| [e.x, e.y]).collect();
        if let Some((_, a)) = crate::stats::principal_axis(&pts).filter(|_| pts.len() >= 2) {
            numbers.push(("fracture_orientation_deg", a.to_degrees()));
        }
    }
    if let Some((st, pi)) = rec.protocol.initiation {
        numbers.push(("initiation_pressure_pa", pi));
        numbers.push(("initiation_step", st as f64));
    }
}
