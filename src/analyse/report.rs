//! `analysis/report.md`: what was analysed (provenance), the rules and settings used, the key
//! numbers beside the thesis's, and links to every table and figure.

use super::{AnalyseError, Results};
use crate::archive::{self, ArchiveError};
use std::fmt::Write;
use std::path::Path;

fn num(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

pub fn write(r: &Results, out: &Path, files: &[String]) -> Result<String, AnalyseError> {
    let a = &r.archive;
    let s = &r.summary;
    let attr = |k: &str| a.attrs.get(k).cloned().unwrap_or_default();
    let mut t = String::new();
    let run = a
        .dir
        .file_name()
        .map(|x| x.to_string_lossy().to_string())
        .unwrap_or_default();
    let _ = writeln!(t, "# Analysis of `{run}`\n");
    let _ = writeln!(t, "## Archive analysed\n");
    let _ = writeln!(
        t,
        "- schema version {}, written by dempipe {} at {}",
        attr("schema_version"),
        attr("dempipe_version"),
        attr("created_utc")
    );
    let _ = writeln!(t, "- pipeline SHA-256 `{}`", attr("pipeline_sha256"));
    for (k, v) in &a.inputs_sha256 {
        let what = if k.ends_with("calibrate.h5") {
            "material from the calibration "
        } else {
            ""
        };
        let _ = writeln!(t, "- {what}`{k}` SHA-256 `{v}`");
    }
    let _ = writeln!(
        t,
        "- analysed by dempipe {}; settings SHA-256 `{}`\n",
        archive::DEMPIPE_VERSION,
        archive::sha256_hex(format!("{:?}", r.params).as_bytes())
    );

    let _ = writeln!(t, "## AE catalog and b-value\n");
    let _ = writeln!(
        t,
        "{} events: {} tensile, {} shear, {} slip. Completeness: {}. Magnitudes M = log10 E are continuous (no bins), so the Aki-Utsu estimator b = log10(e) / (mean M - Mc) (eq 3.5) takes no bin correction; Mc is the same for every subset.\n",
        num(s.get("events"), 0),
        num(s.get("events_tensile"), 0),
        num(s.get("events_shear"), 0),
        num(s.get("events_slip"), 0),
        r.catalog.rule
    );
    let _ = writeln!(
        t,
        "All complete events: b = {} +- {} (Aki 1965; Shi and Bolt 1982: +- {}).\n",
        num(s.get("b_value"), 3),
        num(s.get("b_value_se_aki"), 3),
        num(s.get("b_value_se_shi_bolt"), 3)
    );
    let _ = writeln!(t, "## Loading phases\n\nRule: {}.\n", r.phases.rule);
    let _ = writeln!(
        t,
        "| phase | starts at [s] | events | slip share | b | s.e. (Aki) | thesis b |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|");
    for p in &r.phases.list {
        let n = p.name.to_lowercase();
        let thesis = match p.name {
            "I" => "1.01",
            "III" => "0.59",
            _ => "-",
        };
        let _ = writeln!(
            t,
            "| {} | {:.6e} | {} | {} | {} | {} | {thesis} |",
            p.name,
            p.time_start,
            num(s.get(&format!("phase_{n}_events")), 0),
            num(s.get(&format!("phase_{n}_slip_share")), 3),
            num(s.get(&format!("phase_{n}_b_value")), 3),
            num(s.get(&format!("phase_{n}_b_value_se_aki")), 3),
        );
    }
    let _ = writeln!(
        t,
        "\nTensile share of cracks before phase III: {} (thesis: about 0.72). Mean crack energy: tensile {} J/m, shear {} J/m.\n",
        num(s.get("tensile_share_of_cracks_before_phase_iii"), 3),
        s.get("mean_energy_tensile_j_per_m")
            .map_or("-".into(), |v| format!("{v:.3e}")),
        s.get("mean_energy_shear_j_per_m")
            .map_or("-".into(), |v| format!("{v:.3e}")),
    );
    if let Some(ls) = &r.local {
        let _ = writeln!(t, "## Local strains (thesis figs 4.10-4.11)\n");
        let _ = writeln!(
            t,
            "{} frames of nine regions' four-particle gauges in `local_strain.parquet` (regions 1-9 row by row from the top left).{}\n",
            ls.frame.len(),
            match ls.most_localized() {
                Some((g, d)) => format!(
                    " From the peak of stress to the last frame the local axial strain grew most in region {g}, by {d:.3e}."
                ),
                None => String::new(),
            }
        );
    }
    let _ = writeln!(t, "## Clustering\n");
    let _ = writeln!(
        t,
        "- {} grouped AE events: cracks within {:.3e} m and {:.3e} s (wave speed {:.0} m/s: {}).",
        r.groups.len(),
        r.group_distance,
        r.group_window,
        r.wave_speed,
        r.wave_speed_source
    );
    let _ = writeln!(
        t,
        "- {} DBSCAN clusters of their hypocentres (eps {:.3e} m, min points {}).",
        num(s.get("clusters"), 0),
        r.dbscan_eps,
        r.params.dbscan_min_points
    );
    let _ = writeln!(
        t,
        "- Correlation dimension {} over r in [{:.3e}, {:.3e}] m.\n",
        num(s.get("correlation_dimension"), 3),
        r.correlation_range.0,
        r.correlation_range.1
    );
    if !r.fields.is_empty() {
        let _ = writeln!(t, "## Stress fields\n");
        let _ = writeln!(
            t,
            "Per-particle stress by the `{}` method, IDW (eq A.10) within {:.3e} m (= {} rmax), power {}, grid spacing {:.3e} m; compression positive. Grids in `fields.h5`.\n",
            r.params.stress_method.name(),
            r.params.idw_radius * a.rmax(),
            r.params.idw_radius,
            r.params.idw_power,
            r.fields[0].field.spacing
        );
        for f in &r.fields {
            let _ = writeln!(
                t,
                "- frame {} (step {}, {}): ![stress map](stress_map_frame_{:05}.png)",
                f.frame, f.step, f.why, f.frame
            );
        }
        let _ = writeln!(t);
    }
    if s.get("breakdown_pressure_pa").is_some() {
        let _ = writeln!(t, "## Hydraulic fracturing\n");
        let _ = writeln!(
            t,
            "- initiation pressure {} MPa at {} s (borehole pressure at the first crack)",
            num(s.get("initiation_pressure_pa").map(|v| v / 1e6), 3),
            num(s.get("initiation_time_s"), 6)
        );
        let _ = writeln!(
            t,
            "- breakdown pressure {} MPa at {} s (peak borehole pressure while injecting)",
            num(s.get("breakdown_pressure_pa").map(|v| v / 1e6), 3),
            num(s.get("breakdown_time_s"), 6)
        );
        let _ = writeln!(
            t,
            "- the run's own: initiation {} MPa, breakdown {} MPa",
            num(s.get("run_initiation_pressure_pa").map(|v| v / 1e6), 3),
            num(s.get("run_breakdown_pressure_pa").map(|v| v / 1e6), 3)
        );
        let _ = writeln!(
            t,
            "- cracks since injection began: {} tensile, {} shear; saturated area {} m2 per metre\n",
            num(s.get("injection_cracks_tensile"), 0),
            num(s.get("injection_cracks_shear"), 0),
            s.get("saturated_area_m2").map_or("-".into(), |v| format!("{v:.3e}"))
        );
    }
    if let Some(h) = &r.hydrofrac {
        let n = h.net();
        let _ = writeln!(t, "## Fracture pattern\n");
        let _ = writeln!(
            t,
            "**{}** by rule {}: {}. Pressure-time curve: {}. ![pattern](pattern.png)\n",
            h.pattern(),
            h.rule.name,
            h.rule.text,
            h.curve().map_or("none", |c| c.shape.name())
        );
        let _ = writeln!(
            t,
            "- {} cracks at distinct bonds, {} connected to the slit (link distance {:.3e} m): length {:.3e} m ({:.2} casing radii), aspect {:.2}, orientation {:.1} deg from +x, {} tips, {} branch points",
            h.cracks.len(),
            n.connected.len(),
            h.link_distance,
            n.length,
            n.length / h.casing.outer,
            n.aspect,
            n.orientation_deg,
            n.tips,
            n.branches
        );
        let _ = writeln!(
            t,
            "- porosity in front of the slit {:.3} -> {:.3}; invaded area {} m2 per metre",
            h.porosity_first,
            h.porosity_last,
            h.invaded.map_or("-".into(), |i| format!("{:.3e}", i.area))
        );
        if let Some(p) = &h.profile {
            let _ = writeln!(
                t,
                "- slit-axis pressure profile at frame {} ({}): `slit_profile.parquet`",
                p.frame, p.why
            );
        }
        let _ = writeln!(t, "\nRules, in order (the first that fires decides):\n");
        for x in &h.rules {
            let _ = writeln!(t, "- {}{}", x.text, if x.fires { " (fires)" } else { "" });
        }
        let _ = writeln!(t);
    }
    if !r.notes.is_empty() {
        let _ = writeln!(t, "## Notes\n");
        for n in &r.notes {
            let _ = writeln!(t, "- {n}");
        }
        let _ = writeln!(t);
    }
    let _ = writeln!(t, "## Files\n");
    for f in files {
        if f.ends_with(".png") {
            let _ = writeln!(t, "- [{f}]({f})\n\n  ![{f}]({f})");
        } else {
            let _ = writeln!(t, "- [{f}]({f})");
        }
    }
    let path = out.join("report.md");
    archive::write_atomic(&path, |tmp| {
        std::fs::write(tmp, &t).map_err(ArchiveError::io(&path))
    })?;
    Ok("report.md".into())
}
