//! Interaction forces: rock bonds, unbonded particle contacts and particle-wall contacts, with their
//! dashpots, and the crack and slip events they produce. Sits between state/neighbor (inputs) and
//! integrate (which calls [`Forces::compute`] each step); knows nothing of archives or protocols.
//!
//! Determinism: every interaction writes its force into its own slot of a buffer (in parallel),
//! then each particle sums its slots in a fixed order (CSR incidence lists). No atomics, no order
//! that depends on the thread count.

pub mod bond;
pub mod contact;
pub mod stability;

use crate::state::group::CASING;
use crate::state::{Bonds, ContactHistory, Contacts, Particles, Walls, NO_INDEX};
use crate::team::{self, Pieces};
use bond::{BondOutcome, BondParams, CrackMode};
use contact::{coulomb, Hertz, NormalLaw};

/// Interactions per parallel work item; fixed so results do not depend on the thread count.
pub const CHUNK: usize = 512;

/// Source mechanism of an acoustic-emission event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum EventKind {
    Tensile = 0,
    Shear = 1,
    Slip = 2,
}

impl EventKind {
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Tensile => "tensile",
            EventKind::Shear => "shear",
            EventKind::Slip => "slip",
        }
    }
}

/// A crack (bond breakage) or a slip episode at a contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Step of the breakage, or of the start of the slip episode.
    pub step: u64,
    pub kind: EventKind,
    /// Location [m]: the contact point.
    pub x: f64,
    pub y: f64,
    /// Released strain energy [J/m] (eq 2.14 for cracks, eq 3.1 summed over the episode for slips).
    pub energy: f64,
    /// Particle ids; `j = None` for a slip against a wall.
    pub i: u32,
    pub j: Option<u32>,
    /// Bond normal and shear stress at breakage [Pa] (compression positive); 0 for slips.
    pub sigma: f64,
    pub tau: f64,
    /// Orientation of the crack (perpendicular to the line of centres) [rad], in (-pi/2, pi/2].
    pub angle: f64,
}

/// How unbonded particles touch.
#[derive(Debug, Clone, Copy)]
pub enum ContactModel {
    /// Hertz cylinders (eqs 2.17-2.22): material Ep, nu_p; ks = kn / (2 (1 + nu_p)).
    Hertz { young: f64, poisson: f64 },
    /// Linear springs kn [N/m], ks = ratio kn.
    Linear { kn: f64, ks_ratio: f64 },
}

/// The sand bond (eqs 6.1-6.7): one tensile spring per touching pair, ka = sigma_max / eps_max,
/// critically damped (eq 6.3), removed at eps_max and formed again whenever the pair touches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cohesion {
    /// ka [N/m per metre of thickness = Pa] (eq 6.7).
    pub stiffness: f64,
    /// eps_max: the spring breaks at a gap of eps_max (ri + rj) (eq 6.2).
    pub max_strain: f64,
}

/// Parameters every contact kernel needs.
#[derive(Debug, Clone, Copy)]
pub struct ContactParams {
    pub model: ContactModel,
    /// Sand bonds on every touching pair; `None` for rock and loose assemblies.
    pub cohesion: Option<Cohesion>,
    /// Particle friction tan(phi_p).
    pub friction: f64,
    /// Multiplier of the thesis dashpots (eqs 2.23-2.24).
    pub damping: f64,
    /// Overlap limit as a fraction of the smaller radius; beyond it the run stops.
    pub max_overlap: f64,
}

impl ContactParams {
    #[inline]
    pub fn pair_law(&self, ri: f64, rj: f64) -> (NormalLaw, f64) {
        match self.model {
            ContactModel::Hertz { young, poisson } => (
                NormalLaw::Hertz(Hertz::cylinders(young, poisson, ri, rj)),
                0.5 / (1.0 + poisson),
            ),
            ContactModel::Linear { kn, ks_ratio } => (NormalLaw::Linear(kn), ks_ratio),
        }
    }
    #[inline]
    pub fn wall_law(&self, compliance: f64, r: f64) -> (NormalLaw, f64) {
        match self.model {
            ContactModel::Hertz { poisson, .. } => (
                NormalLaw::Hertz(Hertz::cylinder_on_plate(compliance, r)),
                0.5 / (1.0 + poisson),
            ),
            ContactModel::Linear { kn, ks_ratio } => (NormalLaw::Linear(kn), ks_ratio),
        }
    }
}

