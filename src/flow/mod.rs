//! Pore-network fluid (thesis chapter 5, DESIGN section 6): domains are the pore cells of the
//! contact network, channels the apertures between adjoining particles. Poiseuille flow through
//! channels (eqs 5.1-5.3), pressure from the continuity equation (eq 5.4) with saturation
//! (eq 5.10), pressure and viscous forces on the particles (eqs 5.8-5.9).
//!
//! State per domain: apparent volume V (the polygon through the particle centres), pore capacity
//! Vc (po V at creation, then changed by every change of V: the particles are rigid, so all of
//! dV is pore space, as eq 5.4 has it) and fluid volume Vf. The pressure is a function of the
//! state, `P = Kf max(0, Vf - Vc) / V` (eq 5.4 integrated; P = 0 while S = Vf/Vc < 1, fig 5.6),
//! so fluid volume is conserved exactly by construction and rebuilding the network only moves
//! fluid between domains. Sits beside physics: reads particles, bonds and contacts, adds forces.

pub mod checkpoint;
pub mod network;
pub mod solve;

pub use crate::archive::frames::FlowFrame;
pub use checkpoint::FlowState;

use crate::config::{FluidSolver, Injection};
use crate::physics::CHUNK;
use crate::state::{Bonds, Contacts, Particles, NO_INDEX};
use crate::team::{self, Pieces, Scatter};
use network::{group_domains, signed_area, Locator, Topology, INTERIOR, OUTSIDE, SLIVER_AREA};
use solve::System;

/// Fixed settings of a scene's fluid.
#[derive(Debug, Clone)]
pub struct FlowParams {
    /// Viscosity used in the channels [Pa s]: the fluid's over the time compression.
    pub viscosity: f64,
    /// Kf [Pa].
    pub bulk_modulus: f64,
    /// w0 [m] and F0 [N/m] of eq 5.3.
    pub initial_aperture: f64,
    pub half_aperture_force: f64,
    /// po (eq 5.10).
    pub porosity: f64,
    /// Initial saturation of the rock's domains; at 1, they start at `initial_pressure`.
    pub initial_saturation: f64,
    pub initial_pressure: f64,
    /// Separated neighbours keep a channel below this gap [m].
    pub gap_max: f64,
    /// Smallest particle radius [m] (sliver threshold, re-triangulation distance).
    pub rmin: f64,
    pub solver: FluidSolver,
    pub substeps: bool,
    pub tolerance: f64,
    pub max_pressure: f64,
    /// Pressure held at each side (left, right, bottom, top) [Pa]; `None` is sealed.
    pub sides: [Option<f64>; 4],
    /// The specimen box, to tell which side a hull edge is on [m].
    pub bounds: ([f64; 2], [f64; 2]),
    /// Borehole centre: fluid is injected into the domain that contains it [m].
    pub source: Option<[f64; 2]>,
    pub injection: Option<Injection>,
    /// Physical-time compression (already applied to `viscosity` and the injection rate).
    pub time_compression: f64,
    /// The casing of the sand scene: fluid crosses it only through its slit.
    pub casing: Option<CasingSeal>,
}

/// Which particles form the casing ring and which pair flanks its slit. Channels between ring
/// neighbours are sealed walls, and so are channels from the casing's outer surface into the
/// sand (the rubber tape of the experiment, thesis 6.4.3): fluid leaves the borehole through the
/// slit and cannot run round the casing. The tape leaves a window at the slit: channels of the
/// two slit particles, and of sand particles in front of the slit, are ordinary, or the pores at
/// the slit's mouth would be dead ends.
#[derive(Debug, Clone)]
pub struct CasingSeal {
    /// Per particle (storage index): part of the casing.
    pub member: Vec<bool>,
    /// Storage indices of the two ring particles on either side of the slit.
    pub slit: [u32; 2],
    /// Casing centre [m] and the half-angle of the window from +x [rad].
    pub centre: [f64; 2],
    pub window: f64,
}

/// Edge kinds under a casing.
const EDGE_NORMAL: u8 = 0;
/// Domain boundary without flow.
const EDGE_SEALED: u8 = 1;
/// The slit: a channel of the slit's clear width.
const EDGE_SLIT: u8 = 2;

/// Edge classes of the channel rule: a casing edge never changes, a pair with an intact bond is
/// a channel until the bond breaks, and any other pair is a channel while its gap is small.
const CLASS_FIXED: u8 = 0;
const CLASS_BONDED: u8 = 1;
const CLASS_FREE: u8 = 2;

/// The pressure update diverged.
#[derive(Debug, Clone, thiserror::Error)]
#[error("step {step}: fluid pressure {pressure:.4e} Pa in domain {domain} near ({x:.4e}, {y:.4e}) m is not finite or exceeds numerics.max_pressure = {limit:.3e} Pa: the {solver} pressure update is unstable at {substep:.4e} s per fluid step (explicit limit {stable:.4e} s); use numerics.fluid_solver: implicit or numerics.fluid_substeps: true")]
pub struct FlowError {
    pub step: u64,
    pub domain: usize,
    pub pressure: f64,
    pub x: f64,
    pub y: f64,
    pub limit: f64,
    pub solver: &'static str,
    pub substep: f64,
    pub stable: f64,
}

