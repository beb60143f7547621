//! Loading protocols (thesis 2.3): which walls and grips exist, how they move, what is measured
//! (platen stress, strain gauges, eqs 2.26-2.28) and when the test is over. Sits beside integrate:
//! it prescribes boundary motion and reads the state, never computes forces.

pub mod casing;
pub mod checkpoint;
pub mod measure;
pub mod radial;
mod stop;

pub use checkpoint::ProtocolState;
pub use stop::Stop;

use crate::config::{Pipeline, WallSupport};
use crate::state::{group, Particles, Wall, Walls};
use casing::RigidCasing;

/// The four monitored particles of eqs 2.26-2.27: 1 and 3 across the width, 2 and 4 along the
/// height, at 90% of the specimen's width and height.
#[derive(Debug, Clone)]
pub struct Gauges {
    /// Storage indices of particles 1, 2, 3, 4.
    pub particle: [usize; 4],
    /// Their positions at the start [m].
    pub start: [[f64; 2]; 4],
}

impl Gauges {
    pub fn place(p: &Particles, width: f64, height: f64, origin: [f64; 2]) -> Gauges {
        let particle =
            crate::gauge::targets(origin, width, height).map(|t| crate::gauge::nearest(&p.pos, t));
        let start = particle.map(|q| p.pos[q]);
        Gauges { particle, start }
    }

    /// Axial strain eq 2.26 and radial strain eq 2.27 (compression positive).
    pub fn strains(&self, p: &Particles) -> (f64, f64) {
        crate::gauge::strains(self.start, self.particle.map(|q| p.pos[q]))
    }
}

/// A test protocol with its boundary conditions and measurements.
#[derive(Debug, Clone)]
pub struct Protocol {
    /// Platen or grip speed [m/s].
    pub velocity: f64,
    /// Specimen width, height [m] (diameter for a disc).
    pub width: f64,
    pub height: f64,
    pub gauges: Option<Gauges>,
    /// Index of the moving top platen and the fixed bottom platen in `walls`.
    pub top: Option<usize>,
    pub bottom: Option<usize>,
    /// Grip particles (tension test).
    pub grip_top: Vec<u32>,
    pub grip_bottom: Vec<u32>,
    /// Work done by grips on the specimen [J/m].
    pub grip_work: f64,
    /// Largest load so far [Pa] and the step it occurred.
    pub peak: f64,
    pub peak_step: u64,
    /// Broken bonds when the peak was reached.
    pub cracks_at_peak: u64,
    /// Bonds that must break after the peak before a drop of load ends the test.
    pub min_cracks_after_peak: u64,
    pub stop_below_peak: f64,
    pub max_strain: f64,
    /// Servo-controlled confining walls (hydrofrac_rock): wall index, target stress [Pa], and the
    /// index of the opposite wall (for the loaded length).
    pub servo: Vec<Servo>,
    /// Servo gain [m/(s Pa)] and speed limit [m/s].
    pub servo_gain: f64,
    pub servo_speed: f64,
    pub confine_tolerance: f64,
    /// Step at which injection started (hydrofrac), if it has.
    pub injection_step: Option<u64>,
    /// First crack after injection started: step and borehole pressure [Pa].
    pub initiation: Option<(u64, f64)>,
    /// Permeability test: steady-state tolerance, and the step it was reached.
    pub steady_tolerance: f64,
    /// Affine pre-strain applied before confining (x, y), compression positive.
    pub prestrain: [f64; 2],
    /// Step at which every confining stress first reached its target.
    pub confined_step: Option<u64>,
    /// Steps between confinement and the start of injection or axial loading.
    pub settle_steps: u64,
    /// How the confining walls are held after confinement.
    pub wall_support: WallSupport,
    /// The rigid casing of the sand scene.
    pub casing: Option<RigidCasing>,
    /// Radial-strain control of the top platen (ucs_radial_control), and the platen's starting
    /// height [m].
    pub radial: Option<radial::RadialControl>,
    pub top_start: f64,
    /// Biaxial test: step axial loading started, top platen position [m] and specimen height
    /// [m] then.
    pub axial_start: Option<(u64, f64, f64)>,
    /// hydrofrac_sand equilibrium stop: window [steps], share of the closed-borehole rise, and
    /// the (step, time [s], borehole pressure [Pa]) samples inside the window.
    pub plateau_steps: u64,
    pub plateau_share: f64,
    pub plateau_samples: std::collections::VecDeque<(u64, f64, f64)>,
}

