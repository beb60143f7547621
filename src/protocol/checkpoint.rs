//! The protocol's restart state: servo hand-over, injection start, the biaxial test's axial
//! phase, the rigid casing's motion and the walls' last forces (the servo reads them before the
//! next force computation).

use super::{Gauges, Protocol};
pub use crate::archive::checkpoint::{ProtocolScalars, ProtocolState};
use crate::state::Walls;

fn opt(s: Option<u64>) -> f64 {
    s.map_or(-1.0, |v| v as f64)
}

fn step_of(v: f64) -> Option<u64> {
    (v >= 0.0).then_some(v as u64)
}

impl Protocol {
    pub fn capture(&self, walls: &Walls) -> ProtocolState {
        let (ax_step, ax_y, ax_h) = match self.axial_start {
            Some((s, y, h)) => (s as f64, y, h),
            None => (-1.0, 0.0, 0.0),
        };
        ProtocolState {
            scalars: ProtocolScalars {
                injection_step: opt(self.injection_step),
                initiation_step: opt(self.initiation.map(|i| i.0)),
                initiation_pressure: self.initiation.map_or(0.0, |i| i.1),
                confined_step: opt(self.confined_step),
                axial_start_step: ax_step,
                axial_start_top: ax_y,
                axial_start_height: ax_h,
                width: self.width,
                height: self.height,
            },
            walls: walls
                .list
                .iter()
                .map(|w| {
                    [
                        w.force[0],
                        w.force[1],
                        w.elastic_force[0],
                        w.elastic_force[1],
                        w.velocity[0],
                        w.velocity[1],
                    ]
                })
                .collect(),
            servo: self
                .servo
                .iter()
                .map(|s| {
                    let h = s.hold.unwrap_or([f64::NAN; 2]);
                    [s.wall as f64, h[0], h[1]]
                })
                .collect(),
            gauges: self.gauges.as_ref().map_or(Vec::new(), |g| {
                (0..4)
                    .map(|k| [g.particle[k] as f64, g.start[k][0], g.start[k][1]])
                    .collect()
            }),
            plateau: self
                .plateau_samples
                .iter()
                .map(|&(s, t, p)| [s as f64, t, p])
                .collect(),
            casing: self.casing.as_ref().map_or(Vec::new(), |c| {
                vec![
                    c.centre[0],
                    c.centre[1],
                    c.angle,
                    c.velocity[0],
                    c.velocity[1],
                    c.omega,
                ]
            }),
            control: self.radial.as_ref().map_or(Vec::new(), |c| {
                let armed = f64::from(u8::from(c.armed));
                vec![
                    c.speed,
                    c.lag,
                    c.error,
                    c.rollbacks as f64,
                    c.misses as f64,
                    armed,
                ]
            }),
        }
    }

    /// Continue from a captured state (the scene as built, before its first step).
    pub fn restore(&mut self, st: &ProtocolState, walls: &mut Walls) -> Result<(), String> {
        if st.walls.len() != walls.list.len()
            || (st.gauges.len() != 4 && !st.gauges.is_empty())
            || st.casing.len() != if self.casing.is_some() { 6 } else { 0 }
        {
            return Err(format!(
                "protocol state of {} walls, {} gauges, {} casing values does not fit the scene's {}, 4, {}",
                st.walls.len(),
                st.gauges.len(),
                st.casing.len(),
                walls.list.len(),
                if self.casing.is_some() { 6 } else { 0 }
            ));
        }
        let s = &st.scalars;
        self.injection_step = step_of(s.injection_step);
        self.initiation = step_of(s.initiation_step).map(|k| (k, s.initiation_pressure));
        self.confined_step = step_of(s.confined_step);
        self.axial_start =
            step_of(s.axial_start_step).map(|k| (k, s.axial_start_top, s.axial_start_height));
        self.width = s.width;
        self.height = s.height;
        for (w, v) in walls.list.iter_mut().zip(&st.walls) {
            w.force = [v[0], v[1]];
            w.elastic_force = [v[2], v[3]];
            w.velocity = [v[4], v[5]];
        }
        // Walls leave servo control (the biaxial platen) but never join it.
        let kept: Vec<usize> = st.servo.iter().map(|v| v[0] as usize).collect();
        self.servo.retain(|s| kept.contains(&s.wall));
        for (s, v) in self.servo.iter_mut().zip(&st.servo) {
            if s.wall != v[0] as usize {
                return Err(format!(
                    "servo wall {} where the checkpoint has {}",
                    s.wall, v[0]
                ));
            }
            s.hold = (!v[1].is_nan()).then_some([v[1], v[2]]);
        }
        if st.gauges.len() == 4 {
            let mut g = Gauges {
                particle: [0; 4],
                start: [[0.0; 2]; 4],
            };
            for (k, v) in st.gauges.iter().enumerate() {
                g.particle[k] = v[0] as usize;
                g.start[k] = [v[1], v[2]];
            }
            self.gauges = Some(g);
        }
        self.plateau_samples = st
            .plateau
            .iter()
            .map(|v| (v[0] as u64, v[1], v[2]))
            .collect();
        if let Some(c) = &mut self.radial {
            // Five values before the check inside an interval came, which `armed` serves.
            let (speed, lag, error, rollbacks, misses, armed) = match st.control[..] {
                [s, l, e, r, m] => (s, l, e, r, m, 0.0),
                [s, l, e, r, m, a] => (s, l, e, r, m, a),
                _ => {
                    return Err(format!(
                        "radial control state of {} values, 5 or 6 expected",
                        st.control.len()
                    ))
                }
            };
            (c.speed, c.lag, c.error, c.armed) = (speed, lag, error, armed != 0.0);
            (c.rollbacks, c.misses) = (rollbacks as u64, misses as u64);
            // Checkpoints fall on accepted interval ends.
            (c.repeats, c.last_try, c.best, c.final_try) = (0, None, None, false);
        }
        if let Some(c) = &mut self.casing {
            let v = &st.casing;
            c.centre = [v[0], v[1]];
            c.angle = v[2];
            c.velocity = [v[3], v[4]];
            c.omega = v[5];
        }
        Ok(())
    }
}
