//! Hydraulic fracturing of sand (thesis chapter 6, figs 6.8-6.9): a rigid casing with a slit in
//! the middle of a sand specimen held by four servo walls, each handed to a spring once confined
//! (thesis 6.4.2); fluid is injected through the slit until it finds its way out or the borehole
//! pressure reaches an equilibrium.

use super::{
    hydrofrac_results, real, start_injection, LabTest, Numbers, Recorded, Series, Texts, HYDROFRAC,
};
use crate::config::Pipeline;
use crate::flow::Flow;
use crate::protocol::casing::RigidCasing;
use crate::protocol::{box_walls, sand_prestrain, Protocol, Reading, Servo, Stop};
use crate::state::{Particles, Walls};

pub struct HydrofracSand;

impl LabTest for HydrofracSand {
    fn boundaries(
        &self,
        pl: &Pipeline,
        p: &mut Particles,
        walls: &mut Walls,
        proto: &mut Protocol,
    ) {
        sand_prestrain(pl, p, proto);
        let ([xmin, xmax], [ymin, ymax]) = box_walls(
            p,
            walls,
            proto.width,
            proto.height,
            pl.loading.wall_friction,
        );
        let (sx, sy) = (pl.loading.confining_x, pl.loading.confining_y);
        // A spring backs each wall like a block of modulus E as deep as the specimen.
        let e = pl.loading.wall_support_modulus;
        let (kx, ky) = (e / (xmax - xmin), e / (ymax - ymin));
        proto.servo.push(Servo::new(0, [2, 3], sx).with_spring(kx));
        proto.servo.push(Servo::new(1, [2, 3], sx).with_spring(kx));
        proto.servo.push(Servo::new(2, [0, 1], sy).with_spring(ky));
        proto.servo.push(Servo::new(3, [0, 1], sy).with_spring(ky));
        proto.casing = RigidCasing::build(p);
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
        time: f64,
        r: &mut Reading,
    ) {
        // Mean of the two walls on each axis.
        let sv = |k: usize| proto.wall_stress(walls, &proto.servo[k]);
        r.confining_x = 0.5 * (sv(0) + sv(1));
        r.confining_y = 0.5 * (sv(2) + sv(3));
        r.pressure = flow.map_or(0.0, |f| f.borehole_pressure());
        r.stress = r.pressure;
        r.closed_rate = flow.map_or(0.0, |f| {
            f.ledger.injection_rate * f.params.bulk_modulus
                / f.ledger.borehole_volume.max(f64::MIN_POSITIVE)
        });
        r.time = time;
        r.injecting = proto.injection_step.is_some();
        // How far the walls gave way since they were handed to their springs (outward positive,
        // both walls of an axis summed), and the casing's displacement.
        let open = |a: usize, b: usize| -> f64 {
            [a, b]
                .iter()
                .map(|&k| {
                    let sv = &proto.servo[k];
                    let w = &walls.list[sv.wall];
                    sv.hold.map_or(0.0, |h| {
                        -((w.point[0] - h[0]) * w.normal[0] + (w.point[1] - h[1]) * w.normal[1])
                    })
                })
                .sum()
        };
        r.wall_opening = [open(0, 1), open(2, 3)];
        let c = proto.casing.as_ref();
        r.casing_shift = [
            c.map_or(0.0, |c| c.centre[0] - c.start[0]),
            c.map_or(0.0, |c| c.centre[1] - c.start[1]),
        ];
    }

    fn series(&self) -> &'static [Series] {
        const S: &[Series] = &[
            HYDROFRAC[0],
            HYDROFRAC[1],
            HYDROFRAC[2],
            HYDROFRAC[3],
            real("wall_opening_x_m", "m", |r| r.wall_opening[0]),
            real("wall_opening_y_m", "m", |r| r.wall_opening[1]),
            real("casing_dx_m", "m", |r| r.casing_shift[0]),
            real("casing_dy_m", "m", |r| r.casing_shift[1]),
        ];
        S
    }

    fn stop(&self, proto: &mut Protocol, r: &Reading, step: u64, _cracks: u64) -> Option<Stop> {
        // The fluid found its way out: the borehole pressure fell to a fraction of a peak that
        // had reached half the smaller confining stress (so that the first ripples of a filling
        // borehole do not end the run).
        let least = proto
            .servo
            .iter()
            .map(|s| s.target)
            .fold(f64::INFINITY, f64::min);
        if proto.injection_step.is_some()
            && proto.peak >= 0.5 * least
            && r.stress < proto.stop_below_peak * proto.peak
        {
            return Some(Stop::PressureDrop {
                share: proto.stop_below_peak,
                peak: proto.peak,
            });
        }
        proto.plateau(r, step)
    }

    fn results(&self, rec: &Recorded, numbers: &mut Numbers, _texts: &mut Texts) {
        hydrofrac_results(rec, numbers);
    }
}
