//! The `analyse` section: which analyses run on an archive and their settings. Every default is
//! the thesis's choice where it made one (completeness rule of section 3.4.3, IDW radius 4 rmax and
//! power 1 of the appendix); lengths left unset here are derived from the archive (its rmax).

use super::keys::DefaultValue;
use super::units::Dim;
use super::{At, ConfigError, Range, Resolver, B, Q, S, U};
use schemars::JsonSchema;
use serde::Deserialize;
use std::path::Path;

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawAnalyse {
    /// Completeness rule of the b-value: thesis (slips below the smallest crack energy left out,
    /// section 3.4.3), none (every event) or magnitude (events below `min_magnitude` left out).
    pub completeness: S,
    /// Completeness magnitude Mc for `completeness: magnitude`.
    pub min_magnitude: Q,
    /// Sliding b-value windows: count (`b_window_events` events advanced by `b_window_step_events`)
    /// or time (`b_window_time`, advanced by half of it).
    pub b_window: S,
    /// Events per b-value window (b_window count).
    pub b_window_events: U,
    /// Events a b-value window advances by (b_window count).
    pub b_window_step_events: U,
    /// Time span of a b-value window [s] (b_window time); windows advance by half of it.
    pub b_window_time: Q,
    /// Fewest events a b-value is computed from (fewer: no value).
    pub b_min_events: U,
    /// Events per window of the slip-share test that finds phase II.
    pub phase_window_events: U,
    /// Phase II starts at the first window of `phase_window_events` events in which slips make up
    /// at least this share.
    pub slip_onset_share: Q,
    /// Phase III starts at the first time bin after phase II's start whose AE count is at least
    /// this factor times the mean count per bin since phase II began.
    pub burst_factor: Q,
    /// Time bins over the record for AE rates (phase III, figures).
    pub rate_bins: U,
    /// Cracks within this distance [m] (and the time a wave needs to cross it) form one AE event.
    pub group_distance: Q,
    /// Wave speed [m/s] that sets the grouping time window (distance / speed).
    pub wave_speed: Q,
    /// Group slip events with the cracks (off: cracks only).
    pub group_slips: B,
    /// DBSCAN neighbourhood radius [m] over grouped-event hypocentres.
    pub dbscan_eps: Q,
    /// DBSCAN core-point count (the point itself included).
    pub dbscan_min_points: U,
    /// Lower end of the fit range of the correlation integral [m].
    pub correlation_r_min: Q,
    /// Upper end of the fit range of the correlation integral [m].
    pub correlation_r_max: Q,
    /// Frames (index into /frames, negative from the end) for stress fields.
    pub stress_frames: Option<Vec<At<i64>>>,
    /// Also the frame closest to the peak of the scene's stress.
    pub stress_at_peak: B,
    /// Per-particle stress: average (Love-Weber over pi r^2 / (1 - porosity)) or thesis (eqs
    /// A.1-A.9).
    pub stress_method: S,
    /// IDW search radius relative to rmax (thesis appendix).
    pub idw_radius: Q,
    /// IDW power m (eq A.10).
    pub idw_power: Q,
    /// Stress grid spacing [m].
    pub grid_spacing: Q,
    /// Draw PNG and SVG figures.
    pub figures: B,
    /// Fracture pattern classification (thesis 6.5) and the fracture width, slit-axis pressure
    /// profile and invaded area (figs 6.33, 6.37).
    pub pattern: Option<RawPattern>,
}