/// Incidence lists: for each particle, the interaction slots it takes part in, encoded
/// `slot << 1 | side` (side 0 = the pair's i, 1 = its j), in ascending slot order.
#[derive(Debug, Clone, Default)]
pub struct Incidence {
    pub offset: Vec<u32>,
    pub entry: Vec<u32>,
}

impl Incidence {
    pub fn build(n: usize, i: &[u32], j: &[u32]) -> Incidence {
        let mut inc = Incidence::default();
        inc.rebuild(n, i, j, |_| true);
        inc
    }

    /// The lists again, of the slots `keep` accepts only, reusing the storage.
    pub fn rebuild(&mut self, n: usize, i: &[u32], j: &[u32], keep: impl Fn(usize) -> bool) {
        let count = &mut self.offset;
        count.clear();
        count.resize(n + 1, 0);
        for (s, (&a, &b)) in i.iter().zip(j).enumerate() {
            if keep(s) {
                count[a as usize + 1] += 1;
                count[b as usize + 1] += 1;
            }
        }
        for k in 0..n {
            count[k + 1] += count[k];
        }
        let mut fill = count[..n].to_vec();
        self.entry.clear();
        self.entry.resize(count[n] as usize, 0);
        for (s, (&a, &b)) in i.iter().zip(j).enumerate() {
            if keep(s) {
                self.entry[fill[a as usize] as usize] = (s as u32) << 1;
                fill[a as usize] += 1;
                self.entry[fill[b as usize] as usize] = ((s as u32) << 1) | 1;
                fill[b as usize] += 1;
            }
        }
    }
}

/// Scratch buffers and incidence of the force computation; reused every step.
#[derive(Debug, Default, Clone)]
pub struct Forces {
    pub bond_buf: Vec<[f64; 4]>,
    pub contact_buf: Vec<[f64; 4]>,
    pub bond_inc: Incidence,
    pub contact_inc: Incidence,
    /// Order of the contact pairs within each piece: pairs touching at the last neighbour
    /// rebuild first, then the other pairs without an intact bond, then those an intact bond
    /// holds, so that the kernel's branch on touching is taken in long runs (contacts outlive a
    /// rebuild) and the held pairs can be left out in one run.
    contact_order: Vec<u16>,
    /// Per piece: how many of its pairs no intact bond holds (they come first in
    /// `contact_order`, the held ones after them; a pair joins them when its bond breaks).
    contact_free: Vec<u16>,
    /// Events of the current step, in deterministic order.
    pub events: Vec<Event>,
    /// Fatal problem of the step (extreme overlap): of the contact pairs the one lowest in id
    /// order, else a wall's.
    pub fault: Option<ContactFault>,
    chunk_events: Vec<Vec<Event>>,
    chunk_faults: Vec<Option<PairFault>>,
    /// Wall contact forces of the step (particle, [fx, fy, torque]), reused.
    wall_out: Vec<(usize, [f64; 3])>,
    /// Number of bonds that broke this step.
    pub broke: usize,
}

/// Read-only kinematics shared by the kernels.
struct Kin<'a> {
    pos: &'a [[f64; 2]],
    vel: &'a [[f64; 2]],
    omega: &'a [f64],
    radius: &'a [f64],
    mass: &'a [f64],
    id: &'a [crate::state::ParticleId],
    group: &'a [u8],
}

