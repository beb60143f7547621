//! The channel rule: which pairs of neighbours hold a channel, its aperture and conductance (eqs
//! 5.1-5.3), and which edges seal a domain.

use super::*;

impl Flow {
    /// Map edges to contact slots and bonds (after every neighbour-list rebuild).
    pub(super) fn attach(&mut self, _p: &Particles, bonds: Option<&Bonds>, contacts: &Contacts) {
        let ne = self.topo.edge.len();
        self.edges.edge_contact.clear();
        self.edges.edge_bond.clear();
        self.edges.classed = false;
        for e in &self.topo.edge {
            let (i, j) = (e[0], e[1]);
            let c = bsearch_pair(&contacts.i, &contacts.j, i, j);
            let b = match c {
                Some(c) if contacts.bond[c] != NO_INDEX => contacts.bond[c],
                _ => bonds.map_or(NO_INDEX, |b| find_bond(b, i, j)),
            };
            self.edges
                .edge_contact
                .push(c.map_or(NO_INDEX, |c| c as u32));
            self.edges.edge_bond.push(b);
        }
        debug_assert_eq!(self.edges.edge_contact.len(), ne);
    }

    /// Triangle areas at the current positions; true if any triangle turned over.
    pub(super) fn update_areas(&mut self, p: &Particles) -> bool {
        self.dom.tri_area.resize(self.topo.tri.len(), 0.0);
        let tri = &self.topo.tri;
        let size = crate::physics::CHUNK;
        let mut flips = vec![false; tri.len().div_ceil(size)];
        let areas = Pieces::new(&mut self.dom.tri_area, size);
        let fl = Pieces::new(&mut flips, 1);
        team::for_pieces(fl.count(), &|c| {
            let (areas, f) = (areas.piece(c), fl.slot(c));
            let mut any = false;
            for (o, a) in areas.iter_mut().enumerate() {
                *a = signed_area(&p.pos, tri[c * size + o]);
                any |= *a <= 0.0;
            }
            *f = any;
        });
        flips.contains(&true)
    }

    /// Channel rule for every edge, then apertures and conductances for the edges that can carry
    /// flow this step (`wet`: those touching a live domain or a side held above zero, or all of
    /// them when `all`); returns whether the domain grouping changed. Apertures and conductances
    /// of the other edges are stale: between two domains at zero pressure no fluid moves whatever
    /// their value, so the pressure solve and the flows skip them with the same result.
    pub(super) fn update_channels(
        &mut self,
        p: &Particles,
        bonds: Option<&Bonds>,
        contacts: &Contacts,
        all: bool,
        breaks: u64,
    ) -> bool {
        let ne = self.topo.edge.len();
        if self.edges.forced_open.len() != ne {
            self.edges.edge_kind = casing_edges(&self.topo, self.params.casing.as_ref(), &p.pos);
            self.edges.forced_open = sliver_edges(
                &self.topo,
                &self.dom.tri_area,
                &p.pos,
                self.params.rmin,
                &self.edges.edge_kind,
            );
            if self.edges.gap_ref.len() != ne {
                self.edges.gap_ref = vec![f64::NAN; ne];
            }
            self.edges.open = vec![false; ne];
            self.edges.channel = vec![false; ne];
            self.edges.aperture = vec![0.0; ne];
            self.edges.conductance = vec![0.0; ne];
            self.edges.flow_rate = vec![0.0; ne];
            self.edges.moved.clear();
            self.edges.classed = false;
        }
        let flipped = self.update_flags(p, bonds, breaks);
        self.collect_wet(all);
        self.wet_hydraulics(p, bonds, contacts);
        flipped
    }

