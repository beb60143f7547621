//! The AE catalog: every crack and slip of the run with its magnitude M = log10 E (thesis eq 3.4,
//! E in J/m) and whether it passes the completeness rule (thesis section 3.4.3 by default).

use super::input::{Event, Kind};
use crate::config::Completeness;

#[derive(Debug, Clone)]
pub struct Catalog {
    /// Events in archive order (by step).
    pub events: Vec<Event>,
    /// M = log10(E); NaN when E <= 0 (a slip that released nothing has no magnitude).
    pub magnitude: Vec<f64>,
    /// Passes the completeness rule (and has a magnitude).
    pub complete: Vec<bool>,
    /// Completeness magnitude: the b-value's Mc for every subset.
    pub mc: f64,
    /// The rule in words, written to the outputs.
    pub rule: String,
    /// Recorded span [s] (from the series; else the events').
    pub time_start: f64,
    pub time_end: f64,
}

impl Catalog {
    pub fn build(events: Vec<Event>, rule: Completeness, span: Option<(f64, f64)>) -> Catalog {
        let magnitude: Vec<f64> = events
            .iter()
            .map(|e| {
                if e.energy > 0.0 {
                    e.energy.log10()
                } else {
                    f64::NAN
                }
            })
            .collect();
        let min_m = |f: &dyn Fn(&Event) -> bool| -> Option<f64> {
            events
                .iter()
                .zip(&magnitude)
                .filter(|(e, m)| f(e) && m.is_finite())
                .map(|(_, &m)| m)
                .min_by(f64::total_cmp)
        };
        let (mc, rule) = match rule {
            Completeness::Thesis => match min_m(&|e| e.kind.is_crack()) {
                Some(m) => (
                    m,
                    format!(
                        "thesis 3.4.3: slip events with energy below the smallest crack energy are excluded; Mc = log10(smallest crack energy) = {m:.4}"
                    ),
                ),
                None => {
                    let m = min_m(&|_| true).unwrap_or(f64::NAN);
                    (m, format!("thesis 3.4.3 with no crack in the record: every event with energy > 0 counts; Mc = smallest magnitude = {m:.4}"))
                }
            },
            Completeness::None => {
                let m = min_m(&|_| true).unwrap_or(f64::NAN);
                (
                    m,
                    format!("none: every event with energy > 0 counts; Mc = smallest magnitude = {m:.4}"),
                )
            }
            Completeness::Magnitude(m) => (m, format!("magnitude: events with M < {m:.4} are excluded; Mc = {m:.4}")),
        };
        let complete = magnitude
            .iter()
            .map(|&m| m.is_finite() && m >= mc)
            .collect();
        let (t0, t1) = span.unwrap_or_else(|| {
            (
                events.first().map_or(0.0, |e| e.time),
                events.last().map_or(0.0, |e| e.time),
            )
        });
        Catalog {
            events,
            magnitude,
            complete,
            mc,
            rule,
            time_start: t0,
            time_end: t1,
        }
    }

    pub fn count(&self, kind: Kind) -> usize {
        self.events.iter().filter(|e| e.kind == kind).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(kind: Kind, energy: f64, step: u64) -> Event {
        Event {
            step,
            time: step as f64,
            kind,
            x: 0.0,
            y: 0.0,
            energy,
            i: 0,
            j: Some(1),
        }
    }

    #[test]
    fn thesis_rule_drops_slips_below_the_smallest_crack_energy() {
        let events = vec![
            ev(Kind::Tensile, 1e-3, 1),
            ev(Kind::Slip, 1e-6, 2),
            ev(Kind::Slip, 0.0, 3),
            ev(Kind::Shear, 1e-1, 4),
            ev(Kind::Slip, 1e-2, 5),
        ];
        let c = Catalog::build(events.clone(), Completeness::Thesis, None);
        assert_eq!(c.complete, vec![true, false, false, true, true]);
        assert!((c.mc + 3.0).abs() < 1e-12);
        let c = Catalog::build(events, Completeness::None, None);
        assert_eq!(c.complete, vec![true, true, false, true, true]);
        assert!((c.mc + 6.0).abs() < 1e-12);
    }
}
