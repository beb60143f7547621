//! Advancing-front fill (thesis 2.4.1, fig 2.7 d): each new particle is put tangent to two
//! particles already laid at the lowest open pocket, so the assembly grows upward as a compact
//! front. A drawn radius too large for a pocket goes on to the next pocket; after refusing a few
//! radii a pocket takes the largest particle that fits (three contacts). Filling stops when no
//! pocket can take a particle of radius rmin.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

use super::assembly::{Assembly, Hit};
use super::geom::{apollonius, dist, Tangent, Vec2};
use super::Draw;

/// A place where a new particle can rest: against particle `a` and against `b`, on `side` of the
/// construction. Ordered lowest first (then leftmost, then by indices) for the front.
#[derive(Clone, Copy, Debug)]
struct Pocket {
    /// Fill order class: 0 against the particle being repaired, 1 against other particles of the
    /// focus, 2 the rest.
    rank: u8,
    /// Fill order within a rank, lowest first: the height for `Order::Deposition`, a random
    /// number for `Order::Random`, the distance from the growth origin for `Order::Radial`.
    prio: f64,
    /// Centre of the smallest particle that fits [m].
    key: Vec2,
    a: u32,
    b: Hit,
    side: i8,
    /// Times a drawn radius was too large for this pocket.
    deferred: u8,
}

impl Pocket {
    fn b_code(&self) -> u64 {
        match self.b {
            Hit::Particle(k) => k as u64,
            Hit::Wall(w) => (1u64 << 40) + w as u64,
        }
    }
}

impl PartialEq for Pocket {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Pocket {}
impl PartialOrd for Pocket {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Pocket {
    /// Reversed so that `BinaryHeap` (a max-heap) pops the lowest pocket first.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .rank
            .cmp(&self.rank)
            .then(other.prio.total_cmp(&self.prio))
            .then(other.key[1].total_cmp(&self.key[1]))
            .then(other.key[0].total_cmp(&self.key[0]))
            .then(other.a.cmp(&self.a))
            .then(other.b_code().cmp(&self.b_code()))
            .then(other.side.cmp(&self.side))
    }
}

/// Which open pocket the fill takes next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// The lowest (then leftmost): sequential deposition, which leaves a vertical fabric.
    Deposition,
    /// A random one: the front advances everywhere at once, with no preferred direction.
    Random,
    /// The one nearest the growth origin: a closed front growing outward.
    Radial,
}

/// The open pockets of the front.
pub(crate) struct Front {
    heap: BinaryHeap<Pocket>,
    order: Order,
    /// Growth origin of `Order::Radial` [m].
    origin: Vec2,
    /// Priorities of `Order::Random`.
    rng: ChaCha8Rng,
    /// Particle whose pockets are filled first (contact repair), if any.
    target: Option<u32>,
    /// Particles whose pockets are filled next (contact repair), sorted.
    focus: Vec<u32>,
    /// Drawn radii a pocket may refuse before it takes the largest particle that fits.
    deferrals: u8,
}

impl Front {
    pub(crate) fn new(order: Order, origin: Vec2, seed: u64) -> Self {
        Front {
            heap: BinaryHeap::new(),
            order,
            origin,
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_f20a7),
            target: None,
            focus: Vec::new(),
            deferrals: DEFERRALS_BEFORE_SHRINK,
        }
    }

    /// A front that fills the lowest pocket first.
    pub(crate) fn deposition() -> Self {
        Front::new(Order::Deposition, [0.0, 0.0], 0)
    }

    /// A front that fills the pockets against `target` first, then those against the particles
    /// `focus`, then all others. A drawn radius too large for a pocket is shrunk at once, so that
    /// the order holds.
    pub(crate) fn focused(target: Option<u32>, mut focus: Vec<u32>) -> Self {
        focus.sort_unstable();
        Front {
            heap: BinaryHeap::new(),
            order: Order::Deposition,
            origin: [0.0, 0.0],
            rng: ChaCha8Rng::seed_from_u64(0),
            target,
            focus,
            deferrals: 0,
        }
    }

    fn prio(&mut self, p: Vec2) -> f64 {
        match self.order {
            Order::Deposition => p[1],
            Order::Random => (self.rng.next_u64() >> 11) as f64,
            Order::Radial => {
                let d = [p[0] - self.origin[0], p[1] - self.origin[1]];
                d[0] * d[0] + d[1] * d[1]
            }
        }
    }

    fn rank(&self, a: u32, b: Hit) -> u8 {
        let is = |k: u32| -> bool { Some(k) == self.target };
        let b_particle = match b {
            Hit::Particle(k) => Some(k),
            Hit::Wall(_) => None,
        };
        if is(a) || b_particle.is_some_and(is) {
            0
        } else if self.focus.binary_search(&a).is_ok()
            || b_particle.is_some_and(|k| self.focus.binary_search(&k).is_ok())
        {
            1
        } else {
            2
        }
    }
}