impl<'a> Kin<'a> {
    fn of(p: &'a Particles) -> Kin<'a> {
        Kin {
            pos: &p.pos,
            vel: &p.vel,
            omega: &p.omega,
            radius: &p.radius,
            mass: &p.mass,
            id: &p.id,
            group: &p.group,
        }
    }
}

fn crack_angle(n: [f64; 2]) -> f64 {
    // The crack runs along the tangent (-ny, nx); fold into (-pi/2, pi/2].
    let mut a = n[0].atan2(-n[1]);
    if a <= -std::f64::consts::FRAC_PI_2 {
        a += std::f64::consts::PI;
    } else if a > std::f64::consts::FRAC_PI_2 {
        a -= std::f64::consts::PI;
    }
    a
}

impl Forces {
    /// Set up incidence for the static bond list.
    pub fn set_bonds(&mut self, n: usize, bonds: &Bonds) {
        self.bond_inc = Incidence::build(n, &bonds.i, &bonds.j);
        self.bond_buf = vec![[0.0; 4]; bonds.len()];
    }

    /// After a neighbour rebuild (and a restore): the pairs' visiting order, and zero forces in
    /// the slots of pairs an intact bond holds, which the contact pass then leaves alone (a
    /// rock's bond never forms again, so such a pair stays held until its bond breaks).
    pub fn set_contacts(&mut self, n: usize, contacts: &Contacts, bonds: Option<&Bonds>) {
        self.index_contacts(n, contacts, bonds);
        self.contact_buf.resize(contacts.len(), [0.0; 4]);
        self.contact_order.clear();
        self.contact_free.clear();
        let held = |k: usize| held_by_bond(&contacts.bond, bonds, k);
        for start in (0..contacts.len()).step_by(CHUNK) {
            let end = (start + CHUNK).min(contacts.len());
            let class = |k: usize| {
                let h = &contacts.hist[k];
                if held(k) {
                    2
                } else if h.fn_ > 0.0 || h.cohesive || h.slip_start >= 0 {
                    0
                } else {
                    1
                }
            };
            let at = self.contact_order.len();
            self.contact_order.extend(0..(end - start) as u16);
            // Stable: within a class the pairs keep their storage order.
            self.contact_order[at..].sort_by_key(|&o| class(start + o as usize));
            let free = self.contact_order[at..]
                .iter()
                .take_while(|&&o| class(start + o as usize) < 2)
                .count();
            self.contact_free.push(free as u16);
            for &o in &self.contact_order[at + free..] {
                self.contact_buf[start + o as usize] = [0.0; 4];
            }
        }
    }

    /// Bonds broke this step: their pairs join the free pairs of their piece, which the contact
    /// pass visits (the order within a piece changes no result: each pair writes its own slot
    /// and the events are put in pair order), and the contacts' sums.
    fn release_broken(&mut self, n: usize, contacts: &Contacts, bonds: &Bonds) {
        for (c, free) in self.contact_free.iter_mut().enumerate() {
            let lo = c * CHUNK;
            let hi = (lo + CHUNK).min(contacts.len());
            let piece = &mut self.contact_order[lo..hi];
            let held_from = *free as usize;
            let mut f = held_from;
            for t in held_from..piece.len() {
                if !held_by_bond(&contacts.bond, Some(bonds), lo + piece[t] as usize) {
                    piece.swap(f, t);
                    f += 1;
                }
            }
            *free = f as u16;
        }
        self.index_contacts(n, contacts, Some(bonds));
    }

    /// The contact incidence without the pairs an intact bond holds: their force is zero, and a
    /// particle's sum, which starts at +0.0, never is -0.0, so leaving a zero out changes no bit.
    fn index_contacts(&mut self, n: usize, contacts: &Contacts, bonds: Option<&Bonds>) {
        let held = |k: usize| held_by_bond(&contacts.bond, bonds, k);
        self.contact_inc
            .rebuild(n, &contacts.i, &contacts.j, |k| !held(k));
    }

