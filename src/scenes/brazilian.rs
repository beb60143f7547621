//! Brazilian test (thesis 2.3.2): a disc between two platens, the top one moving down at
//! `loading.velocity`; indirect tensile stress T = 2F / (pi d).

use super::{
    load_drop_or_strain_limit, real, LabTest, Numbers, Recorded, Series, Texts, PLATEN_FORCE,
    PLATEN_STRAIN,
};
use crate::config::{Pipeline, SpecimenParams};
use crate::flow::Flow;
use crate::protocol::{measure, platens, Protocol, Reading, Stop};
use crate::state::{Particles, Walls};

pub struct Brazilian;

impl LabTest for Brazilian {
    fn size(&self, sp: &SpecimenParams) -> (f64, f64) {
        (sp.diameter, sp.diameter)
    }

    fn boundaries(
        &self,
        pl: &Pipeline,
        p: &mut Particles,
        walls: &mut Walls,
        proto: &mut Protocol,
    ) {
        platens(pl, p, walls, proto);
    }

    fn read(
        &self,
        proto: &Protocol,
        _p: &Particles,
        walls: &Walls,
        _flow: Option<&Flow>,
        time: f64,
        r: &mut Reading,
    ) {
        proto.read_platen(walls, time, r);
        r.stress = 2.0 * r.load / (std::f64::consts::PI * proto.width);
    }

    fn series(&self) -> &'static [Series] {
        const S: &[Series] = &[
            real("indirect_tensile_stress_pa", "Pa", |r| r.stress),
            PLATEN_STRAIN,
            PLATEN_FORCE,
        ];
        S
    }

    fn stop(&self, proto: &mut Protocol, r: &Reading, step: u64, cracks: u64) -> Option<Stop> {
        load_drop_or_strain_limit(proto, r, step, cracks)
    }

    fn results(&self, rec: &Recorded, numbers: &mut Numbers, _texts: &mut Texts) {
        let stress = rec.column("indirect_tensile_stress_pa");
        if let Some((pk, _)) = measure::split_peak(&stress) {
            numbers.push(("brazilian_strength_pa", pk));
        }
        if let Some((pk, _)) = measure::peak(&stress) {
            numbers.push(("peak_indirect_tensile_stress_pa", pk));
        }
    }
}
