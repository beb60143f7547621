//! Stress fields (thesis appendix): per-particle stress from the recorded bond and contact forces,
//! interpolated to a grid by inverse distance weighting (Shepard's method, eq A.10), with
//! principal stresses, their direction and the maximum shear. Compression positive.

use super::input::Interactions;
use crate::config::StressMethod;

/// A 2D stress tensor [Pa], compression positive.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stress {
    pub xx: f64,
    pub yy: f64,
    pub xy: f64,
}

impl Stress {
    /// Major and minor principal stress [Pa], the angle of the major one from the x axis [rad],
    /// and the maximum shear stress [Pa].
    pub fn principal(&self) -> (f64, f64, f64, f64) {
        let c = 0.5 * (self.xx + self.yy);
        let r = (0.25 * (self.xx - self.yy).powi(2) + self.xy * self.xy).sqrt();
        let theta = 0.5 * (2.0 * self.xy).atan2(self.xx - self.yy);
        (c + r, c - r, theta, r)
    }
}

/// Per-particle stress from the interactions of one frame.
///
/// `Average` (default): sigma = -(1/A) sum_c (x_c - x_p) (x) f_c, the Love-Weber mean stress of
/// the area A = pi r^2 / (1 - porosity) the particle stands for; x_c is the contact point on the
/// line of centres dividing it in the ratio of the radii, f_c the force on the particle.
/// `Thesis` (eqs A.1-A.9): each contact contributes its fn/D and fs/D, with D = 4 ri rj/(ri+rj)
/// (eq 2.5), as a uniaxial stress along its normal plus shear, rotated to x-y; the sum is
/// halved. This form ignores the particle's area, so its magnitude depends on the coordination
/// number (for six equal contacts it gives 0.87 of the mean stress).
pub fn particle_stress(
    pos: &[[f64; 2]],
    radius: &[f64],
    it: &Interactions,
    porosity: f64,
    method: StressMethod,
) -> Vec<Stress> {
    let n = pos.len();
    let mut s = vec![[0.0f64; 4]; n];
    for k in 0..it.i.len() {
        let (i, j) = (it.i[k] as usize, it.j[k] as usize);
        if i >= n || j >= n {
            continue;
        }
        let f = it.force[k];
        let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if len <= 0.0 {
            continue;
        }
        let (ri, rj) = (radius[i], radius[j]);
        match method {
            StressMethod::Average => {
                // Branch from each centre to the contact point; j feels -f.
                let bi = [d[0] * ri / (ri + rj), d[1] * ri / (ri + rj)];
                let bj = [-d[0] * rj / (ri + rj), -d[1] * rj / (ri + rj)];
                let fj = [-f[0], -f[1]];
                for (p, b, g) in [(i, bi, f), (j, bj, fj)] {
                    s[p][0] += b[0] * g[0];
                    s[p][1] += b[1] * g[1];
                    s[p][2] += b[0] * g[1];
                    s[p][3] += b[1] * g[0];
                }
            }
            StressMethod::Thesis => {
                let nv = [d[0] / len, d[1] / len];
                let t = [-nv[1], nv[0]];
                let dw = 4.0 * ri * rj / (ri + rj);
                // Normal force pressing i towards... away from j is compression: fn = -f.n.
                let fnorm = -(f[0] * nv[0] + f[1] * nv[1]);
                let fs = f[0] * t[0] + f[1] * t[1];
                let (sn, ts) = (fnorm / dw, fs / dw);
                // Local (n, t) tensor [[sn, ts], [ts, 0]] in global axes; both particles feel
                // the same contact stress.
                let xx = sn * nv[0] * nv[0] + 2.0 * ts * nv[0] * t[0];
                let yy = sn * nv[1] * nv[1] + 2.0 * ts * nv[1] * t[1];
                let xy = sn * nv[0] * nv[1] + ts * (nv[0] * t[1] + nv[1] * t[0]);
                for p in [i, j] {
                    s[p][0] += xx;
                    s[p][1] += yy;
                    s[p][2] += xy;
                    s[p][3] += xy;
                }
            }
        }
    }
    let keep = (1.0 - porosity).clamp(0.05, 1.0);
    s.iter()
        .zip(radius)
        .map(|(v, r)| match method {
            StressMethod::Average => {
                let area = std::f64::consts::PI * r * r / keep;
                Stress {
                    xx: -v[0] / area,
                    yy: -v[1] / area,
                    xy: -0.5 * (v[2] + v[3]) / area,
                }
            }
            StressMethod::Thesis => Stress {
                xx: 0.5 * v[0],
                yy: 0.5 * v[1],
                xy: 0.25 * (v[2] + v[3]),
            },
        })
        .collect()
}

