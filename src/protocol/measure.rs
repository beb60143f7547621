//! Macroscopic properties from a test's stress-strain record: UCS, tensile strength, and E and nu
//! by the ISRM secant method (origin to 50% of the peak), converted from the 2D apparent values to
//! plane strain (thesis 2.3.1).

/// Result of evaluating a loading record.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Elastic {
    /// Apparent 2D values sigma/eps1 [Pa] and -eps2/eps1.
    pub young_2d: f64,
    pub poisson_2d: f64,
    /// Plane strain: nu = nu'/(1+nu'), E = E'(1-nu^2).
    pub young: f64,
    pub poisson: f64,
}

pub const ELASTIC_METHOD: &str =
    "ISRM secant from the origin to 50% of the peak stress, plane strain";

/// Peak stress [Pa] and its index in the record.
pub fn peak(stress: &[f64]) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for (k, &s) in stress.iter().enumerate() {
        if best.is_none_or(|(b, _)| s > b) {
            best = Some((s, k));
        }
    }
    best
}

/// Share of the load a disc loses when it splits: a fall of this much below the highest load so
/// far marks the splitting (the failure load of the Brazilian test).
pub const SPLIT_DROP: f64 = 0.2;

/// The load at which the disc splits: the highest load before the load first falls by
/// [`SPLIT_DROP`] of it. A weakly bonded disc goes on carrying load after it has split (its
/// halves are crushed between the platens), so the highest load of the whole test may come later
/// and is not the tensile strength.
/// Drops below this share of the whole test's peak are start-up transients of the platen
/// contact, not a split.
const SPLIT_MIN_SHARE: f64 = 0.25;

pub fn split_peak(stress: &[f64]) -> Option<(f64, usize)> {
    let (top, _) = peak(stress)?;
    let mut best: Option<(f64, usize)> = None;
    for (k, &s) in stress.iter().enumerate() {
        match best {
            Some((b, _)) if b >= SPLIT_MIN_SHARE * top && s < (1.0 - SPLIT_DROP) * b => {
                return best
            }
            Some((b, _)) if s <= b => {}
            _ => best = Some((s, k)),
        }
    }
    best
}