/// A confining wall held at a stress by moving it.
#[derive(Debug, Clone, Copy)]
pub struct Servo {
    pub wall: usize,
    /// The two walls bounding the loaded side (their distance is the loaded length).
    pub span: [usize; 2],
    pub target: f64,
    /// Spring support: the wall's position when it was handed to its spring [m], and the
    /// spring as stress per outward displacement [Pa/m] (thesis 6.4.2).
    pub hold: Option<[f64; 2]>,
    pub stiffness: f64,
}

/// One row of measurements.
#[derive(Debug, Clone, Copy, Default)]
pub struct Reading {
    /// Scene load as a stress [Pa]: axial (ucs), tensile (tension), T = 2F/(pi d) (brazilian).
    pub stress: f64,
    /// Force on the loading platen or grip [N/m].
    pub load: f64,
    /// Gauge strains (eqs 2.26-2.27), compression positive.
    pub axial_strain: f64,
    pub radial_strain: f64,
    /// Platen displacement over specimen height.
    pub platen_strain: f64,
    /// Confining stresses on the x and y walls [Pa] (hydrofrac).
    pub confining_x: f64,
    pub confining_y: f64,
    /// Borehole pressure [Pa] (hydrofrac).
    pub pressure: f64,
    /// Rate at which the borehole pressure would rise if the borehole were closed [Pa/s]
    /// (hydrofrac_sand), and the simulated time [s].
    pub closed_rate: f64,
    pub time: f64,
    /// Flow in at the inlet and out at the outlet [m^2/s], and the permeability eq 5.12 from
    /// their mean [m^2] (permeability).
    pub inflow: f64,
    pub outflow: f64,
    pub permeability: f64,
    /// Injection has started (hydrofrac); axial loading has started (biaxial).
    pub injecting: bool,
    pub loading: bool,
    /// Outward give of the spring-held walls, x and y pairs summed [m], and the casing's
    /// displacement [m] (hydrofrac_sand).
    pub wall_opening: [f64; 2],
    pub casing_shift: [f64; 2],
    /// Radial control: the platen's velocity (down positive) [m/s], the ideal radial strain and
    /// the relative error of the radial strain at the last adjustment.
    pub platen_velocity: f64,
    pub ideal_radial_strain: f64,
    pub control_error: f64,
}

impl Protocol {
    /// The loading state of a specimen occupying [0, width] x [0, height], before its scene
    /// sets up walls and grips (`scenes::Test::boundaries`).
    pub fn new(pl: &Pipeline, width: f64, height: f64) -> Protocol {
        Protocol {
            velocity: pl.loading.velocity,
            width,
            height,
            gauges: None,
            top: None,
            bottom: None,
            grip_top: Vec::new(),
            grip_bottom: Vec::new(),
            grip_work: 0.0,
            peak: 0.0,
            peak_step: 0,
            cracks_at_peak: 0,
            min_cracks_after_peak: pl.loading.min_cracks_after_peak,
            stop_below_peak: pl.loading.stop_below_peak,
            max_strain: pl.loading.max_strain,
            servo: Vec::new(),
            // g = k / sqrt(Ep rho): a stress error of Ep moves the wall at k times the wave speed
            // sqrt(Ep/rho); the response time is then about W/(k c), a wave transit for k = 1.
            servo_gain: pl.loading.servo_gain
                / (pl.material.young_modulus * pl.material.density).sqrt(),
            servo_speed: pl.loading.confine_velocity,
            confine_tolerance: pl.loading.confine_tolerance,
            injection_step: None,
            initiation: None,
            steady_tolerance: pl.loading.steady_tolerance,
            prestrain: [0.0; 2],
            confined_step: None,
            settle_steps: pl.loading.settle_steps,
            wall_support: pl.loading.wall_support,
            casing: None,
            radial: None,
            top_start: 0.0,
            axial_start: None,
            plateau_steps: pl.loading.plateau_steps,
            plateau_share: pl.loading.plateau_share,
            plateau_samples: Default::default(),
        }
    }

