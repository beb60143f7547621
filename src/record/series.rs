//! The series recorder: one row every `record.series_every` steps, the test's columns first (each
//! with its getter, `scenes`), then the pore network's and the ones every scene records.

use super::{Log, RecordError};
use crate::archive::mcap_stream::McapStream;
use crate::archive::tables::Column;
use crate::config::SceneKind;
use crate::protocol::Reading;
use crate::scene::Scene;
use crate::scenes;

/// A column every fluid scene or every scene records, with its getter.
#[derive(Clone, Copy)]
struct Common {
    column: Column,
    get: fn(&Scene) -> f64,
}

const fn common(
    name: &'static str,
    units: &'static str,
    count: bool,
    get: fn(&Scene) -> f64,
) -> Common {
    Common {
        column: Column { name, units, count },
        get,
    }
}

/// The pore network's volume ledger and domains (fluid scenes).
const FLUID: [Common; 5] = [
    common("injected_volume_m2", "m2", false, |s| {
        s.flow.as_ref().map_or(0.0, |f| f.ledger.injected)
    }),
    common("drained_volume_m2", "m2", false, |s| {
        s.flow.as_ref().map_or(0.0, |f| f.ledger.drained)
    }),
    common("stored_volume_m2", "m2", false, |s| {
        s.flow.as_ref().map_or(0.0, |f| f.stored())
    }),
    common("domains", "1", true, |s| {
        s.flow.as_ref().map_or(0.0, |f| f.domains() as f64)
    }),
    common("saturated_domains", "1", true, |s| {
        s.flow.as_ref().map_or(0.0, |f| f.saturated() as f64)
    }),
];

/// What every scene ends its rows with.
const ALWAYS: [Common; 4] = [
    common("kinetic_energy_j", "J/m", false, |s| {
        s.particles.kinetic_energy()
    }),
    common("cracks_tensile", "1", true, |s| s.cracks_tensile as f64),
    common("cracks_shear", "1", true, |s| s.cracks_shear as f64),
    common("slips", "1", true, |s| s.slips as f64),
];

/// A scene's series after `step` and `time`: its test's columns, the fluid's, the common ones.
pub struct SeriesTable {
    test: &'static [scenes::Series],
    common: Vec<Common>,
}

impl SeriesTable {
    pub fn of(kind: SceneKind) -> SeriesTable {
        let fluid: &[Common] = if kind.has_fluid() { &FLUID } else { &[] };
        SeriesTable {
            test: scenes::of(kind).series(),
            common: fluid.iter().chain(&ALWAYS).copied().collect(),
        }
    }

    pub fn columns(&self) -> Vec<Column> {
        let test = self.test.iter().map(|c| c.column);
        test.chain(self.common.iter().map(|c| c.column)).collect()
    }

    pub(super) fn row(&self, s: &Scene, r: &Reading) -> Vec<f64> {
        let test = self.test.iter().map(|c| (c.get)(r));
        test.chain(self.common.iter().map(|c| (c.get)(s))).collect()
    }
}

/// Take a row now: into the log and, when it streams, the MCAP file.
pub(super) fn record_row(
    scene: &Scene,
    table: &SeriesTable,
    log: &mut Log,
    mcap: &mut Option<McapStream>,
    names: &[&str],
) -> Result<Reading, RecordError> {
    let reading = scene.reading();
    let row = table.row(scene, &reading);
    if let Some(m) = mcap {
        m.scalars(scene.step, scene.time, names, &row)?;
    }
    log.steps.push(scene.step);
    log.rows.push(row);
    if scene.protocol.injection_step.is_some() {
        log.max_kinetic_share = log.max_kinetic_share.max(scene.kinetic_share());
    }
    Ok(reading)
}
