//! Unbonded contact laws (thesis 2.2.3): normal force from the overlap, incremental shear spring
//! capped by Coulomb friction (eq 2.25), and the slip energy released by the cap (eq 3.1).
//!
//! The Hertz cylinder stiffness (eqs 2.17-2.20) is a secant stiffness k(F) = F/overlap that vanishes
//! at F = 0, so it is used in total form: the force is solved from the overlap by Newton's method,
//! started from the last step's force. Eliminating the contact width gives
//! `overlap(F) = a F (p + q ln(b/F))` with (p, q) = (2/3, 1) for two cylinders and (1/3, 1/2) for a
//! cylinder on a plate; the map is monotone only while `ln(b/F) > 1/3`, a bound we guard.

/// Normal force law of one contact pair, precomputed from the radii and elastic constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NormalLaw {
    Hertz(Hertz),
    /// Linear spring [N/m].
    Linear(f64),
}

impl NormalLaw {
    /// Elastic normal force [N/m] for an overlap [m] (> 0), with the last force as a start.
    /// `None` when the overlap is beyond what the law describes.
    #[inline(always)]
    pub fn force(&self, overlap: f64, last: f64) -> Option<f64> {
        match self {
            NormalLaw::Hertz(h) => h.force(overlap, last),
            NormalLaw::Linear(k) => Some(k * overlap),
        }
    }
    /// Tangent stiffness dF/d(overlap) at force F [N/m], for the stable time step.
    pub fn tangent_stiffness(&self, force: f64) -> f64 {
        match self {
            NormalLaw::Hertz(h) => h.tangent_stiffness(force),
            NormalLaw::Linear(k) => *k,
        }
    }
}

/// `overlap(F) = a F (p + q ln(b/F))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hertz {
    pub a: f64,
    pub b: f64,
    pub p: f64,
    pub q: f64,
}

impl Hertz {
    /// Two cylinders of radii r1, r2 [m] of the same material (eqs 2.17-2.18).
    pub fn cylinders(young: f64, poisson: f64, r1: f64, r2: f64) -> Hertz {
        let a = 2.0 * (1.0 - poisson * poisson) / (std::f64::consts::PI * young);
        Hertz {
            a,
            b: (r1 + r2) / a,
            p: 2.0 / 3.0,
            q: 1.0,
        }
    }

    /// A cylinder of radius r [m] on a plate, with the combined compliance
    /// `(1-nu_p^2)/Ep + (1-nu_w^2)/Ew` [1/Pa] (eqs 2.19-2.20).
    pub fn cylinder_on_plate(compliance: f64, r: f64) -> Hertz {
        let a = compliance / std::f64::consts::PI;
        Hertz {
            a,
            b: r / a,
            p: 1.0 / 3.0,
            q: 0.5,
        }
    }

    /// Overlap [m] at force F [N/m].
    #[inline]
    pub fn overlap(&self, f: f64) -> f64 {
        self.a * f * (self.p + self.q * (self.b / f).ln())
    }

    /// Largest force on the monotone branch (ln(b/F) = 1/3) [N/m].
    pub fn max_force(&self) -> f64 {
        self.b * (-1.0f64 / 3.0).exp()
    }

    /// Largest overlap the law describes [m].
    pub fn max_overlap(&self) -> f64 {
        self.overlap(self.max_force())
    }

    /// dF/d(overlap) [N/m].
    pub fn tangent_stiffness(&self, f: f64) -> f64 {
        if f <= 0.0 {
            return 0.0;
        }
        let d = self.a * (self.p - self.q + self.q * (self.b / f).ln());
        if d > 0.0 {
            1.0 / d
        } else {
            f64::INFINITY
        }
    }

