//! Loading protocols (thesis 2.3): which walls and grips exist, how they move, what is measured
//! (platen stress, strain gauges, eqs 2.26-2.28) and when the test is over. Sits beside integrate:
//! it prescribes boundary motion and reads the state, never computes forces.

pub mod measure;

use crate::config::{Pipeline, SceneKind};
use crate::flow::Flow;
use crate::state::{group, Particles, Wall, Walls};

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
        let targets = [
            [origin[0] + 0.05 * width, origin[1] + 0.5 * height],
            [origin[0] + 0.5 * width, origin[1] + 0.05 * height],
            [origin[0] + 0.95 * width, origin[1] + 0.5 * height],
            [origin[0] + 0.5 * width, origin[1] + 0.95 * height],
        ];
        let mut particle = [0usize; 4];
        for (g, t) in targets.iter().enumerate() {
            let mut best = (f64::INFINITY, 0);
            for q in 0..p.len() {
                let d = (p.pos[q][0] - t[0]).powi(2) + (p.pos[q][1] - t[1]).powi(2);
                if d < best.0 {
                    best = (d, q);
                }
            }
            particle[g] = best.1;
        }
        let start = particle.map(|q| p.pos[q]);
        Gauges { particle, start }
    }

    /// Axial strain eq 2.26 and radial strain eq 2.27 (compression positive).
    pub fn strains(&self, p: &Particles) -> (f64, f64) {
        let y = |g: usize| p.pos[self.particle[g]][1];
        let x = |g: usize| p.pos[self.particle[g]][0];
        let l0 = self.start[3][1] - self.start[1][1];
        let w0 = self.start[2][0] - self.start[0][0];
        let e1 = (l0 - (y(3) - y(1))) / l0;
        let e2 = (w0 - (x(2) - x(0))) / w0;
        (e1, e2)
    }
}

/// A test protocol with its boundary conditions and measurements.
#[derive(Debug, Clone)]
pub struct Protocol {
    pub kind: SceneKind,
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
}

/// A confining wall held at a stress by moving it.
#[derive(Debug, Clone, Copy)]
pub struct Servo {
    pub wall: usize,
    /// The two walls bounding the loaded side (their distance is the loaded length).
    pub span: [usize; 2],
    pub target: f64,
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
    /// Flow in at the inlet and out at the outlet [m^2/s] (permeability).
    pub inflow: f64,
    pub outflow: f64,
}

