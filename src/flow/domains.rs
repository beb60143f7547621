//! Domains and regrouping: the triangles grouped into pore domains, the fluid carried over when the
//! network is rebuilt, and the pressures and volumes that follow from the state (eqs 5.4, 5.10).

use super::*;

impl Flow {
    /// Install a grouping: domain of each triangle, CSR of triangles, held pressures, volumes.
    pub(super) fn set_domains(&mut self, dom: Vec<u32>, n: usize, p: &Particles) {
        self.dom.tri_domain = dom;
        self.solver.flux_stale = true;
        self.dom.edge_dom = self
            .topo
            .edge_tri
            .iter()
            .map(|t| {
                let b = if t[1] == OUTSIDE {
                    OUTSIDE
                } else {
                    self.dom.tri_domain[t[1] as usize]
                };
                [self.dom.tri_domain[t[0] as usize], b]
            })
            .collect();
        (self.dom.dom_offset, self.dom.dom_tri) = network::incidence(&self.dom.tri_domain, 1, n);
        // A domain open to the outside across a held side takes that side's pressure.
        self.dom.held = vec![f64::NAN; n];
        for e in 0..self.topo.edge.len() {
            let side = self.topo.edge_side[e];
            if side != INTERIOR && self.edges.open[e] {
                if let Some(ps) = self.params.sides[side as usize] {
                    let d = self.dom.tri_domain[self.topo.edge_tri[e][0] as usize] as usize;
                    if self.dom.held[d].is_nan() {
                        self.dom.held[d] = ps;
                    }
                }
            }
        }
        self.dom.volume = (0..n)
            .map(|d| {
                self.dom.dom_tri
                    [self.dom.dom_offset[d] as usize..self.dom.dom_offset[d + 1] as usize]
                    .iter()
                    .map(|&t| self.dom.tri_area[t as usize].max(0.0))
                    .sum()
            })
            .collect();
        if let Some(x) = self.params.source {
            if self.dom.source_tri == OUTSIDE {
                self.dom.source_tri = self.topo.containing(&p.pos, x).unwrap_or(OUTSIDE);
            }
        }
    }

    /// Per-triangle fluid and capacity of the current domains, by area.
    pub(super) fn shares(&self) -> Shares {
        let nt = self.topo.tri.len();
        let mut sh = Shares {
            fluid: vec![0.0; nt],
            capacity: vec![0.0; nt],
        };
        let kf = self.params.bulk_modulus;
        for t in 0..nt {
            let d = self.dom.tri_domain[t] as usize;
            let a = self.dom.tri_area[t].max(0.0);
            if self.dom.held[d].is_nan() {
                // A domain whose triangles all turned over has no area to split by: equal parts.
                let frac = if self.dom.volume[d] > 0.0 {
                    a / self.dom.volume[d]
                } else {
                    1.0 / (self.dom.dom_offset[d + 1] - self.dom.dom_offset[d]) as f64
                };
                sh.fluid[t] = self.dom.fluid[d] * frac;
                sh.capacity[t] = self.dom.capacity[d] * frac;
            } else {
                sh.capacity[t] = self.params.porosity * a;
                sh.fluid[t] = sh.capacity[t] + self.dom.held[d] * a / kf;
            }
        }
        sh
    }

    /// Sum triangle shares into the current domains; fluid entering held domains leaves the store.
    pub(super) fn fill(&mut self, sh: &Shares) {
        let n = self.domains();
        self.dom.fluid = vec![0.0; n];
        self.dom.capacity = vec![0.0; n];
        for t in 0..self.topo.tri.len() {
            let d = self.dom.tri_domain[t] as usize;
            if self.dom.held[d].is_nan() {
                self.dom.fluid[d] += sh.fluid[t];
                self.dom.capacity[d] += sh.capacity[t];
            } else {
                self.ledger.drained += sh.fluid[t];
            }
        }
        for d in 0..n {
            if !self.dom.held[d].is_nan() {
                let v = self.dom.volume[d];
                self.dom.capacity[d] = self.params.porosity * v;
                self.dom.fluid[d] =
                    self.dom.capacity[d] + self.dom.held[d] * v / self.params.bulk_modulus;
            }
        }
        self.dom.pressure.resize(n, 0.0);
    }

    /// Shares of held domains re-enter the store before a regrouping (they are counted out
    /// again by `fill` if they stay held).
    pub(super) fn release_held(&mut self, sh: &Shares) {
        for t in 0..self.topo.tri.len() {
            if !self.dom.held[self.dom.tri_domain[t] as usize].is_nan() {
                self.ledger.drained -= sh.fluid[t];
            }
        }
    }

    /// Regroup after a change of the channel set; fluid moves with its triangles.
    pub(super) fn regroup(&mut self, p: &Particles) {
        let sh = self.shares();
        self.release_held(&sh);
        let old_p = self.pressure_by_triangle();
        self.install(p, &sh, &old_p);
        self.counters.domain_rebuilds += 1;
    }

    pub(super) fn pressure_by_triangle(&self) -> Vec<f64> {
        self.dom
            .tri_domain
            .iter()
            .map(|&d| self.dom.pressure[d as usize])
            .collect()
    }

    pub(super) fn warm_start_from(&mut self, tri_p: &[f64]) {
        let n = self.domains();
        self.dom.pressure = (0..n)
            .map(|d| {
                let t = self.dom.dom_tri[self.dom.dom_offset[d] as usize];
                tri_p[t as usize]
            })
            .collect();
    }