    /// Compute all interaction forces at the current positions (half-step velocities), store them
    /// in `particles.force/torque`, the walls' reactions in `walls`, and this step's events.
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        &mut self,
        particles: &mut Particles,
        bonds: Option<&mut Bonds>,
        bond_params: &BondParams,
        contacts: &mut Contacts,
        walls: &mut Walls,
        cp: &ContactParams,
        dt: f64,
        step: u64,
    ) {
        self.events.clear();
        self.broke = 0;
        let kin = Kin::of(particles);
        let bonds_ref: Option<&Bonds> = match bonds {
            Some(b) => {
                self.bond_pass(&kin, b, bond_params, dt, step);
                if self.broke > 0 {
                    self.release_broken(kin.pos.len(), contacts, b);
                }
                Some(&*b)
            }
            None => None,
        };
        self.contact_pass(&kin, bonds_ref, contacts, cp, dt, step);
        // Gather per particle in a fixed order: bonds, then contacts.
        let (bb, cb) = (&self.bond_buf, &self.contact_buf);
        let (binc, cinc) = (&self.bond_inc, &self.contact_inc);
        let has_bonds = bonds_ref.is_some();
        let n = particles.len();
        let forces = Pieces::new(&mut particles.force, CHUNK);
        let torques = Pieces::new(&mut particles.torque, CHUNK);
        team::for_pieces(forces.count(), &|c| {
            let (f, t) = (forces.piece(c), torques.piece(c));
            for o in 0..f.len() {
                let p = c * CHUNK + o;
                debug_assert!(p < n);
                let mut acc = [0.0f64; 3];
                if has_bonds {
                    gather(&mut acc, binc, bb, p);
                }
                gather(&mut acc, cinc, cb, p);
                f[o] = [acc[0], acc[1]];
                t[o] = acc[2];
            }
        });
        let kin = Kin::of(particles);
        let mut wall_out = std::mem::take(&mut self.wall_out);
        wall_out.clear();
        wall_pass(
            &kin,
            walls,
            cp,
            dt,
            step,
            &mut self.events,
            &mut self.fault,
            &mut wall_out,
        );
        for &(p, f) in &wall_out {
            particles.force[p][0] += f[0];
            particles.force[p][1] += f[1];
            particles.torque[p] += f[2];
        }
        self.wall_out = wall_out;
    }

    fn bond_pass(&mut self, kin: &Kin, b: &mut Bonds, bp: &BondParams, dt: f64, step: u64) {
        let nchunks = b.len().div_ceil(CHUNK);
        self.chunk_events.resize_with(nchunks, Vec::new);
        // The state is moved out while the static arrays are read, then put back.
        let mut state = std::mem::take(&mut b.state);
        let bonds_static: &Bonds = b;
        let bufs = Pieces::new(&mut self.bond_buf, CHUNK);
        let states = Pieces::new(&mut state, CHUNK);
        let events = Pieces::new(&mut self.chunk_events[..nchunks], 1);
        team::for_pieces(nchunks, &|c| {
            let (buf, st, ev) = (bufs.piece(c), states.piece(c), events.slot(c));
            ev.clear();
            for (o, (out, s)) in buf.iter_mut().zip(st.iter_mut()).enumerate() {
                let k = c * CHUNK + o;
                let (i, j) = (bonds_static.i[k] as usize, bonds_static.j[k] as usize);
                match bond::step_bond(
                    bonds_static,
                    k,
                    s,
                    kin.pos[i],
                    kin.pos[j],
                    kin.vel[i],
                    kin.vel[j],
                    kin.omega[i],
                    kin.omega[j],
                    kin.radius[i],
                    dt,
                    step,
                    bp,
                ) {
                    BondOutcome::Force(f) => *out = f,
                    BondOutcome::Inactive => *out = [0.0; 4],
                    BondOutcome::Broke {
                        sigma,
                        tau,
                        energy,
                        point,
                        normal,
                    } => {
                        *out = [0.0; 4];
                        let kind = match bond::classify(sigma, tau) {
                            CrackMode::Tensile => EventKind::Tensile,
                            CrackMode::Shear => EventKind::Shear,
                        };
                        ev.push(Event {
                            step,
                            kind,
                            x: point[0],
                            y: point[1],
                            energy,
                            i: kin.id[i].0,
                            j: Some(kin.id[j].0),
                            sigma,
                            tau,
                            angle: crack_angle(normal),
                        });
                    }
                }
            }
        });
        b.state = state;
        for ev in &self.chunk_events {
            self.broke += ev.len();
            self.events.extend_from_slice(ev);
        }
    }