/// A regular grid of interpolated stress; row-major `[ny][nx]`, NaN where no particle is within
/// the search radius (holes, outside the specimen).
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    pub x0: f64,
    pub y0: f64,
    pub spacing: f64,
    pub nx: usize,
    pub ny: usize,
    pub xx: Vec<f64>,
    pub yy: Vec<f64>,
    pub xy: Vec<f64>,
}

impl Field {
    pub fn x(&self, c: usize) -> f64 {
        self.x0 + c as f64 * self.spacing
    }
    pub fn y(&self, r: usize) -> f64 {
        self.y0 + r as f64 * self.spacing
    }
    pub fn at(&self, r: usize, c: usize) -> Stress {
        let k = r * self.nx + c;
        Stress {
            xx: self.xx[k],
            yy: self.yy[k],
            xy: self.xy[k],
        }
    }
    /// Principal fields: sigma_1, sigma_3, theta_1, tau_max.
    pub fn principal(&self) -> [Vec<f64>; 4] {
        let mut out: [Vec<f64>; 4] = Default::default();
        for k in 0..self.xx.len() {
            let (s1, s3, th, tm) = Stress {
                xx: self.xx[k],
                yy: self.yy[k],
                xy: self.xy[k],
            }
            .principal();
            out[0].push(s1);
            out[1].push(s3);
            out[2].push(th);
            out[3].push(tm);
        }
        out
    }
}