/// `analyse.pattern`: fracture pattern classification and the hydraulic-fracturing measures.
#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawPattern {
    /// true: always (skipped with a note when the archive lacks casing or a borehole pressure);
    /// false: never; left out: when the archive has casing particles and a borehole pressure
    /// series.
    pub enabled: B,
    /// Cracks closer than this [m] belong to one fracture (a crack sits between two particles, so
    /// neighbours along a fracture are about one diameter apart).
    pub link_distance: Q,
    /// Cracks within this distance [m] of the slit mouth start the slit's fracture.
    pub mouth_distance: Q,
    /// Fewer slit-connected cracks than this (and no cavity) is no fracture.
    pub min_cracks: U,
    /// A fracture at least this long from the slit is linear or branched [casing radii].
    pub long_fracture: Q,
    /// Principal extent over width at or above which a fracture is straight.
    pub linear_aspect: Q,
    /// A branch counts when each of its arms is at least this long [casing radii].
    pub branch_min_length: Q,
    /// Radius of the disc in front of the slit where porosity is compared [casing radii].
    pub cavity_radius: Q,
    /// Porosity rise in that disc from injection start to the end that makes a cavity.
    pub cavity_porosity_increase: Q,
    /// Fall of the borehole pressure after its peak, relative to the peak, that makes a peak-drop
    /// curve (LF/BF, fig 6.14).
    pub peak_drop: Q,
    /// Slope before over slope after at a point of the rise that makes a kink (CE).
    pub kink_ratio: Q,
    /// A curve without a drop whose slope over its last tenth is at least this share of the mean
    /// rise rate is still rising: the run ended before it reached an equilibrium, and the pattern
    /// is undetermined (UN) unless a fracture, cavity or kink shows.
    pub rising_share: Q,
    /// A saturated domain is invaded above this share of the peak borehole pressure.
    pub invaded_pressure: Q,
    /// Shortest shear fracture [borehole radii] (thesis fig 6.3b).
    pub shear_length_min: Q,
    /// Longest shear fracture [borehole radii].
    pub shear_length_max: Q,
    /// Smallest angle of a shear fracture to sigma_max [degrees].
    pub shear_angle_min: Q,
    /// Largest angle of a shear fracture to sigma_max [degrees].
    pub shear_angle_max: Q,
    /// Distances from the slit mouth along the slit axis where the fracture width is measured [m]
    /// (fig 6.33).
    pub width_at: Option<Vec<At<super::units::Quantity>>>,
    /// Borehole pressure at which the slit-axis profile is taken [Pa] (fig 6.37); the breakdown
    /// frame when the pressure never reaches it.
    pub profile_pressure: Q,
    /// Half-width of the band about the slit axis whose domains form the profile [m].
    pub profile_band: Q,
}

/// Which events enter the b-value (thesis section 3.4.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Completeness {
    /// Slip events whose energy is below the smallest crack energy are left out (the thesis's rule);
    /// the completeness magnitude is then log10 of the smallest crack energy.
    Thesis,
    /// Every event counts; the completeness magnitude is the smallest magnitude of each sample.
    None,
    /// Events below `min_magnitude` are left out.
    Magnitude(f64),
}

/// How the sliding b-value windows advance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BWindow {
    /// `events` consecutive catalog events, advanced by `step` events.
    Count { events: u64, step: u64 },
    /// A time span [s], advanced by half of it. `None`: a tenth of the recorded duration.
    Time { span: Option<f64> },
}

/// How per-particle stress is formed from the interaction forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StressMethod {
    /// Love-Weber average: sigma = (1/A) sum_c x_c (x) f_c over the particle's contacts and bonds,
    /// with A = pi r^2 / (1 - porosity) the area the particle stands for.
    Average,
    /// Thesis eqs A.1-A.9: each contact's fn/D and fs/D rotated to the global axes, summed, halved.
    Thesis,
}

impl StressMethod {
    pub fn name(self) -> &'static str {
        match self {
            StressMethod::Average => "average",
            StressMethod::Thesis => "thesis",
        }
    }
}

/// A length the archive's rmax sets when the file leaves it out: this many rmax.
#[derive(Debug, Clone, Copy)]
pub struct PerRmax(pub f64);

impl PerRmax {
    pub fn of(self, rmax: f64) -> f64 {
        self.0 * rmax
    }
    fn rule(self) -> String {
        format!("{} rmax of the archive", self.0)
    }
}

/// `analyse.group_distance` left out: two particle diameters.
pub const GROUP_DISTANCE: PerRmax = PerRmax(4.0);
/// `analyse.dbscan_eps` left out.
pub const DBSCAN_EPS: PerRmax = PerRmax(4.0);
/// `analyse.correlation_r_min` left out.
pub const CORRELATION_R_MIN: PerRmax = PerRmax(4.0);
/// `analyse.grid_spacing` left out.
pub const GRID_SPACING: PerRmax = PerRmax(2.0);
/// `analyse.pattern.link_distance` left out: a crack sits between two particles, so neighbours
/// along a fracture are about one diameter apart.
pub const LINK_DISTANCE: PerRmax = PerRmax(2.5);
/// `analyse.pattern.mouth_distance` left out.
pub const MOUTH_DISTANCE: PerRmax = PerRmax(4.0);
/// `analyse.pattern.profile_band` left out.
pub const PROFILE_BAND: PerRmax = PerRmax(2.0);
const WAVE_SPEED_RULE: &str = "the S-wave speed sqrt(G / rho) from the run's measured Young's \
     modulus and Poisson's ratio (else the particle Young's modulus and Poisson's ratio)";
