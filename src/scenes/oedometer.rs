//! Oedometric (uniaxial-strain) compression: the specimen in a rigid box, side walls and bottom
//! platen fixed, the top platen moving down at `loading.velocity`. The side walls' reaction is
//! the lateral stress the rock develops when it cannot expand: the coefficient of earth pressure
//! at rest K0 = sigma_x / sigma_y and the constrained modulus M = d sigma_y / d eps_y, for an
//! elastic medium nu/(1 - nu) and E (1 - nu) / ((1 + nu)(1 - 2 nu)) in plane strain (equally
//! nu' and E'/(1 - nu'^2) in the 2D constants of `measure::Elastic`).

use super::{
    load_drop_or_strain_limit, real, LabTest, Numbers, Recorded, Series, Texts, AXIAL_STRAIN,
    PLATEN_FORCE, PLATEN_STRAIN, RADIAL_STRAIN,
};
use crate::config::Pipeline;
use crate::flow::Flow;
use crate::protocol::{box_walls, measure, Gauges, Protocol, Reading, Stop};
use crate::state::{Particles, Walls};

pub struct Oedometer;

/// The walls `box_walls` adds, in its order.
const LEFT: usize = 0;
const RIGHT: usize = 1;
const BOTTOM: usize = 2;
const TOP: usize = 3;

/// K0 and M are fitted on the elastic part: the rows before the first bond breaks, from this
/// share of the stress there (above the seating of the platen).
const SEATING_SHARE: f64 = 0.1;

impl LabTest for Oedometer {
    fn boundaries(
        &self,
        pl: &Pipeline,
        p: &mut Particles,
        walls: &mut Walls,
        proto: &mut Protocol,
    ) {
        // No servos: every wall stays where the packing's extent put it but the top platen.
        // Frictionless by default (`loading.wall_friction`): a lubricated cell, whose walls
        // carry no shear that would hold part of the axial load.
        box_walls(
            p,
            walls,
            proto.width,
            proto.height,
            pl.loading.wall_friction,
        );
        walls.list[TOP].velocity = [0.0, -pl.loading.velocity];
        proto.bottom = Some(BOTTOM);
        proto.top = Some(TOP);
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
        let w = &walls.list;
        proto.read_platen(walls, time, r);
        let width = w[RIGHT].point[0] - w[LEFT].point[0];
        let height = w[TOP].point[1] - w[BOTTOM].point[1];
        r.stress = r.load / width;
        // The particles push the left wall to -x and the right one to +x.
        r.confining_x = 0.5 * (w[RIGHT].force[0] - w[LEFT].force[0]) / height;
        r.confining_y = r.stress;
    }

    fn series(&self) -> &'static [Series] {
        const S: &[Series] = &[
            real("axial_stress_pa", "Pa", |r| r.stress),
            real("lateral_stress_pa", "Pa", |r| r.confining_x),
            AXIAL_STRAIN,
            RADIAL_STRAIN,
            PLATEN_STRAIN,
            PLATEN_FORCE,
        ];
        S
    }

    fn stop(&self, proto: &mut Protocol, r: &Reading, step: u64, cracks: u64) -> Option<Stop> {
        load_drop_or_strain_limit(proto, r, step, cracks)
    }

    fn results(&self, rec: &Recorded, numbers: &mut Numbers, texts: &mut Texts) {
        let axial = rec.column("axial_stress_pa");
        let lateral = rec.column("lateral_stress_pa");
        let Some((pk, kp)) = measure::peak(&axial) else {
            return;
        };
        numbers.push(("peak_axial_stress_pa", pk));
        if pk > 0.0 {
            numbers.push(("k0_at_peak", lateral[kp] / pk));
        }
        // The elastic part ends at the first broken bond (or the peak, if none broke before it).
        let (tensile, shear) = (rec.column("cracks_tensile"), rec.column("cracks_shear"));
        let broken = |k: usize| tensile.get(k).unwrap_or(&0.0) + shear.get(k).unwrap_or(&0.0) > 0.0;
        let end = (0..=kp).find(|&k| broken(k)).unwrap_or(kp + 1);
        if end <= kp {
            numbers.push(("crack_initiation_axial_stress_pa", axial[end]));
        }
        let top = axial[..end].iter().copied().fold(0.0, f64::max);
        let rows: Vec<usize> = (0..end)
            .filter(|&k| axial[k] >= SEATING_SHARE * top)
            .collect();
        let strain = rec.column("axial_strain");
        let pick = |c: &[f64]| rows.iter().map(|&k| c[k]).collect::<Vec<f64>>();
        let (sy, sx, ey) = (pick(&axial), pick(&lateral), pick(&strain));
        if let (Some(k0), Some(m)) = (crate::stats::slope(&sy, &sx), crate::stats::slope(&ey, &sy))
        {
            numbers.push(("k0", k0));
            numbers.push(("constrained_modulus_pa", m));
            // Plane strain: K0 = nu/(1 - nu) and M = E (1 - nu)/((1 + nu)(1 - 2 nu)).
            let nu = k0 / (1.0 + k0);
            numbers.push(("poisson_ratio", nu));
            numbers.push((
                "young_modulus_pa",
                m * (1.0 + nu) * (1.0 - 2.0 * nu) / (1.0 - nu),
            ));
        }
        texts.push((
            "oedometer_method",
            "least-squares slopes of the lateral on the axial stress (K0) and of the axial stress \
             on the gauge axial strain (M) before the first broken bond, from 10% of the axial \
             stress there; nu and E from them in plane strain"
                .to_string(),
        ));
    }
}