    fn contact_pass(
        &mut self,
        kin: &Kin,
        bonds: Option<&Bonds>,
        contacts: &mut Contacts,
        cp: &ContactParams,
        dt: f64,
        step: u64,
    ) {
        let nchunks = contacts.len().div_ceil(CHUNK);
        self.chunk_events.resize_with(nchunks, Vec::new);
        self.chunk_faults.resize(nchunks, None);
        let (ci, cj, cbond) = (&contacts.i, &contacts.j, &contacts.bond);
        let order = &self.contact_order;
        let bufs = Pieces::new(&mut self.contact_buf, CHUNK);
        let hists = Pieces::new(&mut contacts.hist, CHUNK);
        let events = Pieces::new(&mut self.chunk_events[..nchunks], 1);
        let faults = Pieces::new(&mut self.chunk_faults[..nchunks], 1);
        let free = &self.contact_free;
        team::for_pieces(nchunks, &|c| {
            let (buf, hist, ev, fault) = (
                bufs.piece(c),
                hists.piece(c),
                events.slot(c),
                faults.slot(c),
            );
            ev.clear();
            *fault = None;
            // The pairs an intact bond holds come last and keep the zero force `set_contacts`
            // gave them.
            let piece_order = &order[c * CHUNK..c * CHUNK + free[c] as usize];
            // Inside the rigid casing no force matters.
            let casing = |i: usize, j: usize| kin.group[i] == CASING && kin.group[j] == CASING;
            for &o in piece_order {
                let o = o as usize;
                let k = c * CHUNK + o;
                debug_assert!(!held_by_bond(cbond, bonds, k), "held pair {k} visited");
                let (i, j) = (ci[k] as usize, cj[k] as usize);
                buf[o] = if casing(i, j) {
                    [0.0; 4]
                } else {
                    pair_contact(kin, i, j, &mut hist[o], cp, dt, step, ev, fault)
                };
            }
            if ev.len() > 1 {
                sort_by_pair(ev);
            }
        });
        for ev in &self.chunk_events[..nchunks] {
            self.events.extend_from_slice(ev);
        }
        if self.fault.is_none() {
            self.fault = self.chunk_faults[..nchunks]
                .iter()
                .flatten()
                .min_by_key(|f| f.pair)
                .map(|f| f.fault.clone());
        }
    }
}

/// Contact pair k is held by an intact bond (`bond` the contacts' bond column).
#[inline]
fn held_by_bond(bond: &[u32], bonds: Option<&Bonds>, k: usize) -> bool {
    let b = bond[k];
    b != NO_INDEX && bonds.is_some_and(|bs| bs.intact(b as usize))
}

/// A contact's fatal problem, with the pair's particle ids: of several in one step the pair
/// lowest in id order is reported, so the message does not depend on the order the kernel
/// visited the pairs in (which follows the neighbour list's history, different after a resume).
#[derive(Debug, Clone)]
struct PairFault {
    pair: (u32, u32),
    fault: ContactFault,
}

/// A contact the law cannot give a force for; the run stops on it (`integrate::Blowup::Overlap`).
/// Particles are named by id, walls by name; overlaps in m.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactFault {
    #[error("overlap {overlap:.3e} m between particles {a} and {b} exceeds {limit} of the smaller radius")]
    PairOverlap {
        a: u32,
        b: u32,
        overlap: f64,
        limit: f64,
    },
    #[error(
        "overlap {overlap:.3e} m between particles {a} and {b} is beyond the Hertz law's range"
    )]
    PairBeyondHertz { a: u32, b: u32, overlap: f64 },
    #[error("overlap {overlap:.3e} m of particle {particle} with wall '{wall}' exceeds {limit} of its radius")]
    WallOverlap {
        particle: u32,
        wall: &'static str,
        overlap: f64,
        limit: f64,
    },
    #[error("overlap of particle {particle} with wall '{wall}' is beyond the Hertz law's range")]
    WallBeyondHertz { particle: u32, wall: &'static str },
}