const CORRELATION_R_MAX_RULE: &str =
    "a quarter of the smaller side of the hypocentres' bounding box";

#[derive(Debug, Clone, PartialEq)]
pub struct AnalyseParams {
    /// Completeness rule of the b-value.
    pub completeness: Completeness,
    /// Sliding b-value windows.
    pub b_window: BWindow,
    /// Fewest events a b-value is computed from (fewer: no value).
    pub b_min_events: u64,
    /// Events per window of the slip-share test that finds phase II.
    pub phase_window_events: u64,
    /// Phase II starts at the first window of `phase_window_events` events in which slips make up
    /// at least this share.
    pub slip_onset_share: f64,
    /// Phase III starts at the first time bin after phase II's start whose AE count is at least
    /// this factor times the mean count per bin since phase II began.
    pub burst_factor: f64,
    /// Time bins over the record for AE rates (phase III, figures).
    pub rate_bins: u64,
    /// Cracks within this distance [m] (and the time a wave needs to cross it) form one AE event.
    pub group_distance: Option<f64>,
    /// Wave speed [m/s] that sets the grouping time window (distance / speed).
    pub wave_speed: Option<f64>,
    /// Group slip events with the cracks.
    pub group_slips: bool,
    /// DBSCAN neighbourhood radius [m] over grouped-event hypocentres.
    pub dbscan_eps: Option<f64>,
    /// DBSCAN core-point count (the point itself included).
    pub dbscan_min_points: u64,
    /// Fit range of the correlation integral [m].
    pub correlation_r_min: Option<f64>,
    pub correlation_r_max: Option<f64>,
    /// Frames (index into /frames, negative from the end) for stress fields.
    pub stress_frames: Vec<i64>,
    /// Also the frame closest to the peak of the scene's stress.
    pub stress_at_peak: bool,
    /// Per-particle stress formula.
    pub stress_method: StressMethod,
    /// IDW search radius relative to rmax.
    pub idw_radius: f64,
    /// IDW power m (eq A.10).
    pub idw_power: f64,
    /// Stress grid spacing [m].
    pub grid_spacing: Option<f64>,
    /// Draw PNG and SVG figures.
    pub figures: bool,
    /// Fracture pattern classification (thesis 6.5) and the fracture width, slit-axis pressure
    /// profile and invaded area (figs 6.33, 6.37).
    pub pattern: PatternParams,
}

/// Settings of the fracture pattern classification. Lengths marked "casing radii" are in units
/// of the casing ring's outer radius Rc found in the archive (10 mm borehole + 2 mm wall in the
/// thesis), so one rule set serves specimens of any size; "rmax" is the largest sand particle.
#[derive(Debug, Clone, PartialEq)]
pub struct PatternParams {
    /// `Some(true)`: always (skipped with a note when the archive lacks casing or a borehole
    /// pressure); `Some(false)`: never.
    pub enabled: Option<bool>,
    /// Cracks closer than this [m] belong to one fracture.
    pub link_distance: Option<f64>,
    /// Cracks within this distance [m] of the slit mouth start the slit's fracture.
    pub mouth_distance: Option<f64>,
    /// Fewer slit-connected cracks than this (and no cavity) is no fracture.
    pub min_cracks: u64,
    /// A fracture at least this long from the slit is linear or branched [casing radii].
    pub long_fracture: f64,
    /// Principal extent over width at or above which a fracture is straight.
    pub linear_aspect: f64,
    /// A branch counts when each of its arms is at least this long [casing radii].
    pub branch_min_length: f64,
    /// Radius of the disc in front of the slit where porosity is compared [casing radii].
    pub cavity_radius: f64,
    /// Porosity rise in that disc from injection start to the end that makes a cavity.
    pub cavity_porosity_increase: f64,
    /// Fall of the borehole pressure after its peak, relative to the peak, that makes a peak-drop
    /// curve (LF/BF, fig 6.14).
    pub peak_drop: f64,
    /// Slope before over slope after at a point of the rise that makes a kink (CE).
    pub kink_ratio: f64,
    /// A curve without a drop whose slope over its last tenth is at least this share of the mean
    /// rise rate is still rising: the run ended before it reached an equilibrium, and the pattern
    /// is undetermined (UN) unless a fracture, cavity or kink shows.
    pub rising_share: f64,
    /// A saturated domain is invaded above this share of the peak borehole pressure.
    pub invaded_pressure: f64,
    /// Length range of a shear fracture [borehole radii] (thesis fig 6.3b).
    pub shear_length_min: f64,
    pub shear_length_max: f64,
    /// Angle range to sigma_max of a shear fracture [degrees].
    pub shear_angle_min: f64,
    pub shear_angle_max: f64,
    /// Distances from the slit mouth along the slit axis where the fracture width is measured [m]
    /// (fig 6.33).
    pub width_at: Vec<f64>,
    /// Borehole pressure at which the slit-axis profile is taken [Pa] (fig 6.37).
    pub profile_pressure: f64,
    /// Half-width of the band about the slit axis whose domains form the profile [m].
    pub profile_band: Option<f64>,
}