/// Smallest radius that can touch both `a` and `b` (half their clearance, at least rmin).
fn pocket_r0(asm: &Assembly, a: u32, other: &Tangent) -> f64 {
    let g = other.gap(asm.pos[a as usize], asm.rad[a as usize]);
    asm.rmin.max(0.5 * g)
}

/// Centre of a disc of radius `r` in the pocket (a, other, side).
#[inline]
fn pocket_centre(asm: &Assembly, a: u32, other: &Tangent, side: i8, r: f64) -> Option<Vec2> {
    other.tangent_with(asm.pos[a as usize], asm.rad[a as usize], r, side as f64)
}

/// Opens the pockets between particle `n` and its neighbours (and nearby walls). With
/// `older_only`, only neighbours with a smaller index are paired, so that a batch of particles
/// laid together opens each pocket once.
pub(crate) fn open_pockets(asm: &Assembly, front: &mut Front, n: u32, older_only: bool) {
    let pn = asm.pos[n as usize];
    let rn = asm.rad[n as usize];
    let mut partners: Vec<u32> = Vec::new();
    let reach = rn + asm.r_big + 2.0 * asm.rmax;
    asm.near(pn, reach, |k| {
        if k == n || (older_only && k > n) {
            return;
        }
        if dist(pn, asm.pos[k as usize]) - rn - asm.rad[k as usize] <= 2.0 * asm.rmax {
            partners.push(k);
        }
    });
    // Index order: the pockets (and the random fill's priorities) do not depend on the grid.
    partners.sort_unstable();
    for b in partners.into_iter().map(Hit::Particle) {
        let other = asm.tangent_of(b);
        let r0 = pocket_r0(asm, n, &other);
        if r0 > asm.rmax {
            continue;
        }
        for side in [1i8, -1] {
            let Some(p) = pocket_centre(asm, n, &other, side, r0) else {
                continue;
            };
            // A pocket blocked for its smallest particle is closed for good: particles are
            // only ever added around it.
            if asm.tightest(p, r0, &[Hit::Particle(n), b]).0 < -asm.place_tol {
                continue;
            }
            // The notches between boundary particles and the specimen edge stay empty: a
            // particle there could only ever touch the two above it.
            if let Hit::Particle(k) = b {
                let fixed = asm.group[n as usize] != 0 && asm.group[k as usize] != 0;
                if fixed && asm.depth(p) < asm.depth(pn).min(asm.depth(asm.pos[k as usize])) {
                    continue;
                }
            }
            let rank = front.rank(n, b);
            let prio = front.prio(p);
            front.heap.push(Pocket {
                rank,
                prio,
                key: p,
                a: n,
                b,
                side,
                deferred: 0,
            });
        }
    }
}

/// How many drawn radii a pocket may refuse as too large before it takes the largest particle that
/// fits. Refusing first keeps the radius distribution close to the drawn uniform one (a large
/// particle goes on to the next pocket it fits); shrinking afterwards bounds the work and closes
/// small pockets with a particle touching three neighbours. With 8 the 100 x 200 mm, r 0.5-1.0 mm
/// specimen gets about 9,300 particles, as in the thesis.
const DEFERRALS_BEFORE_SHRINK: u8 = 8;

/// Outcome of offering a drawn radius to a pocket.
enum Settle {
    /// Put the particle here: centre [m], radius [m].
    Placed(Vec2, f64),
    /// The drawn radius does not fit, a smaller one would.
    TooBig,
    /// Not even the pocket's smallest particle fits, now or later.
    Dead,
}