    /// Normal stress a servo's wall carries [Pa] (compression positive), from the elastic part
    /// of the contact forces: the dashpots respond to the wall's own velocity at once, and a servo
    /// fed with them chatters.
    pub fn wall_stress(&self, walls: &Walls, s: &Servo) -> f64 {
        let w = &walls.list[s.wall];
        let (a, b) = (&walls.list[s.span[0]], &walls.list[s.span[1]]);
        // Distance between the two bounding walls along their normal.
        let len = ((b.point[0] - a.point[0]) * a.normal[0]
            + (b.point[1] - a.point[1]) * a.normal[1])
            .abs();
        -(w.elastic_force[0] * w.normal[0] + w.elastic_force[1] * w.normal[1])
            / len.max(f64::MIN_POSITIVE)
    }

    /// Servo walls: velocity proportional to the stress error, limited to the servo speed.
    /// A spring-held wall's target grows with its outward displacement since it was handed to
    /// its spring, so the servo finds the spring's equilibrium (a massless wall on a spring).
    /// Returns whether every confining stress is within tolerance of its target.
    pub fn control_walls(&self, walls: &mut Walls) -> bool {
        let mut ok = true;
        for s in &self.servo {
            let sigma = self.wall_stress(walls, s);
            let target = s.target_at(&walls.list[s.wall]);
            ok &= (sigma - target).abs() <= self.confine_tolerance * target.max(1.0);
            let v = (self.servo_gain * (target - sigma)).clamp(-self.servo_speed, self.servo_speed);
            let w = &mut walls.list[s.wall];
            w.velocity = [v * w.normal[0], v * w.normal[1]];
        }
        ok
    }

    /// The confining stresses are reached: hand spring-supported walls to their springs.
    pub fn confined(&mut self, walls: &Walls, step: u64) {
        self.confined_step = Some(step);
        if self.wall_support == WallSupport::Spring {
            for s in self.servo.iter_mut() {
                if s.stiffness > 0.0 {
                    s.hold = Some(walls.list[s.wall].point);
                }
            }
        }
    }

    /// Whether the settled specimen is ready for injection or axial loading at `step`.
    pub fn ready(&self, step: u64) -> bool {
        self.confined_step
            .is_some_and(|c| step >= c + self.settle_steps)
    }

    /// Biaxial test: stop servo control of the top platen and drive it down at the loading
    /// velocity; strains count from here.
    pub fn start_axial(&mut self, p: &Particles, walls: &mut Walls, step: u64) {
        let (Some(top), Some(bottom)) = (self.top, self.bottom) else {
            return;
        };
        self.servo.retain(|s| s.wall != top);
        let w = &mut walls.list[top];
        w.velocity = [0.0, -self.velocity];
        let y0 = w.point[1];
        let height = y0 - walls.list[bottom].point[1];
        self.axial_start = Some((step, y0, height));
        let (xl, xr) = (walls.list[0].point[0], walls.list[1].point[0]);
        self.gauges = Some(Gauges::place(p, xr - xl, height, [xl, y0 - height]));
        self.width = xr - xl;
        self.height = height;
        self.peak = 0.0;
    }

    /// Prescribed velocities of kinematic particles (grips keep theirs; no rotation).
    pub fn apply_kinematics(&self, p: &mut Particles) {
        let half = 0.5 * self.velocity;
        for &q in &self.grip_top {
            p.vel[q as usize] = [0.0, half];
            p.omega[q as usize] = 0.0;
        }
        for &q in &self.grip_bottom {
            p.vel[q as usize] = [0.0, -half];
            p.omega[q as usize] = 0.0;
        }
    }

    /// Work done by the grips this step: the agent holding a grip applies minus the specimen's force.
    pub fn account_grip_work(&mut self, p: &Particles, dt: f64) {
        let mut w = 0.0;
        for &q in self.grip_top.iter().chain(&self.grip_bottom) {
            let (f, v) = (p.force[q as usize], p.vel[q as usize]);
            w -= (f[0] * v[0] + f[1] * v[1]) * dt;
        }
        self.grip_work += w;
    }

