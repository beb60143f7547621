//! Biaxial compression of sand (thesis 6.3.1, fig 6.12): four servo walls confine the specimen;
//! once confined and settled the top platen leaves servo control and loads it at
//! `loading.velocity` while the side walls hold the confining stress. Peak deviator, E and nu.

use super::{
    count, load_drop_or_strain_limit, real, LabTest, Numbers, Recorded, Series, Texts,
    AXIAL_STRAIN, PLATEN_STRAIN, RADIAL_STRAIN, VOLUMETRIC_STRAIN,
};
use crate::config::Pipeline;
use crate::flow::Flow;
use crate::protocol::{box_walls, measure, sand_prestrain, Protocol, Reading, Servo, Stop};
use crate::state::{Particles, Walls};

pub struct Biaxial;

impl LabTest for Biaxial {
    fn boundaries(
        &self,
        pl: &Pipeline,
        p: &mut Particles,
        walls: &mut Walls,
        proto: &mut Protocol,
    ) {
        sand_prestrain(pl, p, proto);
        box_walls(
            p,
            walls,
            proto.width,
            proto.height,
            pl.loading.wall_friction,
        );
        let (sx, sy) = (pl.loading.confining_x, pl.loading.confining_y);
        // The bottom platen is fixed; the top one confines, then loads.
        proto.servo.push(Servo::new(0, [2, 3], sx));
        proto.servo.push(Servo::new(1, [2, 3], sx));
        proto.servo.push(Servo::new(3, [0, 1], sy));
        proto.bottom = Some(2);
        proto.top = Some(3);
    }

    fn settled(
        &self,
        proto: &mut Protocol,
        walls: &mut Walls,
        p: &Particles,
        _flow: Option<&mut Flow>,
        step: u64,
    ) {
        if proto.axial_start.is_none() {
            proto.start_axial(p, walls, step);
        }
    }

    fn read(
        &self,
        proto: &Protocol,
        _p: &Particles,
        walls: &Walls,
        _flow: Option<&Flow>,
        _time: f64,
        r: &mut Reading,
    ) {
        let (left, right) = (&walls.list[0], &walls.list[1]);
        let width = (right.point[0] - left.point[0]).abs();
        let top = &walls.list[proto.top.unwrap()];
        // Elastic force (as for the servos): the stress the specimen carries.
        r.load = top.elastic_force[1];
        r.stress = r.load / width.max(f64::MIN_POSITIVE);
        r.confining_x = 0.5
            * (proto.wall_stress(walls, &proto.servo[0])
                + proto.wall_stress(walls, &proto.servo[1]));
        r.confining_y = r.stress;
        r.loading = proto.axial_start.is_some();
        if let Some((_, y0, h)) = proto.axial_start {
            r.platen_strain = (y0 - top.point[1]) / h;
        } else {
            r.axial_strain = 0.0;
            r.radial_strain = 0.0;
        }
    }

    fn series(&self) -> &'static [Series] {
        const S: &[Series] = &[
            real("axial_stress_pa", "Pa", |r| r.stress),
            real("confining_pa", "Pa", |r| r.confining_x),
            AXIAL_STRAIN,
            RADIAL_STRAIN,
            VOLUMETRIC_STRAIN,
            PLATEN_STRAIN,
            count("loading", |r| f64::from(u8::from(r.loading))),
        ];
        S
    }

    fn stop(&self, proto: &mut Protocol, r: &Reading, step: u64, cracks: u64) -> Option<Stop> {
        proto.axial_start?;
        load_drop_or_strain_limit(proto, r, step, cracks)
    }

    fn results(&self, rec: &Recorded, numbers: &mut Numbers, texts: &mut Texts) {
        let stress = rec.column("axial_stress_pa");
        let load = rec.column("loading");
        let during: Vec<f64> = stress
            .iter()
            .zip(&load)
            .map(|(s, l)| if *l > 0.0 { *s } else { 0.0 })
            .collect();
        if let Some((pk, k)) = measure::peak(&during) {
            let conf = rec.column("confining_pa");
            numbers.push(("peak_axial_stress_pa", pk));
            numbers.push(("confining_at_peak_pa", conf[k]));
            numbers.push(("peak_deviator_pa", pk - conf[k]));
            // Secant modulus of the deviator against axial strain to half the peak deviator.
            let dev: Vec<f64> = during
                .iter()
                .zip(&conf)
                .zip(&load)
                .map(|((s, c), l)| if *l > 0.0 { s - c } else { 0.0 })
                .collect();
            if let Some(el) = measure::secant_elastic(
                &dev,
                &rec.column("axial_strain"),
                &rec.column("radial_strain"),
            ) {
                numbers.push(("young_modulus_pa", el.young));
                numbers.push(("poisson_ratio", el.poisson));
            }
        }
        texts.push((
            "elastic_method",
            "secant of the deviator stress against the gauge strains to 50% of the peak deviator (plane strain)"
                .to_string(),
        ));
    }
}
