//! The run's results (`/results` of run.h5): the common numbers, the test's own (`scenes`), the
//! casing's and the pore network's.

use super::Log;
use crate::archive::tables::Column;
use crate::config::Pipeline;
use crate::protocol::Stop;
use crate::scene::Scene;
use crate::scenes;

/// Key results of a finished run.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    pub steps: u64,
    pub dt: f64,
    pub stop_reason: String,
    pub numbers: Vec<(&'static str, f64)>,
    pub texts: Vec<(&'static str, String)>,
    pub wall_seconds: f64,
}

pub(super) fn summarize(
    pl: &Pipeline,
    s: &Scene,
    log: &Log,
    cols: &[Column],
    stop: Option<&Stop>,
    wall: f64,
) -> Summary {
    // A run that stopped with an error did not finish: its stop reason stays empty.
    let why = stop.map_or(String::new(), |s| s.to_string());
    let mut numbers: Vec<(&'static str, f64)> = vec![
        ("dt_s", s.dt),
        ("dt_critical_s", s.dt_critical),
        ("steps", s.step as f64),
        ("particles", s.particles.len() as f64),
        ("bonds", s.bonds.as_ref().map_or(0, |b| b.len()) as f64),
        ("cracks_tensile", s.cracks_tensile as f64),
        ("cracks_shear", s.cracks_shear as f64),
        ("slips", s.slips as f64),
        ("wall_seconds", wall),
        ("loading_velocity_m_per_s", pl.loading.velocity),
    ];
    let mut texts = vec![
        ("stop_reason", why.clone()),
        ("scene", s.kind.name().to_string()),
    ];
    if let Some(stop) = stop {
        texts.push(("stop_kind", stop.kind().to_string()));
    }
    scenes::of(s.kind).results(
        &scenes::Recorded {
            columns: cols,
            steps: &log.steps,
            rows: &log.rows,
            events: &log.events,
            protocol: &s.protocol,
            dt: s.dt,
        },
        &mut numbers,
        &mut texts,
    );
    if let Some(c) = &s.protocol.casing {
        numbers.push(("casing_distortion_m", c.max_distortion(&s.particles)));
        numbers.push(("casing_outer_radius_m", c.outer_radius(&s.particles)));
        numbers.push(("casing_x_m", c.centre[0]));
        numbers.push(("casing_y_m", c.centre[1]));
    }
    if let Some(f) = &s.flow {
        numbers.push(("injected_volume_m2", f.ledger.injected));
        numbers.push(("drained_volume_m2", f.ledger.drained));
        numbers.push(("stored_volume_m2", f.stored()));
        numbers.push(("injection_rate_m2_per_s", f.ledger.injection_rate));
        numbers.push(("borehole_volume_m2", f.ledger.borehole_volume));
        numbers.push(("domains", f.domains() as f64));
        numbers.push(("domain_rebuilds", f.counters.domain_rebuilds as f64));
        numbers.push(("retriangulations", f.counters.retriangulations as f64));
        numbers.push((
            "fluid_solver_iterations",
            f.counters.solver_iterations as f64,
        ));
        numbers.push(("time_compression", f.params.time_compression));
        if let Some(crate::config::Injection::PressureRate(q)) = f.params.injection {
            numbers.push(("pressurization_rate_pa_per_s", q));
            if let Some(fl) = &pl.fluid {
                // The thesis's unit: MPa per 1e7 steps of its model (chapter 6).
                numbers.push((
                    "thesis_rate_mpa_per_1e7_steps",
                    q * 1e7 * fl.thesis_step / 1e6,
                ));
                numbers.push(("thesis_step_s", fl.thesis_step));
            }
        }
        numbers.push(("max_kinetic_share", log.max_kinetic_share));
        numbers.push(("fluid_work_j", s.energy.fluid_work));
        texts.push((
            "fluid_solver",
            match f.params.solver {
                crate::config::FluidSolver::Implicit => "implicit (backward Euler, Jacobi-PCG)",
                crate::config::FluidSolver::Explicit => "explicit (eq 5.4, sub-stepped)",
            }
            .to_string(),
        ));
    }
    Summary {
        steps: s.step,
        dt: s.dt,
        stop_reason: why,
        numbers,
        texts,
        wall_seconds: wall,
    }
}