impl Default for PatternParams {
    fn default() -> Self {
        PatternParams {
            enabled: None,
            link_distance: None,
            mouth_distance: None,
            min_cracks: 10,
            long_fracture: 4.0,
            linear_aspect: 3.0,
            branch_min_length: 1.5,
            cavity_radius: 1.0,
            cavity_porosity_increase: 0.1,
            peak_drop: 0.15,
            kink_ratio: 2.5,
            rising_share: 0.2,
            invaded_pressure: 0.1,
            shear_length_min: 0.5,
            shear_length_max: 2.0,
            shear_angle_min: 20.0,
            shear_angle_max: 70.0,
            width_at: vec![0.02, 0.04],
            profile_pressure: 4.5e6,
            profile_band: None,
        }
    }
}

impl Default for AnalyseParams {
    fn default() -> Self {
        AnalyseParams {
            completeness: Completeness::Thesis,
            b_window: BWindow::Count {
                events: 200,
                step: 50,
            },
            b_min_events: 30,
            phase_window_events: 50,
            slip_onset_share: 0.2,
            burst_factor: 4.0,
            rate_bins: 100,
            group_distance: None,
            wave_speed: None,
            group_slips: false,
            dbscan_eps: None,
            dbscan_min_points: 5,
            correlation_r_min: None,
            correlation_r_max: None,
            stress_frames: vec![-1],
            stress_at_peak: true,
            stress_method: StressMethod::Average,
            idw_radius: 4.0,
            idw_power: 1.0,
            grid_spacing: None,
            figures: true,
            pattern: PatternParams::default(),
        }
    }
}

const POSITIVE: Range = Range::new(0.0, true, f64::INFINITY, true);

