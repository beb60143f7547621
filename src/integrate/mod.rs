//! The step: neighbour update -> interaction forces -> integrate (central difference / leapfrog for
//! translation and rotation) -> boundary motion -> events; plus the stable time step and the
//! stability guard (DESIGN section 5). Sits under scene; calls physics, neighbor and protocol.

use crate::physics::{ContactParams, Event, EventKind};
use crate::scene::Scene;
use crate::state::{Bonds, Contacts, Particles, Walls};
use rayon::prelude::*;

/// Energy ledger for the guard [J/m].
#[derive(Debug, Clone, Copy, Default)]
pub struct Energy {
    /// Kinetic plus elastic at the start (or at a resumed checkpoint, carried over).
    pub initial: f64,
    /// Work done on the specimen by walls.
    pub wall_work: f64,
    /// Work done on the particles by fluid pressure and drag.
    pub fluid_work: f64,
}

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

/// Critical time step [s] and the particle that sets it.
///
/// Central differences with viscous damping evaluated at the half-step velocity are stable for a
/// mode `x'' + c x' + w^2 x = 0` while `w^2 dt^2 + 2 c dt <= 4`. Per particle we bound both
/// `w^2 <= W = 2 (Kt/m + Kr/I)` and `c <= D = 2 (Ct/m + Cr/I)` by Gershgorin sums over its springs
/// and dashpots (translational kn + ks, rotational kr + ks (L/2)^2, likewise for the dashpots), and
/// take the root `dt = (sqrt(D^2 + 4 W) - D) / W`. The thesis's dashpots are heavy (damping ratio
/// sqrt(2) per pair), so the damping term usually decides.
#[allow(clippy::too_many_arguments)]
pub fn critical_dt(
    p: &Particles,
    bonds: Option<&Bonds>,
    contacts: &Contacts,
    walls: &Walls,
    cp: &ContactParams,
    f_ref: f64,
    damping: f64,
    fluid_k: Option<&[f64]>,
) -> (f64, usize) {
    let n = p.len();
    // Per particle: translational and rotational stiffness and damping sums.
    let mut kt = vec![0.0f64; n];
    let mut kr = vec![0.0f64; n];
    let mut ct = vec![0.0f64; n];
    let mut cr = vec![0.0f64; n];
    if let Some(b) = bonds {
        for k in 0..b.len() {
            let (i, j) = (b.i[k] as usize, b.j[k] as usize);
            let arm = 0.5 * b.length[k];
            for q in [i, j] {
                kt[q] += b.kn[k] + b.ks[k];
                kr[q] += b.kr[k] + b.ks[k] * arm * arm;
                ct[q] += b.cn[k] + b.cs[k];
                cr[q] += b.cr[k] + b.cs[k] * arm * arm;
            }
        }
    }
    let mut add_contact = |q: usize, k: f64, s: f64, mij: f64, r: f64| {
        let c = damping * 2.0 * (mij * k).sqrt();
        kt[q] += k * (1.0 + s);
        kr[q] += s * k * r * r;
        ct[q] += c * (1.0 + s.sqrt());
        cr[q] += c * s.sqrt() * r * r;
    };
    for c in 0..contacts.len() {
        let (i, j) = (contacts.i[c] as usize, contacts.j[c] as usize);
        if contacts.bond[c] != u32::MAX {
            continue; // counted as a bond, which is stiffer than the contact it becomes
        }
        let (law, s) = cp.pair_law(p.radius[i], p.radius[j]);
        let k = law.tangent_stiffness(f_ref) + cp.cohesion.map_or(0.0, |c| c.stiffness);
        let mij = 2.0 * p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
        add_contact(i, k, s, mij, p.radius[i]);
        add_contact(j, k, s, mij, p.radius[j]);
    }
    for w in &walls.list {
        for &q in &w.cand {
            let q = q as usize;
            let (law, s) = cp.wall_law(walls.compliance, p.radius[q]);
            // A wall does not move with the particle: its spring and dashpot count twice.
            let k = law.tangent_stiffness(f_ref);
            for _ in 0..2 {
                add_contact(q, k, s, 2.0 * p.mass[q], p.radius[q]);
            }
        }
    }
    if let Some(k) = fluid_k {
        for q in 0..n {
            kt[q] += k[q];
        }
    }
    let mut best = (f64::INFINITY, 0);
    for q in 0..n {
        let w2 = 2.0 * (kt[q] * p.inv_mass[q] + kr[q] * p.inv_inertia[q]);
        let d = 2.0 * (ct[q] * p.inv_mass[q] + cr[q] * p.inv_inertia[q]);
        if w2 > 0.0 {
            let dt = ((d * d + 4.0 * w2).sqrt() - d) / w2;
            if dt < best.0 {
                best = (dt, q);
            }
        }
    }
    best
}

/// Elastic energy stored in unbonded contacts [J/m].
pub fn contact_energy(s: &Scene) -> f64 {
    let p = &s.particles;
    let mut e = 0.0;
    for c in 0..s.contacts.len() {
        let h = &s.contacts.hist[c];
        if h.fn_ > 0.0 {
            let (law, ratio) = s.contact_params.pair_law(
                p.radius[s.contacts.i[c] as usize],
                p.radius[s.contacts.j[c] as usize],
            );
            e += normal_energy(&law, h.fn_, h.kn) + shear_energy(h.fs, ratio * h.kn);
        } else if h.fn_ < 0.0 {
            // A stretched sand spring.
            if let Some(c) = s.contact_params.cohesion {
                e += 0.5 * h.fn_ * h.fn_ / c.stiffness;
            }
        }
    }
    for w in &s.walls.list {
        for (q, h) in w.cand.iter().zip(&w.hist) {
            if h.fn_ > 0.0 {
                let (law, ratio) = s
                    .contact_params
                    .wall_law(s.walls.compliance, p.radius[*q as usize]);
                e += normal_energy(&law, h.fn_, h.kn) + shear_energy(h.fs, ratio * h.kn);
            }
        }
    }
    e
}

fn normal_energy(law: &crate::physics::contact::NormalLaw, f: f64, kn: f64) -> f64 {
    match law {
        crate::physics::contact::NormalLaw::Hertz(h) => h.energy(f),
        crate::physics::contact::NormalLaw::Linear(_) => 0.5 * f * f / kn,
    }
}

fn shear_energy(fs: f64, ks: f64) -> f64 {
    if ks > 0.0 {
        0.5 * fs * fs / ks
    } else {
        0.0
    }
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
        s.forces.set_contacts(s.particles.len(), &s.contacts);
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
    // The network advances over the next `fluid_every` steps at once; the particles feel its
    // pressures every step.
    let every = s.fluid_every.max(1);
    if s.step.is_multiple_of(every) {
        fluid_step(s, dt * every as f64, every)?;
    }
    if let Some(f) = &mut s.flow {
        f.apply_forces(&mut s.particles);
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
