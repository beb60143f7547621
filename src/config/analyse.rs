//! The `analyse` section: which analyses run on an archive and their settings. Every default is
//! the thesis's choice where it made one (completeness rule of section 3.4.3, IDW radius 4 rmax and
//! power 1 of the appendix); lengths left unset here are derived from the archive (its rmax).

use super::units::Dim;
use super::{ConfigError, Range, Resolver, B, Q, S, U};
use serde::Deserialize;
use serde_saphyr::Spanned;
use std::path::Path;

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawAnalyse {
    pub completeness: S,
    pub min_magnitude: Q,
    pub b_window: S,
    pub b_window_events: U,
    pub b_window_step_events: U,
    pub b_window_time: Q,
    pub b_min_events: U,
    pub phase_window_events: U,
    pub slip_onset_share: Q,
    pub burst_factor: Q,
    pub rate_bins: U,
    pub group_distance: Q,
    pub wave_speed: Q,
    pub group_slips: B,
    pub dbscan_eps: Q,
    pub dbscan_min_points: U,
    pub correlation_r_min: Q,
    pub correlation_r_max: Q,
    pub stress_frames: Option<Vec<Spanned<i64>>>,
    pub stress_at_peak: B,
    pub stress_method: S,
    pub idw_radius: Q,
    pub idw_power: Q,
    pub grid_spacing: Q,
    pub figures: B,
    pub pattern: Option<RawPattern>,
}

/// `analyse.pattern`: fracture pattern classification and the hydraulic-fracturing measures.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RawPattern {
    pub enabled: B,
    pub link_distance: Q,
    pub mouth_distance: Q,
    pub min_cracks: U,
    pub long_fracture: Q,
    pub linear_aspect: Q,
    pub branch_min_length: Q,
    pub cavity_radius: Q,
    pub cavity_porosity_increase: Q,
    pub peak_drop: Q,
    pub kink_ratio: Q,
    pub rising_share: Q,
    pub invaded_pressure: Q,
    pub shear_length_min: Q,
    pub shear_length_max: Q,
    pub shear_angle_min: Q,
    pub shear_angle_max: Q,
    pub width_at: Option<Vec<Spanned<super::units::Quantity>>>,
    pub profile_pressure: Q,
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