impl Protocol {
    /// Set up walls and grips for the scene; the specimen occupies [0, width] x [0, height].
    pub fn build(pl: &Pipeline, p: &mut Particles, walls: &mut Walls) -> Protocol {
        let sp = &pl.specimen;
        let (width, height) = match pl.scene {
            SceneKind::Brazilian => (sp.diameter, sp.diameter),
            _ => (sp.width, sp.height),
        };
        let mut proto = Protocol {
            kind: pl.scene,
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
        };
        // Bounds of the packed particles (a disc or rectangle may not reach its outline exactly).
        let ymin = (0..p.len())
            .map(|q| p.pos[q][1] - p.radius[q])
            .fold(f64::INFINITY, f64::min);
        let ymax = (0..p.len())
            .map(|q| p.pos[q][1] + p.radius[q])
            .fold(f64::NEG_INFINITY, f64::max);
        match pl.scene {
            SceneKind::Ucs | SceneKind::Brazilian => {
                let span = [-width, 2.0 * width];
                walls.list.push(platen(
                    "bottom",
                    [0.0, ymin],
                    [0.0, 1.0],
                    span,
                    pl.platen.friction,
                ));
                let mut top = platen(
                    "top",
                    [0.0, ymax],
                    [0.0, -1.0],
                    [-2.0 * width, width],
                    pl.platen.friction,
                );
                top.velocity = [0.0, -pl.loading.velocity];
                walls.list.push(top);
                proto.bottom = Some(0);
                proto.top = Some(1);
                if pl.scene == SceneKind::Ucs {
                    proto.gauges = Some(Gauges::place(p, width, height, [0.0, 0.0]));
                }
            }
            SceneKind::Tension => {
                let depth = pl.loading.grip_depth;
                for q in 0..p.len() {
                    if p.pos[q][1] > ymax - depth {
                        p.group[q] = group::GRIP_TOP;
                        p.kinematic[q] = true;
                        p.vel[q] = [0.0, 0.5 * pl.loading.velocity];
                        proto.grip_top.push(q as u32);
                    } else if p.pos[q][1] < ymin + depth {
                        p.group[q] = group::GRIP_BOTTOM;
                        p.kinematic[q] = true;
                        p.vel[q] = [0.0, -0.5 * pl.loading.velocity];
                        proto.grip_bottom.push(q as u32);
                    }
                }
                proto.gauges = Some(Gauges::place(p, width, height, [0.0, 0.0]));
            }
            SceneKind::HydrofracRock => {
                // Start from an affine elastic pre-strain (plane strain, E ~ 0.85 Ep, nu ~ 0.25,
                // typical of our bonded packings) so that the servo walls only correct the
                // estimate: a servo that had to load the whole specimen from its edge would react
                // to the local stress at the wall and creep or chatter.
                let (e_est, nu) = (0.85 * pl.material.young_modulus, 0.25);
                let (e1, nu1) = (e_est / (1.0 - nu * nu), nu / (1.0 - nu));
                let (sx, sy) = (pl.loading.confining_x, pl.loading.confining_y);
                let ex = (sx - nu1 * sy) / e1;
                let ey = (sy - nu1 * sx) / e1;
                for x in p.pos.iter_mut() {
                    x[0] *= 1.0 - ex;
                    x[1] *= 1.0 - ey;
                }
                proto.prestrain = [ex, ey];
                let ymin = (0..p.len())
                    .map(|q| p.pos[q][1] - p.radius[q])
                    .fold(f64::INFINITY, f64::min);
                let ymax = (0..p.len())
                    .map(|q| p.pos[q][1] + p.radius[q])
                    .fold(f64::NEG_INFINITY, f64::max);
                let xmin = (0..p.len())
                    .map(|q| p.pos[q][0] - p.radius[q])
                    .fold(f64::INFINITY, f64::min);
                let xmax = (0..p.len())
                    .map(|q| p.pos[q][0] + p.radius[q])
                    .fold(f64::NEG_INFINITY, f64::max);
                let fr = pl.loading.wall_friction;
                let (w, h) = (width, height);
                // Left and bottom fixed, right and top servo-controlled (fig 5.7a).
                walls.list.push(platen("left", [xmin, 0.0], [1.0, 0.0], [-h, 2.0 * h], fr));
                walls.list.push(platen("right", [xmax, 0.0], [-1.0, 0.0], [-2.0 * h, h], fr));
                walls.list.push(platen("bottom", [0.0, ymin], [0.0, 1.0], [-w, 2.0 * w], fr));
                walls.list.push(platen("top", [0.0, ymax], [0.0, -1.0], [-2.0 * w, w], fr));
                proto.servo.push(Servo {
                    wall: 1,
                    span: [2, 3],
                    target: pl.loading.confining_x,
                });
                proto.servo.push(Servo {
                    wall: 3,
                    span: [0, 1],
                    target: pl.loading.confining_y,
                });
            }
            SceneKind::Relax | SceneKind::Permeability => {}
        }
        if pl.scene == SceneKind::Permeability {
            // The network of the specimen at rest is what is measured: no mechanics at all.
            p.kinematic.iter_mut().for_each(|k| *k = true);
        }
        proto
    }

    /// Normal stress a servo's wall carries [Pa] (compression positive), from the elastic part
    /// of the contact forces: the dashpots respond to the wall's own velocity at once, and a servo
    /// fed with them chatters.
    pub fn wall_stress(&self, walls: &Walls, s: &Servo) -> f64 {
        let w = &walls.list[s.wall];
        let (a, b) = (&walls.list[s.span[0]], &walls.list[s.span[1]]);
        // Distance between the two bounding walls along their normal.
        let len = ((b.point[0] - a.point[0]) * a.normal[0] + (b.point[1] - a.point[1]) * a.normal[1])
            .abs();
        -(w.elastic_force[0] * w.normal[0] + w.elastic_force[1] * w.normal[1])
            / len.max(f64::MIN_POSITIVE)
    }

