//! Gutenberg-Richter b-value by the Aki-Utsu maximum-likelihood estimator (thesis eq 3.5), with
//! its standard error, for any subset of the catalog, in sliding windows, and the cumulative
//! frequency-magnitude table (fig 3.7).
//!
//! Magnitudes here are continuous (M = log10 E of each event, never rounded to bins), so the
//! estimator takes no bin correction: b = log10(e) / (mean(M) - Mc), with Mc the completeness
//! magnitude (the smallest magnitude the catalog is complete above), not Mc - dM/2.

use super::catalog::Catalog;
use crate::config::BWindow;

/// log10(e), the 0.4343 of eq 3.5.
pub const LOG10_E: f64 = std::f64::consts::LOG10_E;

/// A b-value with its standard errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BValue {
    /// Events used (all with M >= mc).
    pub n: usize,
    /// Completeness magnitude.
    pub mc: f64,
    pub mean_magnitude: f64,
    pub b: f64,
    /// Aki (1965): b / sqrt(n).
    pub se_aki: f64,
    /// Shi and Bolt (1982): 2.30 b^2 sqrt(sum (M - mean)^2 / (n (n - 1))).
    pub se_shi_bolt: f64,
}

/// Aki-Utsu estimate from magnitudes at or above `mc` (smaller ones are ignored). `None` with
/// fewer than `min_n` (at least 2) events or no spread above `mc`.
pub fn aki_utsu(mags: impl IntoIterator<Item = f64>, mc: f64, min_n: usize) -> Option<BValue> {
    let m: Vec<f64> = mags.into_iter().filter(|&x| x >= mc).collect();
    let n = m.len();
    if n < min_n.max(2) {
        return None;
    }
    let mean = m.iter().sum::<f64>() / n as f64;
    if mean - mc <= 0.0 {
        return None;
    }
    let b = LOG10_E / (mean - mc);
    let ss: f64 = m.iter().map(|x| (x - mean) * (x - mean)).sum();
    Some(BValue {
        n,
        mc,
        mean_magnitude: mean,
        b,
        se_aki: b / (n as f64).sqrt(),
        se_shi_bolt: std::f64::consts::LN_10 * b * b * (ss / (n as f64 * (n - 1) as f64)).sqrt(),
    })
}

/// One sliding window of the b-value record.
#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    pub index: usize,
    pub step_start: u64,
    pub step_end: u64,
    pub time_start: f64,
    pub time_end: f64,
    /// Events in the window that pass the completeness rule.
    pub n: usize,
    pub value: Option<BValue>,
}

/// Sliding windows over the catalog's complete events (time order), by count or by time.
pub fn windows(cat: &Catalog, how: BWindow, min_n: usize) -> Vec<Window> {
    let idx: Vec<usize> = (0..cat.events.len()).filter(|&k| cat.complete[k]).collect();
    let mut out = Vec::new();
    if idx.is_empty() {
        return out;
    }
    let mut push = |sel: &[usize], t0: f64, t1: f64| {
        let ev = &cat.events;
        let (s0, s1) = match (sel.first(), sel.last()) {
            (Some(&a), Some(&b)) => (ev[a].step, ev[b].step),
            _ => (0, 0),
        };
        out.push(Window {
            index: out.len(),
            step_start: s0,
            step_end: s1,
            time_start: t0,
            time_end: t1,
            n: sel.len(),
            value: aki_utsu(sel.iter().map(|&k| cat.magnitude[k]), cat.mc, min_n),
        });
    };
    match how {
        BWindow::Count { events, step } => {
            let (w, s) = (events as usize, step.max(1) as usize);
            let mut a = 0;
            loop {
                let b = (a + w).min(idx.len());
                let sel = &idx[a..b];
                push(
                    sel,
                    cat.events[sel[0]].time,
                    cat.events[sel[sel.len() - 1]].time,
                );
                if b == idx.len() {
                    break;
                }
                a += s;
            }
        }
        BWindow::Time { span } => {
            let t_first = cat.events[idx[0]].time;
            let t_last = cat.events[idx[idx.len() - 1]].time;
            let span = span.unwrap_or(((cat.time_end - cat.time_start) / 10.0).max(1e-300));
            let mut t0 = cat.time_start.min(t_first);
            while t0 <= t_last {
                let t1 = t0 + span;
                let sel: Vec<usize> = idx
                    .iter()
                    .copied()
                    .filter(|&k| cat.events[k].time >= t0 && cat.events[k].time < t1)
                    .collect();
                push(&sel, t0, t1);
                t0 += 0.5 * span;
            }
        }
    }
    out
}