/// The pore network and its fluid.
pub struct Flow {
    pub params: FlowParams,
    pub topo: Topology,
    locate: Locator,
    /// Positions at the last triangulation [m].
    tri_ref: Vec<[f64; 2]>,
    /// Per edge: contact slot and bond of the pair (`NO_INDEX` if none).
    edge_contact: Vec<u32>,
    edge_bond: Vec<u32>,
    /// Per edge: a sliver's neighbour is merged across it whatever the channel rule says.
    forced_open: Vec<bool>,
    /// Per edge: EDGE_NORMAL, EDGE_SEALED or EDGE_SLIT (casing rules).
    edge_kind: Vec<u8>,
    /// Per edge: the two triangles are one domain (no channel, or forced).
    pub open: Vec<bool>,
    /// Per edge: the pair's gap when the edge first appeared [m] (NaN until measured). The gaps
    /// of the packing are solid skeleton, not pore throats: an aperture counts only the opening
    /// since (the thesis calibrates w0 alone against the permeability).
    gap_ref: Vec<f64>,
    pub channel: Vec<bool>,
    /// Aperture w [m], conductance w^3/(12 mu Lp) [m^2/(Pa s)] and flow rate of the last step
    /// from the edge's first triangle to its second (or out of the specimen) [m^2/s]. Aperture
    /// and conductance are current on the `wet` edges (on all edges after a full pass).
    pub aperture: Vec<f64>,
    pub conductance: Vec<f64>,
    pub flow_rate: Vec<f64>,
    /// Edges that can carry flow this step (ascending), the pieces they were found in, and the
    /// edges whose flow rate the last move wrote.
    wet: Vec<u32>,
    piece_wet: Vec<Vec<u32>>,
    /// Edges with an intact bond and the other edges outside the casing (valid while
    /// `classed`) and the bond breaks seen when they were last sorted.
    bonded_edges: Vec<u32>,
    free_edges: Vec<u32>,
    classed: bool,
    breaks_seen: u64,
    moved: Vec<u32>,
    /// Scratch of `apply_forces`: the pressure force on each corner of each triangle, and the
    /// drag of each `moved` channel on its particles [N/m].
    corner_push: Vec<[[f64; 2]; 3]>,
    channel_push: Vec<[f64; 2]>,
    /// Per domain: it has fluid under pressure, or could take some this step (free domains that
    /// are saturated or pressurized, the injection domain, domains held above zero).
    live: Vec<bool>,
    /// Every step whose network is recorded in a frame computes all apertures (0: none).
    pub frame_every: u64,
    pub tri_area: Vec<f64>,
    pub tri_domain: Vec<u32>,
    /// Per edge: the domains of its two triangles (OUTSIDE beyond the hull).
    edge_dom: Vec<[u32; 2]>,
    /// Triangle containing the borehole centre (OUTSIDE without a source).
    pub source_tri: u32,
    /// Per domain: apparent volume V [m^2], capacity Vc [m^2], fluid Vf [m^2], pressure [Pa], and
    /// the pressure it is held at (NaN when free).
    pub volume: Vec<f64>,
    pub capacity: Vec<f64>,
    pub fluid: Vec<f64>,
    pub pressure: Vec<f64>,
    pub held: Vec<f64>,
    /// Triangles of each domain (CSR).
    dom_offset: Vec<u32>,
    dom_tri: Vec<u32>,
    /// Cumulative injected volume and volume that left through held boundaries [m^2].
    pub injected: f64,
    pub drained: f64,
    /// Flow in from and out to held boundaries in the last step [m^2/s].
    pub boundary_in: f64,
    pub boundary_out: f64,
    /// Injection rate while injecting [m^2/s]; the borehole's initial volume [m^2].
    pub injection_rate: f64,
    pub borehole_volume: f64,
    pub injecting: bool,
    neighbor_builds_seen: u64,
    pub domain_rebuilds: u64,
    pub retriangulations: u64,
    pub solver_iterations: u64,
    pub substeps: u32,
    /// Fluid force on each particle in the last step [N/m].
    pub force: Vec<[f64; 2]>,
    sys: System,
    /// Implicit solve: candidate domains of this step, the domains whose flow pressure it set
    /// (reset next step), whether `flux_p` must be rebuilt (new domains), row of each domain and
    /// whether it is in the system (all false between steps).
    cand: Vec<u32>,
    flux_set: Vec<u32>,
    flux_stale: bool,
    active: Vec<bool>,
    /// Live domains, ascending, and the pieces they were found in.
    live_list: Vec<u32>,
    piece_live: Vec<Vec<u32>>,
    /// A pressure of the last update is not finite or above `max_pressure`.
    pressure_bad: bool,
    row_of: Vec<u32>,
    x: Vec<f64>,
    flux_p: Vec<f64>,
}

impl std::fmt::Debug for Flow {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.debug_struct("Flow")
            .field("triangles", &self.topo.tri.len())
            .field("domains", &self.volume.len())
            .field("injected", &self.injected)
            .field("drained", &self.drained)
            .finish()
    }
}

/// Where the fluid of each triangle goes when the network is rebuilt.
struct Shares {
    fluid: Vec<f64>,
    capacity: Vec<f64>,
}

impl Flow {
    /// Triangulate, find channels and domains, and fill the domains with the initial fluid.
    pub fn build(
        params: FlowParams,
        p: &Particles,
        bonds: Option<&Bonds>,
        contacts: &Contacts,
        neighbor_builds: u64,
    ) -> Flow {
        let (topo, locate) = network::triangulate(&p.pos, params.bounds);
        let mut f = Flow {
            topo,
            locate,
            tri_ref: p.pos.clone(),
            edge_contact: Vec::new(),
            edge_bond: Vec::new(),
            forced_open: Vec::new(),
            edge_kind: Vec::new(),
            open: Vec::new(),
            gap_ref: Vec::new(),
            channel: Vec::new(),
            aperture: Vec::new(),
            conductance: Vec::new(),
            flow_rate: Vec::new(),
            wet: Vec::new(),
            piece_wet: Vec::new(),
            bonded_edges: Vec::new(),
            free_edges: Vec::new(),
            classed: false,
            breaks_seen: 0,
            moved: Vec::new(),
            corner_push: Vec::new(),
            channel_push: Vec::new(),
            live: Vec::new(),
            frame_every: 0,
            tri_area: Vec::new(),
            tri_domain: Vec::new(),
            edge_dom: Vec::new(),
            source_tri: OUTSIDE,
            volume: Vec::new(),
            capacity: Vec::new(),
            fluid: Vec::new(),
            pressure: Vec::new(),
            held: Vec::new(),
            dom_offset: Vec::new(),
            dom_tri: Vec::new(),
            injected: 0.0,
            drained: 0.0,
            boundary_in: 0.0,
            boundary_out: 0.0,
            injection_rate: 0.0,
            borehole_volume: 0.0,
            injecting: false,
            neighbor_builds_seen: neighbor_builds,
            domain_rebuilds: 0,
            retriangulations: 0,
            solver_iterations: 0,
            substeps: 1,
            force: vec![[0.0; 2]; p.len()],
            sys: System::default(),
            cand: Vec::new(),
            flux_set: Vec::new(),
            flux_stale: true,
            active: Vec::new(),
            live_list: Vec::new(),
            piece_live: Vec::new(),
            pressure_bad: false,
            row_of: Vec::new(),
            x: Vec::new(),
            flux_p: Vec::new(),
            params,
        };
        f.attach(p, bonds, contacts);
        f.update_areas(p);
        f.update_channels(p, bonds, contacts, true, 0);
        let (dom, n) = group_domains(&f.topo, &f.open);
        f.set_domains(dom, n, p);
        // Initial fluid: the borehole full at zero pressure, the rock at its initial saturation.
        let kf = f.params.bulk_modulus;
        let src_dom = (f.source_tri != OUTSIDE).then(|| f.tri_domain[f.source_tri as usize]);
        let nt = f.topo.tri.len();
        let mut sh = Shares {
            fluid: vec![0.0; nt],
            capacity: vec![0.0; nt],
        };
        for t in 0..nt {
            let a = f.tri_area[t].max(0.0);
            if Some(f.tri_domain[t]) == src_dom {
                sh.capacity[t] = a;
                sh.fluid[t] = a;
            } else {
                sh.capacity[t] = f.params.porosity * a;
                sh.fluid[t] = f.params.initial_saturation * sh.capacity[t];
                if f.params.initial_saturation >= 1.0 {
                    sh.fluid[t] += f.params.initial_pressure * a / kf;
                }
            }
        }
        f.fill(&sh);
        // Fluid of domains held at a boundary pressure is outside the store from the start.
        f.drained = 0.0;
        f.derive_pressures();
        if let Some(d) = src_dom {
            f.borehole_volume = f.volume[d as usize];
        }
        f.injection_rate = match f.params.injection {
            Some(Injection::PressureRate(q)) => {
                q * f.params.time_compression * f.borehole_volume / kf
            }
            Some(Injection::FlowRate(q)) => q * f.params.time_compression,
            None => 0.0,
        };
        f
    }

