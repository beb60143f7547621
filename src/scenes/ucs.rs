//! Uniaxial compression (thesis 2.3.1, fig 2.12): the specimen between a fixed bottom platen and a
//! top platen moving down at `loading.velocity`; strain gauges (eqs 2.26-2.27); UCS, E and nu.

use super::{
    load_drop_or_strain_limit, real, LabTest, Numbers, Recorded, Series, Texts, AXIAL_STRAIN,
    PLATEN_FORCE, PLATEN_STRAIN, RADIAL_STRAIN, VOLUMETRIC_STRAIN,
};
use crate::config::Pipeline;
use crate::flow::Flow;
use crate::protocol::{measure, platens, Gauges, Protocol, Reading, Stop};
use crate::state::{Particles, Walls};

pub struct Ucs;

/// The UCS test's columns (radial control adds its own after them).
pub(super) const SERIES: [Series; 6] = [
    real("axial_stress_pa", "Pa", |r| r.stress),
    AXIAL_STRAIN,
    RADIAL_STRAIN,
    VOLUMETRIC_STRAIN,
    PLATEN_STRAIN,
    PLATEN_FORCE,
];

impl LabTest for Ucs {
    fn boundaries(
        &self,
        pl: &Pipeline,
        p: &mut Particles,
        walls: &mut Walls,
        proto: &mut Protocol,
    ) {
        platens(pl, p, walls, proto);
        proto.gauges = Some(Gauges::place(p, proto.width, proto.height, [0.0, 0.0]));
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
        r.stress = r.load / proto.width;
    }

    fn series(&self) -> &'static [Series] {
        &SERIES
    }

    fn stop(&self, proto: &mut Protocol, r: &Reading, step: u64, cracks: u64) -> Option<Stop> {
        load_drop_or_strain_limit(proto, r, step, cracks)
    }

    fn results(&self, rec: &Recorded, numbers: &mut Numbers, texts: &mut Texts) {
        let stress = rec.column("axial_stress_pa");
        if let Some((pk, _)) = measure::peak(&stress) {
            numbers.push(("ucs_pa", pk));
        }
        if let Some(el) = measure::secant_elastic(
            &stress,
            &rec.column("axial_strain"),
            &rec.column("radial_strain"),
        ) {
            numbers.push(("young_modulus_pa", el.young));
            numbers.push(("poisson_ratio", el.poisson));
            numbers.push(("young_modulus_2d_pa", el.young_2d));
            numbers.push(("poisson_ratio_2d", el.poisson_2d));
        }
        texts.push(("elastic_method", measure::ELASTIC_METHOD.to_string()));
        if let Some((_, k)) = measure::peak(&stress) {
            let class = measure::post_peak_class(&rec.column("axial_strain"), k);
            texts.push(("post_peak_class", class.to_string()));
        }
    }
}