#[cold]
fn note_fault(
    fault: &mut Option<PairFault>,
    (a, b): (u32, u32),
    what: impl FnOnce() -> ContactFault,
) {
    let pair = (a.min(b), a.max(b));
    if fault.as_ref().is_none_or(|f| pair < f.pair) {
        *fault = Some(PairFault {
            pair,
            fault: what(),
        });
    }
}

/// The (rare) events of one piece in pair order, whatever order its pairs were visited in.
#[cold]
#[inline(never)]
fn sort_by_pair(ev: &mut [Event]) {
    ev.sort_by_key(|e| (e.i, e.j));
}

#[inline]
fn gather(acc: &mut [f64; 3], inc: &Incidence, buf: &[[f64; 4]], p: usize) {
    if inc.offset.is_empty() {
        return;
    }
    let (a, b) = (inc.offset[p] as usize, inc.offset[p + 1] as usize);
    for &e in &inc.entry[a..b] {
        let s = &buf[(e >> 1) as usize];
        if e & 1 == 0 {
            acc[0] += s[0];
            acc[1] += s[1];
            acc[2] += s[2];
        } else {
            acc[0] -= s[0];
            acc[1] -= s[1];
            acc[2] += s[3];
        }
    }
}

/// Close a slip episode: log it as one event with the energy it released.
#[inline]
fn end_slip(h: &mut ContactHistory, i: u32, j: Option<u32>, ev: &mut Vec<Event>) {
    if h.slip_start >= 0 {
        ev.push(Event {
            step: h.slip_start as u64,
            kind: EventKind::Slip,
            x: h.slip_x,
            y: h.slip_y,
            energy: h.slip_energy,
            i,
            j,
            sigma: 0.0,
            tau: 0.0,
            angle: 0.0,
        });
        h.slip_start = -1;
        h.slip_energy = 0.0;
    }
}

/// One unbonded particle pair: Hertz (or linear) normal force, Coulomb-capped shear spring with arm
/// r (eq 2.16), dashpots (eqs 2.23-2.24). Returns force on i and torques on i and j.
#[allow(clippy::too_many_arguments)]
#[inline]
fn pair_contact(
    kin: &Kin,
    i: usize,
    j: usize,
    h: &mut ContactHistory,
    cp: &ContactParams,
    dt: f64,
    step: u64,
    ev: &mut Vec<Event>,
    fault: &mut Option<PairFault>,
) -> [f64; 4] {
    let (xi, xj) = (kin.pos[i], kin.pos[j]);
    let (ri, rj) = (kin.radius[i], kin.radius[j]);
    let dx = xj[0] - xi[0];
    let dy = xj[1] - xi[1];
    let d2 = dx * dx + dy * dy;
    let reach = ri + rj;
    if d2 >= reach * reach {
        if h.fn_ > 0.0 || h.fs != 0.0 || h.slip_start >= 0 {
            end_slip(h, kin.id[i].0, Some(kin.id[j].0), ev);
            *h = ContactHistory {
                cohesive: h.cohesive,
                ..ContactHistory::NEW
            };
        }
        return match (h.cohesive, cp.cohesion) {
            (true, Some(c)) => sand_tension(kin, i, j, h, &c, cp.damping, [dx, dy], step, ev),
            _ => [0.0; 4],
        };
    }
    if cp.cohesion.is_some() {
        // Touching: the sand spring forms (again); compression is the contact's.
        h.cohesive = true;
        if h.fn_ < 0.0 {
            h.fn_ = 0.0;
        }
    }
    let dist = d2.sqrt();
    let overlap = reach - dist;
    let n = [dx / dist, dy / dist];
    let t = [-n[1], n[0]];
    let (law, s_ratio) = cp.pair_law(ri, rj);
    if overlap > cp.max_overlap * ri.min(rj) {
        note_fault(fault, (kin.id[i].0, kin.id[j].0), || {
            ContactFault::PairOverlap {
                a: kin.id[i].0,
                b: kin.id[j].0,
                overlap,
                limit: cp.max_overlap,
            }
        });
    }
    let fe = match law.force(overlap, h.fn_) {
        Some(f) => f,
        None => {
            note_fault(fault, (kin.id[i].0, kin.id[j].0), || {
                ContactFault::PairBeyondHertz {
                    a: kin.id[i].0,
                    b: kin.id[j].0,
                    overlap,
                }
            });
            0.0
        }
    };
    let kn = if overlap > 0.0 { fe / overlap } else { 0.0 };
    let ks = s_ratio * kn;
    let dv = [kin.vel[j][0] - kin.vel[i][0], kin.vel[j][1] - kin.vel[i][1]];
    let vn = dv[0] * n[0] + dv[1] * n[1];
    let vt = dv[0] * t[0] + dv[1] * t[1] - (ri * kin.omega[i] + rj * kin.omega[j]);
    let fs_trial = h.fs + ks * vt * dt;
    let fs = if cp.friction > 0.0 {
        let (fs, released) = coulomb(fs_trial, fe, cp.friction, ks);
        if released > 0.0 {
            if h.slip_start < 0 {
                h.slip_start = step as i64;
                let s = ri * dist / reach;
                h.slip_x = xi[0] + n[0] * s;
                h.slip_y = xi[1] + n[1] * s;
                h.slip_energy = 0.0;
            }
            h.slip_energy += released;
        } else {
            end_slip(h, kin.id[i].0, Some(kin.id[j].0), ev);
        }
        fs
    } else {
        0.0
    };
    h.fn_ = fe;
    h.fs = fs;
    h.kn = kn;
    let mij = 2.0 * kin.mass[i] * kin.mass[j] / (kin.mass[i] + kin.mass[j]);
    let cn = cp.damping * 2.0 * (mij * kn).sqrt();
    let fnt = (fe - cn * vn).max(0.0);
    let fst = if cp.friction > 0.0 {
        fs + cn * s_ratio.sqrt() * vt
    } else {
        0.0
    };
    let f = [-fnt * n[0] + fst * t[0], -fnt * n[1] + fst * t[1]];
    [f[0], f[1], ri * fst, rj * fst]
}

