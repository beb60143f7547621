//! Scene builder: pipeline + packing -> [`Scene`], deciding which modules exist (bonds, walls,
//! grips, friction), deriving stiffness and the stable time step. Sits between config/pack and
//! integrate; the one place where raw settings become derived decisions.

use crate::config::{ContactLaw, Pipeline, SceneKind};
use crate::integrate::{self, Energy};
use crate::neighbor::NeighborList;
use crate::pack::Packing;
use crate::physics::bond::BondParams;
use crate::physics::{ContactModel, ContactParams, Forces};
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
        };
        let bonds = if pack.bonds.is_empty() {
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
            friction: m.friction,
            damping: pl.numerics.damping,
            max_overlap: 0.25,
        };
        let mut walls = Walls {
            list: Vec::new(),
            compliance: (1.0 - m.poisson_ratio.powi(2)) / m.young_modulus
                + (1.0 - pl.platen.poisson_ratio.powi(2)) / pl.platen.young_modulus,
        };
        let protocol = Protocol::build(pl, &mut particles, &mut walls);
        let skin = pl.numerics.skin * pl.specimen.rmin;
        let (bi, bj) = match &bonds {
            Some(b) => (b.i.clone(), b.j.clone()),
            None => (Vec::new(), Vec::new()),
        };
        let mut neighbors = NeighborList::new(skin, n, &bi, &bj);
        let mut contacts = Contacts::default();
        neighbors.rebuild(&particles, &mut contacts, &mut walls);
        let mut forces = Forces::default();
        if let Some(b) = &bonds {
            forces.set_bonds(n, b);
        }
        forces.set_contacts(n, &contacts);
        // Reference force for the contact stiffness in the time step: four times the bond strength
        // over the largest bond diameter covers the stress concentrations of a loaded rock.
        let f_ref = 4.0 * m.tensile_strength.max(m.shear_strength) * 2.0 * pl.specimen.rmax;
        let (crit, worst) = integrate::critical_dt(
            &particles,
            bonds.as_ref(),
            &contacts,
            &walls,
            &contact_params,
            f_ref,
            pl.numerics.damping,
        );
        let dt = match pl.numerics.dt {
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
        scene.energy.initial = scene.total_energy();
        Ok(scene)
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
        e + integrate::contact_energy(self)
    }
}