/// Cumulative count N(M >= m) at each magnitude of a grid (step `dm`) covering the sample.
pub fn cumulative(mags: &[f64], dm: f64) -> Vec<(f64, u64)> {
    let mut m: Vec<f64> = mags.iter().copied().filter(|x| x.is_finite()).collect();
    if m.is_empty() {
        return Vec::new();
    }
    m.sort_by(f64::total_cmp);
    let lo = (m[0] / dm).floor() * dm;
    let hi = m[m.len() - 1];
    let mut out = Vec::new();
    let mut k = 0usize;
    loop {
        let g = lo + k as f64 * dm;
        if g > hi + 1e-12 {
            break;
        }
        let below = m.partition_point(|&x| x < g);
        out.push((g, (m.len() - below) as u64));
        k += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{RngCore, SeedableRng};

    /// Gutenberg-Richter magnitudes above `mc`: M - mc is exponential with rate b ln 10.
    fn synthetic(b: f64, mc: f64, n: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
        (0..n)
            .map(|_| {
                // Uniform in (0, 1]: never 0, so the logarithm is finite.
                let u = ((rng.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
                mc - u.ln() / (b * std::f64::consts::LN_10)
            })
            .collect()
    }

    #[test]
    fn estimates_lie_within_two_standard_errors_of_the_true_b() {
        let mut rng = ChaCha8Rng::seed_from_u64(20);
        for &b in &[0.6, 1.0, 1.5] {
            for &n in &[200usize, 2000] {
                let m = synthetic(b, -3.0, n, &mut rng);
                let v = aki_utsu(m, -3.0, 2).unwrap();
                assert_eq!(v.n, n);
                assert!(
                    (v.b - b).abs() < 2.0 * v.se_aki,
                    "b = {b}, n = {n}: estimate {} +- {}",
                    v.b,
                    v.se_aki
                );
                // The two standard errors agree for an exponential sample (spread = 1/(b ln10)).
                assert!((v.se_shi_bolt / v.se_aki - 1.0).abs() < 0.2, "{v:?}");
            }
        }
    }

    #[test]
    fn the_95_percent_interval_covers_the_true_b_90_to_99_percent_of_the_time() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for &b in &[0.6, 1.0, 1.5] {
            for &n in &[200usize, 2000] {
                let trials = 200;
                let mut hits = 0;
                for _ in 0..trials {
                    let v = aki_utsu(synthetic(b, 0.0, n, &mut rng), 0.0, 2).unwrap();
                    if (v.b - b).abs() <= 1.96 * v.se_aki {
                        hits += 1;
                    }
                }
                let cover = hits as f64 / trials as f64;
                eprintln!("b = {b}, n = {n}: the 95% interval covered b in {cover:.3} of {trials}");
                assert!(
                    (0.90..=0.99).contains(&cover),
                    "b = {b}, n = {n}: coverage {cover}"
                );
            }
        }
    }

    #[test]
    fn a_bin_correction_would_bias_continuous_magnitudes() {
        // Subtracting half a 0.1 bin from Mc (the rounded-catalog form) moves b by about 12%
        // at b = 1 on a large continuous sample: the plain form is the right one here.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let m = synthetic(1.0, 0.0, 20000, &mut rng);
        let plain = aki_utsu(m.iter().copied(), 0.0, 2).unwrap().b;
        let mean = m.iter().sum::<f64>() / m.len() as f64;
        let binned = LOG10_E / (mean - (0.0 - 0.05));
        assert!((plain - 1.0).abs() < 0.03, "{plain}");
        assert!((binned - 1.0).abs() > 0.08, "{binned}");
    }

    #[test]
    fn events_below_mc_are_ignored_and_small_samples_give_nothing() {
        assert!(aki_utsu([1.0], 0.0, 2).is_none());
        let v = aki_utsu([-5.0, 0.5, 1.5], 0.0, 2).unwrap();
        assert_eq!(v.n, 2);
        assert!((v.b - LOG10_E / 1.0).abs() < 1e-12);
    }

    #[test]
    fn windows_by_count_and_by_time_cover_the_catalog() {
        use crate::analyse::catalog::Catalog;
        use crate::analyse::input::{Event, Kind};
        use crate::config::Completeness;
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let m = synthetic(1.0, 0.0, 1000, &mut rng);
        let events: Vec<Event> = m
            .iter()
            .enumerate()
            .map(|(k, &mag)| Event {
                step: k as u64,
                time: k as f64 * 1e-3,
                kind: Kind::Tensile,
                x: 0.0,
                y: 0.0,
                energy: 10f64.powf(mag),
                i: 0,
                j: Some(1),
            })
            .collect();
        let cat = Catalog::build(events, Completeness::Magnitude(0.0), Some((0.0, 1.0)));
        let w = windows(
            &cat,
            BWindow::Count {
                events: 200,
                step: 100,
            },
            30,
        );
        // Starts 0, 100, ..., 800 (the last reaches the end).
        assert_eq!(w.len(), 9);
        assert!(w.iter().all(|x| x.n == 200 && x.value.is_some()));
        for x in &w {
            let v = x.value.unwrap();
            assert!((v.b - 1.0).abs() < 3.0 * v.se_aki, "{x:?}");
        }
        let t = windows(&cat, BWindow::Time { span: Some(0.25) }, 30);
        // Starts every 0.125 s up to the last event; each holds about 250 events.
        assert_eq!(t.len(), 8);
        assert!(t[0].n == 250 && t[1].n == 250, "{:?}", &t[..2]);
    }

    #[test]
    fn cumulative_counts_fall_with_magnitude() {
        let t = cumulative(&[0.05, 0.12, 0.31, 0.31], 0.1);
        assert_eq!(t[0], (0.0, 4));
        assert_eq!(t[1].1, 3);
        assert_eq!(t.last().unwrap().1, 2);
    }
}
