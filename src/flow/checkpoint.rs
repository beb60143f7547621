//! The pore network's restart state: what a resumed run needs to continue bit for bit.
//!
//! The network carries history that cannot be derived from the particles alone: the positions it
//! was last triangulated at, each edge's reference gap, the sliver merges of that triangulation,
//! the domain grouping and each domain's fluid, capacity and pressure. Everything else (edge to
//! contact/bond maps, edge classes, wet and live lists, triangle areas) is rebuilt from these
//! and the restored mechanics; the lazy paths give the same bits as a fresh evaluation (tested
//! in `tests/flow.rs`).

use super::{network, Domains, Edges, Flow, Ledger};
pub use crate::archive::checkpoint::FlowState;
use crate::state::{Bonds, Contacts, Particles, NO_INDEX};

/// Per-edge flag bits of [`FlowState::edge_flags`].
const FORCED: u8 = 1;
const OPEN: u8 = 2;
const CHANNEL: u8 = 4;

/// One list of the fields behind each packed checkpoint array, read by `capture` and written by
/// `restore`, so that the two cannot fall out of step.
macro_rules! columns {
    ($name:ident, $name_mut:ident, [$t:ty; $n:literal], [$($f:ident),+]) => {
        fn $name(&self) -> [&$t; $n] {
            [$(&self.$f),+]
        }
        fn $name_mut(&mut self) -> [&mut $t; $n] {
            [$(&mut self.$f),+]
        }
    };
}

impl Edges {
    // Per edge: reference gap [m], aperture [m], conductance [m^2/(Pa s)], flow rate [m^2/s].
    columns!(
        edge_columns,
        edge_columns_mut,
        [Vec<f64>; 4],
        [gap_ref, aperture, conductance, flow_rate]
    );
}

impl Domains {
    // Per domain: volume, capacity, fluid [m^2], pressure, held pressure [Pa].
    columns!(
        domain_columns,
        domain_columns_mut,
        [Vec<f64>; 5],
        [volume, capacity, fluid, pressure, held]
    );
}

impl Ledger {
    // Injected, drained [m^2], boundary in, out, injection rate [m^2/s], borehole volume [m^2].
    columns!(
        scalars,
        scalars_mut,
        [f64; 6],
        [
            injected,
            drained,
            boundary_in,
            boundary_out,
            injection_rate,
            borehole_volume
        ]
    );
}

impl Flow {
    /// The state a resumed run restores with [`Flow::restore`].
    pub fn capture(&self) -> FlowState {
        let ne = self.topo.edge.len();
        let value = |v: &[f64], e: usize| v.get(e).copied().unwrap_or(0.0);
        let flag = |v: &[bool], e: usize, bit: u8| if v.get(e) == Some(&true) { bit } else { 0 };
        let [gap, rest @ ..] = self.edges.edge_columns();
        FlowState {
            tri_ref: self.tri_ref.clone(),
            edge_values: (0..ne)
                .map(|e| {
                    let mut v = [gap.get(e).copied().unwrap_or(f64::NAN); 4];
                    for (x, c) in v[1..].iter_mut().zip(rest) {
                        *x = value(c, e);
                    }
                    v
                })
                .collect(),
            edge_flags: (0..ne)
                .map(|e| {
                    flag(&self.edges.forced_open, e, FORCED)
                        | flag(&self.edges.open, e, OPEN)
                        | flag(&self.edges.channel, e, CHANNEL)
                })
                .collect(),
            edge_kind: self.edges.edge_kind.clone(),
            moved: self.edges.moved.clone(),
            tri_domain: self.dom.tri_domain.clone(),
            domain_values: (0..self.domains())
                .map(|d| self.dom.domain_columns().map(|c| c[d]))
                .collect(),
            flux_p: self.solver.flux_p.clone(),
            flux_set: self.solver.flux_set.clone(),
            scalars: self.ledger.scalars().map(|x| *x),
            counts: [
                self.dom.source_tri as u64,
                self.ledger.injecting as u64,
                self.counters.neighbor_builds_seen,
                self.counters.domain_rebuilds,
                self.counters.retriangulations,
                self.counters.solver_iterations,
                self.counters.substeps as u64,
                self.solver.flux_stale as u64,
            ],
            force: self.force.clone(),
        }
    }

    /// Continue from a captured state; the particles, bonds and contacts must already be
    /// restored. Errors if the state does not fit the network it describes.
    pub fn restore(
        &mut self,
        st: &FlowState,
        p: &Particles,
        bonds: Option<&Bonds>,
        contacts: &Contacts,
    ) -> Result<(), String> {
        if st.tri_ref.len() != p.len() || st.force.len() != p.len() {
            return Err(format!(
                "fluid checkpoint holds {} particles and forces on {}, the scene {} particles",
                st.tri_ref.len(),
                st.force.len(),
                p.len()
            ));
        }
        // The triangulation is a function of the positions it was made at.
        let (topo, locate) = network::triangulate(&st.tri_ref, self.params.bounds);
        let (ne, nt, nd) = (topo.edge.len(), topo.tri.len(), st.domain_values.len());
        if st.edge_values.len() != ne
            || st.edge_flags.len() != ne
            || st.edge_kind.len() != ne
            || st.tri_domain.len() != nt
            || st.tri_domain.iter().any(|&d| d as usize >= nd)
        {
            return Err(format!(
                "fluid checkpoint holds {} edges and {} triangles; its triangulation has {ne} and {nt}",
                st.edge_values.len(),
                st.tri_domain.len()
            ));
        }
        self.topo = topo;
        self.locate = locate;
        self.tri_ref.clone_from(&st.tri_ref);
        for (k, c) in self.edges.edge_columns_mut().into_iter().enumerate() {
            *c = st.edge_values.iter().map(|v| v[k]).collect();
        }
        let bit = |b: u8| st.edge_flags.iter().map(|f| f & b != 0).collect::<Vec<_>>();
        self.edges.forced_open = bit(FORCED);
        self.edges.open = bit(OPEN);
        self.edges.channel = bit(CHANNEL);
        self.edges.edge_kind.clone_from(&st.edge_kind);
        self.edges.moved.clone_from(&st.moved);
        // Edge maps and classes from the restored contacts; the next step classes afresh.
        self.attach(p, bonds, contacts);
        self.update_areas(p);
        self.set_domains(st.tri_domain.clone(), nd, p);
        self.dom.source_tri = st.counts[0] as u32;
        for (k, c) in self.dom.domain_columns_mut().into_iter().enumerate() {
            *c = st.domain_values.iter().map(|v| v[k]).collect();
        }
        self.solver.flux_p.clone_from(&st.flux_p);
        self.solver.flux_set.clone_from(&st.flux_set);
        self.solver.flux_stale = st.counts[7] != 0;
        self.dom.live = vec![false; nd];
        self.dom.live_list.clear();
        self.solver.active = vec![false; nd];
        self.solver.row_of = vec![NO_INDEX; nd];
        for (x, v) in self.ledger.scalars_mut().into_iter().zip(st.scalars) {
            *x = v;
        }
        self.ledger.injecting = st.counts[1] != 0;
        self.counters.neighbor_builds_seen = st.counts[2];
        self.counters.domain_rebuilds = st.counts[3];
        self.counters.retriangulations = st.counts[4];
        self.counters.solver_iterations = st.counts[5];
        self.counters.substeps = st.counts[6] as u32;
        self.force.clone_from(&st.force);
        Ok(())
    }
}