pub(super) fn resolve(r: &mut Resolver, a: &RawAnalyse) -> AnalyseParams {
    let d = AnalyseParams::default();
    let p = |k: &str| format!("analyse.{k}");
    let opt = |r: &mut Resolver, raw: &Q, key: &str, dim: Dim, rule: &str| -> Option<f64> {
        r.opt_q(raw, &p(key), dim, rule, POSITIVE)
    };
    #[derive(Clone, Copy, PartialEq)]
    enum C {
        Thesis,
        None,
        Magnitude,
    }
    let c = r.choice(
        &a.completeness,
        "analyse.completeness",
        C::Thesis,
        &[
            ("thesis", C::Thesis),
            ("none", C::None),
            ("magnitude", C::Magnitude),
        ],
    );
    let m_range = Range::new(-30.0, false, 30.0, false);
    let min_m = r.q(
        &a.min_magnitude,
        "analyse.min_magnitude",
        Dim::Dimensionless,
        -3.0,
        m_range,
    );
    let completeness = match c {
        C::Thesis => Completeness::Thesis,
        C::None => Completeness::None,
        C::Magnitude => Completeness::Magnitude(min_m),
    };
    #[derive(Clone, Copy, PartialEq)]
    enum W {
        Count,
        Time,
    }
    let BWindow::Count {
        events: d_events,
        step: d_step,
    } = d.b_window
    else {
        unreachable!("the default b-value window counts events")
    };
    let w = r.choice(
        &a.b_window,
        "analyse.b_window",
        W::Count,
        &[("count", W::Count), ("time", W::Time)],
    );
    let b_window = match w {
        W::Count => {
            let events = r.u(&a.b_window_events, "analyse.b_window_events", d_events, 2);
            let step = r.u(
                &a.b_window_step_events,
                "analyse.b_window_step_events",
                d_step,
                1,
            );
            BWindow::Count { events, step }
        }
        W::Time => BWindow::Time {
            span: opt(
                r,
                &a.b_window_time,
                "b_window_time",
                Dim::Time,
                "a tenth of the record",
            ),
        },
    };
    let frames_default = d.stress_frames.iter().map(|&f| f as f64).collect();
    r.other(
        "analyse.stress_frames",
        DefaultValue::Numbers(frames_default),
    );
    let stress_frames = match &a.stress_frames {
        None => d.stress_frames.clone(),
        Some(v) => v.iter().map(|s| s.value).collect(),
    };
    AnalyseParams {
        completeness,
        b_window,
        b_min_events: r.u(&a.b_min_events, "analyse.b_min_events", d.b_min_events, 2),
        phase_window_events: r.u(
            &a.phase_window_events,
            "analyse.phase_window_events",
            d.phase_window_events,
            1,
        ),
        slip_onset_share: r.q(
            &a.slip_onset_share,
            "analyse.slip_onset_share",
            Dim::Dimensionless,
            d.slip_onset_share,
            Range::new(0.0, true, 1.0, false),
        ),
        burst_factor: r.q(
            &a.burst_factor,
            "analyse.burst_factor",
            Dim::Dimensionless,
            d.burst_factor,
            Range::new(1.0, false, f64::INFINITY, true),
        ),
        rate_bins: r.u(&a.rate_bins, "analyse.rate_bins", d.rate_bins, 2),
        group_distance: opt(
            r,
            &a.group_distance,
            "group_distance",
            Dim::Length,
            &GROUP_DISTANCE.rule(),
        ),
        wave_speed: opt(
            r,
            &a.wave_speed,
            "wave_speed",
            Dim::Velocity,
            WAVE_SPEED_RULE,
        ),
        group_slips: r.flag(&a.group_slips, "analyse.group_slips", d.group_slips),
        dbscan_eps: opt(
            r,
            &a.dbscan_eps,
            "dbscan_eps",
            Dim::Length,
            &DBSCAN_EPS.rule(),
        ),
        dbscan_min_points: r.u(
            &a.dbscan_min_points,
            "analyse.dbscan_min_points",
            d.dbscan_min_points,
            1,
        ),
        correlation_r_min: opt(
            r,
            &a.correlation_r_min,
            "correlation_r_min",
            Dim::Length,
            &CORRELATION_R_MIN.rule(),
        ),
        correlation_r_max: opt(
            r,
            &a.correlation_r_max,
            "correlation_r_max",
            Dim::Length,
            CORRELATION_R_MAX_RULE,
        ),
        stress_frames,
        stress_at_peak: r.flag(
            &a.stress_at_peak,
            "analyse.stress_at_peak",
            d.stress_at_peak,
        ),
        stress_method: r.choice(
            &a.stress_method,
            "analyse.stress_method",
            d.stress_method,
            &[
                ("average", StressMethod::Average),
                ("thesis", StressMethod::Thesis),
            ],
        ),
        idw_radius: r.q(
            &a.idw_radius,
            "analyse.idw_radius",
            Dim::Dimensionless,
            d.idw_radius,
            Range::new(0.5, false, 100.0, false),
        ),
        idw_power: r.q(
            &a.idw_power,
            "analyse.idw_power",
            Dim::Dimensionless,
            d.idw_power,
            Range::new(0.0, true, 10.0, false),
        ),
        grid_spacing: opt(
            r,
            &a.grid_spacing,
            "grid_spacing",
            Dim::Length,
            &GRID_SPACING.rule(),
        ),
        figures: r.flag(&a.figures, "analyse.figures", d.figures),
        pattern: a
            .pattern
            .as_ref()
            .map(|p| resolve_pattern(r, p))
            .unwrap_or_default(),
    }
}

