//! Scene builder: pipeline + packing -> [`Scene`], deciding which modules exist (bonds, walls,
//! grips, friction), deriving stiffness and the stable time step. Sits between config/pack and
//! integrate; the one place where raw settings become derived decisions.

use crate::config::{
    self, BondBreakForce, BondKind, ContactLaw, FluidBoundary, FluidSolver, FluidUse, Pipeline,
    SceneKind,
};
use crate::flow::{CasingSeal, Flow, FlowParams};
use crate::neighbor::NeighborList;
use crate::pack::Packing;
use crate::physics::bond::BondParams;
use crate::physics::stability::{self, Energy};
use crate::physics::{Cohesion, ContactModel, ContactParams, Forces};
use crate::protocol::Protocol;
use crate::state::{Bonds, Contacts, Particles, Walls};

/// Everything a run advances, and nothing it does not need.
#[derive(Debug)]
pub struct Scene {
    pub kind: SceneKind,
    pub particles: Particles,
    /// Rock bonds; `None` for an unbonded assembly.
    pub bonds: Option<Bonds>,
    pub bond_params: BondParams,
    pub contacts: Contacts,
    pub contact_params: ContactParams,
    pub walls: Walls,
    pub neighbors: NeighborList,
    pub forces: Forces,
    pub protocol: Protocol,
    /// The pore-network fluid; `None` for a dry scene (no arrays, no `/flow` group).
    pub flow: Option<Flow>,
    /// No mechanics: particles stay where they are and only the fluid advances (permeability).
    pub frozen: bool,
    /// The pore network advances once every this many steps (`numerics.fluid_every`).
    pub fluid_every: u64,
    /// Body acceleration [m/s^2]; zero (the thesis's tests) skips it.
    pub gravity: [f64; 2],
    /// Time step [s] and the critical step it was derived from [s].
    pub dt: f64,
    pub dt_critical: f64,
    /// Steps taken and simulated time [s].
    pub step: u64,
    pub time: f64,
    pub energy: Energy,
    /// Cracks and slip episodes so far.
    pub cracks_tensile: u64,
    pub cracks_shear: u64,
    pub slips: u64,
}

/// Why a scene could not be built.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("the packing has no particles")]
    Empty,
    #[error("numerics.dt = {dt:e} s exceeds the critical time step {crit:e} s of the stiffest interaction (particle {particle}); lower it or leave it unset")]
    TimeStep { dt: f64, crit: f64, particle: u32 },
}

/// Slot of the candidate pair (i, j) in the sorted contact list.
fn contact_slot(c: &Contacts, i: u32, j: u32) -> Option<usize> {
    let (i, j) = (i.min(j), i.max(j));
    let lo = c.i.partition_point(|&x| x < i);
    let hi = c.i.partition_point(|&x| x <= i);
    c.j[lo..hi].binary_search(&j).ok().map(|k| lo + k)
}