    /// The platen tests' load (the particles push the top platen up: compression positive) and
    /// platen strain.
    pub fn read_platen(&self, walls: &Walls, time: f64, r: &mut Reading) {
        let top = self.top.expect("a platen test has a top platen");
        r.load = walls.list[top].force[1];
        r.platen_strain = self.velocity * time / self.height;
    }

    /// hydrofrac_sand: whether the borehole pressure has reached an equilibrium (see
    /// `LoadingParams::plateau_steps`), from the readings since injection started.
    pub fn plateau(&mut self, r: &Reading, step: u64) -> Option<Stop> {
        let start = self.injection_step?;
        if self.plateau_steps == 0 || r.closed_rate <= 0.0 {
            return None;
        }
        let w = &mut self.plateau_samples;
        w.push_back((step, r.time, r.pressure));
        while w.len() > 2 && w[1].0 + self.plateau_steps <= step {
            w.pop_front();
        }
        let (s0, t0, _) = w[0];
        if s0 < start || s0 + self.plateau_steps > step {
            return None;
        }
        let (lo, hi) = w
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x.2), b.max(x.2))
            });
        let closed = r.closed_rate * (r.time - t0);
        (hi - lo < self.plateau_share * closed).then_some(Stop::Plateau {
            moved: hi - lo,
            steps: step - s0,
            share: self.plateau_share,
            closed,
        })
    }

    /// Update the peak load and the cracks when it was reached (`cracks`: broken bonds so far).
    /// A drop of load counts as failure only when `min_cracks_after_peak` bonds broke after the
    /// peak, so a local crushing at a platen (a drop with a few cracks, after which the load
    /// recovers) does not end the test.
    pub fn update_peak(&mut self, r: &Reading, step: u64, cracks: u64) {
        if r.stress > self.peak {
            self.peak = r.stress;
            self.peak_step = step;
            self.cracks_at_peak = cracks;
        }
    }

    /// Crack initiation (hydraulic fracturing): the first step after injection started in which
    /// a bond broke, with the borehole pressure then [Pa].
    pub fn note_initiation(&mut self, broke: bool, step: u64, pressure: impl FnOnce() -> f64) {
        if broke && self.injection_step.is_some() && self.initiation.is_none() {
            self.initiation = Some((step, pressure()));
        }
    }
}

impl Servo {
    pub fn new(wall: usize, span: [usize; 2], target: f64) -> Servo {
        Servo {
            wall,
            span,
            target,
            hold: None,
            stiffness: 0.0,
        }
    }
    pub fn with_spring(mut self, stiffness: f64) -> Servo {
        self.stiffness = stiffness;
        self
    }
    /// Stress the wall must carry where it stands [Pa].
    pub fn target_at(&self, w: &Wall) -> f64 {
        match self.hold {
            Some(h) => {
                let outward =
                    -((w.point[0] - h[0]) * w.normal[0] + (w.point[1] - h[1]) * w.normal[1]);
                self.target + self.stiffness * outward
            }
            None => self.target,
        }
    }
}

/// The platen tests' walls (ucs, brazilian, fig 2.12): a fixed bottom platen and a top platen
/// moving down at the loading velocity, both touching the particles' extent.
pub fn platens(pl: &Pipeline, p: &Particles, walls: &mut Walls, proto: &mut Protocol) {
    // Bounds of the packed particles (a disc or rectangle may not reach its outline exactly).
    let (ymin, ymax) = extent(p, 1);
    let width = proto.width;
    let fr = pl.platen.friction;
    walls.list.push(platen(
        "bottom",
        [0.0, ymin],
        [0.0, 1.0],
        [-width, 2.0 * width],
        fr,
    ));
    let mut top = platen("top", [0.0, ymax], [0.0, -1.0], [-2.0 * width, width], fr);
    top.velocity = [0.0, -pl.loading.velocity];
    walls.list.push(top);
    proto.bottom = Some(0);
    proto.top = Some(1);
}