    /// Channel and open flags of every edge; true if any open flag changed. Once the edges are
    /// classed, only pairs without an intact bond need their gap measured: a bonded pair stays a
    /// channel until its bond breaks (checked only when `breaks` moved) and casing edges never
    /// change.
    pub(super) fn update_flags(
        &mut self,
        p: &Particles,
        bonds: Option<&Bonds>,
        breaks: u64,
    ) -> bool {
        let size = crate::physics::CHUNK;
        if !self.edges.classed {
            self.edges.breaks_seen = breaks;
            return self.classify(p, bonds);
        }
        if breaks != self.edges.breaks_seen {
            self.edges.breaks_seen = breaks;
            let edge_bond = &self.edges.edge_bond;
            let intact = |e: &u32| {
                let b = edge_bond[*e as usize];
                bonds.is_some_and(|bs| bs.intact(b as usize))
            };
            let before = self.edges.free_edges.len();
            for &e in &self.edges.bonded_edges {
                if !intact(&e) {
                    self.edges.free_edges.push(e);
                }
            }
            if self.edges.free_edges.len() > before {
                // Sorted, the list serves as a scatter index without a scratch mask.
                self.edges.free_edges.sort_unstable();
                self.edges.bonded_edges.retain(intact);
            }
        }
        let free = &self.edges.free_edges;
        let pieces = free.len().div_ceil(size);
        let mut flips = vec![false; pieces];
        let edges = &self.topo.edge;
        let forced = &self.edges.forced_open;
        let gap_max = self.params.gap_max;
        let ch = Scatter::new(&mut self.edges.channel, free, size);
        let op = Scatter::new(&mut self.edges.open, free, size);
        let fl = Pieces::new(&mut flips, 1);
        team::for_pieces(pieces, &|c| {
            let mut any = false;
            let (mut ch, mut op) = (ch.piece(c), op.piece(c));
            for (k, &e) in ch.positions().iter().enumerate() {
                let e = e as usize;
                let [i, j] = edges[e];
                let (i, j) = (i as usize, j as usize);
                let channel = gap_below(p, i, j, gap_max);
                let open = !channel || forced[e];
                any |= open != op.get(k);
                ch.set(k, channel);
                op.set(k, open);
            }
            *fl.slot(c) = any;
        });
        flips.contains(&true)
    }

    /// Flags of every edge from scratch, reference gaps of new edges, and the edge classes; true
    /// if an open flag changed.
    pub(super) fn classify(&mut self, p: &Particles, bonds: Option<&Bonds>) -> bool {
        let ne = self.topo.edge.len();
        let size = crate::physics::CHUNK;
        let pieces = ne.div_ceil(size);
        let mut flips = vec![false; pieces];
        let mut class = vec![CLASS_FIXED; ne];
        let edges = &self.topo.edge;
        let (edge_bond, forced, kind) = (
            &self.edges.edge_bond,
            &self.edges.forced_open,
            &self.edges.edge_kind,
        );
        let gap_max = self.params.gap_max;
        let gr = Pieces::new(&mut self.edges.gap_ref, size);
        let ch = Pieces::new(&mut self.edges.channel, size);
        let op = Pieces::new(&mut self.edges.open, size);
        let cl = Pieces::new(&mut class, size);
        let fl = Pieces::new(&mut flips, 1);
        team::for_pieces(pieces, &|c| {
            let (gr, ch, op, cl, f) = (
                gr.piece(c),
                ch.piece(c),
                op.piece(c),
                cl.piece(c),
                fl.slot(c),
            );
            let mut any = false;
            for o in 0..gr.len() {
                let e = c * size + o;
                let [i, j] = edges[e];
                let (i, j) = (i as usize, j as usize);
                if gr[o].is_nan() {
                    gr[o] = gap(p, i, j).max(0.0);
                }
                let b = edge_bond[e];
                let bonded = b != NO_INDEX && bonds.is_some_and(|bs| bs.intact(b as usize));
                let channel = match kind[e] {
                    EDGE_SEALED => false,
                    EDGE_SLIT => true,
                    _ if bonded => true,
                    _ => gap_below(p, i, j, gap_max),
                };
                cl[o] = if kind[e] != EDGE_NORMAL {
                    CLASS_FIXED
                } else if bonded {
                    CLASS_BONDED
                } else {
                    CLASS_FREE
                };
                ch[o] = channel;
                let open = kind[e] != EDGE_SEALED && (!channel || forced[e]);
                any |= open != op[o];
                op[o] = open;
            }
            *f = any;
        });
        self.edges.bonded_edges.clear();
        self.edges.free_edges.clear();
        for (e, &c) in class.iter().enumerate() {
            match c {
                CLASS_BONDED => self.edges.bonded_edges.push(e as u32),
                CLASS_FREE => self.edges.free_edges.push(e as u32),
                _ => {}
            }
        }
        self.edges.classed = true;
        flips.contains(&true)
    }

