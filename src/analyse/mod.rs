//! The analyse stage: reads a run directory's archives (never the physics) and writes
//! `analysis/`: the AE catalog with magnitudes and the completeness rule (thesis 3.4.3), b-values
//! per loading phase and in sliding windows, the loading phases I/II/III (3.4.2), space-time
//! grouped AE events, DBSCAN clusters and the correlation dimension, stress fields (appendix),
//! hydraulic-fracturing pressures when the series has them, the fracture pattern with the fracture
//! width and slit-axis pressure profile when the run has a casing ring, figures and `report.md`.
//!
//! Sits after archive in the flow (archive -> **analyse**); imports archive and config only, so
//! any archived run, old or new, can be analysed again with new settings.

pub mod bvalue;
pub mod catalog;
pub mod cluster;
pub(crate) mod figures;
pub mod fracture;
pub mod input;
pub mod local_strain;
mod output;
pub mod pattern;
pub mod phases;
mod report;
pub mod stress;
pub(crate) mod table;

use crate::archive::ArchiveError;
use crate::config::analyse::{CORRELATION_R_MIN, DBSCAN_EPS, GRID_SPACING, GROUP_DISTANCE};
use crate::config::{self, AnalyseParams};
use bvalue::BValue;
use catalog::Catalog;
use input::{Archive, Kind};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum AnalyseError {
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    #[error("{0}: missing (run the pipeline first)")]
    Missing(PathBuf),
    #[error("{path}: {message}")]
    Figure { path: PathBuf, message: String },
}

/// Material figures the analyses need that the archive holds only in its pipeline text.
#[derive(Debug, Clone, Copy)]
struct Material {
    /// [kg/m3]
    density: f64,
    /// Particle Young's modulus [Pa] and Poisson's ratio (fallback for the wave speed).
    young: f64,
    poisson: f64,
}

/// The analysis settings stored in a run's pipeline (defaults when it has no `analyse` section
/// or its text no longer parses), and its material.
fn stored_settings(a: &Archive) -> (Option<AnalyseParams>, Material, Option<String>) {
    let d = Material {
        density: 2620.0,
        young: 87e9,
        poisson: 0.3,
    };
    match config::parse(&a.pipeline_yaml, Path::new("run.h5:pipeline_yaml")) {
        Ok(pl) => (
            pl.analyse.clone(),
            Material {
                density: pl.material.density,
                young: pl.material.young_modulus,
                poisson: pl.material.poisson_ratio,
            },
            None,
        ),
        Err(e) => (
            None,
            d,
            Some(format!(
                "the stored pipeline does not parse with this dempipe ({}); thesis material defaults used",
                e.first().map(|x| x.message.clone()).unwrap_or_default()
            )),
        ),
    }
}

/// Settings for `dempipe analyse RUN_DIR`: the run's own `analyse` section, else defaults.
pub fn settings_of_run(dir: &Path) -> Result<AnalyseParams, AnalyseError> {
    let run = dir.join("run.h5");
    if !run.exists() {
        return Err(AnalyseError::Missing(run));
    }
    let text = crate::archive::h5::root_attr(&run, "pipeline_yaml")?;
    Ok(config::parse(&text, Path::new("run.h5:pipeline_yaml"))
        .ok()
        .and_then(|p| p.analyse)
        .unwrap_or_default())
}

/// What one analysis found, for the command line and the tests.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    pub dir: PathBuf,
    /// name -> (value, units, note)
    pub values: BTreeMap<String, (Option<f64>, String, String)>,
    pub files: Vec<String>,
    pub wall_seconds: f64,
}

impl Summary {
    fn put(&mut self, name: &str, v: Option<f64>, units: &str, note: &str) {
        self.values.insert(
            name.into(),
            (v.filter(|x| x.is_finite()), units.into(), note.into()),
        );
    }
    pub fn get(&self, name: &str) -> Option<f64> {
        self.values.get(name).and_then(|v| v.0)
    }
}

/// A stress field at one frame.
pub struct FrameField {
    pub frame: usize,
    pub step: u64,
    pub time: f64,
    pub why: String,
    pub field: stress::Field,
    /// Per-particle stresses and positions (for the tests and the table of particle stress).
    pub particles: Vec<stress::Stress>,
    pub positions: Vec<[f64; 2]>,
}

