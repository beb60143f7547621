//! Permeameter (thesis 5.3.2, eq 5.12): the specimen at rest, no mechanics; a pressure
//! difference between the inlet (left) and outlet (right) drives the fluid until inflow and
//! outflow agree within `loading.steady_tolerance`; k = Q mu W / (H (P_in - P_out)).

use super::{real, LabTest, Numbers, Recorded, Series, Texts};
use crate::config::Pipeline;
use crate::flow::Flow;
use crate::protocol::{Protocol, Reading, Stop};
use crate::state::{Particles, Walls};

pub struct Permeability;

/// Eq 5.12 [m^2], from the steady flow Q [m^2/s].
fn permeability(f: &Flow, q: f64) -> f64 {
    let (lo, hi) = f.params.bounds;
    let dp = f.params.sides[0].unwrap_or(0.0) - f.params.sides[1].unwrap_or(0.0);
    q * f.params.viscosity * (hi[0] - lo[0]) / ((hi[1] - lo[1]) * dp)
}

impl LabTest for Permeability {
    fn boundaries(
        &self,
        _pl: &Pipeline,
        p: &mut Particles,
        _walls: &mut Walls,
        _proto: &mut Protocol,
    ) {
        // The network of the specimen at rest is what is measured: no mechanics at all.
        p.kinematic.iter_mut().for_each(|k| *k = true);
    }

    fn read(
        &self,
        _proto: &Protocol,
        _p: &Particles,
        _walls: &Walls,
        flow: Option<&Flow>,
        _time: f64,
        r: &mut Reading,
    ) {
        if let Some(f) = flow {
            r.inflow = f.ledger.boundary_in;
            r.outflow = f.ledger.boundary_out;
            r.permeability = permeability(f, 0.5 * (r.inflow + r.outflow));
        }
    }

    fn series(&self) -> &'static [Series] {
        const S: &[Series] = &[
            real("inflow_m2_per_s", "m2/s", |r| r.inflow),
            real("outflow_m2_per_s", "m2/s", |r| r.outflow),
            real("permeability_m2", "m2", |r| r.permeability),
        ];
        S
    }

    fn stop(&self, proto: &mut Protocol, r: &Reading, step: u64, _cracks: u64) -> Option<Stop> {
        let steady =
            r.inflow > 0.0 && (r.inflow - r.outflow).abs() <= proto.steady_tolerance * r.inflow;
        (steady && step > 0).then_some(Stop::SteadyFlow {
            tolerance: proto.steady_tolerance,
        })
    }

    fn results(&self, rec: &Recorded, numbers: &mut Numbers, _texts: &mut Texts) {
        let (qi, qo) = (
            rec.column("inflow_m2_per_s"),
            rec.column("outflow_m2_per_s"),
        );
        if let (Some(a), Some(b), Some(k)) =
            (qi.last(), qo.last(), rec.column("permeability_m2").last())
        {
            numbers.push(("permeability_m2", *k));
            numbers.push(("permeability_md", k / 9.869_233e-16));
            numbers.push((
                "flow_imbalance",
                (a - b).abs() / a.abs().max(f64::MIN_POSITIVE),
            ));
        }
    }
}