    /// Servo walls: velocity proportional to the stress error, limited to the servo speed.
    /// Returns whether every confining stress is within tolerance of its target.
    pub fn control_walls(&self, walls: &mut Walls) -> bool {
        let mut ok = true;
        for s in &self.servo {
            let sigma = self.wall_stress(walls, s);
            ok &= (sigma - s.target).abs() <= self.confine_tolerance * s.target.max(1.0);
            let v = (self.servo_gain * (s.target - sigma)).clamp(-self.servo_speed, self.servo_speed);
            let w = &mut walls.list[s.wall];
            w.velocity = [v * w.normal[0], v * w.normal[1]];
        }
        ok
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

    pub fn read(&self, p: &Particles, walls: &Walls, flow: Option<&Flow>, time: f64) -> Reading {
        let mut r = Reading::default();
        if let Some(g) = &self.gauges {
            let (e1, e2) = g.strains(p);
            r.axial_strain = e1;
            r.radial_strain = e2;
        }
        match self.kind {
            SceneKind::Ucs | SceneKind::Brazilian => {
                let top = &walls.list[self.top.unwrap()];
                // The particles push the top platen up: a compressive load is positive.
                r.load = top.force[1];
                r.platen_strain = self.velocity * time / self.height;
                r.stress = if self.kind == SceneKind::Ucs {
                    r.load / self.width
                } else {
                    2.0 * r.load / (std::f64::consts::PI * self.width)
                };
            }
            SceneKind::Tension => {
                // The specimen pulls the top grip down: tension is a negative y-force on it.
                let f: f64 = self.grip_top.iter().map(|&q| -p.force[q as usize][1]).sum();
                r.load = f;
                r.stress = f / self.width;
                r.platen_strain = self.velocity * time / self.height;
            }
            SceneKind::HydrofracRock => {
                r.confining_x = self.wall_stress(walls, &self.servo[0]);
                r.confining_y = self.wall_stress(walls, &self.servo[1]);
                r.pressure = flow.map_or(0.0, |f| f.borehole_pressure());
                r.stress = r.pressure;
            }
            SceneKind::Permeability => {
                if let Some(f) = flow {
                    r.inflow = f.boundary_in;
                    r.outflow = f.boundary_out;
                }
            }
            SceneKind::Relax => {}
        }
        r
    }

    /// Update the peak; return why the test is over, if it is.
    /// `cracks` is the number of broken bonds so far: a drop of load counts as failure only when
    /// `min_cracks_after_peak` bonds broke after the peak, so a local crushing at a platen (a
    /// drop with a few cracks, after which the load recovers) does not end the test.
    pub fn update(&mut self, r: &Reading, step: u64, cracks: u64) -> Option<String> {
        if r.stress > self.peak {
            self.peak = r.stress;
            self.peak_step = step;
            self.cracks_at_peak = cracks;
        }
        match self.kind {
            SceneKind::Relax => return None,
            SceneKind::Permeability => {
                let steady = r.inflow > 0.0
                    && (r.inflow - r.outflow).abs() <= self.steady_tolerance * r.inflow;
                return (steady && step > 0).then(|| {
                    format!(
                        "steady flow: inflow and outflow within loading.steady_tolerance = {:e}",
                        self.steady_tolerance
                    )
                });
            }
            SceneKind::HydrofracRock => {
                // Breakdown: the borehole pressure falls after its peak, with cracks past it.
                if self.injection_step.is_some()
                    && self.peak > 0.0
                    && r.stress < self.stop_below_peak * self.peak
                    && cracks >= self.cracks_at_peak + self.min_cracks_after_peak
                {
                    return Some(format!(
                        "borehole pressure fell below {:.0}% of its peak {:.4e} Pa (breakdown)",
                        100.0 * self.stop_below_peak,
                        self.peak
                    ));
                }
                return None;
            }
            _ => {}
        }
        if self.peak > 0.0
            && r.stress < self.stop_below_peak * self.peak
            && step > self.peak_step
            && cracks >= self.cracks_at_peak + self.min_cracks_after_peak
        {
            return Some(format!(
                "load fell below {:.0}% of its peak {:.4e} Pa",
                100.0 * self.stop_below_peak,
                self.peak
            ));
        }
        if r.platen_strain >= self.max_strain {
            return Some(format!(
                "platen strain reached loading.max_strain = {}",
                self.max_strain
            ));
        }
        None
    }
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