/// Everything computed, handed to the writers.
pub struct Results {
    pub archive: Archive,
    pub params: AnalyseParams,
    pub catalog: Catalog,
    pub phases: phases::Phases,
    /// Per phase: b-value and counts.
    pub phase_b: Vec<Option<BValue>>,
    pub b_all: Option<BValue>,
    pub windows: Vec<bvalue::Window>,
    pub groups: Vec<cluster::Group>,
    pub group_distance: f64,
    pub group_window: f64,
    pub wave_speed: f64,
    pub wave_speed_source: String,
    pub group_cluster: Vec<i64>,
    pub dbscan_eps: f64,
    pub correlation: Option<(Vec<(f64, f64)>, f64)>,
    pub correlation_range: (f64, f64),
    pub fields: Vec<FrameField>,
    /// Pore pressure per domain at the stress frames (fluid runs).
    pub flows: Vec<(usize, u64, input::FlowFrame)>,
    /// Fracture pattern, width and slit-axis profile (runs with a casing ring).
    pub hydrofrac: Option<fracture::Hydrofrac>,
    /// Local strains of nine regions (compression tests with frames; thesis figs 4.10-4.11).
    pub local: Option<local_strain::LocalStrains>,
    pub notes: Vec<String>,
    pub summary: Summary,
}

/// Analyse the run in `dir` and write `dir/analysis/`.
pub fn analyse(dir: &Path, params: &AnalyseParams) -> Result<Results, AnalyseError> {
    let started = std::time::Instant::now();
    let a = input::open(dir)?;
    let mut res = compute(a, params)?;
    let out = dir.join("analysis");
    std::fs::create_dir_all(&out).map_err(ArchiveError::io(&out))?;
    let mut files = output::write_tables(&res, &out)?;
    files.extend(output::write_fields(&res, &out)?);
    files.extend(output::write_hydrofrac(&res, &out)?);
    files.extend(output::write_local_strain(&res, &out)?);
    if params.figures {
        match figures::draw_all(&res, &out) {
            Ok(f) => files.extend(f),
            Err(why) => res.notes.push(format!("figures not drawn: {why}")),
        }
    }
    files.push(report::write(&res, &out, &files)?);
    res.summary.files = files;
    res.summary.dir = out;
    res.summary.wall_seconds = started.elapsed().as_secs_f64();
    Ok(res)
}

