//! The step: neighbour update -> interaction forces -> integrate (central difference / leapfrog for
//! translation and rotation) -> boundary motion -> events; plus the stability guard (DESIGN
//! section 5; the stable time step and the energy ledger are `physics::stability`'s). Steps a
//! scene; calls physics, neighbor, protocol and flow.

use crate::physics::{Event, EventKind};
use crate::scene::Scene;
use rayon::prelude::*;

/// Why a run stopped abnormally.
#[derive(Debug, Clone, thiserror::Error)]
pub enum Blowup {
    #[error("step {step}: {what} of particle {particle} is not finite (NaN or infinite): the run diverged; lower numerics.safety or check the inputs")]
    NotFinite {
        step: u64,
        particle: u32,
        what: &'static str,
    },
    #[error("step {step}: {detail}; the time step or the load is too large for the contact law")]
    Overlap {
        step: u64,
        detail: crate::physics::ContactFault,
    },
    #[error("step {step}: kinetic plus elastic energy {energy:.4e} J/m grew beyond the energy put in ({input:.4e} J/m, initial energy plus work of walls and grips): numerical instability; the time step {dt:.4e} s is too large (critical {crit:.4e} s)")]
    EnergyGrowth {
        step: u64,
        energy: f64,
        input: f64,
        dt: f64,
        crit: f64,
    },
    #[error("{0}")]
    Fluid(crate::flow::FlowError),
    #[error(
        "step {step}: particle {particle} left the specimen's surroundings at ({x:.4e}, {y:.4e}) m"
    )]
    Escaped {
        step: u64,
        particle: u32,
        x: f64,
        y: f64,
    },
}

/// What one step produced.
pub struct StepOutcome<'a> {
    /// The step just taken (the scene's step count after it).
    pub step: u64,
    pub events: &'a [Event],
}

/// Advance the scene by one step.
pub fn step(s: &mut Scene) -> Result<StepOutcome<'_>, Blowup> {
    if s.frozen {
        // Only the fluid advances (the permeameter): the particles are at rest.
        s.forces.events.clear();
        fluid_step(s, s.dt, 1)?;
        s.step += 1;
        s.time = s.step as f64 * s.dt;
        return Ok(StepOutcome {
            step: s.step,
            events: &s.forces.events,
        });
    }
    if s.neighbors.needs_rebuild(&s.particles, &s.walls) {
        s.neighbors
            .rebuild(&s.particles, &mut s.contacts, &mut s.walls);
        s.forces
            .set_contacts(s.particles.len(), &s.contacts, s.bonds.as_ref());
    }
    s.forces.compute(
        &mut s.particles,
        s.bonds.as_mut(),
        &s.bond_params,
        &mut s.contacts,
        &mut s.walls,
        &s.contact_params,
        s.dt,
        s.step,
    );
    if let Some(detail) = s.forces.fault.take() {
        return Err(Blowup::Overlap {
            step: s.step,
            detail,
        });
    }
    let dt = s.dt;
    // The network advances over the next `fluid_every` steps at once, and its forces on the
    // particles are held over them, as its pressures are (`docs/physics.md`).
    let every = s.fluid_every.max(1);
    if s.step.is_multiple_of(every) {
        fluid_step(s, dt * every as f64, every)?;
        if let Some(f) = &mut s.flow {
            f.update_forces(&s.particles);
        }
    }
    if let Some(f) = &s.flow {
        f.add_forces(&mut s.particles);
    }
    if let Some(c) = &mut s.protocol.casing {
        c.drive(&mut s.particles, dt);
    }
    s.protocol.account_grip_work(&s.particles, dt);
    for w in s.walls.list.iter_mut() {
        let dw = -(w.force[0] * w.velocity[0] + w.force[1] * w.velocity[1]) * dt;
        w.work += dw;
        s.energy.wall_work += dw;
        w.point[0] += w.velocity[0] * dt;
        w.point[1] += w.velocity[1] * dt;
    }
    // Leapfrog: v(t+dt/2) = v(t-dt/2) + F/m dt; x(t+dt) = x(t) + v(t+dt/2) dt.
    let p = &mut s.particles;
    let g = s.gravity;
    let has_gravity = g != [0.0; 2];
    {
        use crate::physics::CHUNK;
        use crate::team::{self, Pieces};
        let (force, torque, inv_mass, inv_inertia, kinematic) = (
            &p.force,
            &p.torque,
            &p.inv_mass,
            &p.inv_inertia,
            &p.kinematic,
        );
        let pos = Pieces::new(&mut p.pos, CHUNK);
        let vel = Pieces::new(&mut p.vel, CHUNK);
        let rot = Pieces::new(&mut p.rot, CHUNK);
        let omega = Pieces::new(&mut p.omega, CHUNK);
        team::for_pieces(pos.count(), &|c| {
            let (xs, vs, ths, ws) = (pos.piece(c), vel.piece(c), rot.piece(c), omega.piece(c));
            for o in 0..xs.len() {
                let q = c * CHUNK + o;
                let (x, v, w) = (&mut xs[o], &mut vs[o], &mut ws[o]);
                if !kinematic[q] {
                    let a = inv_mass[q];
                    v[0] += force[q][0] * a * dt;
                    v[1] += force[q][1] * a * dt;
                    if has_gravity {
                        v[0] += g[0] * dt;
                        v[1] += g[1] * dt;
                    }
                    *w += torque[q] * inv_inertia[q] * dt;
                }
                x[0] += v[0] * dt;
                x[1] += v[1] * dt;
                ths[o] += *w * dt;
            }
        });
    }
    if let Some(c) = &mut s.protocol.casing {
        c.place(p, dt);
    }
    if let Some(f) = &s.flow {
        // Work of the fluid forces over this step, at the half-step velocities.
        let mut w = 0.0;
        for (fq, v) in f.force.iter().zip(&p.vel) {
            w += (fq[0] * v[0] + fq[1] * v[1]) * dt;
        }
        s.energy.fluid_work += w;
    }
    for e in &s.forces.events {
        match e.kind {
            EventKind::Tensile => s.cracks_tensile += 1,
            EventKind::Shear => s.cracks_shear += 1,
            EventKind::Slip => s.slips += 1,
        }
    }
    s.step += 1;
    s.time = s.step as f64 * dt;
    Ok(StepOutcome {
        step: s.step,
        events: &s.forces.events,
    })
}

