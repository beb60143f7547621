//! Contact repair after the fill (thesis 2.4.1: "when the number of contact points for each
//! particle is less than three, the radius of the particle is modified and/or the position of the
//! particle changed so that the number of contact points become at least three").
//!
//! A move puts one interior particle tangent to three neighbours, with a radius in [rmin, rmax],
//! clear of everything else. Candidates are the deficient particle itself and the interior
//! particles next to it (which can be brought over to touch it, the only way to help a boundary
//! or lining particle, which stays where it was laid). A move is taken only if it lowers the total
//! contact shortfall, sum over particles of max(0, 3 - contacts); the best such move wins (largest
//! gain, then smallest change). Holes a move opens are refilled and the repair repeated.

use super::assembly::{Assembly, Hit};
use super::fill::{self, Front};
use super::geom::{apollonius, dist, Tangent, Vec2};
use super::Draw;

/// Contacts every particle must have.
const MIN_CONTACTS: u32 = 3;

/// Refill / repair rounds before giving up on the last few particles.
const MAX_ROUNDS: usize = 16;

/// Weight of a missing contact on a particle that cannot move (boundary row, lining ring) against
/// one on an interior particle: passing the shortfall from a fixed particle on to a movable one is
/// progress, since the movable one can then be repaired in turn.
const FIXED_WEIGHT: i64 = 4;

fn shortfall(asm: &Assembly, i: u32, c: u32) -> i64 {
    let w = if asm.group[i as usize] == 0 {
        1
    } else {
        FIXED_WEIGHT
    };
    w * MIN_CONTACTS.saturating_sub(c) as i64
}

/// A candidate new centre and radius for particle `m`.
#[derive(Clone, Copy, Debug)]
struct Move {
    m: u32,
    p: Vec2,
    r: f64,
    gain: i64,
    change: f64,
}

struct Repair {
    count: Vec<u32>,
    scratch: Vec<u32>,
}

impl Repair {
    fn new(asm: &Assembly) -> Self {
        Repair {
            count: (0..asm.len() as u32)
                .map(|i| asm.contact_count(i))
                .collect(),
            scratch: Vec::new(),
        }
    }

    /// Particles whose clearance to particle `i` is below `gap` [m], in index order.
    fn neighbours_within(asm: &Assembly, i: u32, gap: f64) -> Vec<u32> {
        let p = asm.pos[i as usize];
        let r = asm.rad[i as usize];
        let mut out = Vec::new();
        asm.near(p, r + asm.r_big + gap, |k| {
            if k != i && dist(p, asm.pos[k as usize]) - r - asm.rad[k as usize] < gap {
                out.push(k);
            }
        });
        out.sort_unstable();
        out
    }

    /// Scores putting particle `m` at (`p`, `r`): `None` if invalid, else the change in total
    /// shortfall (negative is better).
    fn score(&mut self, asm: &Assembly, m: u32, p: Vec2, r: f64) -> Option<i64> {
        if !(r >= asm.rmin && r <= asm.rmax) {
            return None;
        }
        if asm.tightest(p, r, &[Hit::Particle(m)]).0 < -asm.place_tol {
            return None;
        }
        // New contacts of m at the trial place.
        let mut new_c: Vec<u32> = Vec::new();
        asm.near(p, r + asm.r_big + asm.touch_gap, |k| {
            if k != m && dist(p, asm.pos[k as usize]) - asm.rad[k as usize] - r < asm.touch_gap {
                new_c.push(k);
            }
        });
        new_c.sort_unstable();
        asm.contacts(m, &mut self.scratch);
        let old_c = &self.scratch;
        let mut delta =
            shortfall(asm, m, new_c.len() as u32) - shortfall(asm, m, self.count[m as usize]);
        for &k in old_c {
            if new_c.binary_search(&k).is_err() {
                let c = self.count[k as usize];
                delta += shortfall(asm, k, c - 1) - shortfall(asm, k, c);
            }
        }
        for &k in &new_c {
            if old_c.binary_search(&k).is_err() {
                let c = self.count[k as usize];
                delta += shortfall(asm, k, c + 1) - shortfall(asm, k, c);
            }
        }
        Some(delta)
    }

