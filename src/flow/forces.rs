//! Fluid forces on the particles: pressure on each triangle's corners and the viscous drag of the
//! channels (eqs 5.8-5.9), and the stiffness the fluid adds for the time step.

use super::*;

impl Flow {
    /// Add the fluid forces held in `self.force` (computed by [`Flow::update_forces`] when the
    /// network last advanced) to `p.force`.
    pub fn add_forces(&self, p: &mut Particles) {
        let total = Pieces::new(&mut p.force, CHUNK);
        let held = &self.force;
        team::for_pieces(total.count(), &|c| {
            for (o, t) in total.piece(c).iter_mut().enumerate() {
                let f = held[c * CHUNK + o];
                t[0] += f[0];
                t[1] += f[1];
            }
        });
    }

    /// Pressure on each particle bounding a domain, 2 P r sin(phi) along the corner bisector
    /// (eq 5.9), and viscous drag (w/2) dP on both particles of a channel, along the flow
    /// (eq 5.8), at the present positions, into `self.force`. Computed when the network
    /// advances and held until it advances again, as its pressures are.
    pub fn update_forces(&mut self, p: &Particles) {
        // The forces of the corners and channels are computed on the team, and then gathered by
        // each particle. A corner without pressure and a channel that moved no fluid push +0.0,
        // which leaves any sum that is not -0.0 as it was, and a sum that starts at +0.0 and
        // adds finite values never is: so the gather gives the bits of a sweep that skipped
        // them.
        let (tri, pressure, tri_domain) =
            (&self.topo.tri, &self.dom.pressure, &self.dom.tri_domain);
        let (pos, radius) = (&p.pos, &p.radius);
        self.push.corner_push.resize(tri.len(), [[0.0; 2]; 3]);
        {
            let push = Pieces::new(&mut self.push.corner_push, CHUNK);
            team::for_pieces(push.count(), &|c| {
                for (o, out) in push.piece(c).iter_mut().enumerate() {
                    let t = c * CHUNK + o;
                    let pr = pressure[tri_domain[t] as usize];
                    if pr == 0.0 {
                        *out = [[0.0; 2]; 3];
                        continue;
                    }
                    let v = tri[t];
                    let chords = corner_chords(pos, v);
                    for (k, f) in out.iter_mut().enumerate() {
                        let mag = pr * radius[v[k] as usize];
                        *f = [mag * chords[k][0], mag * chords[k][1]];
                    }
                }
            });
        }
        // The drag of each channel that moved fluid, by edge; `moved` is sorted, so each piece
        // of edges finds its run of it.
        self.push.edge_push.resize(self.topo.edge.len(), [0.0; 2]);
        {
            let (moved, flow_rate, flux_p) = (
                &self.edges.moved,
                &self.edges.flow_rate,
                &self.solver.flux_p,
            );
            let (topo, aperture, sides) = (&self.topo, &self.edges.aperture, &self.params.sides);
            let push = Pieces::new(&mut self.push.edge_push, CHUNK);
            team::for_pieces(push.count(), &|c| {
                let (lo, out) = (c * CHUNK, push.piece(c));
                out.fill([0.0; 2]);
                let hi = lo + out.len();
                let first = moved.partition_point(|&e| (e as usize) < lo);
                for &e in moved[first..].iter().take_while(|&&e| (e as usize) < hi) {
                    let e = e as usize;
                    if flow_rate[e] == 0.0 {
                        continue;
                    }
                    let [ta, tb] = topo.edge_tri[e];
                    let pa = flux_p[tri_domain[ta as usize] as usize];
                    let pb = if tb == OUTSIDE {
                        sides[topo.edge_side[e] as usize].unwrap_or(pa)
                    } else {
                        flux_p[tri_domain[tb as usize] as usize]
                    };
                    let [i, j] = topo.edge[e];
                    let (i, j) = (i as usize, j as usize);
                    // Normal of the edge pointing away from the first triangle's third vertex.
                    let tv = topo.tri[ta as usize];
                    let k = tv
                        .iter()
                        .find(|&&v| v as usize != i && v as usize != j)
                        .copied()
                        .unwrap_or(0) as usize;
                    let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
                    let mut n = unit([-d[1], d[0]]);
                    let to_k = [pos[k][0] - pos[i][0], pos[k][1] - pos[i][1]];
                    if n[0] * to_k[0] + n[1] * to_k[1] > 0.0 {
                        n = [-n[0], -n[1]];
                    }
                    let f = 0.5 * aperture[e] * (pa - pb);
                    out[e - lo] = [f * n[0], f * n[1]];
                }
            });
        }
        // Each particle sums its corners in triangle order, then its channels in edge order
        // (that of `moved`), on the team: the bits of a serial sweep over the triangles and
        // then over `moved`, on any count of threads.
        let (start, corners) = (&self.topo.corner_start, &self.topo.corners);
        let (edge_start, edges_of) = (&self.topo.edge_start, &self.topo.edges_of);
        let corner_push = self.push.corner_push.as_flattened();
        let edge_push = &self.push.edge_push;
        self.force.resize(pos.len(), [0.0; 2]);
        let kept = Pieces::new(&mut self.force, CHUNK);
        team::for_pieces(kept.count(), &|c| {
            for (o, f) in kept.piece(c).iter_mut().enumerate() {
                let i = c * CHUNK + o;
                let mut sum = [0.0; 2];
                for &cn in &corners[start[i] as usize..start[i + 1] as usize] {
                    let push = corner_push[cn as usize];
                    sum[0] -= push[0];
                    sum[1] -= push[1];
                }
                for &e in &edges_of[edge_start[i] as usize..edge_start[i + 1] as usize] {
                    let push = edge_push[e as usize];
                    sum[0] += push[0];
                    sum[1] += push[1];
                }
                *f = sum;
            }
        });
    }