/// Sand's affine pre-strain (fig 6.8, fig 6.12a): servo walls alone would take long to compact
/// loose sand from its packing, so the particles start where the contact overlaps carry about
/// the confining stresses (Hertz, a mean contact force sigma (rmin + rmax)) and the servos
/// correct it. About a rigid casing the displacement fades to zero at its ring: sand shrinks
/// towards the casing's surface rather than its centre.
pub fn sand_prestrain(pl: &Pipeline, p: &mut Particles, proto: &mut Protocol) {
    let sp = &pl.specimen;
    let rm = 0.5 * (sp.rmin + sp.rmax);
    let hz = crate::physics::contact::Hertz::cylinders(
        pl.material.young_modulus,
        pl.material.poisson_ratio,
        rm,
        rm,
    );
    let strain = |sigma: f64| {
        let f = sigma * 2.0 * rm;
        if f <= 0.0 {
            return 0.0;
        }
        (hz.a * f * (hz.p + hz.q * (hz.b / f).ln())).max(0.0) / (2.0 * rm)
    };
    let (ex, ey) = (
        strain(pl.loading.confining_x),
        strain(pl.loading.confining_y),
    );
    let ring: Vec<usize> = (0..p.len())
        .filter(|&q| p.group[q] == group::CASING)
        .collect();
    let (c, rc) = if ring.is_empty() {
        ([0.5 * proto.width, 0.5 * proto.height], 0.0)
    } else {
        let n = ring.len() as f64;
        let c = [
            ring.iter().map(|&q| p.pos[q][0]).sum::<f64>() / n,
            ring.iter().map(|&q| p.pos[q][1]).sum::<f64>() / n,
        ];
        let rc = ring
            .iter()
            .map(|&q| (p.pos[q][0] - c[0]).hypot(p.pos[q][1] - c[1]) + p.radius[q])
            .fold(0.0, f64::max);
        (c, rc)
    };
    for q in 0..p.len() {
        if p.group[q] == group::CASING {
            continue;
        }
        let x = &mut p.pos[q];
        let d = [x[0] - c[0], x[1] - c[1]];
        let g = (1.0 - rc / d[0].hypot(d[1]).max(f64::MIN_POSITIVE)).max(0.0);
        x[0] -= ex * d[0] * g;
        x[1] -= ey * d[1] * g;
    }
    proto.prestrain = [ex, ey];
}

/// Four walls touching the particles' extent: left, right, bottom, top (indices 0-3), each long
/// enough to stay in contact as the specimen deforms. Returns the x and y extents [m].
pub fn box_walls(
    p: &Particles,
    walls: &mut Walls,
    w: f64,
    h: f64,
    friction: f64,
) -> ([f64; 2], [f64; 2]) {
    let (ymin, ymax) = extent(p, 1);
    let (xmin, xmax) = extent(p, 0);
    let fr = friction;
    walls.list.extend([
        platen("left", [xmin, 0.0], [1.0, 0.0], [-h, 2.0 * h], fr),
        platen("right", [xmax, 0.0], [-1.0, 0.0], [-2.0 * h, h], fr),
        platen("bottom", [0.0, ymin], [0.0, 1.0], [-w, 2.0 * w], fr),
        platen("top", [0.0, ymax], [0.0, -1.0], [-2.0 * w, w], fr),
    ]);
    ([xmin, xmax], [ymin, ymax])
}

/// Smallest and largest extent of the particles along an axis (0 = x, 1 = y) [m].
pub fn extent(p: &Particles, axis: usize) -> (f64, f64) {
    (0..p.len()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
        let (x, r) = (p.pos[q][axis], p.radius[q]);
        (lo.min(x - r), hi.max(x + r))
    })
}

fn platen(
    name: &'static str,
    point: [f64; 2],
    normal: [f64; 2],
    extent: [f64; 2],
    friction: f64,
) -> Wall {
    Wall {
        name,
        point,
        normal,
        extent,
        velocity: [0.0; 2],
        friction,
        force: [0.0; 2],
        elastic_force: [0.0; 2],
        work: 0.0,
        cand: Vec::new(),
        hist: Vec::new(),
    }
}
