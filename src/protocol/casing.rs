//! The casing of the sand scene (thesis 6.4.2, fig 6.12b) as one rigid body: its ring particles
//! are moved together by the sum of the forces and moments on them. The thesis bonds the ring with
//! springs "stiff and strong enough that its deformation can be ignored"; a rigid body is that
//! limit without the casing's steel stiffness setting the time step of the whole sand specimen.

use crate::state::{group, Particles};

/// A rigid ring of particles: centre of mass, rotation and their rates.
#[derive(Debug, Clone)]
pub struct RigidCasing {
    /// Storage indices of the ring particles, in ring order (counter-clockwise from the slit).
    pub members: Vec<u32>,
    /// Offsets of the members from the centre of mass at build time [m].
    offset: Vec<[f64; 2]>,
    /// Centre of mass [m], rotation since build [rad].
    pub centre: [f64; 2],
    pub angle: f64,
    /// [m/s], [rad/s] at the half step.
    pub velocity: [f64; 2],
    pub omega: f64,
    /// Mass [kg/m] and moment of inertia about the centre [kg m^2/m].
    mass: f64,
    inertia: f64,
    /// Centre of mass at build time [m].
    pub start: [f64; 2],
}

impl RigidCasing {
    /// The particles of group CASING as one body (None if there are none). Marks them kinematic.
    pub fn build(p: &mut Particles) -> Option<RigidCasing> {
        let mut members: Vec<u32> = (0..p.len() as u32)
            .filter(|&q| p.group[q as usize] == group::CASING)
            .collect();
        if members.is_empty() {
            return None;
        }
        let mass: f64 = members.iter().map(|&q| p.mass[q as usize]).sum();
        let mut c = [0.0; 2];
        for &q in &members {
            let (m, x) = (p.mass[q as usize], p.pos[q as usize]);
            c[0] += m * x[0] / mass;
            c[1] += m * x[1] / mass;
        }
        // Ring order: by angle from +x, so the slit pair is the first and the last.
        let angle = |q: &u32| {
            let x = p.pos[*q as usize];
            let a = (x[1] - c[1]).atan2(x[0] - c[0]);
            if a < 0.0 {
                a + std::f64::consts::TAU
            } else {
                a
            }
        };
        members.sort_by(|a, b| angle(a).total_cmp(&angle(b)));
        let mut inertia = 0.0;
        let mut offset = Vec::with_capacity(members.len());
        for &q in &members {
            let q = q as usize;
            let r = [p.pos[q][0] - c[0], p.pos[q][1] - c[1]];
            inertia += p.mass[q] * (r[0] * r[0] + r[1] * r[1]) + 1.0 / p.inv_inertia[q];
            offset.push(r);
            p.kinematic[q] = true;
            p.vel[q] = [0.0; 2];
            p.omega[q] = 0.0;
        }
        Some(RigidCasing {
            members,
            offset,
            centre: c,
            angle: 0.0,
            velocity: [0.0; 2],
            omega: 0.0,
            mass,
            inertia,
            start: c,
        })
    }

    /// The two ring particles that flank the slit (storage indices).
    pub fn slit_pair(&self) -> [u32; 2] {
        [self.members[0], *self.members.last().unwrap()]
    }

    /// Outer radius of the ring from its centre [m].
    pub fn outer_radius(&self, p: &Particles) -> f64 {
        self.members
            .iter()
            .zip(&self.offset)
            .map(|(&q, r)| (r[0] * r[0] + r[1] * r[1]).sqrt() + p.radius[q as usize])
            .fold(0.0, f64::max)
    }

    /// Leapfrog of the body from the forces of this step; gives every member the body's
    /// velocity at its place. Call after all forces (contacts, fluid) are in `p.force`.
    pub fn drive(&mut self, p: &mut Particles, dt: f64) {
        let (mut f, mut t) = ([0.0; 2], 0.0);
        for &q in &self.members {
            let q = q as usize;
            let r = [p.pos[q][0] - self.centre[0], p.pos[q][1] - self.centre[1]];
            f[0] += p.force[q][0];
            f[1] += p.force[q][1];
            t += r[0] * p.force[q][1] - r[1] * p.force[q][0] + p.torque[q];
        }
        self.velocity[0] += f[0] / self.mass * dt;
        self.velocity[1] += f[1] / self.mass * dt;
        self.omega += t / self.inertia * dt;
        for &q in &self.members {
            let q = q as usize;
            let r = [p.pos[q][0] - self.centre[0], p.pos[q][1] - self.centre[1]];
            p.vel[q] = [
                self.velocity[0] - self.omega * r[1],
                self.velocity[1] + self.omega * r[0],
            ];
            p.omega[q] = self.omega;
        }
    }