fn resolve_pattern(r: &mut Resolver, a: &RawPattern) -> PatternParams {
    let d = PatternParams::default();
    let k = |key: &str| format!("analyse.pattern.{key}");
    let opt = |r: &mut Resolver, raw: &Q, key: &str, per: PerRmax| -> Option<f64> {
        r.opt_q(raw, &k(key), Dim::Length, &per.rule(), POSITIVE)
    };
    let num = |r: &mut Resolver, raw: &Q, key: &str, default: f64, range: Range| {
        r.q(raw, &k(key), Dim::Dimensionless, default, range)
    };
    let fraction = Range::new(0.0, true, 1.0, true);
    let angle = Range::new(0.0, false, 90.0, false);
    r.other(&k("width_at"), DefaultValue::Numbers(d.width_at.clone()));
    let width_at = match &a.width_at {
        None => d.width_at.clone(),
        Some(v) => v
            .iter()
            .map(|q| {
                let raw = Some(q.clone());
                r.q_checked(&raw, &k("width_at"), Dim::Length, 0.0, POSITIVE)
            })
            .collect(),
    };
    PatternParams {
        enabled: {
            let rule = "when the archive has casing particles and a borehole pressure series";
            r.other(&k("enabled"), DefaultValue::Rule(rule.into()));
            a.enabled.as_ref().map(|s| s.value)
        },
        link_distance: opt(r, &a.link_distance, "link_distance", LINK_DISTANCE),
        mouth_distance: opt(r, &a.mouth_distance, "mouth_distance", MOUTH_DISTANCE),
        min_cracks: r.u(&a.min_cracks, &k("min_cracks"), d.min_cracks, 1),
        long_fracture: num(
            r,
            &a.long_fracture,
            "long_fracture",
            d.long_fracture,
            POSITIVE,
        ),
        linear_aspect: num(
            r,
            &a.linear_aspect,
            "linear_aspect",
            d.linear_aspect,
            Range::new(1.0, false, f64::INFINITY, true),
        ),
        branch_min_length: num(
            r,
            &a.branch_min_length,
            "branch_min_length",
            d.branch_min_length,
            POSITIVE,
        ),
        cavity_radius: num(
            r,
            &a.cavity_radius,
            "cavity_radius",
            d.cavity_radius,
            POSITIVE,
        ),
        cavity_porosity_increase: num(
            r,
            &a.cavity_porosity_increase,
            "cavity_porosity_increase",
            d.cavity_porosity_increase,
            fraction,
        ),
        peak_drop: num(r, &a.peak_drop, "peak_drop", d.peak_drop, fraction),
        kink_ratio: num(
            r,
            &a.kink_ratio,
            "kink_ratio",
            d.kink_ratio,
            Range::new(1.0, true, f64::INFINITY, true),
        ),
        rising_share: num(r, &a.rising_share, "rising_share", d.rising_share, fraction),
        invaded_pressure: num(
            r,
            &a.invaded_pressure,
            "invaded_pressure",
            d.invaded_pressure,
            Range::new(0.0, false, 1.0, false),
        ),
        shear_length_min: num(
            r,
            &a.shear_length_min,
            "shear_length_min",
            d.shear_length_min,
            POSITIVE,
        ),
        shear_length_max: num(
            r,
            &a.shear_length_max,
            "shear_length_max",
            d.shear_length_max,
            POSITIVE,
        ),
        shear_angle_min: num(
            r,
            &a.shear_angle_min,
            "shear_angle_min",
            d.shear_angle_min,
            angle,
        ),
        shear_angle_max: num(
            r,
            &a.shear_angle_max,
            "shear_angle_max",
            d.shear_angle_max,
            angle,
        ),
        width_at,
        profile_pressure: r.q(
            &a.profile_pressure,
            &k("profile_pressure"),
            Dim::Pressure,
            d.profile_pressure,
            POSITIVE,
        ),
        profile_band: opt(r, &a.profile_band, "profile_band", PROFILE_BAND),
    }
}

/// A settings file for re-analysing an archive: its `analyse` section is read (every other
/// top-level key is ignored, so a whole pipeline file also serves).
#[derive(Debug, Deserialize, Default)]
struct RawSettings {
    analyse: Option<RawAnalyse>,
}

/// Read the `analyse` section of a YAML file (defaults when it has none).
pub fn load_settings(path: &Path) -> Result<AnalyseParams, Vec<ConfigError>> {
    let file = path.display().to_string();
    let fail = |message: String| {
        vec![ConfigError {
            file: file.clone(),
            path: String::new(),
            line: 0,
            column: 0,
            message,
        }]
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| fail(format!("cannot read the settings: {e}")))?;
    let raw: RawSettings = serde_saphyr::from_str(&text).map_err(|e| fail(e.to_string()))?;
    let mut r = Resolver::new(&file);
    let params = raw
        .analyse
        .as_ref()
        .map(|a| resolve(&mut r, a))
        .unwrap_or_default();
    if r.errors.is_empty() {
        Ok(params)
    } else {
        Err(r.errors)
    }
}
