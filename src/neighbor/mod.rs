//! Verlet neighbour list with a skin: candidate particle pairs within `ri + rj + skin`, found with a
//! counting-sort cell list, rebuilt when the largest displacement (particles plus walls) since the
//! last build exceeds half the skin. Contact history is carried across rebuilds by a sorted merge.
//! Sits between state (which it reads) and physics (which consumes the pair list).

use crate::state::{ContactHistory, Contacts, Particles, Walls, NO_INDEX};
use rayon::prelude::*;

/// Cell list and rebuild bookkeeping.
#[derive(Debug, Clone, Default)]
pub struct NeighborList {
    /// Skin distance [m].
    pub skin: f64,
    ref_pos: Vec<[f64; 2]>,
    ref_wall: Vec<[f64; 2]>,
    /// Number of rebuilds so far.
    pub builds: u64,
    /// First bond of each particle as the pair's i, CSR over bonds sorted by (i, j).
    bond_first: Vec<u32>,
    bond_j: Vec<u32>,
}

impl NeighborList {
    pub fn new(skin: f64, n: usize, bonds_i: &[u32], bonds_j: &[u32]) -> NeighborList {
        debug_assert!(
            bonds_i.windows(2).all(|w| w[0] <= w[1]),
            "bonds must be sorted by i"
        );
        let mut first = vec![0u32; n + 1];
        for &i in bonds_i {
            first[i as usize + 1] += 1;
        }
        for k in 0..n {
            first[k + 1] += first[k];
        }
        NeighborList {
            skin,
            ref_pos: Vec::new(),
            ref_wall: Vec::new(),
            builds: 0,
            bond_first: first,
            bond_j: bonds_j.to_vec(),
        }
    }

    /// Reference positions of the last rebuild (particles, walls), for checkpoints.
    pub fn reference(&self) -> (&[[f64; 2]], &[[f64; 2]]) {
        (&self.ref_pos, &self.ref_wall)
    }

    pub fn set_reference(&mut self, pos: &[[f64; 2]], wall: &[[f64; 2]], builds: u64) {
        self.ref_pos = pos.to_vec();
        self.ref_wall = wall.to_vec();
        self.builds = builds;
    }

    /// Bond index of the pair (i < j), or `NO_INDEX`.
    pub fn bond_of(&self, i: u32, j: u32) -> u32 {
        let (a, b) = (
            self.bond_first[i as usize] as usize,
            self.bond_first[i as usize + 1] as usize,
        );
        match self.bond_j[a..b].binary_search(&j) {
            Ok(k) => (a + k) as u32,
            Err(_) => NO_INDEX,
        }
    }

    /// Squared displacement a particle may make since the last build before a pair or a
    /// particle-wall gap could close unseen: pairs close by at most twice a particle's
    /// displacement (skin/2 each), a wall gap by a particle's plus the wall's (skin in all).
    pub fn displacement_limit2(&self, walls: &Walls) -> f64 {
        let max_wall = walls
            .list
            .iter()
            .zip(&self.ref_wall)
            .map(|(w, r)| ((w.point[0] - r[0]).powi(2) + (w.point[1] - r[1]).powi(2)).sqrt())
            .fold(0.0f64, f64::max);
        (0.5 * self.skin).min(self.skin - max_wall).max(0.0).powi(2)
    }

    /// Has anything moved far enough that a new pair could have come within reach?
    pub fn needs_rebuild(&self, p: &Particles, walls: &Walls) -> bool {
        if self.ref_pos.len() != p.len() || self.ref_wall.len() != walls.list.len() {
            return true;
        }
        let lim2 = self.displacement_limit2(walls);
        let size = crate::physics::CHUNK;
        let mut far = vec![false; p.len().div_ceil(size)];
        let slots = crate::team::Pieces::new(&mut far, 1);
        crate::team::for_pieces(slots.count(), &|c| {
            let (lo, hi) = (c * size, ((c + 1) * size).min(p.len()));
            let moved = (lo..hi).any(|q| {
                let (x, r) = (p.pos[q], self.ref_pos[q]);
                (x[0] - r[0]).powi(2) + (x[1] - r[1]).powi(2) > lim2
            });
            *slots.slot(c) = moved;
        });
        far.contains(&true)
    }

