//! The stable time step and the energy ledger the stability guard compares (DESIGN section 5):
//! physics of the springs and dashpots, read by the scene when it is built and by the guard.

use super::ContactParams;
use crate::state::{Bonds, Contacts, Particles, Walls, NO_INDEX};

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
        if contacts.bond[c] != NO_INDEX {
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

/// Elastic energy stored in unbonded contacts, with walls included [J/m].
pub fn contact_energy(
    p: &Particles,
    contacts: &Contacts,
    walls: &Walls,
    cp: &ContactParams,
) -> f64 {
    let mut e = 0.0;
    for c in 0..contacts.len() {
        let h = &contacts.hist[c];
        if h.fn_ > 0.0 {
            let (law, ratio) = cp.pair_law(
                p.radius[contacts.i[c] as usize],
                p.radius[contacts.j[c] as usize],
            );
            e += normal_energy(&law, h.fn_, h.kn) + shear_energy(h.fs, ratio * h.kn);
        } else if h.fn_ < 0.0 {
            // A stretched sand spring.
            if let Some(c) = cp.cohesion {
                e += 0.5 * h.fn_ * h.fn_ / c.stiffness;
            }
        }
    }
    for w in &walls.list {
        for (q, h) in w.cand.iter().zip(&w.hist) {
            if h.fn_ > 0.0 {
                let (law, ratio) = cp.wall_law(walls.compliance, p.radius[*q as usize]);
                e += normal_energy(&law, h.fn_, h.kn) + shear_energy(h.fs, ratio * h.kn);
            }
        }
    }
    e
}

fn normal_energy(law: &super::contact::NormalLaw, f: f64, kn: f64) -> f64 {
    match law {
        super::contact::NormalLaw::Hertz(h) => h.energy(f),
        super::contact::NormalLaw::Linear(_) => 0.5 * f * f / kn,
    }
}

fn shear_energy(fs: f64, ks: f64) -> f64 {
    if ks > 0.0 {
        0.5 * fs * fs / ks
    } else {
        0.0
    }
}