    /// New Delaunay triangulation at the current positions; each old triangle's fluid goes to the
    /// new triangle that contains its centroid.
    pub(super) fn retriangulate(
        &mut self,
        p: &Particles,
        bonds: Option<&Bonds>,
        contacts: &Contacts,
    ) {
        let sh = self.shares();
        self.release_held(&sh);
        let centroids: Vec<[f64; 2]> = self
            .topo
            .tri
            .iter()
            .map(|t| {
                let (a, b, c) = (
                    p.pos[t[0] as usize],
                    p.pos[t[1] as usize],
                    p.pos[t[2] as usize],
                );
                [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0]
            })
            .collect();
        let old_p = self.pressure_by_triangle();
        let old_edges = std::mem::take(&mut self.topo.edge);
        let old_ref = std::mem::take(&mut self.edges.gap_ref);
        let (topo, locate) = network::triangulate(&p.pos, self.params.bounds);
        self.topo = topo;
        // Pairs that stay neighbours keep their reference gap.
        self.edges.gap_ref = self
            .topo
            .edge
            .iter()
            .map(|e| match old_edges.binary_search(e) {
                Ok(k) => old_ref[k],
                Err(_) => f64::NAN,
            })
            .collect();
        self.locate = locate;
        self.tri_ref.clone_from(&p.pos);
        let nt = self.topo.tri.len();
        let mut new = Shares {
            fluid: vec![0.0; nt],
            capacity: vec![0.0; nt],
        };
        let mut new_p = vec![0.0; nt];
        for (k, c) in centroids.iter().enumerate() {
            let t = (self.locate)(*c);
            if t == OUTSIDE {
                // Outside the new hull: the fluid has left the specimen.
                self.ledger.drained += sh.fluid[k];
                continue;
            }
            new.fluid[t as usize] += sh.fluid[k];
            new.capacity[t as usize] += sh.capacity[k];
            new_p[t as usize] = old_p[k];
        }
        self.edges.forced_open.clear();
        self.attach(p, bonds, contacts);
        self.update_areas(p);
        self.update_channels(p, bonds, contacts, true, self.edges.breaks_seen);
        self.dom.source_tri = OUTSIDE;
        self.install(p, &new, &new_p);
        self.counters.retriangulations += 1;
    }

    /// Group the triangles into domains and fill them with the triangles' shares (pressures of
    /// the triangles as the solver's warm start).
    pub(super) fn install(&mut self, p: &Particles, sh: &Shares, tri_p: &[f64]) {
        let (dom, n) = group_domains(&self.topo, &self.edges.open);
        self.set_domains(dom, n, p);
        self.fill(sh);
        self.warm_start_from(tri_p);
        self.derive_pressures();
    }

    /// P = Kf max(0, Vf - Vc) / V for free domains; held domains keep their pressure. Notes
    /// whether any pressure is not finite or above `max_pressure`.
    pub(super) fn derive_pressures(&mut self) {
        let kf = self.params.bulk_modulus;
        let limit = self.params.max_pressure;
        let (held, fluid, capacity, volume) = (
            &self.dom.held,
            &self.dom.fluid,
            &self.dom.capacity,
            &self.dom.volume,
        );
        let size = crate::physics::CHUNK;
        let pr = Pieces::new(&mut self.dom.pressure, size);
        let mut bad = vec![false; pr.count()];
        let bd = Pieces::new(&mut bad, 1);
        team::for_pieces(pr.count(), &|c| {
            let (pr, bad) = (pr.piece(c), bd.slot(c));
            for (o, p) in pr.iter_mut().enumerate() {
                let d = c * size + o;
                *p = if held[d].is_nan() {
                    if volume[d] > 0.0 {
                        kf * (fluid[d] - capacity[d].max(0.0)).max(0.0) / volume[d]
                    } else {
                        0.0
                    }
                } else {
                    held[d]
                };
                *bad |= !(p.is_finite() && *p <= limit);
            }
        });
        self.pressure_bad = bad.contains(&true);
    }

    /// Domain volumes from the triangle areas (every change of V is a change of pore space), and
    /// the live domains.
    pub(super) fn update_volumes(&mut self) {
        let n = self.domains();
        self.dom.live.resize(n, false);
        let inj = self.injection_domain();
        let (dom_offset, dom_tri, tri_area) =
            (&self.dom.dom_offset, &self.dom.dom_tri, &self.dom.tri_area);
        let (held, fluid, pressure) = (&self.dom.held, &self.dom.fluid, &self.dom.pressure);
        let size = crate::physics::CHUNK;
        let vol = Pieces::new(&mut self.dom.volume, size);
        self.dom.piece_live.resize_with(vol.count(), Vec::new);
        let cap = Pieces::new(&mut self.dom.capacity, size);
        let live = Pieces::new(&mut self.dom.live, size);
        let ll = Pieces::new(&mut self.dom.piece_live, 1);
        team::for_pieces(vol.count(), &|c| {
            let (vol, cap, live, list) = (vol.piece(c), cap.piece(c), live.piece(c), ll.slot(c));
            list.clear();
            for o in 0..vol.len() {
                let d = c * size + o;
                let tris = &dom_tri[dom_offset[d] as usize..dom_offset[d + 1] as usize];
                let v: f64 = tris.iter().map(|&t| tri_area[t as usize].max(0.0)).sum();
                cap[o] += v - vol[o];
                vol[o] = v;
                live[o] = Some(d) == inj
                    || if held[d].is_nan() {
                        fluid[d] > cap[o].max(0.0) || pressure[d] > 0.0
                    } else {
                        held[d] != 0.0
                    };
                if live[o] {
                    list.push(d as u32);
                }
            }
        });
        self.dom.live_list.clear();
        for l in &self.dom.piece_live[..vol.count()] {
            self.dom.live_list.extend_from_slice(l);
        }
    }
}

/// Where the fluid of each triangle goes when the network is rebuilt.
pub(super) struct Shares {
    pub(super) fluid: Vec<f64>,
    pub(super) capacity: Vec<f64>,
}
