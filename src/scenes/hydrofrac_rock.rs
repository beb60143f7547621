//! Hydraulic fracturing of rock (thesis chapter 5, fig 5.7a): left and bottom walls fixed, right
//! and top walls servo-held at the confining stresses; once confined and settled, fluid is
//! injected into the borehole until breakdown (the borehole pressure falls after its peak).

use super::{
    hydrofrac_results, start_injection, LabTest, Numbers, Recorded, Series, Texts, HYDROFRAC,
};
use crate::config::Pipeline;
use crate::flow::Flow;
use crate::protocol::{box_walls, Protocol, Reading, Servo, Stop};
use crate::state::{Particles, Walls};

pub struct HydrofracRock;

impl LabTest for HydrofracRock {
    fn boundaries(
        &self,
        pl: &Pipeline,
        p: &mut Particles,
        walls: &mut Walls,
        proto: &mut Protocol,
    ) {
        // Start from an affine elastic pre-strain (plane strain, E ~ 0.85 Ep, nu ~ 0.25, typical
        // of our bonded packings) so that the servo walls only correct the estimate: a servo that
        // had to load the whole specimen from its edge would react to the local stress at the
        // wall and creep or chatter.
        let (e_est, nu) = (0.85 * pl.material.young_modulus, 0.25);
        let (e1, nu1) = (e_est / (1.0 - nu * nu), nu / (1.0 - nu));
        let (sx, sy) = (pl.loading.confining_x, pl.loading.confining_y);
        let ex = (sx - nu1 * sy) / e1;
        let ey = (sy - nu1 * sx) / e1;
        for x in p.pos.iter_mut() {
            x[0] *= 1.0 - ex;
            x[1] *= 1.0 - ey;
        }
        proto.prestrain = [ex, ey];
        box_walls(
            p,
            walls,
            proto.width,
            proto.height,
            pl.loading.wall_friction,
        );
        proto.servo.push(Servo::new(1, [2, 3], sx));
        proto.servo.push(Servo::new(3, [0, 1], sy));
    }

    fn settled(
        &self,
        proto: &mut Protocol,
        _walls: &mut Walls,
        _p: &Particles,
        flow: Option<&mut Flow>,
        step: u64,
    ) {
        start_injection(proto, flow, step);
    }

    fn read(
        &self,
        proto: &Protocol,
        _p: &Particles,
        walls: &Walls,
        flow: Option<&Flow>,
        _time: f64,
        r: &mut Reading,
    ) {
        r.confining_x = proto.wall_stress(walls, &proto.servo[0]);
        r.confining_y = proto.wall_stress(walls, &proto.servo[1]);
        r.pressure = flow.map_or(0.0, |f| f.borehole_pressure());
        r.stress = r.pressure;
        r.injecting = proto.injection_step.is_some();
    }

    fn series(&self) -> &'static [Series] {
        &HYDROFRAC
    }

    fn stop(&self, proto: &mut Protocol, r: &Reading, _step: u64, cracks: u64) -> Option<Stop> {
        // Breakdown: the borehole pressure falls after its peak, with cracks past it.
        (proto.injection_step.is_some()
            && proto.peak > 0.0
            && r.stress < proto.stop_below_peak * proto.peak
            && cracks >= proto.cracks_at_peak + proto.min_cracks_after_peak)
            .then_some(Stop::Breakdown {
                share: proto.stop_below_peak,
                peak: proto.peak,
            })
    }

    fn results(&self, rec: &Recorded, numbers: &mut Numbers, _texts: &mut Texts) {
        hydrofrac_results(rec, numbers);
    }
}