/// All analyses, without writing anything.
pub fn compute(a: Archive, params: &AnalyseParams) -> Result<Results, AnalyseError> {
    let (_, material, note) = stored_settings(&a);
    let mut notes: Vec<String> = note.into_iter().collect();
    let span = a
        .series
        .get("time")
        .and_then(|t| match (t.first(), t.last()) {
            (Some(&x), Some(&y)) => Some((x, y)),
            _ => None,
        });
    let cat = Catalog::build(a.events.clone(), params.completeness, span);
    let phases = phases::detect(
        &cat,
        params.phase_window_events as usize,
        params.slip_onset_share,
        params.burst_factor,
        params.rate_bins as usize,
    );
    let min_n = params.b_min_events as usize;
    let complete_in = |p: Option<usize>| -> Vec<f64> {
        (0..cat.events.len())
            .filter(|&k| cat.complete[k])
            .filter(|&k| p.is_none_or(|p| phases.of(cat.events[k].time) == p))
            .map(|k| cat.magnitude[k])
            .collect()
    };
    let b_all = bvalue::aki_utsu(complete_in(None), cat.mc, min_n);
    let phase_b: Vec<Option<BValue>> = (0..phases.list.len())
        .map(|p| bvalue::aki_utsu(complete_in(Some(p)), cat.mc, min_n))
        .collect();
    let windows = bvalue::windows(&cat, params.b_window, min_n);

    // Space-time grouping: distance from the particle size, time from a wave crossing it.
    let rmax = a.rmax();
    let group_distance = params.group_distance.unwrap_or(GROUP_DISTANCE.of(rmax));
    let (wave_speed, wave_speed_source) = match params.wave_speed {
        Some(c) => (c, "analyse.wave_speed".to_string()),
        None => {
            let (e, nu, src) = match (
                a.results.get("young_modulus_pa"),
                a.results.get("poisson_ratio"),
            ) {
                (Some(&e), Some(&nu)) if e > 0.0 && nu > -1.0 && nu < 0.5 => (
                    e,
                    nu,
                    "the run's measured Young's modulus and Poisson's ratio",
                ),
                _ => (
                    material.young,
                    material.poisson,
                    "the particle Young's modulus and Poisson's ratio (the run measured none)",
                ),
            };
            let g = e / (2.0 * (1.0 + nu));
            (
                (g / material.density).sqrt(),
                format!(
                    "S-wave speed sqrt(G/rho), G = E/(2(1+nu)), from {src} and density {} kg/m3",
                    material.density
                ),
            )
        }
    };
    let group_window = group_distance / wave_speed;
    let take: Vec<usize> = (0..cat.events.len())
        .filter(|&k| cat.complete[k] && (params.group_slips || cat.events[k].kind.is_crack()))
        .collect();
    let groups = cluster::group(&cat.events, &take, group_distance, group_window);
    let hypo: Vec<[f64; 2]> = groups.iter().map(|g| [g.x, g.y]).collect();
    let dbscan_eps = params.dbscan_eps.unwrap_or(DBSCAN_EPS.of(rmax));
    let group_cluster = cluster::dbscan(&hypo, dbscan_eps, params.dbscan_min_points as usize);
    let (lo, hi) = crate::stats::bounds(&hypo);
    let r_min = params
        .correlation_r_min
        .unwrap_or(CORRELATION_R_MIN.of(rmax));
    let r_max = params
        .correlation_r_max
        .unwrap_or(0.25 * (hi[0] - lo[0]).min(hi[1] - lo[1]));
    let correlation = cluster::correlation_dimension(&hypo, r_min, r_max, 12);

    let fields = stress_fields(&a, params, &mut notes)?;
    let mut flows = Vec::new();
    if a.has_flow {
        for (k, _) in stress_frames(&a, params) {
            let pos = input::read_positions(&a, k)?;
            flows.push((k, a.frame_step[k], input::read_flow(&a, k, &pos)?));
        }
    }
    let hydrofrac = fracture::analyse(&a, &params.pattern, &mut notes)?;
    let local = local_strain::analyse(&a)?;
    let mut res = Results {
        archive: a,
        params: params.clone(),
        catalog: cat,
        phases,
        phase_b,
        b_all,
        windows,
        groups,
        group_distance,
        group_window,
        wave_speed,
        wave_speed_source,
        group_cluster,
        dbscan_eps,
        correlation,
        correlation_range: (r_min, r_max),
        fields,
        flows,
        hydrofrac,
        local,
        notes,
        summary: Summary::default(),
    };
    summarize(&mut res);
    Ok(res)
}

/// Frame indices to draw stress at, with the reason for each.
fn stress_frames(a: &Archive, params: &AnalyseParams) -> Vec<(usize, String)> {
    let nf = a.frame_step.len() as i64;
    let mut out: Vec<(usize, String)> = Vec::new();
    let mut add = |k: usize, why: String| {
        if !out.iter().any(|(f, _)| *f == k) {
            out.push((k, why));
        }
    };
    if nf == 0 {
        return out;
    }
    if params.stress_at_peak {
        let peak_of = a.series.stress_column().or_else(|| {
            a.series
                .get("borehole_pressure_pa")
                .map(|c| ("borehole_pressure_pa", c))
        });
        if let (Some((name, s)), Some(steps)) = (peak_of, a.series.get("step")) {
            if let Some(pk) = (0..s.len()).max_by(|&x, &y| s[x].total_cmp(&s[y])) {
                let step = steps[pk] as i64;
                let k = (0..a.frame_step.len())
                    .min_by_key(|&k| (a.frame_step[k] as i64 - step).abs())
                    .unwrap_or(0);
                add(k, format!("frame nearest the peak of {name}"));
            }
        }
    }
    for &f in &params.stress_frames {
        let k = if f < 0 { nf + f } else { f };
        if (0..nf).contains(&k) {
            add(k as usize, format!("analyse.stress_frames entry {f}"));
        }
    }
    out.sort_by_key(|(k, _)| *k);
    out
}

