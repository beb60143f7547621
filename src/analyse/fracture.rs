//! Hydraulic fracturing in sand, from a run with a casing ring (group 5) and a borehole pressure
//! series: the fracture pattern (see `pattern`), the fracture width at points on the slit axis
//! over the frames (thesis fig 6.33), the pore pressure along the slit axis when the borehole
//! first reaches a set pressure (fig 6.37), and the fluid-invaded area over the flow frames.

use super::input::{self, Archive, FlowFrame};
use super::pattern::{self, Casing, Curve, Features, Invaded, Network, Rule};
use super::AnalyseError;
use crate::config::analyse::{PatternParams, LINK_DISTANCE, MOUTH_DISTANCE, PROFILE_BAND};

/// Group code of the casing ring particles.
pub const CASING: u8 = 5;

/// The width of the fracture between two particles on opposite faces, at one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Width {
    pub frame: usize,
    pub step: u64,
    pub time: f64,
    /// Distance of the measuring point from the slit mouth along the slit axis [m].
    pub point: f64,
    pub i: u32,
    pub j: u32,
    /// Centre distance minus both radii [m] (negative: overlap).
    pub width: f64,
}

/// Pore pressure along the +x ray from the slit mouth at one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub frame: usize,
    pub step: u64,
    pub time: f64,
    /// Borehole pressure at that time [Pa], and why this frame.
    pub borehole_pressure: f64,
    pub why: String,
    /// Distance from the mouth [m] and domain pressure [Pa], by distance.
    pub rows: Vec<(f64, f64)>,
}

/// Invaded area at one flow frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InvadedAt {
    pub frame: usize,
    pub step: u64,
    pub time: f64,
    pub area: f64,
}

/// Everything found, for the tables, the figure and the report.
#[derive(Debug, Clone)]
pub struct Hydrofrac {
    pub casing: Casing,
    pub mouth: [f64; 2],
    /// Largest sand particle radius [m] and the link and seed distances used [m].
    pub rmax: f64,
    pub link_distance: f64,
    pub mouth_distance: f64,
    pub cracks: Vec<[f64; 2]>,
    /// Slip events' positions [m] (for the figure).
    pub slips: Vec<[f64; 2]>,
    pub features: Features,
    pub rules: Vec<Rule>,
    pub rule: Rule,
    /// Frame of injection start (reference for porosity and width) and the last frame.
    pub reference_frame: usize,
    pub cavity_radius: f64,
    pub porosity_first: f64,
    pub porosity_last: f64,
    pub cavity_particles_first: usize,
    pub cavity_particles_last: usize,
    pub invaded_threshold: f64,
    /// At the last flow frame: the invaded region and the frame itself.
    pub invaded: Option<Invaded>,
    pub last_flow: Option<(usize, u64, FlowFrame)>,
    pub widths: Vec<Width>,
    pub profile: Option<Profile>,
    pub invaded_series: Vec<InvadedAt>,
    /// Borehole pressure rows while injecting (time [s], pressure [Pa]).
    pub curve_rows: (Vec<f64>, Vec<f64>),
}

