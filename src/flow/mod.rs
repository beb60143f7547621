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
//!
//! One file per concept: `params` (the fixed settings), `network` (the triangulation and its
//! edges), `edges` (the channel rule), `domains` (grouping, regrouping, pressures and volumes),
//! `advance` (the explicit and implicit steps and the guard), `solve` (the implicit step's linear
//! system), `forces` (on the particles), `frames` and `checkpoint` (what the archives keep). This
//! file holds the state and the step that calls them in order.

mod advance;
pub mod checkpoint;
mod domains;
mod edges;
mod forces;
mod frames;
pub mod network;
mod params;
pub mod solve;

pub use crate::archive::frames::FlowFrame;
pub use checkpoint::FlowState;
pub use params::{CasingSeal, FlowError, FlowParams};

use crate::config::{FluidSolver, Injection};
use crate::physics::CHUNK;
use crate::state::{Bonds, Contacts, Particles, NO_INDEX};
use crate::team::{self, Pieces, Scatter};
use domains::Shares;
use network::{group_domains, signed_area, Locator, Topology, INTERIOR, OUTSIDE, SLIVER_AREA};
use solve::System;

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

/// The pore network and its fluid. The state is grouped by concept: the edges and the channel
/// rule ([`Edges`]), the triangles and domains ([`Domains`]), the volume ledger ([`Ledger`]), the
/// counters ([`Counters`]) and the scratch of the implicit solve and the fluid forces.
pub struct Flow {
    pub params: FlowParams,
    pub topo: Topology,
    locate: Locator,
    /// Positions at the last triangulation [m].
    tri_ref: Vec<[f64; 2]>,
    pub edges: Edges,
    pub dom: Domains,
    pub ledger: Ledger,
    pub counters: Counters,
    solver: SolverScratch,
    push: ForceScratch,
    /// Fluid force on each particle [N/m], computed when the network last advanced and added
    /// to the particles at every step until it advances again.
    pub force: Vec<[f64; 2]>,
    /// Every step whose network is recorded in a frame computes all apertures (0: none).
    pub frame_every: u64,
    /// A pressure of the last update is not finite or above `max_pressure`.
    pressure_bad: bool,
}

/// Per-edge state of the network (indexed like `Topology::edge`) and the edge lists of the step.
#[derive(Default)]
pub struct Edges {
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
}

/// Per-triangle and per-domain state: the grouping of triangles into domains and each domain's
/// volumes and pressure.
pub struct Domains {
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
    /// Per domain: it has fluid under pressure, or could take some this step (free domains that
    /// are saturated or pressurized, the injection domain, domains held above zero).
    live: Vec<bool>,
    /// Live domains, ascending, and the pieces they were found in.
    live_list: Vec<u32>,
    piece_live: Vec<Vec<u32>>,
}

/// The fluid volume ledger of the mass balance.
#[derive(Default)]
pub struct Ledger {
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
}

/// What the network has done so far (reported in `/results` and the checkpoint).
pub struct Counters {
    /// The neighbour-list build the edge maps were attached at.
    neighbor_builds_seen: u64,
    pub domain_rebuilds: u64,
    pub retriangulations: u64,
    pub solver_iterations: u64,
    /// Fluid substeps of the last step.
    pub substeps: u32,
}

/// Scratch of the implicit solve: the linear system, candidate domains of this step, the
/// domains whose flow pressure it set (reset next step), whether `flux_p` must be rebuilt (new
/// domains), row of each domain and whether it is in the system (all false between steps).
struct SolverScratch {
    sys: System,
    cand: Vec<u32>,
    flux_set: Vec<u32>,
    flux_stale: bool,
    active: Vec<bool>,
    row_of: Vec<u32>,
    x: Vec<f64>,
    flux_p: Vec<f64>,
}

/// Scratch of `update_forces`: the pressure force on each corner of each triangle, and the drag
/// of each channel on its particles (+0.0 for channels that moved no fluid) [N/m].
#[derive(Default)]
struct ForceScratch {
    corner_push: Vec<[[f64; 2]; 3]>,
    edge_push: Vec<[f64; 2]>,
}

impl std::fmt::Debug for Flow {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.debug_struct("Flow")
            .field("triangles", &self.topo.tri.len())
            .field("domains", &self.dom.volume.len())
            .field("injected", &self.ledger.injected)
            .field("drained", &self.ledger.drained)
            .finish()
    }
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
            edges: Edges::default(),
            dom: Domains {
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
                live: Vec::new(),
                live_list: Vec::new(),
                piece_live: Vec::new(),
            },
            ledger: Ledger::default(),
            counters: Counters {
                neighbor_builds_seen: neighbor_builds,
                domain_rebuilds: 0,
                retriangulations: 0,
                solver_iterations: 0,
                substeps: 1,
            },
            solver: SolverScratch {
                sys: System::default(),
                cand: Vec::new(),
                flux_set: Vec::new(),
                flux_stale: true,
                active: Vec::new(),
                row_of: Vec::new(),
                x: Vec::new(),
                flux_p: Vec::new(),
            },
            push: ForceScratch::default(),
            force: vec![[0.0; 2]; p.len()],
            frame_every: 0,
            pressure_bad: false,
            params,
        };
        f.attach(p, bonds, contacts);
        f.update_areas(p);
        f.update_channels(p, bonds, contacts, true, 0);
        let (dom, n) = group_domains(&f.topo, &f.edges.open);
        f.set_domains(dom, n, p);
        // Initial fluid: the borehole full at zero pressure, the rock at its initial saturation.
        let kf = f.params.bulk_modulus;
        let src_dom =
            (f.dom.source_tri != OUTSIDE).then(|| f.dom.tri_domain[f.dom.source_tri as usize]);
        let nt = f.topo.tri.len();
        let mut sh = Shares {
            fluid: vec![0.0; nt],
            capacity: vec![0.0; nt],
        };
        for t in 0..nt {
            let a = f.dom.tri_area[t].max(0.0);
            if Some(f.dom.tri_domain[t]) == src_dom {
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
        f.ledger.drained = 0.0;
        f.derive_pressures();
        if let Some(d) = src_dom {
            f.ledger.borehole_volume = f.dom.volume[d as usize];
        }
        f.ledger.injection_rate = match f.params.injection {
            Some(Injection::PressureRate(q)) => {
                q * f.params.time_compression * f.ledger.borehole_volume / kf
            }
            Some(Injection::FlowRate(q)) => q * f.params.time_compression,
            None => 0.0,
        };
        f
    }

    pub fn domains(&self) -> usize {
        self.dom.volume.len()
    }

    /// Fluid held in free domains [m^2] (the store of the mass balance).
    pub fn stored(&self) -> f64 {
        let mut s = 0.0;
        for d in 0..self.domains() {
            if self.dom.held[d].is_nan() {
                s += self.dom.fluid[d];
            }
        }
        s
    }

    /// Pressure of the domain holding the borehole [Pa] (0 without one).
    pub fn borehole_pressure(&self) -> f64 {
        if self.dom.source_tri == OUTSIDE {
            0.0
        } else {
            self.dom.pressure[self.dom.tri_domain[self.dom.source_tri as usize] as usize]
        }
    }

    /// Domains with S >= 1 and their share of all domains.
    pub fn saturated(&self) -> usize {
        (0..self.domains())
            .filter(|&d| {
                !self.dom.held[d].is_nan() || self.dom.fluid[d] >= self.dom.capacity[d].max(0.0)
            })
            .count()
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
        if neighbor_builds != self.counters.neighbor_builds_seen {
            self.counters.neighbor_builds_seen = neighbor_builds;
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
}