fn stress_fields(
    a: &Archive,
    params: &AnalyseParams,
    notes: &mut Vec<String>,
) -> Result<Vec<FrameField>, AnalyseError> {
    let frames = stress_frames(a, params);
    if frames.is_empty() {
        return Ok(Vec::new());
    }
    if !a.has_interactions {
        notes.push(
            "no stress fields: the run did not record interaction forces (set record.interactions: true)"
                .into(),
        );
        return Ok(Vec::new());
    }
    let rmax = a.rmax();
    let spacing = params.grid_spacing.unwrap_or(GRID_SPACING.of(rmax));
    let mut out = Vec::new();
    for (k, why) in frames {
        let pos = input::read_positions(a, k)?;
        let it = input::read_interactions(a, k)?;
        let ps = stress::particle_stress(&pos, &a.radius, &it, a.porosity, params.stress_method);
        // A node farther than 1.5 rmax from every centre is in a pore no packing leaves open:
        // a borehole, a crack's opening, or outside the specimen.
        let field = stress::idw(
            &pos,
            &ps,
            spacing,
            params.idw_radius * rmax,
            params.idw_power,
            1.5 * rmax,
            None,
        );
        out.push(FrameField {
            frame: k,
            step: a.frame_step[k],
            time: a.frame_time[k],
            why,
            field,
            particles: ps,
            positions: pos,
        });
    }
    Ok(out)
}

fn summarize(r: &mut Results) {
    let mut s = Summary::default();
    let cat = &r.catalog;
    let n = |k: Kind| cat.count(k) as f64;
    s.put(
        "events",
        Some(cat.events.len() as f64),
        "1",
        "cracks and slips in events.parquet",
    );
    s.put("events_tensile", Some(n(Kind::Tensile)), "1", "");
    s.put("events_shear", Some(n(Kind::Shear)), "1", "");
    s.put("events_slip", Some(n(Kind::Slip)), "1", "");
    let complete = cat.complete.iter().filter(|&&c| c).count();
    s.put("events_complete", Some(complete as f64), "1", &cat.rule);
    s.put(
        "completeness_magnitude",
        Some(cat.mc),
        "1",
        "Mc = log10(E / (1 J/m))",
    );
    if let Some(b) = r.b_all {
        s.put(
            "b_value",
            Some(b.b),
            "1",
            "Aki-Utsu, eq 3.5, all complete events",
        );
        s.put("b_value_se_aki", Some(b.se_aki), "1", "b / sqrt(n)");
        s.put("b_value_se_shi_bolt", Some(b.se_shi_bolt), "1", "");
    }
    let energy = |k: Kind| -> Vec<f64> {
        cat.events
            .iter()
            .filter(|e| e.kind == k)
            .map(|e| e.energy)
            .collect()
    };
    for k in [Kind::Tensile, Kind::Shear, Kind::Slip] {
        let e = energy(k);
        if !e.is_empty() {
            let mean = e.iter().sum::<f64>() / e.len() as f64;
            s.put(
                &format!("mean_energy_{}_j_per_m", k.name()),
                Some(mean),
                "J/m",
                "",
            );
            let mut m = e.clone();
            m.sort_by(f64::total_cmp);
            s.put(
                &format!("median_energy_{}_j_per_m", k.name()),
                Some(m[m.len() / 2]),
                "J/m",
                "",
            );
        }
    }
    for (p, ph) in r.phases.list.iter().enumerate() {
        let inp = |e: &input::Event| r.phases.of(e.time) == p;
        let all: Vec<&input::Event> = cat.events.iter().filter(|e| inp(e)).collect();
        let slips = all.iter().filter(|e| e.kind == Kind::Slip).count();
        let name = ph.name.to_lowercase();
        s.put(
            &format!("phase_{name}_time_start_s"),
            Some(ph.time_start),
            "s",
            "",
        );
        s.put(
            &format!("phase_{name}_events"),
            Some(all.len() as f64),
            "1",
            "",
        );
        if !all.is_empty() {
            s.put(
                &format!("phase_{name}_slip_share"),
                Some(slips as f64 / all.len() as f64),
                "1",
                "slips among all events of the phase",
            );
        }
        if let Some(b) = r.phase_b[p] {
            s.put(&format!("phase_{name}_b_value"), Some(b.b), "1", "");
            s.put(
                &format!("phase_{name}_b_value_se_aki"),
                Some(b.se_aki),
                "1",
                "",
            );
        }
    }
    // Tensile share of cracks before phase III (thesis: about 72%).
    let t3 = r
        .phases
        .list
        .iter()
        .find(|p| p.name == "III")
        .map_or(f64::INFINITY, |p| p.time_start);
    let before: Vec<&input::Event> = cat
        .events
        .iter()
        .filter(|e| e.kind.is_crack() && e.time < t3)
        .collect();
    if !before.is_empty() {
        let t = before.iter().filter(|e| e.kind == Kind::Tensile).count();
        s.put(
            "tensile_share_of_cracks_before_phase_iii",
            Some(t as f64 / before.len() as f64),
            "1",
            "",
        );
    }
    s.put(
        "grouped_events",
        Some(r.groups.len() as f64),
        "1",
        "space-time groups of cracks",
    );
    s.put("group_distance_m", Some(r.group_distance), "m", "");
    s.put(
        "group_window_s",
        Some(r.group_window),
        "s",
        "distance / wave speed",
    );
    s.put(
        "wave_speed_m_per_s",
        Some(r.wave_speed),
        "m/s",
        &r.wave_speed_source,
    );
    let nclusters = r.group_cluster.iter().copied().max().map_or(0, |m| m + 1);
    s.put(
        "clusters",
        Some(nclusters as f64),
        "1",
        "DBSCAN over grouped-event hypocentres",
    );
    s.put("dbscan_eps_m", Some(r.dbscan_eps), "m", "");
    s.put(
        "dbscan_min_points",
        Some(r.params.dbscan_min_points as f64),
        "1",
        "",
    );
    s.put(
        "correlation_dimension",
        r.correlation.as_ref().map(|c| c.1),
        "1",
        "slope of log C(r) against log r",
    );
    s.put("correlation_r_min_m", Some(r.correlation_range.0), "m", "");
    s.put("correlation_r_max_m", Some(r.correlation_range.1), "m", "");
    if let Some((name, col)) = r.archive.series.stress_column() {
        let pk = col.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        s.put(&format!("peak_{name}"), Some(pk), "Pa", "");
    }
    if let Some((region, growth)) = r.local.as_ref().and_then(|l| l.most_localized()) {
        let note = "local_strain.parquet: the region whose axial strain grew most from the peak of stress to the last frame (thesis fig 4.11)";
        s.put("local_strain_region", Some(f64::from(region)), "1", note);
        s.put("local_strain_growth_after_peak", Some(growth), "1", note);
    }
    hydrofrac(r, &mut s);
    if let Some(h) = &r.hydrofrac {
        let note = format!("pattern {} by rule {}", h.pattern(), h.rule.name);
        for (name, units, v) in h.columns() {
            if matches!(
                name,
                "cracks_connected" | "fracture_length_m" | "porosity_increase" | "peak_drop"
            ) {
                s.put(&format!("pattern_{name}"), Some(v), units, &note);
            }
        }
    }
    r.summary = s;
}