impl Hydrofrac {
    pub fn pattern(&self) -> &'static str {
        self.rule.pattern
    }
    pub fn curve(&self) -> Option<Curve> {
        self.features.curve
    }
    pub fn net(&self) -> &Network {
        &self.features.net
    }
    /// The f64 features of `pattern.parquet`: name, units, value (NaN when not measured).
    pub fn columns(&self) -> Vec<(&'static str, &'static str, f64)> {
        let f = &self.features;
        let n = &f.net;
        let c = f.curve;
        let cv = |g: fn(&Curve) -> f64| c.as_ref().map_or(f64::NAN, g);
        let inv = |g: fn(&Invaded) -> f64| self.invaded.as_ref().map_or(f64::NAN, g);
        vec![
            ("casing_x_m", "m", self.casing.centre[0]),
            ("casing_y_m", "m", self.casing.centre[1]),
            ("casing_radius_m", "m", self.casing.outer),
            ("borehole_radius_m", "m", self.casing.inner),
            ("slit_x_m", "m", self.mouth[0]),
            ("slit_y_m", "m", self.mouth[1]),
            ("link_distance_m", "m", self.link_distance),
            ("cracks", "1", f.cracks as f64),
            ("cracks_connected", "1", n.connected.len() as f64),
            ("fracture_length_m", "m", n.length),
            (
                "fracture_length_casing_radii",
                "1",
                n.length / self.casing.outer,
            ),
            ("fracture_extent_m", "m", n.extent),
            ("fracture_width_m", "m", n.width),
            ("fracture_aspect", "1", n.aspect),
            ("fracture_orientation_deg", "deg", n.orientation_deg),
            ("angle_to_sigma_max_deg", "deg", f.angle_to_sigma_max()),
            ("sigma_max_direction_deg", "deg", f.sigma_max_deg),
            ("tips", "1", n.tips as f64),
            ("branch_points", "1", n.branches as f64),
            ("mouth_arms", "1", n.mouth_arms as f64),
            ("invaded_area_m2", "m2", inv(|i| i.area)),
            ("invaded_extent_m", "m", inv(|i| i.extent)),
            ("invaded_width_m", "m", inv(|i| i.width)),
            ("invaded_aspect", "1", inv(|i| i.aspect)),
            (
                "invaded_pressure_threshold_pa",
                "Pa",
                self.invaded_threshold,
            ),
            ("cavity_radius_m", "m", self.cavity_radius),
            ("porosity_first", "1", self.porosity_first),
            ("porosity_last", "1", self.porosity_last),
            ("porosity_increase", "1", f.porosity_increase),
            (
                "cavity_particles_first",
                "1",
                self.cavity_particles_first as f64,
            ),
            (
                "cavity_particles_last",
                "1",
                self.cavity_particles_last as f64,
            ),
            ("peak_pressure_pa", "Pa", cv(|c| c.peak)),
            ("peak_time_s", "s", cv(|c| c.peak_time)),
            ("peak_drop", "1", cv(|c| c.drop)),
            ("final_pressure_ratio", "1", cv(|c| c.final_ratio)),
            ("kink_ratio", "1", cv(|c| c.kink_ratio)),
            ("kink_time_s", "s", cv(|c| c.kink_time)),
            ("kink_pressure_pa", "Pa", cv(|c| c.kink_pressure)),
            ("end_rise", "1", cv(|c| c.end_rise)),
        ]
    }
}

/// Number of flow frames in `/flow` (0 without one).
fn flow_frames(a: &Archive) -> Result<usize, AnalyseError> {
    if !a.has_flow {
        return Ok(0);
    }
    let path = a.run_h5();
    let f = crate::archive::h5::open_read(&path)?;
    let n = f
        .dataset("flow/frame_domain_offset")
        .map(|d| d.size())
        .unwrap_or(0);
    Ok(n.saturating_sub(1).min(a.frame_step.len()))
}

/// Frame whose time is nearest `t`.
fn nearest_frame(a: &Archive, t: f64) -> usize {
    (0..a.frame_time.len())
        .min_by(|&x, &y| {
            (a.frame_time[x] - t)
                .abs()
                .total_cmp(&(a.frame_time[y] - t).abs())
        })
        .unwrap_or(0)
}

/// Whether the archive has what the pattern needs: casing particles and a borehole pressure.
pub fn applicable(a: &Archive) -> Result<(), String> {
    let casing = a.group.iter().filter(|&&g| g == CASING).count();
    if casing < 3 {
        return Err("no casing ring (particle group 5)".into());
    }
    if a.series.get("borehole_pressure_pa").is_none() {
        return Err("no borehole_pressure_pa series".into());
    }
    if a.frame_step.is_empty() {
        return Err("no frames".into());
    }
    Ok(())
}