    /// Rebuild the candidate pairs and wall candidates, keeping the history of surviving pairs.
    pub fn rebuild(&mut self, p: &Particles, contacts: &mut Contacts, walls: &mut Walls) {
        let pairs = candidate_pairs(p, self.skin);
        // Only the histories that carry state move to the new list: the old list is dropped before
        // the new one is built, so the two are never held whole at once (the rebuild's peak memory).
        let old: Vec<((u32, u32), ContactHistory)> = {
            let c = std::mem::take(contacts);
            (c.i.iter().zip(&c.j).zip(&c.hist))
                .filter(|(_, h)| h.carries_state())
                .map(|((&i, &j), &h)| ((i, j), h))
                .collect()
        };
        let mut new = Contacts {
            i: Vec::with_capacity(pairs.len()),
            j: Vec::with_capacity(pairs.len()),
            bond: Vec::with_capacity(pairs.len()),
            hist: Vec::with_capacity(pairs.len()),
        };
        let mut k = 0;
        for (i, j) in pairs {
            while k < old.len() && old[k].0 < (i, j) {
                k += 1;
            }
            let h = if k < old.len() && old[k].0 == (i, j) {
                old[k].1
            } else {
                ContactHistory::NEW
            };
            new.i.push(i);
            new.j.push(j);
            new.bond.push(self.bond_of(i, j));
            new.hist.push(h);
        }
        *contacts = new;
        for w in walls.list.iter_mut() {
            let tw = w.tangent();
            let mut cand = Vec::new();
            let mut hist = Vec::new();
            let mut k = 0;
            for q in 0..p.len() {
                let x = p.pos[q];
                let r = p.radius[q];
                let rel = [x[0] - w.point[0], x[1] - w.point[1]];
                let dn = rel[0] * w.normal[0] + rel[1] * w.normal[1];
                let st = rel[0] * tw[0] + rel[1] * tw[1];
                if dn < r + self.skin
                    && st > w.extent[0] - r - self.skin
                    && st < w.extent[1] + r + self.skin
                {
                    while k < w.cand.len() && w.cand[k] < q as u32 {
                        k += 1;
                    }
                    let h = if k < w.cand.len() && w.cand[k] == q as u32 {
                        w.hist[k]
                    } else {
                        ContactHistory::NEW
                    };
                    cand.push(q as u32);
                    hist.push(h);
                }
            }
            w.cand = cand;
            w.hist = hist;
        }
        self.ref_pos.clear();
        self.ref_pos.extend_from_slice(&p.pos);
        self.ref_wall = walls.list.iter().map(|w| w.point).collect();
        self.builds += 1;
    }
}