/// Secant moduli at 50% of the peak on the rising branch (linear interpolation between rows).
pub fn secant_elastic(stress: &[f64], axial: &[f64], radial: &[f64]) -> Option<Elastic> {
    let (pk, kp) = peak(stress)?;
    if pk <= 0.0 {
        return None;
    }
    let target = 0.5 * pk;
    let k = (1..=kp).find(|&k| stress[k] >= target)?;
    let (s0, s1) = (stress[k - 1], stress[k]);
    let w = if s1 > s0 {
        (target - s0) / (s1 - s0)
    } else {
        1.0
    };
    let e1 = axial[k - 1] + w * (axial[k] - axial[k - 1]);
    let e2 = radial[k - 1] + w * (radial[k] - radial[k - 1]);
    if e1 <= 0.0 {
        return None;
    }
    let young_2d = target / e1;
    let poisson_2d = -e2 / e1;
    let poisson = poisson_2d / (1.0 + poisson_2d);
    Some(Elastic {
        young_2d,
        poisson_2d,
        young: young_2d * (1.0 - poisson * poisson),
        poisson,
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_split_disc_that_goes_on_carrying_load_has_its_split_load_as_strength() {
        // Start-up wobble, a split at 3.1 (26% drop), then crushing up to 6.2.
        let s = [0.0, 1.4, 1.0, 2.3, 3.1, 2.3, 2.7, 4.0, 5.5, 6.2, 3.6];
        assert_eq!(super::split_peak(&s), Some((3.1, 4)));
        assert_eq!(super::peak(&s), Some((6.2, 9)));
        // A clean split: the peak itself.
        let s = [0.0, 2.0, 5.0, 9.7, 9.7, 11.4, 8.4];
        assert_eq!(super::split_peak(&s), Some((11.4, 5)));
    }

    use super::*;

    #[test]
    fn secant_on_linear_record_recovers_plane_strain_constants() {
        // Plane strain with E = 70 GPa, nu = 0.25: E' = E/(1-nu^2), nu' = nu/(1-nu).
        let (e, nu) = (70e9, 0.25);
        let (e2d, nu2d) = (e / (1.0 - nu * nu), nu / (1.0 - nu));
        let axial: Vec<f64> = (0..100).map(|k| k as f64 * 1e-5).collect();
        let stress: Vec<f64> = axial.iter().map(|a| e2d * a).collect();
        let radial: Vec<f64> = axial.iter().map(|a| -nu2d * a).collect();
        let el = secant_elastic(&stress, &axial, &radial).unwrap();
        assert!((el.young - e).abs() / e < 1e-12);
        assert!((el.poisson - nu).abs() < 1e-12);
    }
}

/// A decrease of the gauge axial strain after the peak larger than this share of its value at
/// the peak marks Class II (smaller ones are the gauges' noise).
pub const CLASS_II_SHARE: f64 = 0.02;

/// The post-peak classes of fig 4.1.
pub const CLASS_I: &str = "Class I";
pub const CLASS_II: &str = "Class II";

/// The post-peak class of a compression test (fig 4.1): Class II when the axial strain falls,
/// anywhere after the peak at row `peak`, below its value at the peak by more than
/// `CLASS_II_SHARE` of it; Class I otherwise.
pub fn post_peak_class(axial: &[f64], peak: usize) -> &'static str {
    let at_peak = axial[peak];
    let least = axial[peak..].iter().fold(f64::INFINITY, |m, &e| m.min(e));
    if at_peak > 0.0 && at_peak - least > CLASS_II_SHARE * at_peak {
        CLASS_II
    } else {
        CLASS_I
    }
}

/// A control interval whose mean absolute error of the radial strain exceeds this many times the
/// control tolerance, once an interval has been within the tolerance, marks the control lost.
pub const CONTROL_LOST_FACTOR: f64 = 2.0;

/// Where radial control was lost: the first row of the first control interval whose mean
/// absolute relative error `errors` exceeds `CONTROL_LOST_FACTOR` x `tolerance`, counted from
/// the first interval within the tolerance (before it, the gauges still wait for the platen's
/// first wave). Interval k holds the rows at steps in (k `interval`, (k + 1) `interval`]: the
/// row at an interval's last step reads the state the controller judged. The row at step 0 (no
/// strain yet) is in none. The rule needs a few rows per interval: with one, a row is an
/// interval. The first row when no interval came within the tolerance; `None` when the control
/// held throughout (or there are no rows).
pub fn control_lost(steps: &[u64], errors: &[f64], interval: u64, tolerance: f64) -> Option<usize> {
    let n = interval.max(1);
    let group = |s: u64| s.div_ceil(n);
    let mut held = false;
    let mut start = steps.partition_point(|&s| s == 0);
    let first = start;
    while start < steps.len() {
        let k = group(steps[start]);
        let end = start + steps[start..].partition_point(|&s| group(s) == k);
        let mean = errors[start..end].iter().map(|e| e.abs()).sum::<f64>() / (end - start) as f64;
        if !held {
            held = mean <= tolerance;
        } else if mean > CONTROL_LOST_FACTOR * tolerance {
            return Some(start);
        }
        start = end;
    }
    (!held && first < steps.len()).then_some(first)
}

/// The post-peak class of a radially controlled test whose control was lost at row `lost`: the
/// class of the rows before it when they already show Class II, else `UNCONTROLLED` (the peak or
/// the turn back came after the control was lost, so the curve does not say).
pub fn controlled_class(axial: &[f64], peak: usize, lost: Option<usize>) -> &'static str {
    match lost {
        None => post_peak_class(axial, peak),
        Some(n) if peak < n && post_peak_class(&axial[..n], peak) == CLASS_II => CLASS_II,
        Some(_) => UNCONTROLLED,
    }
}

/// The post-peak class of a curve whose control was lost before it showed its class.
pub const UNCONTROLLED: &str = "uncontrolled";

#[cfg(test)]
mod control_tests {
    use super::*;

    /// A start-up lag, then a held control: not lost. A later interval off by more than twice
    /// the tolerance on average: lost at its first row. A single row's excursion within an
    /// interval whose mean stays within twice the tolerance is not a loss.
    #[test]
    fn control_is_lost_at_the_first_interval_far_off_its_line() {
        // Rows every 250 steps: step 0 alone, then four per interval of 1,000 steps, rows
        // 4k + 1 to 4k + 4 in interval k + 1 (its last row at its last step).
        let steps: Vec<u64> = (0..41).map(|k| k * 250).collect();
        let mut err = vec![0.01; 41];
        err[..5].copy_from_slice(&[0.0, 0.9, 0.6, 0.3, 0.2]); // the first wave's transit
        assert_eq!(control_lost(&steps, &err, 1000, 0.05), None);
        err[22] = 0.3; // one row: interval mean 0.0825 < 0.1
        assert_eq!(control_lost(&steps, &err, 1000, 0.05), None);
        err[29..33].copy_from_slice(&[0.08, -0.15, 0.2, -0.1]); // mean 0.1325
        assert_eq!(control_lost(&steps, &err, 1000, 0.05), Some(29));
        // Never within the tolerance: lost from the first row after the start.
        assert_eq!(control_lost(&steps, &[0.2; 41], 1000, 0.05), Some(1));
        // The start alone is no interval, and no rows are no loss.
        assert_eq!(control_lost(&[0], &[0.0], 1000, 0.05), None);
        assert_eq!(control_lost(&[], &[], 1000, 0.05), None);
        // One row per interval: each row is judged alone.
        let sparse: Vec<u64> = (0..6).map(|k| k * 1000).collect();
        let e = [0.0, 0.5, 0.01, 0.02, 0.15, 0.01];
        assert_eq!(control_lost(&sparse, &e, 1000, 0.05), Some(4));
    }