/// Advance the pore network over `h` [s] (`covers` steps) from this step at the current
/// positions and forces.
fn fluid_step(s: &mut Scene, h: f64, covers: u64) -> Result<(), Blowup> {
    match &mut s.flow {
        Some(f) => f
            .step(
                &s.particles,
                s.bonds.as_ref(),
                &s.contacts,
                s.neighbors.builds,
                h,
                s.step,
                covers,
                s.cracks_tensile + s.cracks_shear,
            )
            .map_err(Blowup::Fluid),
        None => Ok(()),
    }
}

/// The stability guard: finite state, energy bounded by what was put in, particles nearby.
pub fn guard(s: &Scene, bounds: ([f64; 2], [f64; 2])) -> Result<(), Blowup> {
    let p = &s.particles;
    let bad = (0..p.len()).into_par_iter().find_first(|&q| {
        !(p.pos[q][0].is_finite()
            && p.pos[q][1].is_finite()
            && p.vel[q][0].is_finite()
            && p.vel[q][1].is_finite()
            && p.omega[q].is_finite())
    });
    if let Some(q) = bad {
        let what = if !(p.pos[q][0].is_finite() && p.pos[q][1].is_finite()) {
            "position"
        } else {
            "velocity"
        };
        return Err(Blowup::NotFinite {
            step: s.step,
            particle: p.id[q].0,
            what,
        });
    }
    let (lo, hi) = bounds;
    if let Some(q) = (0..p.len()).into_par_iter().find_first(|&q| {
        let x = p.pos[q];
        x[0] < lo[0] || x[0] > hi[0] || x[1] < lo[1] || x[1] > hi[1]
    }) {
        return Err(Blowup::Escaped {
            step: s.step,
            particle: p.id[q].0,
            x: p.pos[q][0],
            y: p.pos[q][1],
        });
    }
    let energy = s.total_energy();
    let input = s.energy.initial + s.energy.wall_work + s.protocol.grip_work + s.energy.fluid_work;
    // Damping and friction only dissipate; allow a margin for the O(dt^2) oscillation of the
    // leapfrog energy and the lag between half-step velocities and positions.
    if energy > 2.0 * input.max(0.0) + 1e-9 * (1.0 + s.energy.initial.abs()) {
        return Err(Blowup::EnergyGrowth {
            step: s.step,
            energy,
            input,
            dt: s.dt,
            crit: s.dt_critical,
        });
    }
    Ok(())
}