/// A separated pair held by its sand spring (eq 6.1): tension ka (L - ri - rj) plus the critical
/// dashpot of eq 6.3 on the normal velocity, never pushing the pair apart; past eps_max the spring
/// breaks (a tensile crack, eq 6.5 stress, energy f^2 / (2 ka)). `h.fn_` holds minus the spring
/// force while it stretches.
#[allow(clippy::too_many_arguments)]
#[inline]
fn sand_tension(
    kin: &Kin,
    i: usize,
    j: usize,
    h: &mut ContactHistory,
    c: &Cohesion,
    damping: f64,
    d: [f64; 2],
    step: u64,
    ev: &mut Vec<Event>,
) -> [f64; 4] {
    let (ri, rj) = (kin.radius[i], kin.radius[j]);
    let reach = ri + rj;
    let dist = (d[0] * d[0] + d[1] * d[1]).sqrt();
    let n = [d[0] / dist, d[1] / dist];
    let stretch = dist - reach;
    let fa = c.stiffness * stretch;
    if stretch >= c.max_strain * reach {
        h.cohesive = false;
        h.fn_ = 0.0;
        let diameter = 4.0 * ri * rj / reach;
        let s = ri * dist / reach;
        ev.push(Event {
            step,
            kind: EventKind::Tensile,
            x: kin.pos[i][0] + n[0] * s,
            y: kin.pos[i][1] + n[1] * s,
            energy: 0.5 * fa * fa / c.stiffness,
            i: kin.id[i].0,
            j: Some(kin.id[j].0),
            sigma: -fa / diameter,
            tau: 0.0,
            angle: crack_angle(n),
        });
        return [0.0; 4];
    }
    h.fn_ = -fa;
    let dv = [kin.vel[j][0] - kin.vel[i][0], kin.vel[j][1] - kin.vel[i][1]];
    let vn = dv[0] * n[0] + dv[1] * n[1];
    let mij = 2.0 * kin.mass[i] * kin.mass[j] / (kin.mass[i] + kin.mass[j]);
    let ca = damping * 2.0 * (mij * c.stiffness).sqrt();
    let pull = (fa + ca * vn).max(0.0);
    [pull * n[0], pull * n[1], 0.0, 0.0]
}