/// Offers a particle of radius `r` to `pocket`.
///
/// The radius is first raised to the pocket's smallest useful size if needed (a wide pocket needs
/// a particle at least half its gap). If the particle would hit a third object it is refused
/// (`TooBig`) or, with `shrink`, shrunk - moving deeper into the pocket - until it just touches
/// that object: the thesis's "radius modified" with three contacts.
fn settle(asm: &Assembly, pocket: &Pocket, r: f64, shrink: bool) -> Settle {
    let a = pocket.a;
    // Pockets outlive particles removed during contact repair.
    if !asm.alive[a as usize] || matches!(pocket.b, Hit::Particle(k) if !asm.alive[k as usize]) {
        return Settle::Dead;
    }
    let other = asm.tangent_of(pocket.b);
    let r0 = pocket_r0(asm, a, &other);
    if r0 > asm.rmax {
        return Settle::Dead;
    }
    let skip = [Hit::Particle(a), pocket.b];
    let fits = |rr: f64| -> Option<Vec2> {
        let p = pocket_centre(asm, a, &other, pocket.side, rr)?;
        (asm.tightest(p, rr, &skip).0 >= -asm.place_tol).then_some(p)
    };
    let rc = r.clamp(r0, asm.rmax);
    if let Some(p) = fits(rc) {
        return Settle::Placed(p, rc);
    }
    if rc == r0 || fits(r0).is_none() {
        return Settle::Dead;
    }
    if !shrink {
        return Settle::TooBig;
    }
    match shrink_to_fit(asm, pocket, &other, r0, rc) {
        Some((p, rr)) => Settle::Placed(p, rr),
        // The smallest particle fits, so fall back to it if the shrinking did not converge.
        None => fits(r0).map_or(Settle::Dead, |p| Settle::Placed(p, r0)),
    }
}

/// Largest radius in [r0, rc) whose particle fits in the pocket, found by shrinking until the
/// particle just touches the object it would hit (problem of Apollonius), repeated while another
/// object is hit.
fn shrink_to_fit(
    asm: &Assembly,
    pocket: &Pocket,
    other: &Tangent,
    r0: f64,
    start: f64,
) -> Option<(Vec2, f64)> {
    let a = pocket.a;
    let skip = [Hit::Particle(a), pocket.b];
    let mut rc = start;
    let mut last: Option<Hit> = None;
    for _ in 0..32 {
        let p = pocket_centre(asm, a, other, pocket.side, rc)?;
        let (gap, hit) = asm.tightest(p, rc, &skip);
        if gap >= -asm.place_tol {
            return Some((p, rc));
        }
        let hit = hit?;
        let obstacle = asm.tangent_of(hit);
        let mut best: Option<f64> = None;
        for (q, rq) in apollonius(asm.pos[a as usize], asm.rad[a as usize], other, &obstacle)
            .into_iter()
            .flatten()
        {
            if rq >= rc || rq < r0 * (1.0 - 1e-12) {
                continue;
            }
            // Only solutions on this pocket's side count.
            let on_branch = pocket_centre(asm, a, other, pocket.side, rq)
                .is_some_and(|c| dist(c, q) <= 1e-7 * rq);
            if on_branch && best.is_none_or(|b| rq > b) {
                best = Some(rq);
            }
        }
        let mut next = match best {
            Some(v) => v,
            // Rounding can leave the same obstacle a hair inside: back off by the overlap.
            None if last == Some(hit) && -gap < 1e-6 * rc => rc + 2.0 * gap,
            None => return None,
        };
        if last == Some(hit) && next >= rc + gap {
            next = rc + 2.0 * gap;
        }
        if next < r0 {
            if next >= r0 * (1.0 - 1e-12) {
                next = r0;
            } else {
                return None;
            }
        }
        rc = next;
        last = Some(hit);
    }
    None
}

/// Fills the open pockets until none can take a particle of radius rmin, calling `report` with
/// the particle count every 1024 particles. Returns the particles added.
pub(crate) fn fill(
    asm: &mut Assembly,
    front: &mut Front,
    draw: &mut Draw,
    report: &dyn Fn(usize),
) -> Vec<u32> {
    let mut added = Vec::new();
    let mut stash: Vec<Pocket> = Vec::new();
    'grow: while !front.heap.is_empty() {
        // One fresh radius per particle laid; dead pockets met on the way are simply dropped.
        let r = draw.radius();
        while let Some(mut pocket) = front.heap.pop() {
            match settle(asm, &pocket, r, pocket.deferred >= front.deferrals) {
                Settle::Placed(p, rr) => {
                    let n = asm.add(p, rr, 0);
                    open_pockets(asm, front, n, false);
                    added.push(n);
                    if asm.len().is_multiple_of(1024) {
                        report(asm.len());
                    }
                    front.heap.extend(stash.drain(..));
                    continue 'grow;
                }
                Settle::TooBig => {
                    pocket.deferred += 1;
                    stash.push(pocket);
                }
                Settle::Dead => {}
            }
        }
        front.heap.extend(stash.drain(..));
    }
    added
}
