//! Radial-strain control of the top platen (thesis 4.2.2, figs 4.3-4.4): the lateral strain at
//! the gauges must grow at a set rate, and the platen's velocity is adjusted so that it does.
//! Two methods: a proportional-integral servo, and the thesis's roll-back (an interval repeated
//! from its start with a corrected velocity; the run loop keeps the saved state).

use crate::config::{ControlCheck, ControlMethod, LoadingParams};

/// The roll-back's default interval in wave transits. Its end reading carries the noise of the
/// last change's waves and of cracks near a gauge, about the same whatever the interval, while
/// the set change of radial strain grows with it: on the calibrated half-size diorite one transit
/// lost the control at 83 MPa of a 191 MPa strength, 2.9 (20,000 steps) held it to 188 MPa; at
/// full size three followed the Class II curve through its peak (`docs/results.md`, "The control
/// interval").
pub const ROLLBACK_TRANSITS: u64 = 3;

/// The controller's settings and state.
#[derive(Debug, Clone)]
pub struct RadialControl {
    pub method: ControlMethod,
    /// Set rate of lateral expansion at the gauges [1/s].
    pub rate: f64,
    /// Steps between adjustments.
    pub interval: u64,
    /// Nominal platen speed [m/s] (the servo's unit of velocity change) and the speed limit.
    pub v0: f64,
    pub max_speed: f64,
    pub gain: f64,
    pub tolerance: f64,
    pub attempts: u64,
    /// Roll-back: judged at the interval's end only, or at every step from one wave transit in.
    pub check: ControlCheck,
    /// Steps of one elastic wave's transit of the specimen height.
    pub transit: u64,
    /// Roll-back: an interval has ended within the tolerance (before that the gauges still wait
    /// for the platen's first wave, and a check inside an interval would only chase it).
    pub armed: bool,
    /// The platen's speed, positive down [m/s].
    pub speed: f64,
    /// Lag of the last adjustment, in intervals of the set change (the servo's memory).
    pub lag: f64,
    /// Relative error of the radial strain at the last adjustment.
    pub error: f64,
    /// Intervals repeated so far (roll-back), and repeats of the current one.
    pub rollbacks: u64,
    pub repeats: u64,
    /// Roll-back: the current interval's previous attempt (speed [m/s], expansion), its best
    /// attempt (score: the absolute relative miss, times I/k for a miss k steps into an interval
    /// of I; speed [m/s]), and whether the repeat now running is the last, at the best speed.
    pub last_try: Option<(f64, f64)>,
    pub best: Option<(f64, f64)>,
    pub final_try: bool,
    /// Intervals accepted outside the tolerance after `attempts` repeats.
    pub misses: u64,
}

/// What roll-back control makes of an interval's end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    Accept,
    /// Repeat the interval from its start at this speed [m/s].
    Repeat(f64),
}

impl RadialControl {
    pub fn new(l: &LoadingParams) -> RadialControl {
        RadialControl {
            method: l.control_method,
            rate: l.radial_strain_rate,
            // Set by the scene builder once the time step is known (`set_interval`).
            interval: l.control_interval.unwrap_or(0),
            v0: l.velocity,
            max_speed: l.control_max_velocity,
            gain: l.control_gain,
            tolerance: l.control_tolerance,
            attempts: l.control_attempts,
            check: l.control_check,
            transit: 0,
            armed: false,
            speed: l.velocity,
            lag: 0.0,
            error: 0.0,
            rollbacks: 0,
            repeats: 0,
            last_try: None,
            best: None,
            final_try: false,
            misses: 0,
        }
    }

    /// Without a set interval: one elastic wave's transit of `height` [m] at `wave_speed` [m/s]
    /// in steps of `dt` [s] for the servo, `ROLLBACK_TRANSITS` of them for the roll-back.
    pub fn set_interval(&mut self, height: f64, wave_speed: f64, dt: f64) {
        self.transit = ((height / wave_speed / dt).round() as u64).max(1);
        if self.interval == 0 {
            self.interval = match self.method {
                ControlMethod::Servo => self.transit,
                ControlMethod::Rollback => ROLLBACK_TRANSITS * self.transit,
            };
        }
    }

    /// Roll-back with `continuous` checks: whether the radial strain is judged at `elapsed`
    /// steps into an interval (short of its end, which `judge` takes): once armed, from one wave
    /// transit in, and not in the last run at the best speed, which is accepted whatever it does.
    pub fn checks_inside(&self, elapsed: u64) -> bool {
        self.check == ControlCheck::Continuous
            && self.armed
            && !self.final_try
            && elapsed >= self.transit
            && elapsed < self.interval
    }