#[derive(Debug, Clone, PartialEq)]
pub struct AnalyseParams {
    /// Completeness rule of the b-value. Default: thesis (slips below the smallest crack energy out).
    pub completeness: Completeness,
    /// Sliding b-value windows. Default: 200 events advanced by 50.
    pub b_window: BWindow,
    /// Fewest events a b-value is computed from (fewer: no value). Default: 30.
    pub b_min_events: u64,
    /// Events per window of the slip-share test that finds phase II. Default: 50.
    pub phase_window_events: u64,
    /// Phase II starts at the first window of `phase_window_events` events in which slips make up
    /// at least this share. Default: 0.2.
    pub slip_onset_share: f64,
    /// Phase III starts at the first time bin after phase II's start whose AE count is at least
    /// this factor times the mean count per bin since phase II began. Default: 4.
    pub burst_factor: f64,
    /// Time bins over the record for AE rates (phase III, figures). Default: 100.
    pub rate_bins: u64,
    /// Cracks within this distance [m] (and the time a wave needs to cross it) form one AE event.
    /// Default: 4 rmax of the archive (two particle diameters).
    pub group_distance: Option<f64>,
    /// Wave speed [m/s] that sets the grouping time window (distance / speed). Default: the S-wave
    /// speed sqrt(G / rho) from the run's measured Young's modulus and Poisson's ratio (else the
    /// particle Young's modulus and Poisson's ratio).
    pub wave_speed: Option<f64>,
    /// Group slip events with the cracks. Default: false (cracks only).
    pub group_slips: bool,
    /// DBSCAN neighbourhood radius [m] over grouped-event hypocentres. Default: 4 rmax.
    pub dbscan_eps: Option<f64>,
    /// DBSCAN core-point count (the point itself included). Default: 5.
    pub dbscan_min_points: u64,
    /// Fit range of the correlation integral [m]. Default: 4 rmax to a quarter of the smaller side
    /// of the hypocentres' bounding box.
    pub correlation_r_min: Option<f64>,
    pub correlation_r_max: Option<f64>,
    /// Frames (index into /frames, negative from the end) for stress fields. Default: [-1].
    pub stress_frames: Vec<i64>,
    /// Also the frame closest to the peak of the scene's stress. Default: true.
    pub stress_at_peak: bool,
    /// Per-particle stress formula. Default: average.
    pub stress_method: StressMethod,
    /// IDW search radius relative to rmax. Default: 4 (thesis appendix).
    pub idw_radius: f64,
    /// IDW power m (eq A.10). Default: 1.
    pub idw_power: f64,
    /// Stress grid spacing [m]. Default: 2 rmax.
    pub grid_spacing: Option<f64>,
    /// Draw PNG and SVG figures. Default: true.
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
    /// pressure); `Some(false)`: never. Default `None`: when the archive has casing particles
    /// (group 5) and a `borehole_pressure_pa` series.
    pub enabled: Option<bool>,
    /// Cracks closer than this [m] belong to one fracture. Default: 2.5 rmax (a crack sits between
    /// two particles, so neighbours along a fracture are about one diameter apart).
    pub link_distance: Option<f64>,
    /// Cracks within this distance [m] of the slit mouth start the slit's fracture. Default: 4 rmax.
    pub mouth_distance: Option<f64>,
    /// Fewer slit-connected cracks than this (and no cavity) is no fracture. Default: 10.
    pub min_cracks: u64,
    /// A fracture at least this long from the slit is linear or branched [casing radii]. Default: 4.
    pub long_fracture: f64,
    /// Principal extent over width at or above which a fracture is straight. Default: 3.
    pub linear_aspect: f64,
    /// A branch counts when each of its arms is at least this long [casing radii]. Default: 1.5.
    pub branch_min_length: f64,
    /// Radius of the disc in front of the slit where porosity is compared [casing radii]. Default: 1.
    pub cavity_radius: f64,
    /// Porosity rise in that disc from injection start to the end that makes a cavity. Default: 0.1.
    pub cavity_porosity_increase: f64,
    /// Fall of the borehole pressure after its peak, relative to the peak, that makes a
    /// peak-drop curve (LF/BF, fig 6.14). Default: 0.15.
    pub peak_drop: f64,
    /// Slope before over slope after at a point of the rise that makes a kink (CE). Default: 2.5.
    pub kink_ratio: f64,
    /// A curve without a drop whose slope over its last tenth is at least this share of the
    /// mean rise rate is still rising: the run ended before it reached an equilibrium, and the
    /// pattern is undetermined (UN) unless a fracture, cavity or kink shows. Default: 0.2.
    pub rising_share: f64,
    /// A saturated domain is invaded above this share of the peak borehole pressure. Default: 0.1.
    pub invaded_pressure: f64,
    /// Length range of a shear fracture [borehole radii] (thesis fig 6.3b). Default: 0.5 .. 2.
    pub shear_length_min: f64,
    pub shear_length_max: f64,
    /// Angle range to sigma_max of a shear fracture [degrees]. Default: 20 .. 70.
    pub shear_angle_min: f64,
    pub shear_angle_max: f64,
    /// Distances from the slit mouth along the slit axis where the fracture width is measured
    /// [m] (fig 6.33). Default: 20 mm and 40 mm.
    pub width_at: Vec<f64>,
    /// Borehole pressure at which the slit-axis profile is taken [Pa] (fig 6.37). Default: 4.5 MPa;
    /// the breakdown frame when the pressure never reaches it.
    pub profile_pressure: f64,
    /// Half-width of the band about the slit axis whose domains form the profile [m]. Default:
    /// 2 rmax.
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
    let opt = |r: &mut Resolver, raw: &Q, key: &str, dim: Dim| -> Option<f64> {
        raw.as_ref().map(|_| r.q(raw, &p(key), dim, 0.0, POSITIVE))
    };
    #[derive(Clone, Copy)]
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
    #[derive(Clone, Copy)]
    enum W {
        Count,
        Time,
    }
    let w = r.choice(
        &a.b_window,
        "analyse.b_window",
        W::Count,
        &[("count", W::Count), ("time", W::Time)],
    );
    let b_window = match w {
        W::Count => {
            let events = r.u(&a.b_window_events, "analyse.b_window_events", 200, 2);
            let step = r.u(
                &a.b_window_step_events,
                "analyse.b_window_step_events",
                50,
                1,
            );
            BWindow::Count { events, step }
        }
        W::Time => BWindow::Time {
            span: opt(r, &a.b_window_time, "b_window_time", Dim::Time),
        },
    };
    let stress_frames = match &a.stress_frames {
        None => d.stress_frames.clone(),
        Some(v) => v.iter().map(|s| s.value).collect(),
    };
    let flag = |b: &B, default: bool| b.as_ref().map(|s| s.value).unwrap_or(default);
    AnalyseParams {
        completeness,
        b_window,
        b_min_events: r.u(&a.b_min_events, "analyse.b_min_events", 30, 2),
        phase_window_events: r.u(&a.phase_window_events, "analyse.phase_window_events", 50, 1),
        slip_onset_share: r.q(
            &a.slip_onset_share,
            "analyse.slip_onset_share",
            Dim::Dimensionless,
            0.2,
            Range::new(0.0, true, 1.0, false),
        ),
        burst_factor: r.q(
            &a.burst_factor,
            "analyse.burst_factor",
            Dim::Dimensionless,
            4.0,
            Range::new(1.0, false, f64::INFINITY, true),
        ),
        rate_bins: r.u(&a.rate_bins, "analyse.rate_bins", 100, 2),
        group_distance: opt(r, &a.group_distance, "group_distance", Dim::Length),
        wave_speed: opt(r, &a.wave_speed, "wave_speed", Dim::Velocity),
        group_slips: flag(&a.group_slips, false),
        dbscan_eps: opt(r, &a.dbscan_eps, "dbscan_eps", Dim::Length),
        dbscan_min_points: r.u(&a.dbscan_min_points, "analyse.dbscan_min_points", 5, 1),
        correlation_r_min: opt(r, &a.correlation_r_min, "correlation_r_min", Dim::Length),
        correlation_r_max: opt(r, &a.correlation_r_max, "correlation_r_max", Dim::Length),
        stress_frames,
        stress_at_peak: flag(&a.stress_at_peak, true),
        stress_method: r.choice(
            &a.stress_method,
            "analyse.stress_method",
            StressMethod::Average,
            &[
                ("average", StressMethod::Average),
                ("thesis", StressMethod::Thesis),
            ],
        ),
        idw_radius: r.q(
            &a.idw_radius,
            "analyse.idw_radius",
            Dim::Dimensionless,
            4.0,
            Range::new(0.5, false, 100.0, false),
        ),
        idw_power: r.q(
            &a.idw_power,
            "analyse.idw_power",
            Dim::Dimensionless,
            1.0,
            Range::new(0.0, true, 10.0, false),
        ),
        grid_spacing: opt(r, &a.grid_spacing, "grid_spacing", Dim::Length),
        figures: flag(&a.figures, true),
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
    let opt = |r: &mut Resolver, raw: &Q, key: &str| -> Option<f64> {
        raw.as_ref()
            .map(|_| r.q(raw, &k(key), Dim::Length, 0.0, POSITIVE))
    };
    let num = |r: &mut Resolver, raw: &Q, key: &str, default: f64, range: Range| {
        r.q(raw, &k(key), Dim::Dimensionless, default, range)
    };
    let fraction = Range::new(0.0, true, 1.0, true);
    let angle = Range::new(0.0, false, 90.0, false);
    let width_at = match &a.width_at {
        None => d.width_at.clone(),
        Some(v) => v
            .iter()
            .map(|q| {
                let raw = Some(q.clone());
                r.q(&raw, &k("width_at"), Dim::Length, 0.0, POSITIVE)
            })
            .collect(),
    };
    PatternParams {
        enabled: a.enabled.as_ref().map(|s| s.value),
        link_distance: opt(r, &a.link_distance, "link_distance"),
        mouth_distance: opt(r, &a.mouth_distance, "mouth_distance"),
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
        profile_band: opt(r, &a.profile_band, "profile_band"),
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
    let mut r = Resolver {
        file: &file,
        errors: Vec::new(),
    };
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
