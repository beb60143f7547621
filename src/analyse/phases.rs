//! Loading phases I/II/III from the AE record (thesis section 3.4.2): I, cracking with tensile AE
//! dominant and no slip; II, from the onset of slip AE; III, the burst of AE before collapse.
//! Only events that pass the completeness rule count (the AE an experiment would see).

use super::catalog::Catalog;

#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    /// "I", "II" or "III".
    pub name: &'static str,
    pub time_start: f64,
    pub time_end: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Phases {
    pub list: Vec<Phase>,
    /// The rule with its thresholds, in words.
    pub rule: String,
}

impl Phases {
    /// Index of the phase holding time `t` (the last phase is closed at its end).
    pub fn of(&self, t: f64) -> usize {
        self.list
            .iter()
            .position(|p| t < p.time_end)
            .unwrap_or(self.list.len().saturating_sub(1))
    }
}

/// Detect the phases.
/// - II starts at the first slip of the first window of `window` consecutive complete events in
///   which slips make up at least `slip_share`.
/// - III starts at the first of `bins` equal time bins (after the one holding II's start) whose
///   complete-AE count is at least `burst_factor` times the mean count per bin from II's start
///   up to that bin.
pub fn detect(
    cat: &Catalog,
    window: usize,
    slip_share: f64,
    burst_factor: f64,
    bins: usize,
) -> Phases {
    let rule = format!(
        "phase II starts at the first slip of the first window of {window} consecutive complete AE events with a slip share >= {slip_share}; phase III starts at the first of {bins} equal time bins after phase II's start whose complete-AE count is >= {burst_factor} x the mean count per bin since phase II began"
    );
    let (t0, t1) = (cat.time_start, cat.time_end.max(cat.time_start));
    let idx: Vec<usize> = (0..cat.events.len()).filter(|&k| cat.complete[k]).collect();
    let is_slip = |k: usize| !cat.events[k].kind.is_crack();
    let mut t2 = None;
    if idx.len() >= window && window > 0 {
        let mut slips = idx[..window].iter().filter(|&&k| is_slip(k)).count();
        for a in 0..=idx.len() - window {
            if a > 0 {
                slips -= is_slip(idx[a - 1]) as usize;
                slips += is_slip(idx[a + window - 1]) as usize;
            }
            if slips as f64 >= slip_share * window as f64 {
                let first = idx[a..a + window].iter().find(|&&k| is_slip(k));
                t2 = first.map(|&k| cat.events[k].time);
                break;
            }
        }
    }
    let mut t3 = None;
    if let Some(t2) = t2 {
        let width = (t1 - t0) / bins as f64;
        if width > 0.0 {
            let mut count = vec![0usize; bins];
            for &k in &idx {
                let b = (((cat.events[k].time - t0) / width) as usize).min(bins - 1);
                count[b] += 1;
            }
            let b2 = (((t2 - t0) / width) as usize).min(bins - 1);
            let mut sum = count[b2];
            for (b, &c) in count.iter().enumerate().skip(b2 + 1) {
                let mean = sum as f64 / (b - b2) as f64;
                if mean > 0.0 && c as f64 >= burst_factor * mean {
                    t3 = Some(t0 + b as f64 * width);
                    break;
                }
                sum += c;
            }
        }
    }
    let mut list = vec![Phase {
        name: "I",
        time_start: t0,
        time_end: t1,
    }];
    if let Some(t2) = t2 {
        list[0].time_end = t2;
        list.push(Phase {
            name: "II",
            time_start: t2,
            time_end: t1,
        });
        if let Some(t3) = t3 {
            list[1].time_end = t3;
            list.push(Phase {
                name: "III",
                time_start: t3,
                time_end: t1,
            });
        }
    }
    Phases { list, rule }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analyse::input::{Event, Kind};
    use crate::config::Completeness;

    fn ev(kind: Kind, time: f64) -> Event {
        Event {
            step: (time * 1000.0) as u64,
            time,
            kind,
            x: 0.0,
            y: 0.0,
            energy: 1.0,
            i: 0,
            j: None,
        }
    }

    #[test]
    fn tensile_then_slips_then_a_burst_give_three_phases() {
        let mut e = Vec::new();
        // Phase I: sparse cracks over 0..5 s; II: cracks and slips at the same rate 5..9 s;
        // III: a burst at 9.5 s.
        for k in 0..50 {
            e.push(ev(Kind::Tensile, 0.1 * k as f64));
        }
        for k in 0..40 {
            let kind = if k % 2 == 0 { Kind::Slip } else { Kind::Shear };
            e.push(ev(kind, 5.0 + 0.1 * k as f64));
        }
        for k in 0..200 {
            e.push(ev(Kind::Slip, 9.5 + 0.0004 * k as f64));
        }
        let cat = Catalog::build(e, Completeness::None, Some((0.0, 10.0)));
        let p = detect(&cat, 20, 0.2, 4.0, 100);
        assert_eq!(p.list.len(), 3, "{p:?}");
        assert!((p.list[1].time_start - 5.0).abs() < 1e-9, "{p:?}");
        assert!((p.list[2].time_start - 9.5).abs() < 0.11, "{p:?}");
        // A slip share that only windows reaching into the all-slip burst attain moves the
        // onset of phase II to the end of the mixed stretch.
        let p = detect(&cat, 20, 0.9, 4.0, 100);
        assert!(p.list[1].time_start > 8.5, "{p:?}");
    }
}
