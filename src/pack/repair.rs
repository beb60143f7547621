//! Contact repair after the fill (thesis 2.4.1: "when the number of contact points for each
//! particle is less than three, the radius of the particle is modified and/or the position of the
//! particle changed so that the number of contact points become at least three").
//!
//! Remedies, tried in this order for every particle left with fewer than three contacts:
//!
//! * **move**: put one interior particle - the deficient one or a neighbour brought over to touch
//!   it - tangent to three neighbours, with a radius in [rmin, rmax], clear of everything else;
//! * **re-pack**: take out the interior particles around the deficient one, fill the hole again
//!   (pockets against the deficient particle first, then against the fixed particles around,
//!   each particle shrunk to fit where its drawn radius is too large) and repair the newcomers by
//!   moves; the hole size cycles between attempts and every attempt draws fresh radii;
//! * **re-lay** (boundary particles only): lay the stretch of boundary row around the deficient
//!   particle afresh with new radii, between the same anchors, then re-pack against it. Two
//!   small boundary particles side by side can share a notch that holds only one interior
//!   particle; no interior arrangement helps them.
//!
//! A re-pack or re-lay is kept only if it lowers the contact shortfall around it, the sum over
//! particles of max(0, 3 - contacts), else undone; a move must lower it too. A missing contact on
//! a boundary or lining particle (which stays where it was laid) weighs more than one on an
//! interior particle: handing the shortfall from a fixed particle to a movable one is progress,
//! since the movable one can be repaired in turn. After each round the whole specimen is checked
//! again for holes that take a particle of radius rmin.

use super::assembly::{Assembly, Hit};
use super::boundary;
use super::fill::{self, Front};
use super::geom::{apollonius, dist, Tangent, Vec2};
use super::Draw;

/// Contacts every particle must have.
const MIN_CONTACTS: u32 = 3;

/// Weight of a missing contact on a fixed (boundary, lining) particle against one on an interior
/// particle.
const FIXED_WEIGHT: i64 = 4;

/// Repair rounds (moves, re-packs, completeness fill) before giving up on the last few particles.
const MAX_ROUNDS: usize = 12;

/// Re-pack attempts per deficient particle and round; attempt k clears a hole of radius
/// (2 + k mod 4) rmax around it, each time with fresh radii.
const REPACK_ATTEMPTS: usize = 24;

/// Attempts at laying the boundary row afresh around a boundary particle.
const RELAY_ATTEMPTS: usize = 12;

/// Weighted shortfall of particle `i` with `c` contacts.
fn shortfall(asm: &Assembly, i: u32, c: u32) -> i64 {
    let w = if asm.group[i as usize] == 0 {
        1
    } else {
        FIXED_WEIGHT
    };
    w * MIN_CONTACTS.saturating_sub(c) as i64
}