/// The pattern and the measures, or `None` (with a note) when they do not apply.
pub fn analyse(
    a: &Archive,
    s: &PatternParams,
    notes: &mut Vec<String>,
) -> Result<Option<Hydrofrac>, AnalyseError> {
    if s.enabled == Some(false) {
        return Ok(None);
    }
    if let Err(why) = applicable(a) {
        if s.enabled == Some(true) {
            notes.push(format!(
                "no fracture pattern or width/profile measures: {why}"
            ));
        }
        return Ok(None);
    }
    let series = &a.series;
    let time = series.column("time");
    let p = series.column("borehole_pressure_pa");
    let injecting = series.get("injecting");
    let on = |k: usize| injecting.is_none_or(|c| c[k] > 0.0);
    let rows: Vec<usize> = (0..p.len().min(time.len())).filter(|&k| on(k)).collect();
    let t_inj = rows.first().map_or(0.0, |&k| time[k]);
    let ct: Vec<f64> = rows.iter().map(|&k| time[k]).collect();
    let cp: Vec<f64> = rows.iter().map(|&k| p[k]).collect();
    let curve = pattern::curve(&ct, &cp, s.peak_drop, s.kink_ratio);
    let peak = cp.iter().copied().fold(0.0, f64::max);

    // Reference: the last frame at or before injection start.
    let reference = (0..a.frame_time.len())
        .rev()
        .find(|&k| a.frame_time[k] <= t_inj)
        .unwrap_or(0);
    let last = a.frame_time.len() - 1;
    let pos0 = input::read_positions(a, reference)?;
    let is_casing: Vec<bool> = a.group.iter().map(|&g| g == CASING).collect();
    let (cpos, crad): (Vec<[f64; 2]>, Vec<f64>) = (0..pos0.len())
        .filter(|&k| is_casing[k])
        .map(|k| (pos0[k], a.radius[k]))
        .unzip();
    let Some(casing) = Casing::from_particles(&cpos, &crad) else {
        return Ok(None);
    };
    let mouth = casing.mouth();
    let rmax = (0..a.radius.len())
        .filter(|&k| !is_casing[k])
        .map(|k| a.radius[k])
        .fold(0.0, f64::max);
    let link = s.link_distance.unwrap_or(LINK_DISTANCE.of(rmax));
    let seed = s.mouth_distance.unwrap_or(MOUTH_DISTANCE.of(rmax));
    let floor = 2.0 * rmax;
    let cracks = pattern::unique_cracks(&a.events);
    let net = pattern::network(
        &cracks,
        mouth,
        link,
        seed,
        s.branch_min_length * casing.outer,
        floor,
    );

    // Porosity in front of the slit, injection start against the end.
    let r_disc = s.cavity_radius * casing.outer;
    let pos1 = input::read_positions(a, last)?;
    let (phi0, n0) = pattern::disc_porosity(&pos0, &a.radius, &is_casing, mouth, r_disc);
    let (phi1, n1) = pattern::disc_porosity(&pos1, &a.radius, &is_casing, mouth, r_disc);

    let sigma_max_deg = match (
        series.get("confining_x_pa").and_then(|c| c.last()),
        series.get("confining_y_pa").and_then(|c| c.last()),
    ) {
        (Some(x), Some(y)) if y > x => 90.0,
        _ => 0.0,
    };
    let features = Features {
        casing_radius: casing.outer,
        borehole_radius: casing.inner,
        cracks: cracks.len(),
        net,
        sigma_max_deg,
        porosity_increase: phi1 - phi0,
        curve,
    };
    let rules = pattern::rules(&features, s);
    let rule = pattern::classify(&features, s);

    // Width points: the nearest sand particles above and below the slit axis at each distance.
    let pairs: Vec<(f64, usize, usize)> = s
        .width_at
        .iter()
        .filter_map(|&d| {
            let at = [mouth[0] + d, mouth[1]];
            let pick = |above: bool| {
                (0..pos0.len())
                    .filter(|&k| !is_casing[k] && (pos0[k][1] >= mouth[1]) == above)
                    .min_by(|&x, &y| {
                        let dx = (pos0[x][0] - at[0]).hypot(pos0[x][1] - at[1]);
                        let dy = (pos0[y][0] - at[0]).hypot(pos0[y][1] - at[1]);
                        dx.total_cmp(&dy)
                    })
            };
            Some((d, pick(true)?, pick(false)?))
        })
        .collect();
    if pairs.len() < s.width_at.len() {
        notes.push(
            "some fracture-width points have no particle on one side of the slit axis".into(),
        );
    }
    let threshold = s.invaded_pressure * peak;
    let nflow = flow_frames(a)?;
    if nflow == 0 {
        notes.push(
            "no pore network (/flow) in the run: no invaded region or slit-axis pressure profile"
                .into(),
        );
    }
    let mut widths = Vec::new();
    let mut invaded_series = Vec::new();
    let mut last_flow = None;
    for k in 0..a.frame_step.len() {
        let pos = if k == reference {
            pos0.clone()
        } else if k == last {
            pos1.clone()
        } else {
            input::read_positions(a, k)?
        };
        for &(d, i, j) in &pairs {
            let w =
                (pos[i][0] - pos[j][0]).hypot(pos[i][1] - pos[j][1]) - a.radius[i] - a.radius[j];
            widths.push(Width {
                frame: k,
                step: a.frame_step[k],
                time: a.frame_time[k],
                point: d,
                i: i as u32,
                j: j as u32,
                width: w,
            });
        }
        if k < nflow {
            let fl = input::read_flow(a, k, &pos)?;
            let inv = pattern::invaded(&fl, &casing, threshold, floor);
            invaded_series.push(InvadedAt {
                frame: k,
                step: a.frame_step[k],
                time: a.frame_time[k],
                area: inv.area,
            });
            if k + 1 == nflow {
                last_flow = Some((k, a.frame_step[k], fl));
            }
        }
    }
    let invaded = last_flow
        .as_ref()
        .map(|(_, _, fl)| pattern::invaded(fl, &casing, threshold, floor));

    // Slit-axis profile at the first time the borehole reaches the set pressure.
    let mut profile = None;
    if nflow > 0 {
        let reach = rows.iter().find(|&&k| p[k] >= s.profile_pressure);
        let (t_at, why) = match (reach, curve) {
            (Some(&k), _) => (
                time[k],
                format!(
                    "first frame after the borehole pressure reached {:.3} MPa",
                    s.profile_pressure / 1e6
                ),
            ),
            (None, Some(c)) => (
                c.peak_time,
                format!(
                    "the borehole pressure never reached {:.3} MPa: frame nearest the breakdown (peak)",
                    s.profile_pressure / 1e6
                ),
            ),
            (None, None) => (t_inj, "no pressure curve: injection start".into()),
        };
        let k = if reach.is_some() {
            (0..nflow)
                .find(|&k| a.frame_time[k] >= t_at)
                .unwrap_or(nflow - 1)
        } else {
            nearest_frame(a, t_at).min(nflow - 1)
        };
        let pos = input::read_positions(a, k)?;
        let fl = input::read_flow(a, k, &pos)?;
        let band = s.profile_band.unwrap_or(PROFILE_BAND.of(rmax));
        let mut rows: Vec<(f64, f64)> = (0..fl.pressure.len())
            .filter(|&d| {
                let c = fl.centroid[d];
                c[0].is_finite() && c[0] >= mouth[0] && (c[1] - mouth[1]).abs() <= band
            })
            .map(|d| (fl.centroid[d][0] - mouth[0], fl.pressure[d]))
            .collect();
        rows.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
        profile = Some(Profile {
            frame: k,
            step: a.frame_step[k],
            time: a.frame_time[k],
            borehole_pressure: series
                .at_time("borehole_pressure_pa", a.frame_time[k])
                .unwrap_or(f64::NAN),
            why,
            rows,
        });
    }
    Ok(Some(Hydrofrac {
        casing,
        mouth,
        rmax,
        link_distance: link,
        mouth_distance: seed,
        cracks,
        slips: a
            .events
            .iter()
            .filter(|e| !e.kind.is_crack())
            .map(|e| [e.x, e.y])
            .collect(),
        features,
        rules,
        rule,
        reference_frame: reference,
        cavity_radius: r_disc,
        porosity_first: phi0,
        porosity_last: phi1,
        cavity_particles_first: n0,
        cavity_particles_last: n1,
        invaded_threshold: threshold,
        invaded,
        last_flow,
        widths,
        profile,
        invaded_series,
        curve_rows: (ct, cp),
    }))
}
