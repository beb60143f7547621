//! Loading protocols (thesis 2.3): which walls and grips exist, how they move, what is measured
//! (platen stress, strain gauges, eqs 2.26-2.28) and when the test is over. Sits beside integrate:
//! it prescribes boundary motion and reads the state, never computes forces.

pub mod measure;

use crate::config::{Pipeline, SceneKind};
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
            SceneKind::Relax => {}
        }
        proto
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

    pub fn read(&self, p: &Particles, walls: &Walls, time: f64) -> Reading {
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
        if self.kind == SceneKind::Relax {
            return None;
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
        work: 0.0,
        cand: Vec::new(),
        hist: Vec::new(),
    }
}