    /// Solve overlap(F) = delta for F by Newton's method. The map is concave, so after one step the
    /// iterates approach the root from below and cannot overshoot it.
    #[inline(always)]
    pub fn force(&self, delta: f64, last: f64) -> Option<f64> {
        if delta <= 0.0 {
            return Some(0.0);
        }
        // Safety margin below the turning point, where Newton would lose its footing.
        if delta >= 0.999 * self.max_overlap_fast() {
            return None;
        }
        let mut f = if last > 0.0 {
            last
        } else {
            delta / (self.a * (self.p + self.q * (self.b * self.a / delta).ln()).max(self.p))
        };
        // One logarithm per solve: later iterates move ln(b/F) by the series of ln(1 + s), s the
        // relative Newton step, which is exact to rounding while |s| < 1e-3.
        let mut l = (self.b / f).ln();
        for _ in 0..60 {
            let g = self.a * f * (self.p + self.q * l) - delta;
            let dg = self.a * (self.p - self.q + self.q * l);
            if dg <= 0.0 {
                // Start lay beyond the turning point: restart from below.
                (f, l) = self.restart();
                continue;
            }
            // The step relative to F: next = F (1 - r).
            let r = g / (dg * f);
            let next = if r < 1.0 { f * (1.0 - r) } else { 0.1 * f };
            // Newton's relative error after this step is a q r^2 / (2 dg) (from g'' = -a q / F):
            // once that is below a quarter ulp the root is reached, without a confirming step.
            if self.a * self.q * r * r <= 0.5 * f64::EPSILON * dg
                || (next - f).abs() <= 4.0 * f64::EPSILON * next
            {
                return Some(next);
            }
            l = if r.abs() < 1e-3 {
                l - ln_1p_small(-r)
            } else {
                (self.b / next).ln()
            };
            f = next;
        }
        Some(f)
    }

    /// The Newton restart below the turning point, with its logarithm. Out of line: inlined,
    /// the compiler hoists this loop-invariant logarithm out of the loop and takes it on every
    /// solve, though a restart is rare.
    #[cold]
    #[inline(never)]
    fn restart(&self) -> (f64, f64) {
        let f = 0.5 * self.max_force();
        (f, (self.b / f).ln())
    }

    #[inline]
    fn max_overlap_fast(&self) -> f64 {
        // a * b * e^{-1/3} * (p + q/3)
        self.a * self.b * 0.716_531_310_573_789_2 * (self.p + self.q / 3.0)
    }

    /// Elastic energy stored at force F, the integral of F d(overlap) [J/m].
    pub fn energy(&self, f: f64) -> f64 {
        if f <= 0.0 {
            return 0.0;
        }
        let l = (self.b / f).ln();
        self.a * f * f * ((self.p - self.q) / 2.0 + self.q * l / 2.0 + self.q / 4.0)
    }
}

/// ln(1 + s) for |s| < 1e-3 by its series to s^5: the first term left out, s^6 / 6, is below
/// 2e-19, under a hundredth of an ulp of the logarithms it corrects (ln(b/F) > 1/3).
#[inline]
fn ln_1p_small(s: f64) -> f64 {
    s * (1.0 - s * (0.5 - s * (1.0 / 3.0 - s * (0.25 - s * 0.2))))
}