/// Particle-wall contacts (eqs 2.19-2.20 for Hertz), serially: walls touch few particles.
/// Appends (particle, [fx, fy, torque]) to `out` and sets each wall's reaction.
#[allow(clippy::too_many_arguments)]
fn wall_pass(
    kin: &Kin,
    walls: &mut Walls,
    cp: &ContactParams,
    dt: f64,
    step: u64,
    events: &mut Vec<Event>,
    fault: &mut Option<ContactFault>,
    out: &mut Vec<(usize, [f64; 3])>,
) {
    let compliance = walls.compliance;
    for w in walls.list.iter_mut() {
        w.force = [0.0; 2];
        w.elastic_force = [0.0; 2];
        let nw = w.normal;
        let tw = [-nw[1], nw[0]];
        for (c, h) in w.cand.iter().zip(w.hist.iter_mut()) {
            let p = *c as usize;
            let x = kin.pos[p];
            let r = kin.radius[p];
            let rel = [x[0] - w.point[0], x[1] - w.point[1]];
            let dn = rel[0] * nw[0] + rel[1] * nw[1];
            let st = rel[0] * tw[0] + rel[1] * tw[1];
            let overlap = r - dn;
            if overlap <= 0.0 || st < w.extent[0] || st > w.extent[1] {
                if h.fn_ != 0.0 || h.fs != 0.0 || h.slip_start >= 0 {
                    end_slip(h, kin.id[p].0, None, events);
                    *h = ContactHistory::NEW;
                }
                continue;
            }
            if overlap > cp.max_overlap * r {
                fault.get_or_insert(ContactFault::WallOverlap {
                    particle: kin.id[p].0,
                    wall: w.name,
                    overlap,
                    limit: cp.max_overlap,
                });
            }
            let (law, s_ratio) = cp.wall_law(compliance, r);
            let fe = law.force(overlap, h.fn_).unwrap_or_else(|| {
                fault.get_or_insert(ContactFault::WallBeyondHertz {
                    particle: kin.id[p].0,
                    wall: w.name,
                });
                0.0
            });
            let kn = fe / overlap;
            let dv = [kin.vel[p][0] - w.velocity[0], kin.vel[p][1] - w.velocity[1]];
            let vn = dv[0] * nw[0] + dv[1] * nw[1];
            let m = kin.mass[p];
            // A rigid wall has infinite mass: m_ij = 2 m (limit of eq 2.8).
            let cn = cp.damping * 2.0 * (2.0 * m * kn).sqrt();
            let fnt = (fe - cn * vn).max(0.0);
            let mut fst = 0.0;
            if w.friction > 0.0 {
                let ks = s_ratio * kn;
                let vt = dv[0] * tw[0] + dv[1] * tw[1] - kin.omega[p] * r;
                let (fs, released) = coulomb(h.fs + ks * vt * dt, fe, w.friction, ks);
                if released > 0.0 {
                    if h.slip_start < 0 {
                        h.slip_start = step as i64;
                        h.slip_x = x[0] - nw[0] * r;
                        h.slip_y = x[1] - nw[1] * r;
                        h.slip_energy = 0.0;
                    }
                    h.slip_energy += released;
                } else {
                    end_slip(h, kin.id[p].0, None, events);
                }
                h.fs = fs;
                fst = fs + cn * s_ratio.sqrt() * vt;
            }
            h.fn_ = fe;
            h.kn = kn;
            // Normal pushes into the specimen; friction opposes the particle's sliding.
            let f = [fnt * nw[0] - fst * tw[0], fnt * nw[1] - fst * tw[1]];
            w.force[0] -= f[0];
            w.force[1] -= f[1];
            w.elastic_force[0] -= fe * nw[0] - h.fs * tw[0];
            w.elastic_force[1] -= fe * nw[1] - h.fs * tw[1];
            out.push((p, [f[0], f[1], r * fst]));
        }
    }
}