    /// Stiffness the fluid adds to each particle's translation [N/m], a Gershgorin row bound of
    /// dF/dx through eq 5.4: Kf c_i (sum of the chords c of the domain's corners in the triangle)
    /// / V, with chord c = 2 r sin(phi).
    pub fn stiffness(&self, p: &Particles) -> Vec<f64> {
        let mut k = vec![0.0; p.len()];
        let kf = self.params.bulk_modulus;
        for (t, v) in self.topo.tri.iter().enumerate() {
            let vol = self.dom.volume[self.dom.tri_domain[t] as usize];
            if vol <= 0.0 {
                continue;
            }
            let unit_chords = corner_chords(&p.pos, *v);
            let chord: [f64; 3] = std::array::from_fn(|kk| {
                let c = unit_chords[kk];
                p.radius[v[kk] as usize] * (c[0] * c[0] + c[1] * c[1]).sqrt()
            });
            let sum: f64 = chord.iter().sum();
            for kk in 0..3 {
                k[v[kk] as usize] += kf * chord[kk] * sum / vol;
            }
        }
        k
    }
}

/// The corner chords of triangle `v` on unit circles: for corner k, the chord between the points
/// where a unit circle about the vertex crosses its two edges, turned to point into the triangle
/// along the corner's bisector; its length is 2 sin(phi_k / 2). A pressure p in the triangle
/// pushes the particle of radius r at corner k out of it with p r times this vector (eq 5.9). Each
/// edge's direction is computed once for the two corners it bounds.
fn corner_chords(pos: &[[f64; 2]], v: [u32; 3]) -> [[f64; 2]; 3] {
    let x = v.map(|a| pos[a as usize]);
    // Edge k runs from vertex k to vertex k + 1.
    let e: [[f64; 2]; 3] = std::array::from_fn(|k| {
        let b = x[(k + 1) % 3];
        unit([b[0] - x[k][0], b[1] - x[k][1]])
    });
    std::array::from_fn(|k| {
        let e1 = e[k];
        let e2 = [-e[(k + 2) % 3][0], -e[(k + 2) % 3][1]];
        // e2 - e1 turned by -90 degrees lies along the bisector e1 + e2, one way or the other.
        let d = [e2[1] - e1[1], e1[0] - e2[0]];
        if d[0] * (e1[0] + e2[0]) + d[1] * (e1[1] + e2[1]) < 0.0 {
            [-d[0], -d[1]]
        } else {
            d
        }
    })
}

fn unit(v: [f64; 2]) -> [f64; 2] {
    let l = (v[0] * v[0] + v[1] * v[1]).sqrt();
    if l > 0.0 {
        [v[0] / l, v[1] / l]
    } else {
        [0.0, 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each corner chord is 2 sin(phi / 2) long along the corner's inward bisector, for
    /// triangles of either orientation, sharp and blunt.
    #[test]
    fn corner_chords_are_twice_the_half_angle_sine_along_the_bisector() {
        let shapes = [
            [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]],
            [[0.3, -0.2], [2.1, 0.4], [0.9, 0.05]],
            [[1e-3, 2e-3], [1.5e-3, 2.1e-3], [0.2e-3, 4e-3]],
            [[0.0, 0.0], [1.0, 0.0], [0.5, 1e-4]],
        ];
        for pos in shapes {
            let chords = corner_chords(&pos, [0, 1, 2]);
            for (k, c) in chords.iter().enumerate() {
                let a = pos[k];
                let (b, d) = (pos[(k + 1) % 3], pos[(k + 2) % 3]);
                let t1 = (b[1] - a[1]).atan2(b[0] - a[0]);
                let t2 = (d[1] - a[1]).atan2(d[0] - a[0]);
                // The shorter turn from edge 1 to edge 2; the bisector lies halfway along it.
                let pi = std::f64::consts::PI;
                let turn = (t2 - t1 + 3.0 * pi).rem_euclid(2.0 * pi) - pi;
                let phi = turn.abs();
                let len = (c[0] * c[0] + c[1] * c[1]).sqrt();
                assert!(
                    (len - 2.0 * (phi / 2.0).sin()).abs() < 1e-13,
                    "{pos:?} corner {k}"
                );
                let off =
                    (c[1].atan2(c[0]) - (t1 + turn / 2.0) + 3.0 * pi).rem_euclid(2.0 * pi) - pi;
                assert!(
                    off.abs() < 1e-12,
                    "{pos:?} corner {k}: {off:e} off the bisector"
                );
                // Into the triangle: towards its centroid.
                let centroid = [
                    (pos[0][0] + pos[1][0] + pos[2][0]) / 3.0,
                    (pos[0][1] + pos[1][1] + pos[2][1]) / 3.0,
                ];
                let to_c = [centroid[0] - a[0], centroid[1] - a[1]];
                assert!(
                    c[0] * to_c[0] + c[1] * to_c[1] > 0.0,
                    "{pos:?} corner {k} points out"
                );
            }
        }
    }
}
