//! Hot simulation state in structure-of-arrays: [`Particles`], rock [`Bonds`], unbonded [`Contacts`]
//! and [`Walls`]. Sits under scene (which builds it) and above physics/integrate (which update it).
//! Storage index `usize` is for the hot loops; [`ParticleId`] is the stable id written to archives.

/// Stable particle id, independent of storage order (the packing's index).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ParticleId(pub u32);

/// Group codes of particles (archived in `/particles/group`).
pub mod group {
    pub const INTERIOR: u8 = 0;
    pub const BOUNDARY: u8 = 1;
    pub const LINING: u8 = 2;
    /// Moved kinematically by the tension protocol.
    pub const GRIP_BOTTOM: u8 = 3;
    pub const GRIP_TOP: u8 = 4;
    /// The casing ring around the borehole of the sand scene (moves as one rigid body; its
    /// slit faces +x).
    pub const CASING: u8 = 5;
}

/// Discs of unit thickness (1 m): mass = rho pi r^2 [kg per metre], inertia = m r^2 / 2.
#[derive(Debug, Clone, Default)]
pub struct Particles {
    pub id: Vec<ParticleId>,
    /// [m]
    pub radius: Vec<f64>,
    /// [kg] (per metre of thickness)
    pub mass: Vec<f64>,
    /// 1/mass [1/kg]
    pub inv_mass: Vec<f64>,
    /// 1/(m r^2 / 2) [1/(kg m^2)]
    pub inv_inertia: Vec<f64>,
    pub group: Vec<u8>,
    /// Velocity prescribed by a protocol (grips); forces on them are reactions.
    pub kinematic: Vec<bool>,
    /// [m]
    pub pos: Vec<[f64; 2]>,
    /// [m/s], at the half step (leapfrog)
    pub vel: Vec<[f64; 2]>,
    /// [rad]
    pub rot: Vec<f64>,
    /// [rad/s], at the half step
    pub omega: Vec<f64>,
    /// [N/m] (force per metre of thickness)
    pub force: Vec<[f64; 2]>,
    /// [N m/m]
    pub torque: Vec<f64>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.radius.len()
    }
    pub fn is_empty(&self) -> bool {
        self.radius.is_empty()
    }

    /// Build from packing output: positions [m], radii [m], groups, density [kg/m3].
    pub fn new(pos: &[[f64; 2]], radius: &[f64], group: &[u8], density: f64) -> Particles {
        let n = radius.len();
        let mass: Vec<f64> = radius
            .iter()
            .map(|r| density * std::f64::consts::PI * r * r)
            .collect();
        Particles {
            id: (0..n as u32).map(ParticleId).collect(),
            inv_mass: mass.iter().map(|m| 1.0 / m).collect(),
            inv_inertia: mass
                .iter()
                .zip(radius)
                .map(|(m, r)| 2.0 / (m * r * r))
                .collect(),
            mass,
            radius: radius.to_vec(),
            group: group.to_vec(),
            kinematic: vec![false; n],
            pos: pos.to_vec(),
            vel: vec![[0.0; 2]; n],
            rot: vec![0.0; n],
            omega: vec![0.0; n],
            force: vec![[0.0; 2]; n],
            torque: vec![0.0; n],
        }
    }

    /// Kinetic energy, translational plus rotational [J/m].
    pub fn kinetic_energy(&self) -> f64 {
        let mut e = 0.0;
        for k in 0..self.len() {
            let v = self.vel[k];
            e += 0.5 * self.mass[k] * (v[0] * v[0] + v[1] * v[1]);
            e += 0.5 * self.omega[k] * self.omega[k] / self.inv_inertia[k];
        }
        e
    }
}

/// Rock bonds (thesis eqs 2.1-2.13): normal, shear and rotational springs per bonded pair.
/// Incremental shear force and moment; the normal force is kn times the change of centre distance.
#[derive(Debug, Clone, Default)]
pub struct Bonds {
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    /// Normal, shear, rotational stiffness [N/m, N/m, N m/rad per metre].
    pub kn: Vec<f64>,
    pub ks: Vec<f64>,
    pub kr: Vec<f64>,
    /// Bond length L = ri + rj [m] (shear arm L/2) and diameter D = 4 ri rj/(ri+rj) [m].
    pub length: Vec<f64>,
    pub diameter: Vec<f64>,
    /// Centre distance when the bond formed [m] (stress-free state).
    pub rest: Vec<f64>,
    /// Mutable spring state, one record per bond (updated together in the bond kernel).
    pub state: Vec<BondState>,
    /// Dashpots [N s/m], [N s/m], [N m s/m].
    pub cn: Vec<f64>,
    pub cs: Vec<f64>,
    pub cr: Vec<f64>,
}