    #[test]
    fn a_curve_that_turned_back_before_the_control_was_lost_stays_class_ii() {
        let axial = [0.0, 1.0, 2.0, 3.0, 2.5, 2.0, 2.6, 4.0];
        assert_eq!(controlled_class(&axial, 3, None), "Class II");
        assert_eq!(controlled_class(&axial, 3, Some(6)), "Class II");
        // Lost before the turn back, or before the peak: the curve does not say.
        assert_eq!(controlled_class(&axial, 3, Some(4)), UNCONTROLLED);
        assert_eq!(controlled_class(&axial, 3, Some(2)), UNCONTROLLED);
        // Lost after a Class I peak that never turned back: uncontrolled, not Class I.
        assert_eq!(
            controlled_class(&[0.0, 1.0, 2.0, 3.0, 4.0], 3, Some(4)),
            UNCONTROLLED
        );
    }
}

/// The Mohr-Coulomb line tangent to two Mohr circles at failure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MohrCoulomb {
    /// phi [rad].
    pub friction_angle: f64,
    /// c [Pa].
    pub cohesion: f64,
}

/// The line through two failures `(sigma_3, sigma_1)` [Pa] (the confining and the peak axial
/// stress of two biaxial tests): sigma_1 = N sigma_3 + 2 c sqrt(N) with
/// N = (1 + sin phi) / (1 - sin phi). `None` unless the stronger confinement gives the higher peak
/// and the slope N is at least 1 (a friction angle of zero or more).
pub fn mohr_coulomb(low: (f64, f64), high: (f64, f64)) -> Option<MohrCoulomb> {
    let ((s3a, s1a), (s3b, s1b)) = (low, high);
    let n = (s1b - s1a) / (s3b - s3a);
    if !(n.is_finite() && n >= 1.0 && s3b > s3a) {
        return None;
    }
    Some(MohrCoulomb {
        friction_angle: ((n - 1.0) / (n + 1.0)).asin(),
        cohesion: (s1a - n * s3a) / (2.0 * n.sqrt()),
    })
}

#[cfg(test)]
mod mohr_coulomb_tests {
    use super::*;

    /// Failures made from a known line come back as that line, and the order of the two
    /// circles' tangent points is that of the analytic solution.
    #[test]
    fn recovers_the_line_that_made_two_failures() {
        let (phi, c) = (28.71f64.to_radians(), 0.087e6);
        let n = (1.0 + phi.sin()) / (1.0 - phi.sin());
        let s1 = |s3: f64| n * s3 + 2.0 * c * n.sqrt();
        let m = mohr_coulomb((3e6, s1(3e6)), (6e6, s1(6e6))).unwrap();
        assert!((m.friction_angle - phi).abs() < 1e-12, "{m:?}");
        assert!((m.cohesion - c).abs() < 1e-6, "{m:?}");
        // Each circle touches the line: its centre's distance to the line equals its radius.
        for s3 in [3e6, 6e6] {
            let (centre, radius) = (0.5 * (s1(s3) + s3), 0.5 * (s1(s3) - s3));
            let dist = (c + centre * phi.tan()) * phi.cos();
            assert!((dist - radius).abs() < 1e-6 * radius);
        }
        // Without cohesion: the line through the origin.
        let m = mohr_coulomb((3e6, 3e6 * n), (6e6, 6e6 * n)).unwrap();
        assert!(m.cohesion.abs() < 1e-6);
        assert!(mohr_coulomb((3e6, 12e6), (6e6, 11e6)).is_none());
        assert!(mohr_coulomb((6e6, 12e6), (3e6, 11e6)).is_none());
    }
}
