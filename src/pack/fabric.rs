//! Fabric of a packing: how the directions of its bonds (or touching pairs) are spread.
//!
//! The fabric tensor is the mean of n n over the pairs' unit branch vectors n (Satake 1982); an
//! isotropic packing has phi_xx = phi_yy = 1/2 and phi_xy = 0. The rose counts the branch
//! directions in 15-degree bins over [0, 180) deg, as multiples of the mean count per bin.

/// Number of 15-degree bins over [0, 180) deg.
pub const ROSE_BINS: usize = 12;

/// Fabric tensor and orientation rose of a set of pairs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fabric {
    /// Mean of n_x n_x, n_y n_y and n_x n_y over the pairs.
    pub phi: [f64; 3],
    /// Pairs per bin over the mean per bin; bin k covers [15 k, 15 (k + 1)) deg from +x.
    pub rose: [f64; ROSE_BINS],
    /// Number of pairs.
    pub pairs: usize,
}

impl Fabric {
    /// Fabric of the pairs `pairs` of particles at `position` [m].
    pub fn of(position: &[[f64; 2]], pairs: impl IntoIterator<Item = [u32; 2]>) -> Fabric {
        let mut phi = [0.0; 3];
        let mut bins = [0usize; ROSE_BINS];
        let mut n = 0usize;
        for [i, j] in pairs {
            let (a, b) = (position[i as usize], position[j as usize]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let l = d[0].hypot(d[1]);
            if l == 0.0 {
                continue;
            }
            let (nx, ny) = (d[0] / l, d[1] / l);
            phi[0] += nx * nx;
            phi[1] += ny * ny;
            phi[2] += nx * ny;
            // Direction modulo 180 deg.
            let mut ang = ny.atan2(nx).to_degrees();
            if ang < 0.0 {
                ang += 180.0;
            }
            let k = ((ang / (180.0 / ROSE_BINS as f64)) as usize).min(ROSE_BINS - 1);
            bins[k] += 1;
            n += 1;
        }
        let mut rose = [0.0; ROSE_BINS];
        if n > 0 {
            for v in &mut phi {
                *v /= n as f64;
            }
            let mean = n as f64 / ROSE_BINS as f64;
            for (r, &b) in rose.iter_mut().zip(&bins) {
                *r = b as f64 / mean;
            }
        }
        Fabric {
            phi,
            rose,
            pairs: n,
        }
    }

    /// |phi_xx - phi_yy|: 0 for an isotropic packing.
    pub fn deviator(&self) -> f64 {
        (self.phi[0] - self.phi[1]).abs()
    }

    /// The rose bin farthest from 1 (the mean), as |bin - 1|.
    pub fn rose_spread(&self) -> f64 {
        self.rose
            .iter()
            .map(|r| (r - 1.0).abs())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hexagonal_lattice_is_isotropic_in_its_tensor_but_not_its_rose() {
        // Three bond directions 60 deg apart: phi = I/2 exactly, rose peaks in 3 of 12 bins.
        let pos = [[0.0, 0.0], [1.0, 0.0], [0.5, 3f64.sqrt() / 2.0]];
        let f = Fabric::of(&pos, [[0, 1], [0, 2], [1, 2]]);
        assert!(f.deviator() < 1e-12 && f.phi[2].abs() < 1e-12, "{f:?}");
        assert!((f.rose[0] - 4.0).abs() < 1e-12 && f.rose_spread() > 2.9);
    }

    #[test]
    fn vertical_pairs_give_phi_yy_one() {
        let pos = [[0.0, 0.0], [0.0, 1.0], [0.0, 2.0]];
        let f = Fabric::of(&pos, [[0, 1], [1, 2]]);
        assert_eq!(f.phi, [0.0, 1.0, 0.0]);
        assert_eq!(f.rose[6], 12.0);
    }
}