/// Shear spring with a Coulomb cap: returns the new elastic shear force and the strain energy
/// released by the cap this step (eq 3.1, as a positive number).
#[inline]
pub fn coulomb(fs_trial: f64, fn_: f64, friction: f64, ks: f64) -> (f64, f64) {
    let cap = friction * fn_;
    if fs_trial.abs() > cap {
        let fs = cap.copysign(fs_trial);
        let released = if ks > 0.0 {
            (fs_trial * fs_trial - fs * fs) / (2.0 * ks)
        } else {
            0.0
        };
        (fs, released)
    } else {
        (fs_trial, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Thesis eqs 2.17-2.18 written out literally: secant stiffness from the contact width.
    fn thesis_kn_cylinders(e: f64, nu: f64, r1: f64, r2: f64, f: f64) -> f64 {
        let d2 = 32.0 * (1.0 - nu * nu) / (PI * e) * r1 * r2 / (r1 + r2) * f;
        let d = d2.sqrt();
        PI * e / (2.0 * (1.0 - nu * nu) * (2.0 / 3.0 + (4.0 * r1 / d).ln() + (4.0 * r2 / d).ln()))
    }

    /// Thesis eqs 2.19-2.20.
    fn thesis_kn_plate(ep: f64, nup: f64, ew: f64, nuw: f64, r: f64, f: f64) -> f64 {
        let c = (1.0 - nup * nup) / ep + (1.0 - nuw * nuw) / ew;
        let d = (16.0 * r / PI * c * f).sqrt();
        PI / (c * (1.0 / 3.0 + (4.0 * r / d).ln()))
    }

    #[test]
    fn hertz_total_form_matches_thesis_secant_stiffness() {
        let (e, nu) = (87e9, 0.3);
        for &(r1, r2) in &[(0.5e-3, 0.5e-3), (0.5e-3, 1.0e-3), (0.7e-3, 0.9e-3)] {
            let h = Hertz::cylinders(e, nu, r1, r2);
            for &delta in &[1e-9, 1e-8, 1e-7, 1e-6, 5e-6] {
                let f = h.force(delta, 0.0).unwrap();
                let k = thesis_kn_cylinders(e, nu, r1, r2, f);
                let rel = (f / delta - k).abs() / k;
                assert!(
                    rel < 1e-9,
                    "r1={r1} r2={r2} delta={delta}: F/delta={} k={k} rel={rel}",
                    f / delta
                );
                // Warm start from a nearby force gives the same root.
                let f2 = h.force(delta, f * 1.3).unwrap();
                assert!((f2 - f).abs() / f < 1e-12);
            }
        }
    }

    #[test]
    fn hertz_plate_matches_thesis() {
        let c = (1.0 - 0.09) / 87e9 + (1.0 - 0.09) / 200e9;
        let r = 0.8e-3;
        let h = Hertz::cylinder_on_plate(c, r);
        for &delta in &[1e-9, 1e-7, 2e-6] {
            let f = h.force(delta, 0.0).unwrap();
            let k = thesis_kn_plate(87e9, 0.3, 200e9, 0.3, r, f);
            assert!(((f / delta) - k).abs() / k < 1e-9);
        }
    }

    #[test]
    fn extreme_overlap_is_refused_not_wrong() {
        let h = Hertz::cylinders(87e9, 0.3, 1e-3, 1e-3);
        assert!(h.force(h.max_overlap() * 1.01, 0.0).is_none());
        assert!(h.force(h.max_overlap() * 0.9, 0.0).is_some());
        // The returned force reproduces the overlap near the bound too.
        let d = h.max_overlap() * 0.9;
        let f = h.force(d, 0.0).unwrap();
        assert!((h.overlap(f) - d).abs() / d < 1e-10);
    }

    #[test]
    fn energy_is_integral_of_force() {
        let h = Hertz::cylinders(87e9, 0.3, 1e-3, 0.6e-3);
        let (d0, n) = (2e-6, 20000);
        let mut w = 0.0;
        let mut last = 0.0;
        for k in 0..n {
            let d = d0 * (k as f64 + 0.5) / n as f64;
            last = h.force(d, last).unwrap();
            w += last * d0 / n as f64;
        }
        let e = h.energy(h.force(d0, 0.0).unwrap());
        assert!((w - e).abs() / e < 1e-6, "{w} vs {e}");
    }

    /// The solve with one logarithm lands on the root as closely as one taking a fresh
    /// logarithm every iteration: warm starts from small and large steps, cold starts, both laws.
    #[test]
    fn one_logarithm_solve_is_as_exact_as_a_logarithm_per_iteration() {
        fn reference(h: &Hertz, delta: f64, mut f: f64) -> f64 {
            for _ in 0..60 {
                let l = (h.b / f).ln();
                let g = h.a * f * (h.p + h.q * l) - delta;
                let next = (f - g / (h.a * (h.p - h.q + h.q * l))).max(0.1 * f);
                if (next - f).abs() <= 4.0 * f64::EPSILON * next {
                    return next;
                }
                f = next;
            }
            f
        }
        let laws = [
            Hertz::cylinders(87e9, 0.3, 0.5e-3, 1e-3),
            Hertz::cylinders(500e6, 0.2, 0.3e-3, 0.3e-3),
            Hertz::cylinder_on_plate(1.0 / 200e9 + 1.0 / 146e9, 0.6e-3),
        ];
        let mut worst: f64 = 0.0;
        for h in &laws {
            for &share in &[1e-6, 1e-4, 1e-2, 0.3, 0.9] {
                let delta = share * h.max_overlap();
                let guess = delta / (h.a * (h.p + h.q * (h.b * h.a / delta).ln()).max(h.p));
                let root = reference(h, delta, guess);
                let cold = h.force(delta, 0.0).unwrap();
                worst = worst.max((cold - root).abs() / root);
                for &jump in &[0.0, 1e-9, 1e-6, 1e-4, 1e-3, 3e-3, 0.1, -0.1, -1e-5] {
                    let f = h.force(delta, root * (1.0 + jump)).unwrap();
                    let residual = (h.overlap(f) - delta).abs() / delta;
                    assert!(
                        residual < 1e-14,
                        "share {share} jump {jump}: residual {residual:e}"
                    );
                    worst = worst.max((f - root).abs() / root);
                }
            }
        }
        assert!(worst < 8.0 * f64::EPSILON, "largest difference {worst:e}");
    }

    #[test]
    fn coulomb_cap_releases_energy() {
        let (fs, e) = coulomb(10.0, 20.0, 0.3, 100.0);
        assert_eq!(fs, 6.0);
        assert!((e - (100.0 - 36.0) / 200.0).abs() < 1e-15);
        assert_eq!(coulomb(-5.0, 20.0, 0.3, 100.0), (-5.0, 0.0));
    }
}
