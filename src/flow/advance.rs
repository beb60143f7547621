//! The fluid's time step: the explicit scheme with its stability limit, the implicit (backward
//! Euler) one with its linear system, and the guard against blow-ups.

use super::*;

impl Flow {
    /// Injection into each domain this step [m^2/s].
    pub(super) fn injection_domain(&self) -> Option<usize> {
        (self.ledger.injecting
            && self.dom.source_tri != OUTSIDE
            && self.ledger.injection_rate > 0.0)
            .then(|| self.dom.tri_domain[self.dom.source_tri as usize] as usize)
    }

    /// The explicit stability limit V / (Kf sum C) over free domains [s].
    pub fn explicit_limit(&self) -> f64 {
        let n = self.domains();
        let mut csum = vec![0.0f64; n];
        for e in 0..self.topo.edge.len() {
            let c = self.edges.conductance[e];
            if c == 0.0 {
                continue;
            }
            let [da, db] = self.dom.edge_dom[e];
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
            .filter(|&d| self.dom.held[d].is_nan() && csum[d] > 0.0)
            .map(|d| self.dom.volume[d] / (kf * csum[d]))
            .fold(f64::INFINITY, f64::min)
    }

    /// Flows at the pressures `flux_p` (per domain), moved over `h` seconds; returns nothing, but
    /// updates fluid, the boundary tallies and `flow_rate`.
    pub(super) fn move_fluid(&mut self, h: f64) {
        let mut bin = 0.0;
        let mut bout = 0.0;
        for &e in &self.edges.moved {
            self.edges.flow_rate[e as usize] = 0.0;
        }
        for &e in &self.edges.wet {
            let e = e as usize;
            let c = self.edges.conductance[e];
            if c == 0.0 {
                self.edges.flow_rate[e] = 0.0;
                continue;
            }
            let [da, db] = self.dom.edge_dom[e];
            let da = da as usize;
            let (pb, db) = if db == OUTSIDE {
                match self.params.sides[self.topo.edge_side[e] as usize] {
                    Some(ps) => (ps, usize::MAX),
                    None => {
                        self.edges.flow_rate[e] = 0.0;
                        continue;
                    }
                }
            } else {
                let db = db as usize;
                if db == da {
                    self.edges.flow_rate[e] = 0.0;
                    continue;
                }
                (self.solver.flux_p[db], db)
            };
            let q = c * (self.solver.flux_p[da] - pb);
            self.edges.flow_rate[e] = q;
            let a_free = self.dom.held[da].is_nan();
            let b_free = db != usize::MAX && self.dom.held[db].is_nan();
            if a_free {
                self.dom.fluid[da] -= q * h;
            }
            if b_free {
                self.dom.fluid[db] += q * h;
            }
            // Flow between the store and a held boundary or held domain.
            match (a_free, b_free) {
                (true, false) => {
                    if q > 0.0 {
                        bout += q;
                    } else {
                        bin -= q;
                    }
                    self.ledger.drained += q * h;
                }
                (false, true) => {
                    if q < 0.0 {
                        bout -= q;
                    } else {
                        bin += q;
                    }
                    self.ledger.drained -= q * h;
                }
                _ => {}
            }
        }
        self.edges.moved.clone_from(&self.edges.wet);
        if let Some(d) = self.injection_domain() {
            if self.dom.held[d].is_nan() {
                self.dom.fluid[d] += self.ledger.injection_rate * h;
            } else {
                self.ledger.drained += self.ledger.injection_rate * h;
            }
            self.ledger.injected += self.ledger.injection_rate * h;
        }
        self.ledger.boundary_in = bin;
        self.ledger.boundary_out = bout;
    }

    pub(super) fn explicit(&mut self, dt: f64) {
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
        self.counters.substeps = n;
        let h = dt / n as f64;
        for _ in 0..n {
            self.solver.flux_p.clone_from(&self.dom.pressure);
            self.move_fluid(h);
            self.derive_pressures();
        }
    }

    pub(super) fn implicit(&mut self, dt: f64) {
        let n = self.domains();
        let kf = self.params.bulk_modulus;
        let inj = self.injection_domain();
        // Candidates: the live free domains that are saturated or pressurized (ascending). The
        // rest stay at zero pressure this step.
        self.solver.active.resize(n, false);
        self.solver.row_of.resize(n, NO_INDEX);
        let mut cand = std::mem::take(&mut self.solver.cand);
        cand.clear();
        for &d in &self.dom.live_list {
            let d = d as usize;
            let extra = if Some(d) == inj {
                dt * self.ledger.injection_rate
            } else {
                0.0
            };
            if self.dom.held[d].is_nan()
                && (self.dom.fluid[d] + extra > self.dom.capacity[d].max(0.0)
                    || self.dom.pressure[d] > 0.0)
            {
                cand.push(d as u32);
                self.solver.active[d] = true;
            }
        }
        let mut active = std::mem::take(&mut self.solver.active);
        for _pass in 0..if cand.is_empty() { 0 } else { 8 } {
            let mut rows = 0u32;
            for &d in &cand {
                let d = d as usize;
                self.solver.row_of[d] = if active[d] {
                    rows += 1;
                    rows - 1
                } else {
                    NO_INDEX
                };
            }
            self.solver.sys.clear(rows as usize);
            self.solver.x.clear();
            for &d in &cand {
                let d = d as usize;
                if active[d] {
                    let r = self.solver.row_of[d] as usize;
                    self.solver.sys.diag[r] = self.dom.volume[d] / kf;
                    self.solver.sys.rhs[r] = self.dom.fluid[d] - self.dom.capacity[d].max(0.0)
                        + if Some(d) == inj {
                            dt * self.ledger.injection_rate
                        } else {
                            0.0
                        };
                    self.solver.x.push(self.dom.pressure[d]);
                }
            }
            let known = |s: &Self, d: usize| {
                if s.dom.held[d].is_nan() {
                    0.0
                } else {
                    s.dom.held[d]
                }
            };
            for &e in &self.edges.wet {
                let e = e as usize;
                let c = self.edges.conductance[e];
                if c == 0.0 {
                    continue;
                }
                let g = dt * c;
                let [da, db] = self.dom.edge_dom[e];
                let da = da as usize;
                if db == OUTSIDE {
                    if let Some(ps) = self.params.sides[self.topo.edge_side[e] as usize] {
                        if active[da] {
                            let r = self.solver.row_of[da] as usize;
                            self.solver.sys.diag[r] += g;
                            self.solver.sys.rhs[r] += g * ps;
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
                        let (ra, rb) = (self.solver.row_of[da], self.solver.row_of[db]);
                        self.solver.sys.diag[ra as usize] += g;
                        self.solver.sys.diag[rb as usize] += g;
                        self.solver.sys.links.push((ra, rb, g));
                    }
                    (true, false) => {
                        let r = self.solver.row_of[da] as usize;
                        self.solver.sys.diag[r] += g;
                        self.solver.sys.rhs[r] += g * known(self, db);
                    }
                    (false, true) => {
                        let r = self.solver.row_of[db] as usize;
                        self.solver.sys.diag[r] += g;
                        self.solver.sys.rhs[r] += g * known(self, da);
                    }
                    (false, false) => {}
                }
            }
            let mut x = std::mem::take(&mut self.solver.x);
            let st = self.solver.sys.solve(&mut x, self.params.tolerance, 10_000);
            self.counters.solver_iterations += st.iterations as u64;
            let mut dropped = false;
            for &d in &cand {
                let d = d as usize;
                if active[d] && x[self.solver.row_of[d] as usize] < 0.0 {
                    active[d] = false;
                    dropped = true;
                }
            }
            self.solver.x = x;
            if !dropped {
                break;
            }
        }
        // Flow pressures: held domains at their pressure, candidates at the solution, the rest
        // at zero (kept between steps; only the last candidates need resetting).
        if self.solver.flux_stale || self.solver.flux_p.len() != n {
            self.solver.flux_p.clear();
            self.solver.flux_p.extend(
                self.dom
                    .held
                    .iter()
                    .map(|&h| if h.is_nan() { 0.0 } else { h }),
            );
            self.solver.flux_stale = false;
        } else {
            for &d in &self.solver.flux_set {
                self.solver.flux_p[d as usize] = 0.0;
            }
        }
        for &d in &cand {
            let d = d as usize;
            self.solver.flux_p[d] = if active[d] {
                self.solver.x[self.solver.row_of[d] as usize].max(0.0)
            } else {
                0.0
            };
        }
        for &d in &cand {
            active[d as usize] = false;
        }
        self.solver.active = active;
        self.solver.flux_set.clone_from(&cand);
        self.solver.cand = cand;
        self.counters.substeps = 1;
        self.move_fluid(dt);
        self.derive_pressures();
    }

    /// A domain whose pressure is not finite or above `max_pressure`.
    pub(super) fn unstable(&self) -> Option<usize> {
        let limit = self.params.max_pressure;
        (0..self.domains())
            .find(|&d| !(self.dom.pressure[d].is_finite() && self.dom.pressure[d] <= limit))
    }

    pub(super) fn check(&self, p: &Particles, dt: f64, step: u64) -> Result<(), FlowError> {
        let limit = self.params.max_pressure;
        let bad = if self.pressure_bad {
            self.unstable()
        } else {
            None
        };
        if let Some(d) = bad {
            let t = self.topo.tri[self.dom.dom_tri[self.dom.dom_offset[d] as usize] as usize];
            let x = p.pos[t[0] as usize];
            return Err(FlowError {
                step,
                domain: d,
                pressure: self.dom.pressure[d],
                x: x[0],
                y: x[1],
                limit,
                solver: match self.params.solver {
                    FluidSolver::Explicit => "explicit",
                    FluidSolver::Implicit => "implicit",
                },
                substep: dt / self.counters.substeps as f64,
                stable: self.explicit_limit(),
            });
        }
        Ok(())
    }
}