    pub fn domains(&self) -> usize {
        self.volume.len()
    }

    /// Fluid held in free domains [m^2] (the store of the mass balance).
    pub fn stored(&self) -> f64 {
        let mut s = 0.0;
        for d in 0..self.domains() {
            if self.held[d].is_nan() {
                s += self.fluid[d];
            }
        }
        s
    }

    /// Pressure of the domain holding the borehole [Pa] (0 without one).
    pub fn borehole_pressure(&self) -> f64 {
        if self.source_tri == OUTSIDE {
            0.0
        } else {
            self.pressure[self.tri_domain[self.source_tri as usize] as usize]
        }
    }

    /// Domains with S >= 1 and their share of all domains.
    pub fn saturated(&self) -> usize {
        (0..self.domains())
            .filter(|&d| !self.held[d].is_nan() || self.fluid[d] >= self.capacity[d].max(0.0))
            .count()
    }

    /// Map edges to contact slots and bonds (after every neighbour-list rebuild).
    fn attach(&mut self, _p: &Particles, bonds: Option<&Bonds>, contacts: &Contacts) {
        let ne = self.topo.edge.len();
        self.edge_contact.clear();
        self.edge_bond.clear();
        self.classed = false;
        for e in &self.topo.edge {
            let (i, j) = (e[0], e[1]);
            let c = bsearch_pair(&contacts.i, &contacts.j, i, j);
            let b = match c {
                Some(c) if contacts.bond[c] != NO_INDEX => contacts.bond[c],
                _ => bonds.map_or(NO_INDEX, |b| find_bond(b, i, j)),
            };
            self.edge_contact.push(c.map_or(NO_INDEX, |c| c as u32));
            self.edge_bond.push(b);
        }
        debug_assert_eq!(self.edge_contact.len(), ne);
    }