/// Alive particles with centres within `reach` of `c`, in index order.
fn particles_near(asm: &Assembly, c: Vec2, reach: f64) -> Vec<u32> {
    let mut out = Vec::new();
    asm.near(c, reach, |k| {
        if dist(c, asm.pos[k as usize]) <= reach {
            out.push(k);
        }
    });
    out.sort_unstable();
    out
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

/// One change to the assembly, recorded so that a failed re-pack can be undone.
enum Change {
    Moved { i: u32, p: Vec2, r: f64 },
    Added(u32),
    Removed(u32),
}

/// Undoes `journal` (newest first).
fn undo(asm: &mut Assembly, journal: Vec<Change>) {
    for ch in journal.into_iter().rev() {
        match ch {
            Change::Moved { i, p, r } => asm.relocate(i, p, r),
            Change::Added(i) => asm.remove(i),
            Change::Removed(i) => asm.restore(i),
        }
    }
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

/// Change in weighted shortfall if particle `m` were put at (`p`, `r`); `None` if that place is
/// not admissible.
fn score(asm: &Assembly, m: u32, p: Vec2, r: f64, old_c: &[u32]) -> Option<i64> {
    if !(r >= asm.rmin && r <= asm.rmax) {
        return None;
    }
    if asm.tightest(p, r, &[Hit::Particle(m)]).0 < -asm.place_tol {
        return None;
    }
    let mut new_c: Vec<u32> = Vec::new();
    asm.near(p, r + asm.r_big + asm.touch_gap, |k| {
        if k != m && dist(p, asm.pos[k as usize]) - asm.rad[k as usize] - r < asm.touch_gap {
            new_c.push(k);
        }
    });
    new_c.sort_unstable();
    let mut delta = shortfall(asm, m, new_c.len() as u32) - shortfall(asm, m, old_c.len() as u32);
    for &k in old_c {
        if new_c.binary_search(&k).is_err() {
            let c = asm.contact_count(k);
            delta += shortfall(asm, k, c - 1) - shortfall(asm, k, c);
        }
    }
    for &k in &new_c {
        if old_c.binary_search(&k).is_err() {
            let c = asm.contact_count(k);
            delta += shortfall(asm, k, c + 1) - shortfall(asm, k, c);
        }
    }
    Some(delta)
}

/// Best improving placement of `m` tangent to three of `partners` (each triple containing all
/// of `must`), folded into `best`.
fn try_moves(asm: &Assembly, m: u32, partners: &[u32], must: &[u32], best: &mut Option<Move>) {
    let n = partners.len();
    let pm = asm.pos[m as usize];
    let rm = asm.rad[m as usize];
    let mut old_c = Vec::new();
    asm.contacts(m, &mut old_c);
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
                    let Some(gain) = score(asm, m, p, r, &old_c) else {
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

/// Best improving move that helps the deficient particle `x`: move x itself to three of its
/// near neighbours, or bring an interior neighbour over so that it touches x.
fn best_move_for(asm: &Assembly, x: u32) -> Option<Move> {
    let reach = asm.rmax;
    let mut best: Option<Move> = None;
    let near_x = neighbours_within(asm, x, reach);
    if asm.group[x as usize] == 0 {
        try_moves(asm, x, &near_x, &[], &mut best);
    }
    for &q in &near_x {
        if asm.group[q as usize] != 0 {
            continue;
        }
        let partners = neighbours_within(asm, q, reach);
        try_moves(asm, q, &partners, &[x], &mut best);
    }
    best
}

/// Repairs by moves the deficient particles among `candidates` (and any the moves leave
/// deficient nearby) until no move helps. Returns whether anything moved.
fn repair_by_moves(asm: &mut Assembly, candidates: &[u32], journal: &mut Vec<Change>) -> bool {
    let mut todo: Vec<u32> = candidates.to_vec();
    let mut any = false;
    loop {
        let mut progress = false;
        let mut next: Vec<u32> = Vec::new();
        for &x in &todo {
            if !asm.alive[x as usize] || asm.contact_count(x) >= MIN_CONTACTS {
                continue;
            }
            if let Some(mv) = best_move_for(asm, x) {
                let (op, or) = (asm.pos[mv.m as usize], asm.rad[mv.m as usize]);
                let mut touched = Vec::new();
                asm.contacts(mv.m, &mut touched);
                journal.push(Change::Moved {
                    i: mv.m,
                    p: op,
                    r: or,
                });
                asm.relocate(mv.m, mv.p, mv.r);
                let mut now = Vec::new();
                asm.contacts(mv.m, &mut now);
                // Particles that lost m may now be short of contacts.
                next.extend(touched.iter().chain(now.iter()).copied());
                next.push(mv.m);
                progress = true;
                any = true;
            }
        }
        if !progress {
            return any;
        }
        next.extend(todo.iter().copied());
        next.sort_unstable();
        next.dedup();
        todo = next;
    }
}

/// Weighted shortfall of the alive particles within `reach` of `c`.
fn local_shortfall(asm: &Assembly, c: Vec2, reach: f64) -> i64 {
    particles_near(asm, c, reach)
        .into_iter()
        .map(|k| shortfall(asm, k, asm.contact_count(k)))
        .sum()
}

/// Clears the interior particles within `hole` of `c`, fills the hole again (pockets against
/// `target` first, then against the fixed particles around it) and repairs the newcomers by
/// moves. Every change goes into `journal`.
fn rebuild(
    asm: &mut Assembly,
    draw: &mut Draw,
    target: Option<u32>,
    c: Vec2,
    hole: f64,
    journal: &mut Vec<Change>,
) {
    let cleared: Vec<u32> = particles_near(asm, c, hole)
        .into_iter()
        .filter(|&k| asm.group[k as usize] == 0)
        .collect();
    for &k in &cleared {
        asm.remove(k);
        journal.push(Change::Removed(k));
    }
    // Fixed particles cannot move to find contacts themselves: their pockets go first.
    let focus: Vec<u32> = particles_near(asm, c, hole + 2.0 * asm.rmax)
        .into_iter()
        .filter(|&k| asm.group[k as usize] != 0)
        .collect();
    let mut front = Front::focused(target, focus);
    for k in particles_near(asm, c, hole + 2.0 * asm.r_big + 2.0 * asm.rmax) {
        fill::open_pockets(asm, &mut front, k, false);
    }
    let added = fill::fill(asm, &mut front, draw, &|_| {});
    journal.extend(added.iter().map(|&k| Change::Added(k)));
    let region = hole + 2.0 * asm.r_big + asm.rmax;
    let mut suspects = particles_near(asm, c, region);
    suspects.retain(|&k| asm.contact_count(k) < MIN_CONTACTS);
    repair_by_moves(asm, &suspects, journal);
}

/// Hole radius of re-pack attempt `attempt` around a particle of radius `r`.
fn hole_radius(asm: &Assembly, r: f64, attempt: usize) -> f64 {
    r + (2.0 + (attempt % 4) as f64) * asm.rmax
}

/// Keeps the changes in `journal` if the weighted shortfall within `region` of `c` fell below
/// `before`, else undoes them. Returns whether they were kept.
fn keep_if_better(
    asm: &mut Assembly,
    c: Vec2,
    region: f64,
    before: i64,
    journal: Vec<Change>,
) -> bool {
    if local_shortfall(asm, c, region) < before {
        true
    } else {
        undo(asm, journal);
        false
    }
}

/// Re-packs the neighbourhood of deficient particle `x`; keeps the result only if the weighted
/// shortfall around it drops. Returns whether it was kept.
fn repack(asm: &mut Assembly, draw: &mut Draw, x: u32, attempt: usize) -> bool {
    let cx = asm.pos[x as usize];
    let hole = hole_radius(asm, asm.rad[x as usize], attempt);
    // Everything whose contacts the re-pack can change.
    let region = hole + 2.0 * asm.r_big + asm.rmax;
    if !particles_near(asm, cx, hole)
        .iter()
        .any(|&k| asm.group[k as usize] == 0)
    {
        return false;
    }
    let before = local_shortfall(asm, cx, region);
    let mut journal: Vec<Change> = Vec::new();
    let target = asm.alive[x as usize].then_some(x);
    rebuild(asm, draw, target, cx, hole, &mut journal);
    keep_if_better(asm, cx, region, before, journal)
}

/// Specimen boundary pieces that boundary particle `i` rests on.
fn walls_touched(asm: &Assembly, i: u32) -> Vec<u32> {
    let (p, r) = (asm.pos[i as usize], asm.rad[i as usize]);
    (0..asm.walls.len() as u32)
        .filter(|&w| asm.wall_gap(w, p, r).abs() <= asm.touch_gap)
        .collect()
}

/// Boundary-row neighbours of boundary particle `i` (touching boundary particles).
fn row_neighbours(asm: &Assembly, i: u32) -> Vec<u32> {
    let mut c = Vec::new();
    asm.contacts(i, &mut c);
    c.retain(|&k| asm.group[k as usize] == 1);
    c
}

/// Walks `steps` particles along the boundary row from `x` through its neighbour `first`;
/// returns the particles passed (ending at the anchor) and the one beyond it, stopping early at a
/// corner (a particle resting on two edges), which serves as anchor itself.
fn walk_row(asm: &Assembly, x: u32, first: u32, steps: usize) -> (Vec<u32>, Option<u32>) {
    let mut path = vec![first];
    let (mut prev, mut cur) = (x, first);
    for _ in 1..steps {
        if walls_touched(asm, cur).len() != 1 {
            break;
        }
        let next: Vec<u32> = row_neighbours(asm, cur)
            .into_iter()
            .filter(|&k| k != prev)
            .collect();
        if next.len() != 1 {
            break;
        }
        prev = cur;
        cur = next[0];
        path.push(cur);
    }
    let beyond: Vec<u32> = row_neighbours(asm, cur)
        .into_iter()
        .filter(|&k| k != prev)
        .collect();
    (path, (beyond.len() == 1).then(|| beyond[0]))
}

/// Last resort for a boundary particle `x` that no interior arrangement can reach (say two small
/// boundary particles side by side, sharing a notch that holds only one interior particle):
/// lay the stretch of row around it afresh, with new radii, between anchors `reach` particles
/// away on either side, then re-pack the interior against it. Kept only if it helps.
fn relay_boundary(asm: &mut Assembly, draw: &mut Draw, x: u32, attempt: usize) -> bool {
    if asm.group[x as usize] != 1 {
        return false;
    }
    let walls = walls_touched(asm, x);
    let row = row_neighbours(asm, x);
    if walls.len() != 1 || row.len() != 2 {
        return false;
    }
    let wall = asm.walls[walls[0] as usize];
    let reach = 2 + attempt % 2;
    let (left, left_out) = walk_row(asm, x, row[0], reach);
    let (right, right_out) = walk_row(asm, x, row[1], reach);
    let (a, b) = (
        *left.last().expect("walked"),
        *right.last().expect("walked"),
    );
    if a == b || left.contains(&b) || right.contains(&a) {
        return false;
    }
    // Anchors must rest on this edge (corners rest on two, which is fine).
    if !walls_touched(asm, a).contains(&walls[0]) || !walls_touched(asm, b).contains(&walls[0]) {
        return false;
    }
    let mut old: Vec<u32> = left[..left.len() - 1].to_vec();
    old.push(x);
    old.extend_from_slice(&right[..right.len() - 1]);
    let seed = |k: u32| (asm.pos[k as usize], asm.rad[k as usize]);
    // Other fixed particles the new stretch must stay clear of.
    let fixed: Vec<(Vec2, f64)> = (0..asm.len() as u32)
        .filter(|&k| {
            asm.alive[k as usize]
                && asm.group[k as usize] != 0
                && !old.contains(&k)
                && k != a
                && k != b
        })
        .filter(|&k| dist(asm.pos[k as usize], asm.pos[x as usize]) < 12.0 * asm.rmax)
        .map(seed)
        .collect();
    let Some(stretch) = boundary::relay_stretch(
        &wall,
        seed(a),
        seed(b),
        left_out.map(seed),
        right_out.map(seed),
        &fixed,
        draw,
        asm.rmin,
        asm.rmax,
        1e-11 * asm.rmin,
    ) else {
        return false;
    };
    let c = asm.pos[x as usize];
    let span = dist(asm.pos[a as usize], asm.pos[b as usize]);
    let hole = 0.5 * span + (2.0 + (attempt / 2 % 3) as f64) * asm.rmax;
    let region = hole + 2.0 * asm.r_big + asm.rmax;
    let before = local_shortfall(asm, c, region);
    let mut journal: Vec<Change> = Vec::new();
    for &k in &old {
        asm.remove(k);
        journal.push(Change::Removed(k));
    }
    for &(p, r) in &stretch {
        // Interior particles in the way go; the re-pack refills around.
        let in_way: Vec<u32> = particles_near(asm, p, r + asm.r_big)
            .into_iter()
            .filter(|&k| dist(p, asm.pos[k as usize]) - asm.rad[k as usize] - r < -asm.place_tol)
            .collect();
        for k in in_way {
            asm.remove(k);
            journal.push(Change::Removed(k));
        }
        let k = asm.add(p, r, 1);
        journal.push(Change::Added(k));
    }
    rebuild(asm, draw, None, c, hole, &mut journal);
    keep_if_better(asm, c, region, before, journal)
}

/// Alive particles with fewer than three contacts, in index order.
fn deficient(asm: &Assembly) -> Vec<u32> {
    (0..asm.len() as u32)
        .filter(|&i| asm.alive[i as usize] && asm.contact_count(i) < MIN_CONTACTS)
        .collect()
}

/// Repairs particles with fewer than three contacts and refills any hole the repairs open.
/// Particles that cannot be repaired are left as they are (the packing's `min_coordination`
/// shows it).
pub(crate) fn ensure_three_contacts(asm: &mut Assembly, draw: &mut Draw) {
    for _ in 0..MAX_ROUNDS {
        let short = deficient(asm);
        let mut changed = false;
        if !short.is_empty() {
            let mut journal = Vec::new();
            changed |= repair_by_moves(asm, &short, &mut journal);
            for x in deficient(asm) {
                let done =
                    |asm: &Assembly| !asm.alive[x as usize] || asm.contact_count(x) >= MIN_CONTACTS;
                for attempt in 0..REPACK_ATTEMPTS {
                    if done(asm) {
                        break;
                    }
                    changed |= repack(asm, draw, x, attempt);
                }
                for attempt in 0..RELAY_ATTEMPTS {
                    if done(asm) {
                        break;
                    }
                    changed |= relay_boundary(asm, draw, x, attempt);
                }
            }
        }
        // Moves and re-packs can open holes: check the whole specimen for pockets that take a
        // particle of radius rmin.
        let mut front = Front::deposition();
        for k in 0..asm.len() as u32 {
            if asm.alive[k as usize] {
                fill::open_pockets(asm, &mut front, k, true);
            }
        }
        let added = fill::fill(asm, &mut front, draw, &|_| {});
        if added.is_empty() && (!changed || deficient(asm).is_empty()) {
            return;
        }
    }
}