impl Scene {
    pub fn build(pl: &Pipeline, pack: &Packing) -> Result<Scene, SceneError> {
        if pack.radius.is_empty() {
            return Err(SceneError::Empty);
        }
        let m = &pl.material;
        let mut particles = Particles::new(&pack.position, &pack.radius, &pack.group, m.density);
        let n = particles.len();
        let bond_params = BondParams {
            young: m.young_modulus,
            stiffness_ratio: m.stiffness_ratio,
            tensile_strength: m.tensile_strength,
            shear_strength: m.shear_strength,
            damping: pl.numerics.damping,
            section: m.bond_section.fraction(),
            break_on_damped: m.bond_break_force == BondBreakForce::SpringAndDashpot,
        };
        let sand = m.bond == BondKind::Sand;
        let bonds = if pack.bonds.is_empty() || sand {
            // Sand keeps its bonds as contact springs (no rotational springs are allocated).
            None
        } else {
            Some(Bonds::build(
                &pack.bonds,
                &particles.radius,
                &particles.mass,
                &particles.pos,
                &bond_params,
            ))
        };
        let model = match pl.numerics.contact_law {
            ContactLaw::Hertz => ContactModel::Hertz {
                young: m.young_modulus,
                poisson: m.poisson_ratio,
            },
            ContactLaw::Linear => ContactModel::Linear {
                kn: pl.numerics.linear_kn,
                ks_ratio: pl.numerics.linear_ks_ratio,
            },
        };
        let contact_params = ContactParams {
            model,
            cohesion: sand.then(|| Cohesion {
                stiffness: m.bond_max_stress / m.bond_max_strain,
                max_strain: m.bond_max_strain,
            }),
            friction: m.friction,
            damping: pl.numerics.damping,
            max_overlap: pl.numerics.max_overlap,
        };
        let mut walls = Walls {
            list: Vec::new(),
            compliance: (1.0 - m.poisson_ratio.powi(2)) / m.young_modulus
                + (1.0 - pl.platen.poisson_ratio.powi(2)) / pl.platen.young_modulus,
        };
        let test = crate::scenes::of(pl.scene);
        let (width, height) = test.size(&pl.specimen);
        let mut protocol = Protocol::new(pl, width, height);
        test.boundaries(pl, &mut particles, &mut walls, &mut protocol);
        let skin = pl.numerics.skin * pl.specimen.rmin;
        let (bi, bj) = match &bonds {
            Some(b) => (b.i.clone(), b.j.clone()),
            None => (Vec::new(), Vec::new()),
        };
        let mut neighbors = NeighborList::new(skin, n, &bi, &bj);
        let mut contacts = Contacts::default();
        neighbors.rebuild(&particles, &mut contacts, &mut walls);
        if sand {
            // The packing's touching pairs start with their sand springs.
            for b in &pack.bonds {
                if let Some(c) = contact_slot(&contacts, b[0], b[1]) {
                    contacts.hist[c].cohesive = true;
                }
            }
        }
        let mut forces = Forces::default();
        if let Some(b) = &bonds {
            forces.set_bonds(n, b);
        }
        forces.set_contacts(n, &contacts, bonds.as_ref());
        // Reference force for the contact stiffness in the time step: four times the bond strength
        // over the largest bond diameter covers the stress concentrations of a loaded rock.
        let f_ref = if sand {
            // Sand carries its confining stress in force chains of several times the mean.
            let l = &pl.loading;
            10.0 * l
                .confining_x
                .max(l.confining_y)
                .max(m.bond_max_stress)
                .max(1e6)
                * 2.0
                * pl.specimen.rmax
        } else {
            4.0 * m.tensile_strength.max(m.shear_strength) * 2.0 * pl.specimen.rmax
        };
        let flow = pl.fluid.as_ref().map(|fl| {
            let permeameter = pl.scene.spec().fluid == FluidUse::Permeameter;
            let sides = match (permeameter, fl.boundary) {
                (true, _) => [
                    Some(fl.inlet_pressure),
                    Some(fl.outlet_pressure),
                    None,
                    None,
                ],
                (_, FluidBoundary::Drained) => [Some(0.0); 4],
                (_, FluidBoundary::Sealed) => [None; 4],
            };
            let params = FlowParams {
                viscosity: fl.viscosity / fl.time_compression,
                bulk_modulus: fl.bulk_modulus,
                initial_aperture: fl.initial_aperture,
                half_aperture_force: fl.half_aperture_force,
                porosity: fl.assumed_porosity,
                // The permeameter starts saturated at the outlet pressure (only the steady state
                // is measured).
                initial_saturation: if permeameter {
                    1.0
                } else {
                    fl.initial_saturation
                },
                initial_pressure: if permeameter { fl.outlet_pressure } else { 0.0 },
                gap_max: fl.gap_max,
                rmin: pl.specimen.rmin,
                solver: pl.numerics.fluid_solver,
                substeps: pl.numerics.fluid_substeps,
                tolerance: pl.numerics.fluid_tolerance,
                max_pressure: pl.numerics.max_pressure,
                sides,
                bounds: ([0.0, 0.0], [pl.specimen.width, pl.specimen.height]),
                source: pl.scene.injects().then_some([
                    0.5 * pl.specimen.width + pl.specimen.borehole_offset[0],
                    0.5 * pl.specimen.height + pl.specimen.borehole_offset[1],
                ]),
                injection: pl.scene.injects().then_some(fl.injection),
                casing: protocol.casing.as_ref().map(|c| {
                    // The window spans the slit and one ring particle on each side of it.
                    let [qa, qb] = c.slit_pair().map(|q| q as usize);
                    let (a, b) = (particles.pos[qa], particles.pos[qb]);
                    let half = |x: [f64; 2]| (x[1] - c.centre[1]).atan2(x[0] - c.centre[0]).abs();
                    let rho = (a[0] - c.centre[0]).hypot(a[1] - c.centre[1]);
                    let step = 2.0 * (particles.radius[qa] / rho).min(1.0).asin();
                    CasingSeal {
                        member: (0..n)
                            .map(|q| particles.group[q] == crate::state::group::CASING)
                            .collect(),
                        slit: c.slit_pair(),
                        centre: c.centre,
                        window: half(a).max(half(b)) + step,
                    }
                }),
                time_compression: fl.time_compression,
            };
            Flow::build(
                params,
                &particles,
                bonds.as_ref(),
                &contacts,
                neighbors.builds,
            )
        });
        let fluid_k = flow.as_ref().map(|f| f.stiffness(&particles));
        let (crit, worst) = stability::critical_dt(
            &particles,
            bonds.as_ref(),
            &contacts,
            &walls,
            &contact_params,
            f_ref,
            pl.numerics.damping,
            fluid_k.as_deref(),
        );
        // The permeameter's grains stay at rest: only the network steps.
        let frozen = pl.scene.spec().fluid == FluidUse::Permeameter;
        let (crit, worst) = match (&flow, frozen) {
            (Some(f), true) => {
                let dt = match pl.numerics.fluid_solver {
                    FluidSolver::Explicit => config::FLUID_DT_EXPLICIT_SHARE * f.explicit_limit(),
                    FluidSolver::Implicit => config::FLUID_DT_IMPLICIT,
                };
                (pl.numerics.fluid_dt.unwrap_or(dt), worst)
            }
            _ => (crit, worst),
        };
        let dt = match pl.numerics.dt {
            _ if frozen => crit,
            Some(dt) if dt > crit * pl.numerics.safety.max(1.0) => {
                return Err(SceneError::TimeStep {
                    dt,
                    crit,
                    particle: particles.id[worst].0,
                })
            }
            Some(dt) => dt,
            None => pl.numerics.safety * crit,
        };
        if let Some(c) = &mut protocol.radial {
            c.set_interval(pl.specimen.height, (m.young_modulus / m.density).sqrt(), dt);
        }
        let energy = Energy::default();
        let mut scene = Scene {
            kind: pl.scene,
            particles,
            bonds,
            bond_params,
            contacts,
            contact_params,
            walls,
            neighbors,
            forces,
            protocol,
            flow,
            frozen,
            fluid_every: pl.numerics.fluid_every,
            gravity: [0.0; 2],
            dt,
            dt_critical: crit,
            step: 0,
            time: 0.0,
            energy,
            cracks_tensile: 0,
            cracks_shear: 0,
            slips: 0,
        };
        if scene.protocol.prestrain != [0.0; 2] {
            // A pre-strained specimen starts with elastic energy: evaluate the springs once so
            // that the energy ledger of the guard starts from it.
            scene.forces.compute(
                &mut scene.particles,
                scene.bonds.as_mut(),
                &scene.bond_params,
                &mut scene.contacts,
                &mut scene.walls,
                &scene.contact_params,
                scene.dt,
                0,
            );
        }
        scene.energy.initial = scene.total_energy();
        Ok(scene)
    }

