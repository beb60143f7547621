//! Direct tension (thesis 2.3.3): the particles within `loading.grip_depth` of the top and bottom
//! are grips pulled apart at `loading.velocity`; strain gauges as in the UCS test.

use super::{
    load_drop_or_strain_limit, real, LabTest, Numbers, Recorded, Series, Texts, AXIAL_STRAIN,
    RADIAL_STRAIN,
};
use crate::config::Pipeline;
use crate::flow::Flow;
use crate::protocol::{extent, measure, Gauges, Protocol, Reading, Stop};
use crate::state::{group, Particles, Walls};

pub struct Tension;

impl LabTest for Tension {
    fn boundaries(
        &self,
        pl: &Pipeline,
        p: &mut Particles,
        _walls: &mut Walls,
        proto: &mut Protocol,
    ) {
        let (ymin, ymax) = extent(p, 1);
        let depth = pl.loading.grip_depth;
        for q in 0..p.len() {
            if p.pos[q][1] > ymax - depth {
                p.group[q] = group::GRIP_TOP;
                p.kinematic[q] = true;
                p.vel[q] = [0.0, 0.5 * pl.loading.velocity];
                proto.grip_top.push(q as u32);
            } else if p.pos[q][1] < ymin + depth {
                p.group[q] = group::GRIP_BOTTOM;
                p.kinematic[q] = true;
                p.vel[q] = [0.0, -0.5 * pl.loading.velocity];
                proto.grip_bottom.push(q as u32);
            }
        }
        proto.gauges = Some(Gauges::place(p, proto.width, proto.height, [0.0, 0.0]));
    }

    fn read(
        &self,
        proto: &Protocol,
        p: &Particles,
        _walls: &Walls,
        _flow: Option<&Flow>,
        time: f64,
        r: &mut Reading,
    ) {
        // The specimen pulls the top grip down: tension is a negative y-force on it.
        let f: f64 = proto
            .grip_top
            .iter()
            .map(|&q| -p.force[q as usize][1])
            .sum();
        r.load = f;
        r.stress = f / proto.width;
        r.platen_strain = proto.velocity * time / proto.height;
    }

    fn series(&self) -> &'static [Series] {
        const S: &[Series] = &[
            real("tensile_stress_pa", "Pa", |r| r.stress),
            AXIAL_STRAIN,
            RADIAL_STRAIN,
            real("grip_strain", "1", |r| r.platen_strain),
            real("grip_force_n_per_m", "N/m", |r| r.load),
        ];
        S
    }

    fn stop(&self, proto: &mut Protocol, r: &Reading, step: u64, cracks: u64) -> Option<Stop> {
        load_drop_or_strain_limit(proto, r, step, cracks)
    }

    fn results(&self, rec: &Recorded, numbers: &mut Numbers, _texts: &mut Texts) {
        if let Some((pk, _)) = measure::peak(&rec.column("tensile_stress_pa")) {
            numbers.push(("tensile_strength_pa", pk));
        }
    }
}
