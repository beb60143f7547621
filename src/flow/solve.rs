//! Linear algebra of the implicit pressure step: a symmetric positive definite system
//! `diag x - sum_links c (x_other)` solved by Jacobi-preconditioned conjugate gradients with a
//! warm start. Serial and in a fixed order, so results do not depend on the thread count.

/// `A = D - sum over links (a, b, c) of c (e_a e_b^T + e_b e_a^T)`, with `D` the full diagonal.
#[derive(Debug, Default, Clone)]
pub struct System {
    pub diag: Vec<f64>,
    pub links: Vec<(u32, u32, f64)>,
    pub rhs: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
}

/// How a solve went.
#[derive(Debug, Clone, Copy, Default)]
pub struct SolveStats {
    pub iterations: u32,
    pub residual: f64,
}

impl System {
    pub fn clear(&mut self, n: usize) {
        self.diag.clear();
        self.diag.resize(n, 0.0);
        self.rhs.clear();
        self.rhs.resize(n, 0.0);
        self.links.clear();
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        for (k, (yk, d)) in y.iter_mut().zip(&self.diag).enumerate() {
            *yk = d * x[k];
        }
        for &(a, b, c) in &self.links {
            let (a, b) = (a as usize, b as usize);
            y[a] -= c * x[b];
            y[b] -= c * x[a];
        }
    }

    /// Solve in place from the warm start `x` to relative residual `tol`.
    pub fn solve(&mut self, x: &mut [f64], tol: f64, max_iter: u32) -> SolveStats {
        let n = x.len();
        let mut r = std::mem::take(&mut self.r);
        let mut z = std::mem::take(&mut self.z);
        let mut p = std::mem::take(&mut self.p);
        let mut q = std::mem::take(&mut self.q);
        for v in [&mut r, &mut z, &mut p, &mut q] {
            v.clear();
            v.resize(n, 0.0);
        }
        self.apply(x, &mut q);
        let bnorm = self.rhs.iter().map(|v| v * v).sum::<f64>().sqrt();
        for k in 0..n {
            r[k] = self.rhs[k] - q[k];
        }
        let mut stats = SolveStats::default();
        let target = tol * bnorm.max(f64::MIN_POSITIVE);
        let mut rnorm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if rnorm > target {
            for k in 0..n {
                z[k] = r[k] / self.diag[k];
                p[k] = z[k];
            }
            let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
            while stats.iterations < max_iter {
                stats.iterations += 1;
                self.apply(&p, &mut q);
                let pq: f64 = p.iter().zip(&q).map(|(a, b)| a * b).sum();
                if pq <= 0.0 {
                    break;
                }
                let alpha = rz / pq;
                for k in 0..n {
                    x[k] += alpha * p[k];
                    r[k] -= alpha * q[k];
                }
                rnorm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
                if rnorm <= target {
                    break;
                }
                for k in 0..n {
                    z[k] = r[k] / self.diag[k];
                }
                let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
                let beta = rz_new / rz;
                rz = rz_new;
                for k in 0..n {
                    p[k] = z[k] + beta * p[k];
                }
            }
        }
        stats.residual = rnorm / bnorm.max(f64::MIN_POSITIVE);
        self.r = r;
        self.z = z;
        self.p = p;
        self.q = q;
        stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_with_fixed_ends_gives_linear_profile() {
        // Pure conduction along a chain of n nodes, held at 1 and 0 beyond the ends.
        let n = 50;
        let mut s = System::default();
        s.clear(n);
        for k in 0..n {
            s.diag[k] = 2.0;
        }
        for k in 0..n - 1 {
            s.links.push((k as u32, k as u32 + 1, 1.0));
        }
        s.rhs[0] = 1.0;
        let mut x = vec![0.0; n];
        let st = s.solve(&mut x, 1e-12, 1000);
        assert!(st.residual <= 1e-12, "{st:?}");
        for (k, v) in x.iter().enumerate() {
            let exact = 1.0 - (k as f64 + 1.0) / (n as f64 + 1.0);
            assert!((v - exact).abs() < 1e-10, "{k}: {v} vs {exact}");
        }
    }
}