    /// Advance the body by one step and put the members exactly where the rigid body has them
    /// (the particle update moved them along straight lines).
    pub fn place(&mut self, p: &mut Particles, dt: f64) {
        self.centre[0] += self.velocity[0] * dt;
        self.centre[1] += self.velocity[1] * dt;
        self.angle += self.omega * dt;
        let (s, c) = self.angle.sin_cos();
        for (&q, r) in self.members.iter().zip(&self.offset) {
            p.pos[q as usize] = [
                self.centre[0] + c * r[0] - s * r[1],
                self.centre[1] + s * r[0] + c * r[1],
            ];
        }
    }

    /// Largest change of distance between ring neighbours from build [m] (zero for a rigid body
    /// up to rounding; the check of the casing test).
    pub fn max_distortion(&self, p: &Particles) -> f64 {
        let n = self.members.len();
        let mut worst = 0.0f64;
        for k in 0..n {
            let (a, b) = (self.members[k] as usize, self.members[(k + 1) % n] as usize);
            let (oa, ob) = (self.offset[k], self.offset[(k + 1) % n]);
            let d0 = ((ob[0] - oa[0]).powi(2) + (ob[1] - oa[1]).powi(2)).sqrt();
            let d =
                ((p.pos[b][0] - p.pos[a][0]).powi(2) + (p.pos[b][1] - p.pos[a][1]).powi(2)).sqrt();
            worst = worst.max((d - d0).abs());
        }
        worst
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ring of 30 particles loaded by 10 MPa on one side: it translates and turns as one body
    /// with the momentum the net force and moment give it, and its shape does not change.
    #[test]
    fn casing_moves_as_one_rigid_body_under_a_one_sided_load() {
        let (n, rho, r) = (30usize, 11e-3, 1e-3);
        let pos: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                [0.1 + rho * a.cos(), 0.1 + rho * a.sin()]
            })
            .collect();
        let mut p = Particles::new(&pos, &vec![r; n], &vec![group::CASING; n], 7800.0);
        let mut c = RigidCasing::build(&mut p).unwrap();
        let (dt, steps) = (1e-7, 2000);
        let mut impulse = [0.0; 2];
        let mut angular = 0.0;
        for _ in 0..steps {
            for (q, f) in p.force.iter_mut().enumerate() {
                // 10 MPa over a particle diameter, pushing -x on the right half, plus a twist.
                let x = pos[q][0] - 0.1;
                *f = if x > 0.0 {
                    [-10e6 * 2.0 * r, 0.0]
                } else {
                    [0.0; 2]
                };
            }
            p.torque.iter_mut().for_each(|t| *t = 1.0);
            c.drive(&mut p, dt);
            let (f, t) = (p.force.clone(), p.torque.clone());
            for q in 0..n {
                impulse[0] += f[q][0] * dt;
                impulse[1] += f[q][1] * dt;
                let rr = [p.pos[q][0] - c.centre[0], p.pos[q][1] - c.centre[1]];
                angular += (rr[0] * f[q][1] - rr[1] * f[q][0] + t[q]) * dt;
            }
            for q in 0..n {
                p.pos[q][0] += p.vel[q][0] * dt;
                p.pos[q][1] += p.vel[q][1] * dt;
            }
            c.place(&mut p, dt);
        }
        assert!(c.max_distortion(&p) < 1e-15, "{}", c.max_distortion(&p));
        let m: f64 = p.mass.iter().sum();
        assert!((c.velocity[0] * m - impulse[0]).abs() < 1e-9 * impulse[0].abs());
        assert!(c.velocity[0] < 0.0 && c.omega > 0.0);
        assert!((c.omega * c.inertia - angular).abs() < 1e-6 * angular.abs());
        // Every member moves with the body: v = V + omega x r (a zero step sets them at the
        // current positions).
        c.drive(&mut p, 0.0);
        for q in 0..n {
            let rr = [p.pos[q][0] - c.centre[0], p.pos[q][1] - c.centre[1]];
            let v = [
                c.velocity[0] - c.omega * rr[1],
                c.velocity[1] + c.omega * rr[0],
            ];
            assert!((p.vel[q][0] - v[0]).abs() < 1e-12 && (p.vel[q][1] - v[1]).abs() < 1e-12);
        }
    }
}