    /// Roll-back, `elapsed` (> 0) steps into an interval that began at the radial strain
    /// `e2_start`: `None` while the radial strain `e2` is within the tolerance, else the speed
    /// [m/s] to repeat the interval at, corrected from the expansion so far carried on to the
    /// interval's end.
    pub fn judge_inside(
        &mut self,
        e2_start: f64,
        e2: f64,
        time: f64,
        dt: f64,
        elapsed: u64,
    ) -> Option<f64> {
        debug_assert!(elapsed > 0 && elapsed < self.interval);
        let rel = self.relative_error(e2, time, dt);
        if rel.abs() <= self.tolerance {
            return None;
        }
        // An attempt that fails early is worse than one that fails late by the same miss.
        let score = rel.abs() * self.interval as f64 / elapsed as f64;
        let end = time + (self.interval - elapsed) as f64 * dt;
        Some(self.repeat(score, e2_start, e2, self.ideal(end), elapsed))
    }

    /// The ideal radial strain at `time` [s] (compression positive: expansion is negative).
    pub fn ideal(&self, time: f64) -> f64 {
        -self.rate * time
    }

    /// One interval's set change of radial strain, for `dt` [s].
    fn span(&self, dt: f64) -> f64 {
        self.rate * self.interval as f64 * dt
    }

    /// Relative error of the radial strain `e2` at `time`: of the ideal value, or of one
    /// interval's set change while the ideal value is smaller (at the start).
    pub fn relative_error(&self, e2: f64, time: f64, dt: f64) -> f64 {
        let ideal = self.ideal(time);
        (e2 - ideal) / ideal.abs().max(self.span(dt))
    }

    /// Servo: adjust the speed from the lag of the radial strain `e2` behind its ideal value
    /// (velocity form of a PI controller, the integral gain a quarter of the proportional one).
    pub fn servo(&mut self, e2: f64, time: f64, dt: f64) {
        let lag = (e2 - self.ideal(time)) / self.span(dt);
        let dv = self.v0 * self.gain * ((lag - self.lag) + 0.25 * lag);
        self.speed = (self.speed + dv).clamp(-self.max_speed, self.max_speed);
        self.lag = lag;
        self.error = self.relative_error(e2, time, dt);
    }

    /// Roll-back, at the end of an interval that began at the radial strain `e2_start` and ended
    /// at `e2`: accept it when within the tolerance; else repeat it at a corrected speed; after
    /// `attempts` repeats, run it once more at its best attempt's speed and accept that (a miss).
    pub fn judge(&mut self, e2_start: f64, e2: f64, time: f64, dt: f64) -> Verdict {
        let rel = self.relative_error(e2, time, dt);
        let within = rel.abs() <= self.tolerance;
        if within || self.final_try {
            self.misses += u64::from(!within);
            self.armed |= within;
            self.error = rel;
            (self.repeats, self.last_try, self.best, self.final_try) = (0, None, None, false);
            return Verdict::Accept;
        }
        Verdict::Repeat(self.repeat(rel.abs(), e2_start, e2, self.ideal(time), self.interval))
    }

    /// The speed [m/s] of a repeat of the interval after an attempt that missed by `score` (its
    /// relative miss, scaled up if it failed inside the interval) at the radial strain `e2`,
    /// `elapsed` steps in, where `ideal_end` is the ideal value at the interval's end: corrected,
    /// or after `attempts` repeats the best attempt's.
    fn repeat(&mut self, score: f64, e2_start: f64, e2: f64, ideal_end: f64, elapsed: u64) -> f64 {
        if self.best.is_none_or(|(b, _)| score < b) {
            self.best = Some((score, self.speed));
        }
        self.rollbacks += 1;
        self.repeats += 1;
        if self.repeats >= self.attempts {
            self.final_try = true;
            return self.best.map_or(self.speed, |b| b.1);
        }
        let e2 = if elapsed == self.interval {
            e2
        } else {
            // The expansion so far carried on to the interval's end at its mean rate.
            e2_start + (e2 - e2_start) * (self.interval as f64 / elapsed as f64)
        };
        self.corrected_speed(e2_start, e2, ideal_end)
    }

