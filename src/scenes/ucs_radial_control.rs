//! Uniaxial compression under radial-strain control (thesis chapter 4, figs 4.3-4.4): the UCS
//! test whose top platen is driven so that the lateral strain at the gauges grows at
//! `loading.radial_strain_rate`. Past the peak of a brittle rock the platen backs off and the
//! axial strain decreases: the Class II curve (fig 4.1, OABDE) that axial control cannot follow.

use super::{
    load_drop, real, ucs::Ucs, ucs::SERIES as UCS, LabTest, Numbers, Recorded, Series, Texts,
};
use crate::config::{ControlMethod, Pipeline};
use crate::flow::Flow;
use crate::protocol::radial::RadialControl;
use crate::protocol::{measure, Protocol, Reading, Stop};
use crate::state::{Particles, Walls};

pub struct UcsRadialControl;

impl LabTest for UcsRadialControl {
    fn boundaries(
        &self,
        pl: &Pipeline,
        p: &mut Particles,
        walls: &mut Walls,
        proto: &mut Protocol,
    ) {
        Ucs.boundaries(pl, p, walls, proto);
        proto.radial = Some(RadialControl::new(&pl.loading));
        proto.top_start = walls.list[proto.top.expect("platens")].point[1];
    }

    fn drive(&self, proto: &mut Protocol, walls: &mut Walls, p: &Particles, step: u64, dt: f64) {
        let (Some(c), Some(g), Some(top)) = (proto.radial.as_mut(), &proto.gauges, proto.top)
        else {
            return;
        };
        if c.method == ControlMethod::Servo && step > 0 && step.is_multiple_of(c.interval) {
            let (_, e2) = g.strains(p);
            c.servo(e2, step as f64 * dt, dt);
        }
        walls.list[top].velocity = [0.0, -c.speed];
    }

    fn read(
        &self,
        proto: &Protocol,
        p: &Particles,
        walls: &Walls,
        flow: Option<&Flow>,
        time: f64,
        r: &mut Reading,
    ) {
        Ucs.read(proto, p, walls, flow, time, r);
        let top = &walls.list[proto.top.expect("platens")];
        // The platen moves both ways: its strain is its displacement, not velocity x time.
        r.platen_strain = (proto.top_start - top.point[1]) / proto.height;
        if let Some(c) = &proto.radial {
            r.platen_velocity = -top.velocity[1];
            r.ideal_radial_strain = c.ideal(time);
            r.control_error = c.error;
        }
    }

    fn series(&self) -> &'static [Series] {
        const S: &[Series] = &[
            UCS[0],
            UCS[1],
            UCS[2],
            UCS[3],
            UCS[4],
            UCS[5],
            real("platen_velocity_m_per_s", "m/s", |r| r.platen_velocity),
            real("ideal_radial_strain", "1", |r| r.ideal_radial_strain),
            real("control_error", "1", |r| r.control_error),
        ];
        S
    }

    fn stop(&self, proto: &mut Protocol, r: &Reading, step: u64, cracks: u64) -> Option<Stop> {
        if let Some(stop) = load_drop(proto, r, step, cracks) {
            return Some(stop);
        }
        // The controlled strain is the radial one: the strain limit applies to it.
        (-r.radial_strain >= proto.max_strain).then_some(Stop::RadialStrain {
            limit: proto.max_strain,
        })
    }

    fn results(&self, rec: &Recorded, numbers: &mut Numbers, texts: &mut Texts) {
        // UCS, E, nu and the post-peak class as for axial control.
        Ucs.results(rec, numbers, texts);
        let err = rec.column("control_error");
        let worst = err.iter().fold(0.0f64, |m, e| m.max(e.abs()));
        numbers.push(("max_control_error", worst));
        if let Some(c) = &rec.protocol.radial {
            numbers.push(("radial_strain_rate_per_s", c.rate));
            numbers.push(("control_interval_steps", c.interval as f64));
            numbers.push(("control_transit_steps", c.transit as f64));
            numbers.push(("control_tolerance", c.tolerance));
            numbers.push(("control_rollbacks", c.rollbacks as f64));
            numbers.push(("control_misses", c.misses as f64));
            // The curve shows its class only where the radial strain followed its line.
            let e2 = rec.column("radial_strain");
            let errors: Vec<f64> = (rec.steps.iter().zip(&e2))
                .map(|(&n, &e)| c.relative_error(e, n as f64 * rec.dt, rec.dt))
                .collect();
            let lost = measure::control_lost(rec.steps, &errors, c.interval, c.tolerance);
            let stress = rec.column("axial_stress_pa");
            if let Some(k) = lost {
                numbers.push(("control_lost_step", rec.steps[k] as f64));
                numbers.push(("control_lost_stress_pa", stress[k]));
            }
            if let (Some((_, pk)), Some(t)) = (
                measure::peak(&stress),
                texts.iter_mut().find(|t| t.0 == "post_peak_class"),
            ) {
                let class = measure::controlled_class(&rec.column("axial_strain"), pk, lost);
                t.1 = class.to_string();
            }
            texts.push((
                "control_method",
                match c.method {
                    ControlMethod::Servo => "servo (PI on the radial strain)",
                    ControlMethod::Rollback => "rollback (thesis fig 4.4)",
                }
                .to_string(),
            ));
            if c.method == ControlMethod::Rollback {
                texts.push(("control_check", c.check.name().to_string()));
            }
        }
    }
}