impl Bonds {
    pub fn len(&self) -> usize {
        self.i.len()
    }
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }
    pub fn intact(&self, b: usize) -> bool {
        self.state[b].broken_step < 0
    }
    pub fn intact_count(&self) -> usize {
        self.state.iter().filter(|s| s.broken_step < 0).count()
    }
    /// Elastic energy stored in the springs [J/m].
    pub fn strain_energy(&self) -> f64 {
        let mut e = 0.0;
        for b in 0..self.len() {
            let s = &self.state[b];
            if s.broken_step < 0 {
                e += 0.5 * s.fn_ * s.fn_ / self.kn[b];
                if self.ks[b] > 0.0 {
                    e += 0.5 * s.fs * s.fs / self.ks[b];
                }
                if self.kr[b] > 0.0 {
                    e += 0.5 * s.moment * s.moment / self.kr[b];
                }
            }
        }
        e
    }
}

/// Spring forces of one bond: normal (compression positive) [N/m], shear [N/m], moment [N m/m],
/// and the step at which it broke (-1 while intact).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BondState {
    pub fn_: f64,
    pub fs: f64,
    pub moment: f64,
    pub broken_step: i64,
}

/// History of one unbonded contact (particle-particle or particle-wall).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactHistory {
    /// Elastic normal force [N/m] (Newton start for the next step).
    pub fn_: f64,
    /// Elastic shear force [N/m].
    pub fs: f64,
    /// Secant normal stiffness at the current force [N/m].
    pub kn: f64,
    /// Energy released by slip in the current episode [J/m].
    pub slip_energy: f64,
    /// Step the current slip episode started, or -1 when not slipping.
    pub slip_start: i64,
    /// Contact point when the slip episode started [m].
    pub slip_x: f64,
    pub slip_y: f64,
    /// Sand: the pair's tensile spring is present (formed on touching, removed at eps_max).
    pub cohesive: bool,
}

impl ContactHistory {
    pub const NEW: ContactHistory = ContactHistory {
        fn_: 0.0,
        fs: 0.0,
        kn: 0.0,
        slip_energy: 0.0,
        slip_start: -1,
        slip_x: 0.0,
        slip_y: 0.0,
        cohesive: false,
    };

    /// Whether this history differs in any bit from a fresh one (a pair that must keep it).
    pub fn carries_state(&self) -> bool {
        let bits = |h: &ContactHistory| {
            [
                h.fn_.to_bits(),
                h.fs.to_bits(),
                h.kn.to_bits(),
                h.slip_energy.to_bits(),
                h.slip_start as u64,
                h.slip_x.to_bits(),
                h.slip_y.to_bits(),
                h.cohesive as u64,
            ]
        };
        bits(self) != bits(&ContactHistory::NEW)
    }
}

/// Candidate particle pairs within the neighbour cutoff, sorted by (i, j), i < j, with history.
/// "No index" in the u32 index arrays (a pair's bond, an edge's contact slot, a domain's solver
/// row): an `Option<u32>` would double these hot arrays.
pub const NO_INDEX: u32 = u32::MAX;

/// Pairs that carry an intact bond are skipped by the contact law.
#[derive(Debug, Clone, Default)]
pub struct Contacts {
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    /// Bond of this pair, or `NO_INDEX`.
    pub bond: Vec<u32>,
    pub hist: Vec<ContactHistory>,
}

impl Contacts {
    pub fn len(&self) -> usize {
        self.i.len()
    }
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }
}

/// A rigid straight wall (platen) of unit thickness: the line through `point` with unit `normal`
/// pointing into the specimen; contacts only where the projection falls within `extent` along the
/// tangent `t = (-ny, nx)`.
#[derive(Debug, Clone)]
pub struct Wall {
    pub name: &'static str,
    pub point: [f64; 2],
    pub normal: [f64; 2],
    /// Tangential extent [m] measured from `point` along the tangent.
    pub extent: [f64; 2],
    /// [m/s]
    pub velocity: [f64; 2],
    /// Friction coefficient; 0 skips the shear spring entirely.
    pub friction: f64,
    /// Total force exerted by the particles on the wall this step [N/m].
    pub force: [f64; 2],
    /// Its elastic part (springs only, no dashpots) [N/m].
    pub elastic_force: [f64; 2],
    /// Work done by the wall on the specimen so far [J/m].
    pub work: f64,
    /// Candidate particles (storage index) and their contact history, sorted by particle.
    pub cand: Vec<u32>,
    pub hist: Vec<ContactHistory>,
}

impl Wall {
    pub fn tangent(&self) -> [f64; 2] {
        [-self.normal[1], self.normal[0]]
    }
}

/// All walls of a scene (none for a free specimen).
#[derive(Debug, Clone, Default)]
pub struct Walls {
    pub list: Vec<Wall>,
    /// Combined Hertz compliance (1-nu_p^2)/Ep + (1-nu_w^2)/Ew [1/Pa] (eq 2.19).
    pub compliance: f64,
}
