//! Relaxation: no walls and no load; the assembly settles (packing checks, physics tests).

use super::{LabTest, Numbers, Recorded, Series, Texts};
use crate::config::Pipeline;
use crate::flow::Flow;
use crate::protocol::{Protocol, Reading, Stop};
use crate::state::{Particles, Walls};

pub struct Relax;

impl LabTest for Relax {
    fn boundaries(
        &self,
        _pl: &Pipeline,
        _p: &mut Particles,
        _walls: &mut Walls,
        _proto: &mut Protocol,
    ) {
    }

    fn read(
        &self,
        _proto: &Protocol,
        _p: &Particles,
        _walls: &Walls,
        _flow: Option<&Flow>,
        _time: f64,
        _r: &mut Reading,
    ) {
    }

    fn series(&self) -> &'static [Series] {
        &[]
    }

    fn stop(&self, _proto: &mut Protocol, _r: &Reading, _step: u64, _cracks: u64) -> Option<Stop> {
        None
    }

    fn results(&self, _rec: &Recorded, _numbers: &mut Numbers, _texts: &mut Texts) {}
}