    /// The edges that can carry flow this step, ascending: all of them, or those of the live
    /// domains' triangles and the hull edges on sides held above zero (when few domains are
    /// live), or those the flat test picks.
    pub(super) fn collect_wet(&mut self, all: bool) {
        let ne = self.topo.edge.len();
        self.edges.wet.clear();
        if all {
            self.edges.wet.extend(0..ne as u32);
            return;
        }
        let live = &self.dom.live_list;
        let side_live = self.params.sides.map(|s| s.is_some_and(|ps| ps != 0.0));
        if live.len() * 8 <= self.dom.live.len() {
            for &d in live {
                let (lo, hi) = (
                    self.dom.dom_offset[d as usize],
                    self.dom.dom_offset[d as usize + 1],
                );
                for &t in &self.dom.dom_tri[lo as usize..hi as usize] {
                    self.edges
                        .wet
                        .extend_from_slice(&self.topo.tri_edge[t as usize]);
                }
            }
            if side_live.contains(&true) {
                for e in 0..ne {
                    let s = self.topo.edge_side[e];
                    if s != INTERIOR && side_live[s as usize] {
                        self.edges.wet.push(e as u32);
                    }
                }
            }
            self.edges.wet.sort_unstable();
            self.edges.wet.dedup();
            return;
        }
        let size = crate::physics::CHUNK;
        let pieces = ne.div_ceil(size);
        self.edges.piece_wet.resize_with(pieces, Vec::new);
        let (live, edge_dom, edge_side) =
            (&self.dom.live, &self.dom.edge_dom, &self.topo.edge_side);
        let wl = Pieces::new(&mut self.edges.piece_wet, 1);
        team::for_pieces(pieces, &|c| {
            let wet = wl.slot(c);
            wet.clear();
            for e in c * size..((c + 1) * size).min(ne) {
                let [da, db] = edge_dom[e];
                let on = live[da as usize]
                    || if db == OUTSIDE {
                        side_live[edge_side[e] as usize]
                    } else {
                        live[db as usize]
                    };
                if on {
                    wet.push(e as u32);
                }
            }
        });
        for w in &self.edges.piece_wet {
            self.edges.wet.extend_from_slice(w);
        }
    }

    /// Apertures and conductances of the wet edges.
    pub(super) fn wet_hydraulics(
        &mut self,
        p: &Particles,
        bonds: Option<&Bonds>,
        contacts: &Contacts,
    ) {
        let size = crate::physics::CHUNK;
        let (wet, edges, prm) = (&self.edges.wet, &self.topo.edge, &self.params);
        let (edge_bond, edge_contact, kind) = (
            &self.edges.edge_bond,
            &self.edges.edge_contact,
            &self.edges.edge_kind,
        );
        let (gref, channel) = (&self.edges.gap_ref, &self.edges.channel);
        let apt = Scatter::new(&mut self.edges.aperture, wet, size);
        let co = Scatter::new(&mut self.edges.conductance, wet, size);
        team::for_pieces(apt.count(), &|c| {
            let (mut apt, mut co) = (apt.piece(c), co.piece(c));
            for (k, &e) in apt.positions().iter().enumerate() {
                let e = e as usize;
                let [i, j] = edges[e];
                let (i, j) = (i as usize, j as usize);
                let d = [p.pos[j][0] - p.pos[i][0], p.pos[j][1] - p.pos[i][1]];
                let b = edge_bond[e];
                let bonded = b != NO_INDEX && bonds.is_some_and(|bs| bs.intact(b as usize));
                let link = Link {
                    gap: (d[0] * d[0] + d[1] * d[1]).sqrt() - p.radius[i] - p.radius[j],
                    gap_ref: gref[e],
                    channel: channel[e],
                    bond: if bonded { b } else { NO_INDEX },
                    contact: edge_contact[e],
                    kind: kind[e],
                };
                let (w, cond) = link.hydraulics(prm, i, j, p, bonds, contacts);
                apt.set(k, w);
                co.set(k, cond);
            }
        });
    }
}

/// Gap between particles `i` and `j` [m].
fn gap(p: &Particles, i: usize, j: usize) -> f64 {
    let d = [p.pos[j][0] - p.pos[i][0], p.pos[j][1] - p.pos[i][1]];
    (d[0] * d[0] + d[1] * d[1]).sqrt() - p.radius[i] - p.radius[j]
}

/// gap < gap_max, decided on the squared distance away from the threshold (where the rounding of
/// the square root and the subtractions cannot matter) and on the gap itself near it.
#[inline]
fn gap_below(p: &Particles, i: usize, j: usize, gap_max: f64) -> bool {
    let d = [p.pos[j][0] - p.pos[i][0], p.pos[j][1] - p.pos[i][1]];
    let d2 = d[0] * d[0] + d[1] * d[1];
    let t = gap_max + p.radius[i] + p.radius[j];
    if d2 < t * t * (1.0 - 1e-9) {
        true
    } else if d2 > t * t * (1.0 + 1e-9) {
        false
    } else {
        d2.sqrt() - p.radius[i] - p.radius[j] < gap_max
    }
}

/// What the aperture of one edge depends on.
struct Link {
    /// Gap between the two particles now and when the edge appeared [m].
    gap: f64,
    gap_ref: f64,
    channel: bool,
    /// Intact bond of the pair, else its contact slot (`NO_INDEX` if none).
    bond: u32,
    contact: u32,
    kind: u8,
}