/// All pairs (i < j) with centre distance below ri + rj + skin, sorted by (i, j).
pub fn candidate_pairs(p: &Particles, skin: f64) -> Vec<(u32, u32)> {
    let n = p.len();
    if n == 0 {
        return Vec::new();
    }
    let rmax = p.radius.iter().cloned().fold(0.0, f64::max);
    let cell = 2.0 * rmax + skin;
    let (lo, hi) = crate::stats::bounds(&p.pos);
    let nx = (((hi[0] - lo[0]) / cell) as usize + 1).min(1 << 15);
    let ny = (((hi[1] - lo[1]) / cell) as usize + 1).min(1 << 15);
    let cell_of = |x: [f64; 2]| -> (usize, usize) {
        let cx = (((x[0] - lo[0]) / cell) as usize).min(nx - 1);
        let cy = (((x[1] - lo[1]) / cell) as usize).min(ny - 1);
        (cx, cy)
    };
    // Counting sort of particles by cell.
    let mut start = vec![0u32; nx * ny + 1];
    let cells: Vec<usize> = p
        .pos
        .iter()
        .map(|&x| {
            let (cx, cy) = cell_of(x);
            cy * nx + cx
        })
        .collect();
    for &c in &cells {
        start[c + 1] += 1;
    }
    for c in 0..nx * ny {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; n];
    for (q, &c) in cells.iter().enumerate() {
        sorted[fill[c] as usize] = q as u32;
        fill[c] += 1;
    }
    let chunks: Vec<Vec<(u32, u32)>> = (0..n)
        .collect::<Vec<_>>()
        .par_chunks(4096)
        .map(|range| {
            let mut out = Vec::new();
            let mut js: Vec<u32> = Vec::new();
            for &i in range {
                js.clear();
                let xi = p.pos[i];
                let ri = p.radius[i];
                let (cx, cy) = cell_of(xi);
                for gy in cy.saturating_sub(1)..=(cy + 1).min(ny - 1) {
                    for gx in cx.saturating_sub(1)..=(cx + 1).min(nx - 1) {
                        let c = gy * nx + gx;
                        for &j in &sorted[start[c] as usize..start[c + 1] as usize] {
                            if (j as usize) <= i {
                                continue;
                            }
                            let xj = p.pos[j as usize];
                            let reach = ri + p.radius[j as usize] + skin;
                            let d2 = (xj[0] - xi[0]).powi(2) + (xj[1] - xi[1]).powi(2);
                            if d2 < reach * reach {
                                js.push(j);
                            }
                        }
                    }
                }
                js.sort_unstable();
                out.extend(js.iter().map(|&j| (i as u32, j)));
            }
            out
        })
        .collect();
    chunks.concat()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(p: &Particles, skin: f64) -> Vec<(u32, u32)> {
        let mut v = Vec::new();
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                let reach = p.radius[i] + p.radius[j] + skin;
                let d2 = (p.pos[j][0] - p.pos[i][0]).powi(2) + (p.pos[j][1] - p.pos[i][1]).powi(2);
                if d2 < reach * reach {
                    v.push((i as u32, j as u32));
                }
            }
        }
        v
    }

    /// A rebuild keeps every surviving pair's history bit for bit (also one that differs from a
    /// fresh history only in a sign of zero or the sand-spring flag), gives new pairs a fresh
    /// one and drops the pairs that left.
    #[test]
    fn rebuild_carries_every_surviving_history() {
        let pos: Vec<[f64; 2]> = (0..40)
            .map(|k| [(k % 8) as f64 * 1.9e-3, (k / 8) as f64 * 1.9e-3])
            .collect();
        let mut p = Particles::new(&pos, &[1e-3; 40], &[0; 40], 2600.0);
        let mut nl = NeighborList::new(2e-4, p.len(), &[], &[]);
        let (mut c, mut walls) = (Contacts::default(), Walls::default());
        nl.rebuild(&p, &mut c, &mut walls);
        let marked = |k: usize| ContactHistory {
            fs: if k.is_multiple_of(3) { -0.0 } else { k as f64 },
            cohesive: k % 3 == 1,
            slip_start: if k % 3 == 2 { k as i64 } else { -1 },
            ..ContactHistory::NEW
        };
        for k in 0..c.len() {
            c.hist[k] = marked(k);
        }
        let before: Vec<((u32, u32), ContactHistory)> = (0..c.len())
            .map(|k| ((c.i[k], c.j[k]), c.hist[k]))
            .collect();
        // Spread the last row apart and bring the first two columns together.
        for q in 32..40 {
            p.pos[q][1] += 2e-3;
        }
        for q in (0..40).step_by(8) {
            p.pos[q][0] += 1.7e-3;
        }
        nl.rebuild(&p, &mut c, &mut walls);
        assert_eq!(c.i.len(), candidate_pairs(&p, 2e-4).len());
        let (mut kept, mut fresh) = (0, 0);
        for k in 0..c.len() {
            let old = before.iter().find(|(ij, _)| *ij == (c.i[k], c.j[k]));
            let bits = |h: &ContactHistory| (h.fs.to_bits(), h.cohesive, h.slip_start);
            match old {
                Some((_, h)) => {
                    assert_eq!(bits(&c.hist[k]), bits(h));
                    kept += 1;
                }
                None => {
                    assert_eq!(bits(&c.hist[k]), bits(&ContactHistory::NEW));
                    fresh += 1;
                }
            }
        }
        assert!(
            kept > 0 && fresh > 0 && kept < before.len(),
            "{kept} {fresh}"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn cell_list_equals_brute_force(
            pts in prop::collection::vec((0.0f64..0.05, 0.0f64..0.03, 0.0003f64..0.001), 1..300),
            skin in 0.0f64..0.0005,
        ) {
            let pos: Vec<[f64; 2]> = pts.iter().map(|&(x, y, _)| [x, y]).collect();
            let r: Vec<f64> = pts.iter().map(|&(_, _, r)| r).collect();
            let p = Particles::new(&pos, &r, &vec![0; r.len()], 2600.0);
            prop_assert_eq!(candidate_pairs(&p, skin), brute(&p, skin));
        }
    }
}