/// Inverse distance weighting (eq A.10) of particle stresses onto a grid of spacing `h` over the
/// particles' bounding box: Z = sum Z_i d_i^-m / sum d_i^-m over particles within `radius`.
/// Nodes farther than `void` from every particle centre lie in a hole or outside the specimen
/// and are NaN (pass `radius` to fill every node the search reaches).
pub fn idw(
    pos: &[[f64; 2]],
    values: &[Stress],
    spacing: f64,
    radius: f64,
    power: f64,
    void: f64,
    mask: Option<&[bool]>,
) -> Field {
    let use_p = |k: usize| mask.is_none_or(|m| m[k]);
    let (mut lo, mut hi) = crate::stats::bounds(
        pos.iter()
            .enumerate()
            .filter(|&(k, _)| use_p(k))
            .map(|(_, p)| p),
    );
    if !lo[0].is_finite() {
        lo = [0.0; 2];
        hi = [0.0; 2];
    }
    let nx = ((hi[0] - lo[0]) / spacing).floor() as usize + 1;
    let ny = ((hi[1] - lo[1]) / spacing).floor() as usize + 1;
    // Bin particles in cells of the search radius.
    let cell = radius.max(spacing);
    let cx = ((hi[0] - lo[0]) / cell) as usize + 1;
    let cy = ((hi[1] - lo[1]) / cell) as usize + 1;
    let mut bins: Vec<Vec<usize>> = vec![Vec::new(); cx * cy];
    for (k, p) in pos.iter().enumerate() {
        if use_p(k) {
            let a = (((p[0] - lo[0]) / cell) as usize).min(cx - 1);
            let b = (((p[1] - lo[1]) / cell) as usize).min(cy - 1);
            bins[b * cx + a].push(k);
        }
    }
    use rayon::prelude::*;
    let rows: Vec<Vec<[f64; 3]>> = (0..ny)
        .into_par_iter()
        .map(|r| {
            let y = lo[1] + r as f64 * spacing;
            (0..nx)
                .map(|c| {
                    let x = lo[0] + c as f64 * spacing;
                    let (a, b) = (((x - lo[0]) / cell) as isize, ((y - lo[1]) / cell) as isize);
                    let (mut w, mut z) = (0.0, [0.0f64; 3]);
                    let mut exact = None;
                    let mut nearest = f64::INFINITY;
                    for bb in (b - 1).max(0)..=(b + 1).min(cy as isize - 1) {
                        for aa in (a - 1).max(0)..=(a + 1).min(cx as isize - 1) {
                            for &k in &bins[bb as usize * cx + aa as usize] {
                                let d = ((pos[k][0] - x).powi(2) + (pos[k][1] - y).powi(2)).sqrt();
                                nearest = nearest.min(d);
                                if d > radius {
                                    continue;
                                }
                                if d < 1e-12 * radius {
                                    exact = Some(k);
                                    continue;
                                }
                                let wk = d.powf(-power);
                                w += wk;
                                z[0] += wk * values[k].xx;
                                z[1] += wk * values[k].yy;
                                z[2] += wk * values[k].xy;
                            }
                        }
                    }
                    if nearest > void {
                        [f64::NAN; 3]
                    } else if let Some(k) = exact {
                        [values[k].xx, values[k].yy, values[k].xy]
                    } else if w > 0.0 {
                        [z[0] / w, z[1] / w, z[2] / w]
                    } else {
                        [f64::NAN; 3]
                    }
                })
                .collect()
        })
        .collect();
    let mut f = Field {
        x0: lo[0],
        y0: lo[1],
        spacing,
        nx,
        ny,
        xx: Vec::with_capacity(nx * ny),
        yy: Vec::with_capacity(nx * ny),
        xy: Vec::with_capacity(nx * ny),
    };
    for row in rows {
        for v in row {
            f.xx.push(v[0]);
            f.yy.push(v[1]);
            f.xy.push(v[2]);
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hexagonal lattice of equal discs under isotropic pressure p: every contact carries
    /// fn = 2 r p / sqrt(3) (the force over a hexagonal cell's side), so the average stress is p.
    #[test]
    fn hexagonal_lattice_under_pressure_gives_the_pressure() {
        let (r, p) = (1e-3, 10e6);
        let (nx, ny) = (12, 12);
        let mut pos = Vec::new();
        for b in 0..ny {
            for a in 0..nx {
                let x = 2.0 * r * a as f64 + if b % 2 == 1 { r } else { 0.0 };
                pos.push([x, 3f64.sqrt() * r * b as f64]);
            }
        }
        let radius = vec![r; pos.len()];
        let fnorm = 2.0 * r * p / 3f64.sqrt();
        let mut it = Interactions::default();
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
                let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
                if (l - 2.0 * r).abs() < 1e-9 {
                    // Compression pushes i away from j.
                    it.i.push(i as u32);
                    it.j.push(j as u32);
                    it.bonded.push(1);
                    it.force.push([-fnorm * d[0] / l, -fnorm * d[1] / l]);
                }
            }
        }
        // Porosity of the hexagonal packing.
        let porosity = 1.0 - std::f64::consts::PI / (2.0 * 3f64.sqrt());
        let s = particle_stress(&pos, &radius, &it, porosity, StressMethod::Average);
        let interior = 5 * nx + 5;
        assert!((s[interior].xx / p - 1.0).abs() < 1e-9, "{:?}", s[interior]);
        assert!((s[interior].yy / p - 1.0).abs() < 1e-9, "{:?}", s[interior]);
        assert!(s[interior].xy.abs() < 1e-6 * p);
        let t = particle_stress(&pos, &radius, &it, porosity, StressMethod::Thesis);
        // Thesis form: 6 contacts, sum of fn/D n n^T = 3 fn/D I, halved: 1.5 fn / (2r).
        let expect = 1.5 * fnorm / (2.0 * r);
        assert!(
            (t[interior].xx / expect - 1.0).abs() < 1e-9,
            "{:?}",
            t[interior]
        );
        let (s1, s3, _, tm) = s[interior].principal();
        assert!((s1 / p - 1.0).abs() < 1e-9 && (s3 / p - 1.0).abs() < 1e-9 && tm < 1e-3 * p);
    }

    #[test]
    fn principal_stresses_of_a_rotated_uniaxial_state() {
        // sigma = 10 along 30 degrees.
        let a: f64 = 30f64.to_radians();
        let s = Stress {
            xx: 10.0 * a.cos().powi(2),
            yy: 10.0 * a.sin().powi(2),
            xy: 10.0 * a.sin() * a.cos(),
        };
        let (s1, s3, th, tm) = s.principal();
        assert!((s1 - 10.0).abs() < 1e-12 && s3.abs() < 1e-12);
        assert!((th - a).abs() < 1e-12 && (tm - 5.0).abs() < 1e-12);
    }

    #[test]
    fn idw_reproduces_a_constant_and_leaves_empty_nodes_nan() {
        let pos = vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [5.0, 5.0]];
        let v = vec![
            Stress {
                xx: 2.0,
                yy: 3.0,
                xy: 0.5
            };
            4
        ];
        let f = idw(&pos, &v, 0.5, 1.2, 1.0, 1.2, None);
        let s = f.at(1, 1);
        assert!((s.xx - 2.0).abs() < 1e-12 && (s.yy - 3.0).abs() < 1e-12);
        assert!(f.at(5, 5).xx.is_nan(), "no particle within the radius");
        // Power m changes weights, not a constant field.
        let g = idw(&pos, &v, 0.5, 1.2, 3.0, 1.2, None);
        // A node 0.7 from the nearest centre is void when `void` is 0.5.
        let h = idw(&pos, &v, 0.5, 1.2, 1.0, 0.5, None);
        assert!(h.at(1, 1).xx.is_nan() && h.at(0, 0).xx == 2.0);
        assert!((g.at(1, 1).xy - 0.5).abs() < 1e-12);
    }
}