    /// Roll-back: the speed for a repeat of the interval that began at the radial strain
    /// `e2_start` and ended at `e2`, where it should have reached `ideal_end`. Secant through the
    /// interval's last two attempts (lateral expansion against speed: expansion need not vanish
    /// at rest past the peak); after the first attempt, proportional; a speed that moved nothing
    /// steps by the nominal speed.
    pub fn corrected_speed(&mut self, e2_start: f64, e2: f64, ideal_end: f64) -> f64 {
        let (want, got, v) = (e2_start - ideal_end, e2_start - e2, self.speed);
        let tiny = 1e-6 * want.abs().max(f64::MIN_POSITIVE);
        let next = match self.last_try {
            Some((va, ga)) if (got - ga).abs() > tiny => v + (want - got) * (v - va) / (got - ga),
            _ if got.abs() > tiny && v != 0.0 => v * want / got,
            _ => v + self.v0 * (want - got).signum(),
        };
        self.last_try = Some((v, got));
        next.clamp(-self.max_speed, self.max_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn rollback(check: &str) -> RadialControl {
        let yaml = format!(
            "scene: ucs_radial_control\nloading: {{velocity: 1 m/s, radial_strain_rate: 1 1/s, control_method: rollback, control_check: {check}, control_interval: 100}}\n"
        );
        let pl = crate::config::parse(&yaml, Path::new("t.yaml")).unwrap();
        let mut c = RadialControl::new(&pl.loading);
        c.transit = 10;
        c
    }

    #[test]
    fn the_default_interval_is_one_transit_for_the_servo_and_three_for_the_rollback() {
        for (method, transits) in [("servo", 1), ("rollback", 3)] {
            let yaml =
                format!("scene: ucs_radial_control\nloading: {{control_method: {method}}}\n");
            let pl = crate::config::parse(&yaml, Path::new("t.yaml")).unwrap();
            let mut c = RadialControl::new(&pl.loading);
            // 0.1 m at 5,000 m/s in steps of 1 us: 20 steps.
            c.set_interval(0.1, 5000.0, 1e-6);
            assert_eq!((c.transit, c.interval), (20, 20 * transits), "{method}");
        }
    }

    #[test]
    fn continuous_checks_wait_for_an_interval_on_its_line_and_for_the_wave() {
        let mut c = rollback("continuous");
        assert!(
            !c.checks_inside(50),
            "not before an interval ended within the tolerance"
        );
        // An interval that ends on its line arms the checks: from one transit in, short of the end.
        let dt = 1e-3;
        assert_eq!(c.judge(0.0, -0.1, 0.1, dt), Verdict::Accept);
        assert!(c.armed);
        assert!(!c.checks_inside(9) && c.checks_inside(10) && c.checks_inside(99));
        assert!(!c.checks_inside(100), "the end is judge's");
        c.final_try = true;
        assert!(
            !c.checks_inside(50),
            "the last run at the best speed is accepted as it is"
        );
        let mut end = rollback("end");
        end.armed = true;
        assert!(!end.checks_inside(50), "judged at the end only");
    }

    #[test]
    fn a_miss_inside_an_interval_corrects_the_speed_from_the_expansion_so_far() {
        let mut c = rollback("continuous");
        let dt = 1e-3;
        c.armed = true;
        // Half-way through an interval that began on the line at t = 1 s: the ideal strain is
        // -1.05; within 5% nothing happens.
        assert_eq!(c.judge_inside(-1.0, -1.07, 1.05, dt, 50), None);
        // Expanding four times too fast: repeat at a quarter of the speed (the expansion so far,
        // carried to the end, against the expansion wanted by then).
        let v = c.judge_inside(-1.0, -1.2, 1.05, dt, 50).unwrap();
        assert!((v - 0.25).abs() < 1e-12, "{v}");
        assert_eq!((c.rollbacks, c.repeats), (1, 1));
        // Its score is the miss scaled by how early it failed.
        let (score, speed) = c.best.unwrap();
        assert!((score - 2.0 * 0.15 / 1.05).abs() < 1e-12 && speed == 1.0);
        // An interval that began 3% behind its line: the aim is the line at the interval's end
        // (0.13 of expansion wanted over the interval, 0.4 on course), not the miss so far
        // doubled (0.16).
        let mut c = rollback("continuous");
        c.armed = true;
        let v = c.judge_inside(-0.97, -1.17, 1.05, dt, 50).unwrap();
        assert!((v - 0.325).abs() < 1e-12, "{v}");
    }
}