    /// Tries every placement of `m` tangent to three of `partners` (each triple containing all of
    /// `must`), keeping the best improving one in `best`.
    fn try_moves(
        &mut self,
        asm: &Assembly,
        m: u32,
        partners: &[u32],
        must: &[u32],
        best: &mut Option<Move>,
    ) {
        let n = partners.len();
        let pm = asm.pos[m as usize];
        let rm = asm.rad[m as usize];
        let tangent = |k: u32| Tangent::particle(asm.pos[k as usize], asm.rad[k as usize]);
        for i in 0..n {
            for j in i + 1..n {
                for k in j + 1..n {
                    let t = [partners[i], partners[j], partners[k]];
                    if !must.iter().all(|x| t.contains(x)) {
                        continue;
                    }
                    let base = t[0] as usize;
                    for (p, r) in
                        apollonius(asm.pos[base], asm.rad[base], &tangent(t[1]), &tangent(t[2]))
                            .into_iter()
                            .flatten()
                    {
                        let Some(gain) = self.score(asm, m, p, r) else {
                            continue;
                        };
                        if gain >= 0 {
                            continue;
                        }
                        let change = dist(p, pm) + (r - rm).abs();
                        let better = match best {
                            None => true,
                            Some(b) => gain < b.gain || (gain == b.gain && change < b.change),
                        };
                        if better {
                            *best = Some(Move {
                                m,
                                p,
                                r,
                                gain,
                                change,
                            });
                        }
                    }
                }
            }
        }
    }

    /// Best improving move that helps the deficient particle `x`.
    fn best_move_for(&mut self, asm: &Assembly, x: u32) -> Option<Move> {
        let reach = std::env::var("REACH")
            .ok()
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(1.0)
            * asm.rmax;
        let mut best: Option<Move> = None;
        // Move x itself, to three of its near neighbours.
        if asm.group[x as usize] == 0 {
            let partners = Self::neighbours_within(asm, x, reach);
            self.try_moves(asm, x, &partners, &[], &mut best);
        }
        // Bring an interior neighbour q over so that it touches x.
        for q in Self::neighbours_within(asm, x, reach) {
            if asm.group[q as usize] != 0 {
                continue;
            }
            let mut partners = Self::neighbours_within(asm, q, reach);
            if partners.binary_search(&x).is_err() {
                continue;
            }
            partners.retain(|&k| k != q);
            self.try_moves(asm, q, &partners, &[x], &mut best);
        }
        best
    }

    /// Applies a move and updates contact counts.
    fn apply(&mut self, asm: &mut Assembly, mv: &Move) {
        let mut old_c = Vec::new();
        asm.contacts(mv.m, &mut old_c);
        asm.relocate(mv.m, mv.p, mv.r);
        let mut new_c = Vec::new();
        asm.contacts(mv.m, &mut new_c);
        for &k in old_c.iter().chain(new_c.iter()) {
            self.count[k as usize] = asm.contact_count(k);
        }
        self.count[mv.m as usize] = new_c.len() as u32;
    }
}

/// Repairs particles with fewer than three contacts; refills any hole the moves open. Particles
/// that cannot be repaired are left as they are (the packing's `min_coordination` shows it).
pub(crate) fn ensure_three_contacts(asm: &mut Assembly, front: &mut Front, draw: &mut Draw) {
    for _ in 0..MAX_ROUNDS {
        let mut rep = Repair::new(asm);
        let mut moved: Vec<(u32, Vec2)> = Vec::new();
        loop {
            let mut progress = false;
            for x in 0..asm.len() as u32 {
                if rep.count[x as usize] >= MIN_CONTACTS {
                    continue;
                }
                if let Some(mv) = rep.best_move_for(asm, x) {
                    moved.push((mv.m, asm.pos[mv.m as usize]));
                    rep.apply(asm, &mv);
                    progress = true;
                }
            }
            if !progress {
                break;
            }
        }
        if moved.is_empty() {
            return;
        }
        // Reopen pockets around the old and new places of moved particles.
        let before = asm.len();
        let reach = 2.0 * asm.r_big + 2.0 * asm.rmax;
        let mut touched: Vec<u32> = Vec::new();
        for &(m, old) in &moved {
            for c in [old, asm.pos[m as usize]] {
                asm.near(c, reach, |k| touched.push(k));
            }
        }
        touched.sort_unstable();
        touched.dedup();
        for k in touched {
            fill::open_pockets(asm, front, k, false);
        }
        let added = fill::fill(asm, front, draw);
        debug_assert_eq!(asm.len(), before + added);
        if added == 0 && Repair::new(asm).count.iter().all(|&c| c >= MIN_CONTACTS) {
            return;
        }
    }
}