impl Link {
    /// Aperture w [m] (eq 5.3 in compression, w0 plus the opening when apart) and conductance
    /// w^3 / (12 mu Lp) [m^2/(Pa s)] with Lp = 2 (2 ri rj / (ri + rj)) (eq 5.2).
    #[allow(clippy::too_many_arguments)]
    fn hydraulics(
        &self,
        prm: &FlowParams,
        i: usize,
        j: usize,
        p: &Particles,
        bonds: Option<&Bonds>,
        contacts: &Contacts,
    ) -> (f64, f64) {
        let force = if self.bond != NO_INDEX {
            bonds.map_or(0.0, |bs| bs.state[self.bond as usize].fn_)
        } else if self.contact != NO_INDEX {
            contacts.hist[self.contact as usize].fn_
        } else {
            0.0
        };
        let w = if self.kind == EDGE_SLIT {
            // The slit's own width is an open aperture, not packing skeleton.
            prm.initial_aperture + self.gap.max(0.0)
        } else if force > 0.0 {
            prm.initial_aperture * prm.half_aperture_force / (force + prm.half_aperture_force)
        } else {
            prm.initial_aperture + (self.gap - self.gap_ref).max(0.0)
        };
        let (ri, rj) = (p.radius[i], p.radius[j]);
        let c = if self.channel {
            w * w * w * (ri + rj) / (48.0 * prm.viscosity * ri * rj)
        } else {
            0.0
        };
        (w, c)
    }
}

/// Index of pair (i, j) in lists sorted by (i, j).
fn bsearch_pair(ci: &[u32], cj: &[u32], i: u32, j: u32) -> Option<usize> {
    let (mut lo, mut hi) = (0usize, ci.len());
    while lo < hi {
        let mid = (lo + hi) / 2;
        if (ci[mid], cj[mid]) < (i, j) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    (lo < ci.len() && ci[lo] == i && cj[lo] == j).then_some(lo)
}

/// The bond of pair (i, j), if any (bonds are sorted by (i, j)).
fn find_bond(b: &Bonds, i: u32, j: u32) -> u32 {
    bsearch_pair(&b.i, &b.j, i, j).map_or(NO_INDEX, |k| k as u32)
}

/// Casing rules per edge: ring neighbours (but the slit pair) and casing-to-sand edges off the
/// slit particles are sealed, the slit pair is the slit; chords across the bore stay open.
fn casing_edges(topo: &Topology, casing: Option<&CasingSeal>, pos: &[[f64; 2]]) -> Vec<u8> {
    let Some(c) = casing else {
        return vec![EDGE_NORMAL; topo.edge.len()];
    };
    let in_window = |q: u32| {
        let x = pos[q as usize];
        (x[1] - c.centre[1]).atan2(x[0] - c.centre[0]).abs() <= c.window
    };
    // Slit particles and sand in front of the slit keep ordinary channels.
    let slit = |q: u32| c.slit.contains(&q) || (!c.member[q as usize] && in_window(q));
    topo.edge
        .iter()
        .zip(&topo.edge_tri)
        .map(|(&[i, j], t)| {
            let (ci, cj) = (c.member[i as usize], c.member[j as usize]);
            if ci && cj {
                if slit(i) && slit(j) {
                    EDGE_SLIT
                } else if t[1] != OUTSIDE && is_ring_wall(topo, t, &c.member) {
                    EDGE_SEALED
                } else {
                    EDGE_NORMAL
                }
            } else if (ci && !slit(i)) || (cj && !slit(j)) {
                EDGE_SEALED
            } else {
                EDGE_NORMAL
            }
        })
        .collect()
}

/// A casing-casing edge is the ring's wall when exactly one of its two triangles lies inside the
/// bore (all three vertices on the casing); a chord across the bore has the bore on both sides.
fn is_ring_wall(topo: &Topology, t: &[u32; 2], member: &[bool]) -> bool {
    let inside = |k: u32| topo.tri[k as usize].iter().all(|&v| member[v as usize]);
    inside(t[0]) != inside(t[1])
}

/// For each sliver triangle, its longest interior edge that is not sealed: merged whatever the
/// channel rule.
fn sliver_edges(
    topo: &Topology,
    area: &[f64],
    pos: &[[f64; 2]],
    rmin: f64,
    kind: &[u8],
) -> Vec<bool> {
    let mut forced = vec![false; topo.edge.len()];
    for (t, edges) in topo.tri_edge.iter().enumerate() {
        if area[t] >= SLIVER_AREA * rmin * rmin {
            continue;
        }
        let mut best: Option<(f64, u32)> = None;
        for &e in edges {
            if topo.edge_side[e as usize] != INTERIOR || kind[e as usize] == EDGE_SEALED {
                continue;
            }
            let [i, j] = topo.edge[e as usize];
            let (a, b) = (pos[i as usize], pos[j as usize]);
            let l2 = (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
            if best.is_none_or(|(l, _)| l2 > l) {
                best = Some((l2, e));
            }
        }
        if let Some((_, e)) = best {
            forced[e as usize] = true;
        }
    }
    forced
}