/// Hydraulic-fracturing measures when the series records a borehole pressure: injection start
/// (first row with `injecting` > 0, else the record's start), breakdown pressure (the peak
/// borehole pressure while injecting), initiation pressure (the borehole pressure at the first
/// crack after injection began), and the cracks and their energies since injection began.
fn hydrofrac(r: &Results, s: &mut Summary) {
    let series = &r.archive.series;
    let (Some(p), Some(t)) = (series.get("borehole_pressure_pa"), series.get("time")) else {
        return;
    };
    let injecting = series.get("injecting");
    let on = |k: usize| injecting.is_none_or(|c| c[k] > 0.0);
    let Some(first) = (0..p.len()).find(|&k| on(k)) else {
        return;
    };
    let t_inj = t[first];
    s.put(
        "injection_start_time_s",
        Some(t_inj),
        "s",
        "first row with injecting > 0",
    );
    if let Some(k) = (first..p.len())
        .filter(|&k| on(k))
        .max_by(|&a, &b| p[a].total_cmp(&p[b]))
    {
        s.put(
            "breakdown_pressure_pa",
            Some(p[k]),
            "Pa",
            "peak borehole pressure while injecting",
        );
        s.put("breakdown_time_s", Some(t[k]), "s", "");
    }
    let ev = &r.catalog.events;
    if let Some(e) = ev.iter().find(|e| e.kind.is_crack() && e.time >= t_inj) {
        s.put(
            "initiation_pressure_pa",
            series.at_time("borehole_pressure_pa", e.time),
            "Pa",
            "borehole pressure at the first crack after injection began",
        );
        s.put("initiation_time_s", Some(e.time), "s", "");
    }
    for kind in [Kind::Tensile, Kind::Shear] {
        let sel: Vec<&input::Event> = ev
            .iter()
            .filter(|e| e.kind == kind && e.time >= t_inj)
            .collect();
        s.put(
            &format!("injection_cracks_{}", kind.name()),
            Some(sel.len() as f64),
            "1",
            "since injection began",
        );
        s.put(
            &format!("injection_energy_{}_j_per_m", kind.name()),
            Some(sel.iter().map(|e| e.energy).sum()),
            "J/m",
            "since injection began",
        );
    }
    for name in ["initiation_pressure_pa", "breakdown_pressure_pa"] {
        if let Some(&v) = r.archive.results.get(name) {
            s.put(
                &format!("run_{name}"),
                Some(v),
                "Pa",
                "as the run itself recorded it",
            );
        }
    }
    if let Some((k, _, fl)) = r.flows.last() {
        let area: f64 = fl
            .saturation
            .iter()
            .zip(&fl.volume)
            .filter(|(s, _)| **s >= 0.999)
            .map(|(_, v)| v)
            .sum();
        s.put(
            "saturated_area_m2",
            Some(area),
            "m2",
            &format!(
                "apparent volume of saturated domains at frame {k}, borehole included, per metre"
            ),
        );
    }
    if let Some(v) = series
        .get("injected_volume_m2")
        .and_then(|v| v.last().copied())
    {
        s.put(
            "injected_volume_m2",
            Some(v),
            "m2",
            "per metre of thickness, at the end of the record",
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use input::{Event, Series};

    fn archive(series: Series, events: Vec<Event>) -> Archive {
        Archive {
            dir: PathBuf::from("synthetic"),
            events,
            series,
            radius: vec![1e-3],
            group: vec![0],
            frame_step: Vec::new(),
            frame_time: Vec::new(),
            has_interactions: false,
            has_flow: false,
            results: BTreeMap::new(),
            result_texts: BTreeMap::new(),
            attrs: BTreeMap::new(),
            pipeline_yaml: String::new(),
            porosity: 0.2,
            inputs_sha256: BTreeMap::new(),
        }
    }

    #[test]
    fn breakdown_and_initiation_pressure_come_from_the_borehole_pressure_while_injecting() {
        // Pressure rises at 1 MPa/s from injection at t = 2 s to 10 MPa at t = 12 s, then drops.
        let t: Vec<f64> = (0..200).map(|k| 0.1 * k as f64).collect();
        let p: Vec<f64> = t
            .iter()
            .map(|&t| {
                if t < 2.0 {
                    0.0
                } else if t <= 12.0 {
                    1e6 * (t - 2.0)
                } else {
                    2e6
                }
            })
            .collect();
        let inj: Vec<f64> = t
            .iter()
            .map(|&t| if t >= 2.0 { 1.0 } else { 0.0 })
            .collect();
        let series = Series {
            names: vec![
                "step".into(),
                "time".into(),
                "borehole_pressure_pa".into(),
                "injecting".into(),
            ],
            units: vec!["1".into(), "s".into(), "Pa".into(), "1".into()],
            columns: vec![(0..200).map(|k| k as f64).collect(), t, p, inj],
        };
        let crack = |time: f64, kind| Event {
            step: (time * 10.0) as u64,
            time,
            kind,
            x: 0.0,
            y: 0.0,
            energy: 1e-3,
            i: 0,
            j: Some(1),
        };
        // A crack before injection (from confinement) does not count as initiation.
        let events = vec![
            crack(1.0, Kind::Shear),
            crack(9.05, Kind::Tensile),
            crack(12.5, Kind::Tensile),
        ];
        let r = compute(archive(series, events), &AnalyseParams::default()).unwrap();
        let s = &r.summary;
        assert!((s.get("breakdown_pressure_pa").unwrap() - 10e6).abs() < 1.0);
        assert!((s.get("breakdown_time_s").unwrap() - 12.0).abs() < 1e-9);
        assert!((s.get("initiation_pressure_pa").unwrap() - 7.05e6).abs() < 1.0);
        assert_eq!(s.get("injection_cracks_tensile"), Some(2.0));
        assert_eq!(s.get("injection_cracks_shear"), Some(0.0));
        // No borehole pressure in the series: no such measures.
        let r = compute(
            archive(Series::default(), Vec::new()),
            &AnalyseParams::default(),
        )
        .unwrap();
        assert!(r.summary.get("breakdown_pressure_pa").is_none());
    }
}