    /// Boundary conditions for the next step: kinematic particles, servo walls, and the test
    /// proper (injection, axial loading) once the confining stresses are reached.
    pub fn prepare_step(&mut self) {
        self.protocol.apply_kinematics(&mut self.particles);
        let test = crate::scenes::of(self.kind);
        test.drive(
            &mut self.protocol,
            &mut self.walls,
            &self.particles,
            self.step,
            self.dt,
        );
        if !self.protocol.servo.is_empty() {
            let confined = self.protocol.control_walls(&mut self.walls);
            if confined && self.protocol.confined_step.is_none() {
                self.protocol.confined(&self.walls, self.step);
            }
            if self.protocol.ready(self.step) {
                test.settled(
                    &mut self.protocol,
                    &mut self.walls,
                    &self.particles,
                    self.flow.as_mut(),
                    self.step,
                );
            }
        }
    }

    /// A copy of the whole state to continue from (the roll-back of radial control); `None` for
    /// a scene with a pore network, whose triangulation's point locator is not copied.
    pub fn snapshot(&self) -> Option<Scene> {
        if self.flow.is_some() {
            return None;
        }
        Some(Scene {
            kind: self.kind,
            particles: self.particles.clone(),
            bonds: self.bonds.clone(),
            bond_params: self.bond_params,
            contacts: self.contacts.clone(),
            contact_params: self.contact_params,
            walls: self.walls.clone(),
            neighbors: self.neighbors.clone(),
            forces: self.forces.clone(),
            protocol: self.protocol.clone(),
            flow: None,
            frozen: self.frozen,
            fluid_every: self.fluid_every,
            gravity: self.gravity,
            dt: self.dt,
            dt_critical: self.dt_critical,
            step: self.step,
            time: self.time,
            energy: self.energy,
            cracks_tensile: self.cracks_tensile,
            cracks_shear: self.cracks_shear,
            slips: self.slips,
        })
    }

    /// The test's measurements now (gauges, platen or wall stresses, borehole pressure, flow).
    pub fn reading(&self) -> crate::protocol::Reading {
        crate::scenes::reading(
            crate::scenes::of(self.kind),
            &self.protocol,
            &self.particles,
            &self.walls,
            self.flow.as_ref(),
            self.time,
        )
    }

    /// Largest kinetic energy seen at a record row over the work put in so far (walls, grips,
    /// fluid): the quasi-static check of time compression (DESIGN section 6).
    pub fn kinetic_share(&self) -> f64 {
        let input = self.energy.wall_work + self.protocol.grip_work + self.energy.fluid_work;
        self.particles.kinetic_energy() / input.abs().max(f64::MIN_POSITIVE)
    }

    /// Kinetic plus elastic energy [J/m].
    pub fn total_energy(&self) -> f64 {
        let mut e = self.particles.kinetic_energy();
        if self.gravity != [0.0; 2] {
            // Potential energy in the body force field.
            let p = &self.particles;
            for q in 0..p.len() {
                e -= p.mass[q] * (self.gravity[0] * p.pos[q][0] + self.gravity[1] * p.pos[q][1]);
            }
        }
        if let Some(b) = &self.bonds {
            e += b.strain_energy();
        }
        e + stability::contact_energy(
            &self.particles,
            &self.contacts,
            &self.walls,
            &self.contact_params,
        )
    }
}