    /// Triangle areas at the current positions; true if any triangle turned over.
    fn update_areas(&mut self, p: &Particles) -> bool {
        self.tri_area.resize(self.topo.tri.len(), 0.0);
        let tri = &self.topo.tri;
        let size = crate::physics::CHUNK;
        let mut flips = vec![false; tri.len().div_ceil(size)];
        let areas = Pieces::new(&mut self.tri_area, size);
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
    fn update_channels(
        &mut self,
        p: &Particles,
        bonds: Option<&Bonds>,
        contacts: &Contacts,
        all: bool,
        breaks: u64,
    ) -> bool {
        let ne = self.topo.edge.len();
        if self.forced_open.len() != ne {
            self.edge_kind = casing_edges(&self.topo, self.params.casing.as_ref(), &p.pos);
            self.forced_open = sliver_edges(
                &self.topo,
                &self.tri_area,
                &p.pos,
                self.params.rmin,
                &self.edge_kind,
            );
            if self.gap_ref.len() != ne {
                self.gap_ref = vec![f64::NAN; ne];
            }
            self.open = vec![false; ne];
            self.channel = vec![false; ne];
            self.aperture = vec![0.0; ne];
            self.conductance = vec![0.0; ne];
            self.flow_rate = vec![0.0; ne];
            self.moved.clear();
            self.classed = false;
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
    fn update_flags(&mut self, p: &Particles, bonds: Option<&Bonds>, breaks: u64) -> bool {
        let size = crate::physics::CHUNK;
        if !self.classed {
            self.breaks_seen = breaks;
            return self.classify(p, bonds);
        }
        if breaks != self.breaks_seen {
            self.breaks_seen = breaks;
            let edge_bond = &self.edge_bond;
            let intact = |e: &u32| {
                let b = edge_bond[*e as usize];
                bonds.is_some_and(|bs| bs.intact(b as usize))
            };
            let before = self.free_edges.len();
            for &e in &self.bonded_edges {
                if !intact(&e) {
                    self.free_edges.push(e);
                }
            }
            if self.free_edges.len() > before {
                // Sorted, the list serves as a scatter index without a scratch mask.
                self.free_edges.sort_unstable();
                self.bonded_edges.retain(intact);
            }
        }
        let free = &self.free_edges;
        let pieces = free.len().div_ceil(size);
        let mut flips = vec![false; pieces];
        let edges = &self.topo.edge;
        let forced = &self.forced_open;
        let gap_max = self.params.gap_max;
        let ch = Scatter::new(&mut self.channel, free, size);
        let op = Scatter::new(&mut self.open, free, size);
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
    fn classify(&mut self, p: &Particles, bonds: Option<&Bonds>) -> bool {
        let ne = self.topo.edge.len();
        let size = crate::physics::CHUNK;
        let pieces = ne.div_ceil(size);
        let mut flips = vec![false; pieces];
        let mut class = vec![CLASS_FIXED; ne];
        let edges = &self.topo.edge;
        let (edge_bond, forced, kind) = (&self.edge_bond, &self.forced_open, &self.edge_kind);
        let gap_max = self.params.gap_max;
        let gr = Pieces::new(&mut self.gap_ref, size);
        let ch = Pieces::new(&mut self.channel, size);
        let op = Pieces::new(&mut self.open, size);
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
        self.bonded_edges.clear();
        self.free_edges.clear();
        for (e, &c) in class.iter().enumerate() {
            match c {
                CLASS_BONDED => self.bonded_edges.push(e as u32),
                CLASS_FREE => self.free_edges.push(e as u32),
                _ => {}
            }
        }
        self.classed = true;
        flips.contains(&true)
    }

    /// The edges that can carry flow this step, ascending: all of them, or those of the live
    /// domains' triangles and the hull edges on sides held above zero (when few domains are
    /// live), or those the flat test picks.
    fn collect_wet(&mut self, all: bool) {
        let ne = self.topo.edge.len();
        self.wet.clear();
        if all {
            self.wet.extend(0..ne as u32);
            return;
        }
        let live = &self.live_list;
        let side_live = self.params.sides.map(|s| s.is_some_and(|ps| ps != 0.0));
        if live.len() * 8 <= self.live.len() {
            for &d in live {
                let (lo, hi) = (self.dom_offset[d as usize], self.dom_offset[d as usize + 1]);
                for &t in &self.dom_tri[lo as usize..hi as usize] {
                    self.wet.extend_from_slice(&self.topo.tri_edge[t as usize]);
                }
            }
            if side_live.contains(&true) {
                for e in 0..ne {
                    let s = self.topo.edge_side[e];
                    if s != INTERIOR && side_live[s as usize] {
                        self.wet.push(e as u32);
                    }
                }
            }
            self.wet.sort_unstable();
            self.wet.dedup();
            return;
        }
        let size = crate::physics::CHUNK;
        let pieces = ne.div_ceil(size);
        self.piece_wet.resize_with(pieces, Vec::new);
        let (live, edge_dom, edge_side) = (&self.live, &self.edge_dom, &self.topo.edge_side);
        let wl = Pieces::new(&mut self.piece_wet, 1);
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
        for w in &self.piece_wet {
            self.wet.extend_from_slice(w);
        }
    }

    /// Apertures and conductances of the wet edges.
    fn wet_hydraulics(&mut self, p: &Particles, bonds: Option<&Bonds>, contacts: &Contacts) {
        let size = crate::physics::CHUNK;
        let (wet, edges, prm) = (&self.wet, &self.topo.edge, &self.params);
        let (edge_bond, edge_contact, kind) =
            (&self.edge_bond, &self.edge_contact, &self.edge_kind);
        let (gref, channel) = (&self.gap_ref, &self.channel);
        let apt = Scatter::new(&mut self.aperture, wet, size);
        let co = Scatter::new(&mut self.conductance, wet, size);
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

    /// Install a grouping: domain of each triangle, CSR of triangles, held pressures, volumes.
    fn set_domains(&mut self, dom: Vec<u32>, n: usize, p: &Particles) {
        self.tri_domain = dom;
        self.flux_stale = true;
        self.edge_dom = self
            .topo
            .edge_tri
            .iter()
            .map(|t| {
                let b = if t[1] == OUTSIDE {
                    OUTSIDE
                } else {
                    self.tri_domain[t[1] as usize]
                };
                [self.tri_domain[t[0] as usize], b]
            })
            .collect();
        let mut offset = vec![0u32; n + 1];
        for &d in &self.tri_domain {
            offset[d as usize + 1] += 1;
        }
        for d in 0..n {
            offset[d + 1] += offset[d];
        }
        let mut fill = offset.clone();
        let mut list = vec![0u32; self.tri_domain.len()];
        for (t, &d) in self.tri_domain.iter().enumerate() {
            list[fill[d as usize] as usize] = t as u32;
            fill[d as usize] += 1;
        }
        self.dom_offset = offset;
        self.dom_tri = list;
        // A domain open to the outside across a held side takes that side's pressure.
        self.held = vec![f64::NAN; n];
        for e in 0..self.topo.edge.len() {
            let side = self.topo.edge_side[e];
            if side != INTERIOR && self.open[e] {
                if let Some(ps) = self.params.sides[side as usize] {
                    let d = self.tri_domain[self.topo.edge_tri[e][0] as usize] as usize;
                    if self.held[d].is_nan() {
                        self.held[d] = ps;
                    }
                }
            }
        }
        self.volume = (0..n)
            .map(|d| {
                self.dom_tri[self.dom_offset[d] as usize..self.dom_offset[d + 1] as usize]
                    .iter()
                    .map(|&t| self.tri_area[t as usize].max(0.0))
                    .sum()
            })
            .collect();
        if let Some(x) = self.params.source {
            if self.source_tri == OUTSIDE {
                self.source_tri = self.topo.containing(&p.pos, x).unwrap_or(OUTSIDE);
            }
        }
    }

    /// Per-triangle fluid and capacity of the current domains, by area.
    fn shares(&self) -> Shares {
        let nt = self.topo.tri.len();
        let mut sh = Shares {
            fluid: vec![0.0; nt],
            capacity: vec![0.0; nt],
        };
        let kf = self.params.bulk_modulus;
        for t in 0..nt {
            let d = self.tri_domain[t] as usize;
            let a = self.tri_area[t].max(0.0);
            if self.held[d].is_nan() {
                // A domain whose triangles all turned over has no area to split by: equal parts.
                let frac = if self.volume[d] > 0.0 {
                    a / self.volume[d]
                } else {
                    1.0 / (self.dom_offset[d + 1] - self.dom_offset[d]) as f64
                };
                sh.fluid[t] = self.fluid[d] * frac;
                sh.capacity[t] = self.capacity[d] * frac;
            } else {
                sh.capacity[t] = self.params.porosity * a;
                sh.fluid[t] = sh.capacity[t] + self.held[d] * a / kf;
            }
        }
        sh
    }

    /// Sum triangle shares into the current domains; fluid entering held domains leaves the store.
    fn fill(&mut self, sh: &Shares) {
        let n = self.domains();
        self.fluid = vec![0.0; n];
        self.capacity = vec![0.0; n];
        for t in 0..self.topo.tri.len() {
            let d = self.tri_domain[t] as usize;
            if self.held[d].is_nan() {
                self.fluid[d] += sh.fluid[t];
                self.capacity[d] += sh.capacity[t];
            } else {
                self.drained += sh.fluid[t];
            }
        }
        for d in 0..n {
            if !self.held[d].is_nan() {
                let v = self.volume[d];
                self.capacity[d] = self.params.porosity * v;
                self.fluid[d] = self.capacity[d] + self.held[d] * v / self.params.bulk_modulus;
            }
        }
        self.pressure.resize(n, 0.0);
    }

    /// Shares of held domains re-enter the store before a regrouping (they are counted out
    /// again by `fill` if they stay held).
    fn release_held(&mut self, sh: &Shares) {
        for t in 0..self.topo.tri.len() {
            if !self.held[self.tri_domain[t] as usize].is_nan() {
                self.drained -= sh.fluid[t];
            }
        }
    }

    /// Regroup after a change of the channel set; fluid moves with its triangles.
    fn regroup(&mut self, p: &Particles) {
        let sh = self.shares();
        self.release_held(&sh);
        let old_p = self.pressure_by_triangle();
        self.install(p, &sh, &old_p);
        self.domain_rebuilds += 1;
    }

    fn pressure_by_triangle(&self) -> Vec<f64> {
        self.tri_domain
            .iter()
            .map(|&d| self.pressure[d as usize])
            .collect()
    }

    fn warm_start_from(&mut self, tri_p: &[f64]) {
        let n = self.domains();
        self.pressure = (0..n)
            .map(|d| {
                let t = self.dom_tri[self.dom_offset[d] as usize];
                tri_p[t as usize]
            })
            .collect();
    }

    /// New Delaunay triangulation at the current positions; each old triangle's fluid goes to the
    /// new triangle that contains its centroid.
    fn retriangulate(&mut self, p: &Particles, bonds: Option<&Bonds>, contacts: &Contacts) {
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
        let old_ref = std::mem::take(&mut self.gap_ref);
        let (topo, locate) = network::triangulate(&p.pos, self.params.bounds);
        self.topo = topo;
        // Pairs that stay neighbours keep their reference gap.
        self.gap_ref = self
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
                self.drained += sh.fluid[k];
                continue;
            }
            new.fluid[t as usize] += sh.fluid[k];
            new.capacity[t as usize] += sh.capacity[k];
            new_p[t as usize] = old_p[k];
        }
        self.forced_open.clear();
        self.attach(p, bonds, contacts);
        self.update_areas(p);
        self.update_channels(p, bonds, contacts, true, self.breaks_seen);
        self.source_tri = OUTSIDE;
        self.install(p, &new, &new_p);
        self.retriangulations += 1;
    }

    /// Group the triangles into domains and fill them with the triangles' shares (pressures of
    /// the triangles as the solver's warm start).
    fn install(&mut self, p: &Particles, sh: &Shares, tri_p: &[f64]) {
        let (dom, n) = group_domains(&self.topo, &self.open);
        self.set_domains(dom, n, p);
        self.fill(sh);
        self.warm_start_from(tri_p);
        self.derive_pressures();
    }

    /// P = Kf max(0, Vf - Vc) / V for free domains; held domains keep their pressure. Notes
    /// whether any pressure is not finite or above `max_pressure`.
    fn derive_pressures(&mut self) {
        let kf = self.params.bulk_modulus;
        let limit = self.params.max_pressure;
        let (held, fluid, capacity, volume) =
            (&self.held, &self.fluid, &self.capacity, &self.volume);
        let size = crate::physics::CHUNK;
        let pr = Pieces::new(&mut self.pressure, size);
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
    fn update_volumes(&mut self) {
        let n = self.domains();
        self.live.resize(n, false);
        let inj = self.injection_domain();
        let (dom_offset, dom_tri, tri_area) = (&self.dom_offset, &self.dom_tri, &self.tri_area);
        let (held, fluid, pressure) = (&self.held, &self.fluid, &self.pressure);
        let size = crate::physics::CHUNK;
        let vol = Pieces::new(&mut self.volume, size);
        self.piece_live.resize_with(vol.count(), Vec::new);
        let cap = Pieces::new(&mut self.capacity, size);
        let live = Pieces::new(&mut self.live, size);
        let ll = Pieces::new(&mut self.piece_live, 1);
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
        self.live_list.clear();
        for l in &self.piece_live[..vol.count()] {
            self.live_list.extend_from_slice(l);
        }
    }

    /// One step of the fluid, `dt` [s] covering `covers` mechanical steps from `step`: network
    /// update, pressure solve, flows. `breaks` counts the bond breaks so far (any change makes
    /// the network look at its bonded pairs again).
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        p: &Particles,
        bonds: Option<&Bonds>,
        contacts: &Contacts,
        neighbor_builds: u64,
        dt: f64,
        step: u64,
        covers: u64,
        breaks: u64,
    ) -> Result<(), FlowError> {
        if neighbor_builds != self.neighbor_builds_seen {
            self.neighbor_builds_seen = neighbor_builds;
            self.attach(p, bonds, contacts);
            // Far from the triangulated positions the Delaunay property is lost: start afresh.
            let lim = (0.5 * self.params.rmin).powi(2);
            let moved = p
                .pos
                .iter()
                .zip(&self.tri_ref)
                .any(|(a, b)| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) > lim);
            if moved {
                self.update_areas(p);
                self.update_volumes();
                self.retriangulate(p, bonds, contacts);
            }
        }
        if self.update_areas(p) {
            self.update_volumes();
            self.retriangulate(p, bonds, contacts);
        }
        self.update_volumes();
        // A frame records every channel's aperture; the explicit limit needs every conductance.
        let fe = self.frame_every;
        let all = self.params.solver == FluidSolver::Explicit
            || (fe > 0 && (step + covers) / fe > step / fe);
        if self.update_channels(p, bonds, contacts, all, breaks) {
            self.regroup(p);
            self.update_volumes();
            self.collect_wet(all);
            self.wet_hydraulics(p, bonds, contacts);
        }
        match self.params.solver {
            FluidSolver::Implicit => self.implicit(dt),
            FluidSolver::Explicit => self.explicit(dt),
        }
        if self.pressure_bad {
            // Every conductance for the report's explicit limit.
            self.update_channels(p, bonds, contacts, true, breaks);
        }
        self.check(p, dt, step)
    }

    /// Injection into each domain this step [m^2/s].
    fn injection_domain(&self) -> Option<usize> {
        (self.injecting && self.source_tri != OUTSIDE && self.injection_rate > 0.0)
            .then(|| self.tri_domain[self.source_tri as usize] as usize)
    }

    /// The explicit stability limit V / (Kf sum C) over free domains [s].
    pub fn explicit_limit(&self) -> f64 {
        let n = self.domains();
        let mut csum = vec![0.0f64; n];
        for e in 0..self.topo.edge.len() {
            let c = self.conductance[e];
            if c == 0.0 {
                continue;
            }
            let [da, db] = self.edge_dom[e];
            let da = da as usize;
            if db == OUTSIDE {
                if self.params.sides[self.topo.edge_side[e] as usize].is_some() {
                    csum[da] += c;
                }
                continue;
            }
            let db = db as usize;
            if da != db {
                csum[da] += c;
                csum[db] += c;
            }
        }
        let kf = self.params.bulk_modulus;
        (0..n)
            .filter(|&d| self.held[d].is_nan() && csum[d] > 0.0)
            .map(|d| self.volume[d] / (kf * csum[d]))
            .fold(f64::INFINITY, f64::min)
    }

    /// Flows at the pressures `flux_p` (per domain), moved over `h` seconds; returns nothing, but
    /// updates fluid, the boundary tallies and `flow_rate`.
    fn move_fluid(&mut self, h: f64) {
        let mut bin = 0.0;
        let mut bout = 0.0;
        for &e in &self.moved {
            self.flow_rate[e as usize] = 0.0;
        }
        for &e in &self.wet {
            let e = e as usize;
            let c = self.conductance[e];
            if c == 0.0 {
                self.flow_rate[e] = 0.0;
                continue;
            }
            let [da, db] = self.edge_dom[e];
            let da = da as usize;
            let (pb, db) = if db == OUTSIDE {
                match self.params.sides[self.topo.edge_side[e] as usize] {
                    Some(ps) => (ps, usize::MAX),
                    None => {
                        self.flow_rate[e] = 0.0;
                        continue;
                    }
                }
            } else {
                let db = db as usize;
                if db == da {
                    self.flow_rate[e] = 0.0;
                    continue;
                }
                (self.flux_p[db], db)
            };
            let q = c * (self.flux_p[da] - pb);
            self.flow_rate[e] = q;
            let a_free = self.held[da].is_nan();
            let b_free = db != usize::MAX && self.held[db].is_nan();
            if a_free {
                self.fluid[da] -= q * h;
            }
            if b_free {
                self.fluid[db] += q * h;
            }
            // Flow between the store and a held boundary or held domain.
            match (a_free, b_free) {
                (true, false) => {
                    if q > 0.0 {
                        bout += q;
                    } else {
                        bin -= q;
                    }
                    self.drained += q * h;
                }
                (false, true) => {
                    if q < 0.0 {
                        bout -= q;
                    } else {
                        bin += q;
                    }
                    self.drained -= q * h;
                }
                _ => {}
            }
        }
        self.moved.clone_from(&self.wet);
        if let Some(d) = self.injection_domain() {
            if self.held[d].is_nan() {
                self.fluid[d] += self.injection_rate * h;
            } else {
                self.drained += self.injection_rate * h;
            }
            self.injected += self.injection_rate * h;
        }
        self.boundary_in = bin;
        self.boundary_out = bout;
    }

    fn explicit(&mut self, dt: f64) {
        let n = if self.params.substeps {
            let lim = 0.9 * self.explicit_limit();
            if lim.is_finite() && lim > 0.0 {
                (dt / lim).ceil().clamp(1.0, 1e7) as u32
            } else {
                1
            }
        } else {
            1
        };
        self.substeps = n;
        let h = dt / n as f64;
        for _ in 0..n {
            self.flux_p.clone_from(&self.pressure);
            self.move_fluid(h);
            self.derive_pressures();
        }
    }

    fn implicit(&mut self, dt: f64) {
        let n = self.domains();
        let kf = self.params.bulk_modulus;
        let inj = self.injection_domain();
        // Candidates: the live free domains that are saturated or pressurized (ascending). The
        // rest stay at zero pressure this step.
        self.active.resize(n, false);
        self.row_of.resize(n, NO_INDEX);
        let mut cand = std::mem::take(&mut self.cand);
        cand.clear();
        for &d in &self.live_list {
            let d = d as usize;
            let extra = if Some(d) == inj {
                dt * self.injection_rate
            } else {
                0.0
            };
            if self.held[d].is_nan()
                && (self.fluid[d] + extra > self.capacity[d].max(0.0) || self.pressure[d] > 0.0)
            {
                cand.push(d as u32);
                self.active[d] = true;
            }
        }
        let mut active = std::mem::take(&mut self.active);
        for _pass in 0..if cand.is_empty() { 0 } else { 8 } {
            let mut rows = 0u32;
            for &d in &cand {
                let d = d as usize;
                self.row_of[d] = if active[d] {
                    rows += 1;
                    rows - 1
                } else {
                    NO_INDEX
                };
            }
            self.sys.clear(rows as usize);
            self.x.clear();
            for &d in &cand {
                let d = d as usize;
                if active[d] {
                    let r = self.row_of[d] as usize;
                    self.sys.diag[r] = self.volume[d] / kf;
                    self.sys.rhs[r] = self.fluid[d] - self.capacity[d].max(0.0)
                        + if Some(d) == inj {
                            dt * self.injection_rate
                        } else {
                            0.0
                        };
                    self.x.push(self.pressure[d]);
                }
            }
            let known = |s: &Self, d: usize| if s.held[d].is_nan() { 0.0 } else { s.held[d] };
            for &e in &self.wet {
                let e = e as usize;
                let c = self.conductance[e];
                if c == 0.0 {
                    continue;
                }
                let g = dt * c;
                let [da, db] = self.edge_dom[e];
                let da = da as usize;
                if db == OUTSIDE {
                    if let Some(ps) = self.params.sides[self.topo.edge_side[e] as usize] {
                        if active[da] {
                            let r = self.row_of[da] as usize;
                            self.sys.diag[r] += g;
                            self.sys.rhs[r] += g * ps;
                        }
                    }
                    continue;
                }
                let db = db as usize;
                if da == db {
                    continue;
                }
                match (active[da], active[db]) {
                    (true, true) => {
                        let (ra, rb) = (self.row_of[da], self.row_of[db]);
                        self.sys.diag[ra as usize] += g;
                        self.sys.diag[rb as usize] += g;
                        self.sys.links.push((ra, rb, g));
                    }
                    (true, false) => {
                        let r = self.row_of[da] as usize;
                        self.sys.diag[r] += g;
                        self.sys.rhs[r] += g * known(self, db);
                    }
                    (false, true) => {
                        let r = self.row_of[db] as usize;
                        self.sys.diag[r] += g;
                        self.sys.rhs[r] += g * known(self, da);
                    }
                    (false, false) => {}
                }
            }
            let mut x = std::mem::take(&mut self.x);
            let st = self.sys.solve(&mut x, self.params.tolerance, 10_000);
            self.solver_iterations += st.iterations as u64;
            let mut dropped = false;
            for &d in &cand {
                let d = d as usize;
                if active[d] && x[self.row_of[d] as usize] < 0.0 {
                    active[d] = false;
                    dropped = true;
                }
            }
            self.x = x;
            if !dropped {
                break;
            }
        }
        // Flow pressures: held domains at their pressure, candidates at the solution, the rest
        // at zero (kept between steps; only the last candidates need resetting).
        if self.flux_stale || self.flux_p.len() != n {
            self.flux_p.clear();
            self.flux_p
                .extend(self.held.iter().map(|&h| if h.is_nan() { 0.0 } else { h }));
            self.flux_stale = false;
        } else {
            for &d in &self.flux_set {
                self.flux_p[d as usize] = 0.0;
            }
        }
        for &d in &cand {
            let d = d as usize;
            self.flux_p[d] = if active[d] {
                self.x[self.row_of[d] as usize].max(0.0)
            } else {
                0.0
            };
        }
        for &d in &cand {
            active[d as usize] = false;
        }
        self.active = active;
        self.flux_set.clone_from(&cand);
        self.cand = cand;
        self.substeps = 1;
        self.move_fluid(dt);
        self.derive_pressures();
    }

    /// A domain whose pressure is not finite or above `max_pressure`.
    fn unstable(&self) -> Option<usize> {
        let limit = self.params.max_pressure;
        (0..self.domains()).find(|&d| !(self.pressure[d].is_finite() && self.pressure[d] <= limit))
    }

    fn check(&self, p: &Particles, dt: f64, step: u64) -> Result<(), FlowError> {
        let limit = self.params.max_pressure;
        let bad = if self.pressure_bad {
            self.unstable()
        } else {
            None
        };
        if let Some(d) = bad {
            let t = self.topo.tri[self.dom_tri[self.dom_offset[d] as usize] as usize];
            let x = p.pos[t[0] as usize];
            return Err(FlowError {
                step,
                domain: d,
                pressure: self.pressure[d],
                x: x[0],
                y: x[1],
                limit,
                solver: match self.params.solver {
                    FluidSolver::Explicit => "explicit",
                    FluidSolver::Implicit => "implicit",
                },
                substep: dt / self.substeps as f64,
                stable: self.explicit_limit(),
            });
        }
        Ok(())
    }

    /// Pressure on each particle bounding a domain, 2 P r sin(phi) along the corner bisector
    /// (eq 5.9), and viscous drag (w/2) dP on both particles of a channel, along the flow
    /// (eq 5.8). Added to `p.force`; also kept in `self.force`.
    pub fn apply_forces(&mut self, p: &mut Particles) {
        // The forces of the corners and channels are computed on the team, and then summed on
        // each particle in the serial order (its corners by triangle, then its channels in
        // `moved` order), so they are the same bits on any count of threads.
        let (tri, pressure, tri_domain) = (&self.topo.tri, &self.pressure, &self.tri_domain);
        let (pos, radius) = (&p.pos, &p.radius);
        self.corner_push.resize(tri.len(), [[0.0; 2]; 3]);
        {
            let push = Pieces::new(&mut self.corner_push, CHUNK);
            team::for_pieces(push.count(), &|c| {
                for (o, out) in push.piece(c).iter_mut().enumerate() {
                    let t = c * CHUNK + o;
                    let pr = pressure[tri_domain[t] as usize];
                    if pr == 0.0 {
                        continue;
                    }
                    let v = tri[t];
                    let chords = corner_chords(pos, v);
                    for (k, f) in out.iter_mut().enumerate() {
                        let mag = pr * radius[v[k] as usize];
                        *f = [mag * chords[k][0], mag * chords[k][1]];
                    }
                }
            });
        }
        // Local borrows: through `self` every store to `force` would reload the other fields.
        let force = &mut self.force[..];
        force.fill([0.0; 2]);
        for ((v, push), &d) in tri.iter().zip(&self.corner_push).zip(tri_domain) {
            // Triangles of domains without pressure add nothing (not even a zero).
            if pressure[d as usize] == 0.0 {
                continue;
            }
            for k in 0..3 {
                let f = &mut force[v[k] as usize];
                f[0] -= push[k][0];
                f[1] -= push[k][1];
            }
        }
        // The drag of each channel that moved fluid (on the team), then added to its two
        // particles in `moved` order.
        self.channel_push.resize(self.moved.len(), [0.0; 2]);
        {
            let (moved, flow_rate, flux_p) = (&self.moved, &self.flow_rate, &self.flux_p);
            let (topo, aperture, sides) = (&self.topo, &self.aperture, &self.params.sides);
            let push = Pieces::new(&mut self.channel_push, CHUNK);
            team::for_pieces(push.count(), &|c| {
                for (o, out) in push.piece(c).iter_mut().enumerate() {
                    let e = moved[c * CHUNK + o] as usize;
                    if flow_rate[e] == 0.0 {
                        continue;
                    }
                    let [ta, tb] = topo.edge_tri[e];
                    let pa = flux_p[tri_domain[ta as usize] as usize];
                    let pb = if tb == OUTSIDE {
                        sides[topo.edge_side[e] as usize].unwrap_or(pa)
                    } else {
                        flux_p[tri_domain[tb as usize] as usize]
                    };
                    let [i, j] = topo.edge[e];
                    let (i, j) = (i as usize, j as usize);
                    // Normal of the edge pointing away from the first triangle's third vertex.
                    let tv = topo.tri[ta as usize];
                    let k = tv
                        .iter()
                        .find(|&&v| v as usize != i && v as usize != j)
                        .copied()
                        .unwrap_or(0) as usize;
                    let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
                    let mut n = unit([-d[1], d[0]]);
                    let to_k = [pos[k][0] - pos[i][0], pos[k][1] - pos[i][1]];
                    if n[0] * to_k[0] + n[1] * to_k[1] > 0.0 {
                        n = [-n[0], -n[1]];
                    }
                    let f = 0.5 * aperture[e] * (pa - pb);
                    *out = [f * n[0], f * n[1]];
                }
            });
        }
        let (force, flow_rate, edge) = (&mut self.force[..], &self.flow_rate, &self.topo.edge);
        for (&e, push) in self.moved.iter().zip(&self.channel_push) {
            let e = e as usize;
            if flow_rate[e] == 0.0 {
                continue;
            }
            for q in edge[e] {
                let f = &mut force[q as usize];
                f[0] += push[0];
                f[1] += push[1];
            }
        }
        let force = &self.force;
        let total = Pieces::new(&mut p.force, CHUNK);
        team::for_pieces(total.count(), &|c| {
            for (o, t) in total.piece(c).iter_mut().enumerate() {
                let f = force[c * CHUNK + o];
                t[0] += f[0];
                t[1] += f[1];
            }
        });
    }

    /// Stiffness the fluid adds to each particle's translation [N/m], a Gershgorin row bound of
    /// dF/dx through eq 5.4: Kf c_i (sum of the chords c of the domain's corners in the triangle)
    /// / V, with chord c = 2 r sin(phi).
    pub fn stiffness(&self, p: &Particles) -> Vec<f64> {
        let mut k = vec![0.0; p.len()];
        let kf = self.params.bulk_modulus;
        for (t, v) in self.topo.tri.iter().enumerate() {
            let vol = self.volume[self.tri_domain[t] as usize];
            if vol <= 0.0 {
                continue;
            }
            let unit_chords = corner_chords(&p.pos, *v);
            let chord: [f64; 3] = std::array::from_fn(|kk| {
                let c = unit_chords[kk];
                p.radius[v[kk] as usize] * (c[0] * c[0] + c[1] * c[1]).sqrt()
            });
            let sum: f64 = chord.iter().sum();
            for kk in 0..3 {
                k[v[kk] as usize] += kf * chord[kk] * sum / vol;
            }
        }
        k
    }

    /// The network as recorded in a frame.
    pub fn frame(&self, p: &Particles) -> FlowFrame {
        let n = self.domains();
        let mut fr = FlowFrame {
            pressure: self.pressure.clone(),
            volume: self.volume.clone(),
            saturation: (0..n)
                .map(|d| {
                    if !self.held[d].is_nan() {
                        1.0
                    } else if self.capacity[d] > 0.0 {
                        self.fluid[d] / self.capacity[d]
                    } else {
                        1.0
                    }
                })
                .collect(),
            ..FlowFrame::default()
        };
        // (id, storage index) of each domain's bounding particles, in id order.
        let mut verts: Vec<(u32, u32)> = Vec::new();
        for d in 0..n {
            verts.clear();
            for &t in &self.dom_tri[self.dom_offset[d] as usize..self.dom_offset[d + 1] as usize] {
                verts.extend(
                    self.topo.tri[t as usize]
                        .iter()
                        .map(|&q| (p.id[q as usize].0, q)),
                );
            }
            verts.sort_unstable();
            verts.dedup();
            let mut c = [0.0; 2];
            for &(_, q) in &verts {
                c[0] += p.pos[q as usize][0];
                c[1] += p.pos[q as usize][1];
            }
            let m = verts.len().max(1) as f64;
            fr.centroid.push([c[0] / m, c[1] / m]);
            fr.vertex_count.push(verts.len() as u32);
            fr.vertices.extend(verts.iter().map(|v| v.0));
        }
        for e in 0..self.topo.edge.len() {
            if self.channel[e] {
                let [i, j] = self.topo.edge[e];
                fr.channel_i.push(p.id[i as usize].0);
                fr.channel_j.push(p.id[j as usize].0);
                fr.aperture.push(self.aperture[e]);
                fr.flow_rate.push(self.flow_rate[e]);
            }
        }
        fr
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

/// The corner chords of triangle `v` on unit circles: for corner k, the chord between the points
/// where a unit circle about the vertex crosses its two edges, turned to point into the triangle
/// along the corner's bisector; its length is 2 sin(phi_k / 2). A pressure p in the triangle
/// pushes the particle of radius r at corner k out of it with p r times this vector (eq 5.9). Each
/// edge's direction is computed once for the two corners it bounds.
fn corner_chords(pos: &[[f64; 2]], v: [u32; 3]) -> [[f64; 2]; 3] {
    let x = v.map(|a| pos[a as usize]);
    // Edge k runs from vertex k to vertex k + 1.
    let e: [[f64; 2]; 3] = std::array::from_fn(|k| {
        let b = x[(k + 1) % 3];
        unit([b[0] - x[k][0], b[1] - x[k][1]])
    });
    std::array::from_fn(|k| {
        let e1 = e[k];
        let e2 = [-e[(k + 2) % 3][0], -e[(k + 2) % 3][1]];
        // e2 - e1 turned by -90 degrees lies along the bisector e1 + e2, one way or the other.
        let d = [e2[1] - e1[1], e1[0] - e2[0]];
        if d[0] * (e1[0] + e2[0]) + d[1] * (e1[1] + e2[1]) < 0.0 {
            [-d[0], -d[1]]
        } else {
            d
        }
    })
}

fn unit(v: [f64; 2]) -> [f64; 2] {
    let l = (v[0] * v[0] + v[1] * v[1]).sqrt();
    if l > 0.0 {
        [v[0] / l, v[1] / l]
    } else {
        [0.0, 0.0]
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Each corner chord is 2 sin(phi / 2) long along the corner's inward bisector, for
    /// triangles of either orientation, sharp and blunt.
    #[test]
    fn corner_chords_are_twice_the_half_angle_sine_along_the_bisector() {
        let shapes = [
            [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]],
            [[0.3, -0.2], [2.1, 0.4], [0.9, 0.05]],
            [[1e-3, 2e-3], [1.5e-3, 2.1e-3], [0.2e-3, 4e-3]],
            [[0.0, 0.0], [1.0, 0.0], [0.5, 1e-4]],
        ];
        for pos in shapes {
            let chords = corner_chords(&pos, [0, 1, 2]);
            for (k, c) in chords.iter().enumerate() {
                let a = pos[k];
                let (b, d) = (pos[(k + 1) % 3], pos[(k + 2) % 3]);
                let t1 = (b[1] - a[1]).atan2(b[0] - a[0]);
                let t2 = (d[1] - a[1]).atan2(d[0] - a[0]);
                // The shorter turn from edge 1 to edge 2; the bisector lies halfway along it.
                let pi = std::f64::consts::PI;
                let turn = (t2 - t1 + 3.0 * pi).rem_euclid(2.0 * pi) - pi;
                let phi = turn.abs();
                let len = (c[0] * c[0] + c[1] * c[1]).sqrt();
                assert!(
                    (len - 2.0 * (phi / 2.0).sin()).abs() < 1e-13,
                    "{pos:?} corner {k}"
                );
                let off =
                    (c[1].atan2(c[0]) - (t1 + turn / 2.0) + 3.0 * pi).rem_euclid(2.0 * pi) - pi;
                assert!(
                    off.abs() < 1e-12,
                    "{pos:?} corner {k}: {off:e} off the bisector"
                );
                // Into the triangle: towards its centroid.
                let centroid = [
                    (pos[0][0] + pos[1][0] + pos[2][0]) / 3.0,
                    (pos[0][1] + pos[1][1] + pos[2][1]) / 3.0,
                ];
                let to_c = [centroid[0] - a[0], centroid[1] - a[1]];
                assert!(
                    c[0] * to_c[0] + c[1] * to_c[1] > 0.0,
                    "{pos:?} corner {k} points out"
                );
            }
        }
    }
}
