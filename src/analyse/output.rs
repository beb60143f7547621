//! Writing the analysis: the Parquet tables (each with units and the provenance of the archive
//! analysed) and the stress grids in `fields.h5`.

use super::input::Kind;
use super::table::Table;
use super::{bvalue, AnalyseError, Results};
use crate::archive::{self, ArchiveError};
use crate::config::BWindow;
use std::collections::BTreeMap;
use std::path::Path;

/// Metadata written with every analysis table.
pub fn provenance(r: &Results) -> BTreeMap<String, String> {
    let a = &r.archive;
    let mut m = BTreeMap::new();
    let attr = |k: &str| a.attrs.get(k).cloned().unwrap_or_default();
    m.insert(
        "analysed_run".into(),
        a.dir
            .file_name()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default(),
    );
    m.insert("archive_schema_version".into(), attr("schema_version"));
    m.insert("archive_dempipe_version".into(), attr("dempipe_version"));
    m.insert("archive_pipeline_sha256".into(), attr("pipeline_sha256"));
    m.insert("archive_config_sha256".into(), attr("config_sha256"));
    m.insert("archive_created_utc".into(), attr("created_utc"));
    m.insert(
        "inputs_sha256".into(),
        serde_json::to_string(&a.inputs_sha256).unwrap_or_default(),
    );
    let settings = format!("{:?}", r.params);
    m.insert(
        "analyse_settings_sha256".into(),
        archive::sha256_hex(settings.as_bytes()),
    );
    m.insert("analyse_settings".into(), settings);
    m.insert("completeness_rule".into(), r.catalog.rule.clone());
    m.insert(
        "magnitude".into(),
        "M = log10(E / (1 J/m)) (thesis eq 3.4); continuous, no binning, so no bin correction in the b-value".into(),
    );
    m
}

pub fn write_tables(r: &Results, out: &Path) -> Result<Vec<String>, AnalyseError> {
    let meta = provenance(r);
    let with = |extra: &[(&str, String)]| {
        let mut m = meta.clone();
        for (k, v) in extra {
            m.insert(k.to_string(), v.clone());
        }
        m
    };
    let cat = &r.catalog;
    let ev = &cat.events;
    let mut files = Vec::new();
    let mut group_of = vec![-1i64; ev.len()];
    for (g, gr) in r.groups.iter().enumerate() {
        for &m in &gr.members {
            group_of[m] = g as i64;
        }
    }
    let phase_name = |t: f64| r.phases.list[r.phases.of(t)].name;
    Table::default()
        .u64("step", "1", ev.iter().map(|e| e.step))
        .f64("time", "s", ev.iter().map(|e| e.time))
        .str("kind", ev.iter().map(|e| e.kind.name()))
        .f64("x", "m", ev.iter().map(|e| e.x))
        .f64("y", "m", ev.iter().map(|e| e.y))
        .f64("energy_j", "J/m", ev.iter().map(|e| e.energy))
        .opt_f64(
            "magnitude",
            "1",
            cat.magnitude.iter().map(|&m| m.is_finite().then_some(m)),
        )
        .bool("complete", cat.complete.iter().copied())
        .str("phase", ev.iter().map(|e| phase_name(e.time)))
        .i64("event_id", "1", group_of.iter().copied())
        .write(&out.join("catalog.parquet"), "catalog", &meta)?;
    files.push("catalog.parquet".into());

    let w = &r.windows;
    let how = match r.params.b_window {
        BWindow::Count { events, step } => format!("{events} complete events advanced by {step}"),
        BWindow::Time { span } => format!(
            "time windows of {} advanced by half their span",
            span.map_or("a tenth of the record".into(), |s| format!("{s:e} s"))
        ),
    };
    let stress_at = |t: f64| {
        r.archive
            .series
            .stress_column()
            .and_then(|(n, _)| r.archive.series.at_time(n, t))
    };
    Table::default()
        .u64("window", "1", w.iter().map(|x| x.index as u64))
        .u64("step_start", "1", w.iter().map(|x| x.step_start))
        .u64("step_end", "1", w.iter().map(|x| x.step_end))
        .f64("time_start", "s", w.iter().map(|x| x.time_start))
        .f64("time_end", "s", w.iter().map(|x| x.time_end))
        .u64("n", "1", w.iter().map(|x| x.n as u64))
        .opt_f64("b", "1", w.iter().map(|x| x.value.map(|v| v.b)))
        .opt_f64("se_aki", "1", w.iter().map(|x| x.value.map(|v| v.se_aki)))
        .opt_f64(
            "se_shi_bolt",
            "1",
            w.iter().map(|x| x.value.map(|v| v.se_shi_bolt)),
        )
        .f64("mc", "1", w.iter().map(|_| cat.mc))
        .opt_f64("stress_pa", "Pa", w.iter().map(|x| stress_at(x.time_end)))
        .str("phase", w.iter().map(|x| phase_name(x.time_end)))
        .write(
            &out.join("bvalue_windows.parquet"),
            "bvalue_windows",
            &with(&[("windows", how)]),
        )?;
    files.push("bvalue_windows.parquet".into());

    let ph = &r.phases.list;
    let in_phase = |p: usize, f: &dyn Fn(usize) -> bool| -> Vec<usize> {
        (0..ev.len())
            .filter(|&k| r.phases.of(ev[k].time) == p && f(k))
            .collect()
    };
    let count = |p: usize, kind: Kind| in_phase(p, &|k| ev[k].kind == kind).len() as u64;
    let esum = |p: usize, kind: Kind| -> f64 {
        in_phase(p, &|k| ev[k].kind == kind)
            .iter()
            .map(|&k| ev[k].energy)
            .sum()
    };
    let steps_at = |t: f64| -> u64 {
        r.archive
            .series
            .at_time("step", t)
            .map_or(0, |s| s.round() as u64)
    };
    let pb = &r.phase_b;
    Table::default()
        .str("phase", ph.iter().map(|p| p.name))
        .f64("time_start", "s", ph.iter().map(|p| p.time_start))
        .f64("time_end", "s", ph.iter().map(|p| p.time_end))
        .u64("step_start", "1", ph.iter().map(|p| steps_at(p.time_start)))
        .u64("step_end", "1", ph.iter().map(|p| steps_at(p.time_end)))
        .u64(
            "tensile",
            "1",
            (0..ph.len()).map(|p| count(p, Kind::Tensile)),
        )
        .u64("shear", "1", (0..ph.len()).map(|p| count(p, Kind::Shear)))
        .u64("slip", "1", (0..ph.len()).map(|p| count(p, Kind::Slip)))
        .u64(
            "complete",
            "1",
            (0..ph.len()).map(|p| in_phase(p, &|k| cat.complete[k]).len() as u64),
        )
        .f64(
            "energy_tensile_j",
            "J/m",
            (0..ph.len()).map(|p| esum(p, Kind::Tensile)),
        )
        .f64(
            "energy_shear_j",
            "J/m",
            (0..ph.len()).map(|p| esum(p, Kind::Shear)),
        )
        .f64(
            "energy_slip_j",
            "J/m",
            (0..ph.len()).map(|p| esum(p, Kind::Slip)),
        )
        .opt_f64("b", "1", pb.iter().map(|b| b.map(|v| v.b)))
        .opt_f64("se_aki", "1", pb.iter().map(|b| b.map(|v| v.se_aki)))
        .opt_f64(
            "se_shi_bolt",
            "1",
            pb.iter().map(|b| b.map(|v| v.se_shi_bolt)),
        )
        .u64("b_n", "1", pb.iter().map(|b| b.map_or(0, |v| v.n as u64)))
        .f64("mc", "1", ph.iter().map(|_| cat.mc))
        .opt_f64(
            "stress_start_pa",
            "Pa",
            ph.iter().map(|p| stress_at(p.time_start)),
        )
        .opt_f64(
            "stress_end_pa",
            "Pa",
            ph.iter().map(|p| stress_at(p.time_end)),
        )
        .write(
            &out.join("phases.parquet"),
            "phases",
            &with(&[("phase_rule", r.phases.rule.clone())]),
        )?;
    files.push("phases.parquet".into());

    // Cumulative frequency-magnitude table, all complete events and per phase.
    let (mut fp, mut fm, mut fn_) = (Vec::new(), Vec::new(), Vec::new());
    let mut sets: Vec<(&str, Option<usize>)> = vec![("all", None)];
    for (p, x) in ph.iter().enumerate() {
        sets.push((x.name, Some(p)));
    }
    for (name, p) in sets {
        let mags: Vec<f64> = (0..ev.len())
            .filter(|&k| cat.complete[k] && p.is_none_or(|p| r.phases.of(ev[k].time) == p))
            .map(|k| cat.magnitude[k])
            .collect();
        for (m, c) in bvalue::cumulative(&mags, 0.1) {
            fp.push(name);
            fm.push(m);
            fn_.push(c);
        }
    }
    Table::default()
        .str("phase", fp)
        .f64("magnitude", "1", fm)
        .u64("cumulative_count", "1", fn_)
        .write(
            &out.join("frequency_magnitude.parquet"),
            "frequency_magnitude",
            &with(&[(
                "table",
                "N(M >= magnitude) of complete events on a 0.1 grid".into(),
            )]),
        )?;
    files.push("frequency_magnitude.parquet".into());

    let g = &r.groups;
    let grouping = format!(
        "cracks within {:e} m of a member of an open event, and within {:e} s of its latest member (distance / wave speed {:.1} m/s: {}), join it; energies add; slips grouped: {}",
        r.group_distance, r.group_window, r.wave_speed, r.wave_speed_source, r.params.group_slips
    );
    Table::default()
        .u64("event_id", "1", 0..g.len() as u64)
        .u64("step_start", "1", g.iter().map(|x| x.step_start))
        .u64("step_end", "1", g.iter().map(|x| x.step_end))
        .f64("time_start", "s", g.iter().map(|x| x.time_start))
        .f64("time_end", "s", g.iter().map(|x| x.time_end))
        .f64("x", "m", g.iter().map(|x| x.x))
        .f64("y", "m", g.iter().map(|x| x.y))
        .f64("energy_j", "J/m", g.iter().map(|x| x.energy))
        .opt_f64(
            "magnitude",
            "1",
            g.iter().map(|x| (x.energy > 0.0).then(|| x.energy.log10())),
        )
        .u64("cracks", "1", g.iter().map(|x| x.size()))
        .u64("tensile", "1", g.iter().map(|x| x.tensile))
        .u64("shear", "1", g.iter().map(|x| x.shear))
        .u64("slip", "1", g.iter().map(|x| x.slip))
        .str("kind", g.iter().map(|x| x.kind(ev).name()))
        .str("phase", g.iter().map(|x| phase_name(x.time_start)))
        .i64("cluster", "1", r.group_cluster.iter().copied())
        .write(
            &out.join("events_grouped.parquet"),
            "events_grouped",
            &with(&[("grouping", grouping)]),
        )?;
    files.push("events_grouped.parquet".into());

    let nclusters = r.group_cluster.iter().copied().max().map_or(0, |m| m + 1) as usize;
    // Per cluster: events, centroid x, y, rms radius, energy, first and last time, cracks.
    type Row = (u64, f64, f64, f64, f64, f64, f64, u64);
    let mut rows: Vec<Row> = Vec::new();
    for c in 0..nclusters {
        let mem: Vec<usize> = (0..g.len())
            .filter(|&k| r.group_cluster[k] == c as i64)
            .collect();
        let n = mem.len() as f64;
        let cx = mem.iter().map(|&k| g[k].x).sum::<f64>() / n;
        let cy = mem.iter().map(|&k| g[k].y).sum::<f64>() / n;
        let rms = (mem
            .iter()
            .map(|&k| (g[k].x - cx).powi(2) + (g[k].y - cy).powi(2))
            .sum::<f64>()
            / n)
            .sqrt();
        let e: f64 = mem.iter().map(|&k| g[k].energy).sum();
        let t0 = mem
            .iter()
            .map(|&k| g[k].time_start)
            .fold(f64::INFINITY, f64::min);
        let t1 = mem
            .iter()
            .map(|&k| g[k].time_end)
            .fold(f64::NEG_INFINITY, f64::max);
        let cracks: u64 = mem.iter().map(|&k| g[k].size()).sum();
        rows.push((mem.len() as u64, cx, cy, rms, e, t0, t1, cracks));
    }
    let noise = r.group_cluster.iter().filter(|&&c| c < 0).count();
    Table::default()
        .u64("cluster", "1", 0..rows.len() as u64)
        .u64("events", "1", rows.iter().map(|x| x.0))
        .u64("cracks", "1", rows.iter().map(|x| x.7))
        .f64("x", "m", rows.iter().map(|x| x.1))
        .f64("y", "m", rows.iter().map(|x| x.2))
        .f64("rms_radius_m", "m", rows.iter().map(|x| x.3))
        .f64("energy_j", "J/m", rows.iter().map(|x| x.4))
        .f64("time_start", "s", rows.iter().map(|x| x.5))
        .f64("time_end", "s", rows.iter().map(|x| x.6))
        .write(
            &out.join("clusters.parquet"),
            "clusters",
            &with(&[(
                "dbscan",
                format!(
                    "DBSCAN over grouped-event hypocentres: eps = {:e} m, min_points = {} (the point itself included); {noise} events are noise",
                    r.dbscan_eps, r.params.dbscan_min_points
                ),
            )]),
        )?;
    files.push("clusters.parquet".into());

    let corr = r
        .correlation
        .as_ref()
        .map(|c| c.0.clone())
        .unwrap_or_default();
    Table::default()
        .f64("r_m", "m", corr.iter().map(|c| c.0))
        .f64("c_r", "1", corr.iter().map(|c| c.1))
        .write(
            &out.join("correlation.parquet"),
            "correlation",
            &with(&[(
                "correlation_dimension",
                r.correlation
                    .as_ref()
                    .map_or("not computed (fewer than 10 hypocentres)".into(), |c| {
                        format!("{:.4}", c.1)
                    }),
            )]),
        )?;
    files.push("correlation.parquet".into());

    let s = &r.summary.values;
    Table::default()
        .str("name", s.keys())
        .opt_f64("value", "see units", s.values().map(|v| v.0))
        .str("units", s.values().map(|v| v.1.as_str()))
        .str("note", s.values().map(|v| v.2.as_str()))
        .write(
            &out.join("summary.parquet"),
            "summary",
            &with(&[("phase_rule", r.phases.rule.clone())]),
        )?;
    files.push("summary.parquet".into());
    Ok(files)
}

/// Stress grids in `analysis/fields.h5`: one group per frame.
pub fn write_fields(r: &Results, out: &Path) -> Result<Vec<String>, AnalyseError> {
    if r.fields.is_empty() {
        return Ok(Vec::new());
    }
    use crate::archive::h5::{num_attr, str_attr};
    let path = out.join("fields.h5");
    archive::write_atomic(&path, |tmp| {
        let e = ArchiveError::h5(&path);
        let f = hdf5::File::create(tmp).map_err(&e)?;
        let meta = provenance(r);
        str_attr(&f, "schema", "dempipe.analysis.fields").map_err(&e)?;
        str_attr(&f, "schema_version", archive::SCHEMA_VERSION).map_err(&e)?;
        for (k, v) in &meta {
            str_attr(&f, k, v).map_err(&e)?;
        }
        str_attr(&f, "stress_method", r.params.stress_method.name()).map_err(&e)?;
        num_attr(&f, "idw_radius_m", r.params.idw_radius * r.archive.rmax()).map_err(&e)?;
        num_attr(&f, "idw_power", r.params.idw_power).map_err(&e)?;
        num_attr(&f, "porosity", r.archive.porosity).map_err(&e)?;
        str_attr(&f, "sign", "compression positive").map_err(&e)?;
        for ff in &r.fields {
            let g = f
                .create_group(&format!("frame_{:05}", ff.frame))
                .map_err(&e)?;
            num_attr(&g, "frame", ff.frame as u64).map_err(&e)?;
            num_attr(&g, "step", ff.step).map_err(&e)?;
            num_attr(&g, "time", ff.time).map_err(&e)?;
            str_attr(&g, "why", &ff.why).map_err(&e)?;
            let fl = &ff.field;
            num_attr(&g, "x0", fl.x0).map_err(&e)?;
            num_attr(&g, "y0", fl.y0).map_err(&e)?;
            num_attr(&g, "spacing", fl.spacing).map_err(&e)?;
            let [s1, s3, th, tm] = fl.principal();
            let grids: [(&str, &Vec<f64>, &str, &str); 7] = [
                ("sigma_xx", &fl.xx, "Pa", "Normal stress along x"),
                ("sigma_yy", &fl.yy, "Pa", "Normal stress along y"),
                ("tau_xy", &fl.xy, "Pa", "Shear stress"),
                ("sigma_1", &s1, "Pa", "Major principal stress"),
                ("sigma_3", &s3, "Pa", "Minor principal stress"),
                (
                    "theta_1",
                    &th,
                    "rad",
                    "Direction of sigma_1 from the x axis",
                ),
                (
                    "tau_max",
                    &tm,
                    "Pa",
                    "Maximum shear stress (sigma_1 - sigma_3)/2",
                ),
            ];
            for (name, v, units, desc) in grids {
                let a =
                    ndarray::Array2::from_shape_vec((fl.ny, fl.nx), v.clone()).expect("grid shape");
                let ds = g
                    .new_dataset_builder()
                    .with_data(&a)
                    .create(name)
                    .map_err(&e)?;
                str_attr(&ds, "units", units).map_err(&e)?;
                str_attr(&ds, "description", desc).map_err(&e)?;
            }
        }
        f.flush().map_err(&e)?;
        Ok(())
    })?;
    Ok(vec!["fields.h5".into()])
}

/// Settings and rules of the pattern, as file metadata.
fn pattern_meta(r: &Results, h: &super::fracture::Hydrofrac) -> BTreeMap<String, String> {
    let mut m = provenance(r);
    let rules: Vec<String> = h
        .rules
        .iter()
        .map(|x| format!("{}{}", x.text, if x.fires { " [fires]" } else { "" }))
        .collect();
    m.insert("rules".into(), rules.join("\n"));
    m.insert(
        "curve_shape".into(),
        h.curve().map_or("none", |c| c.shape.name()).into(),
    );
    m.insert(
        "casing".into(),
        format!(
            "group 5 ring at the injection-start frame {}: centre ({:e}, {:e}) m, outer radius {:e} m, inner {:e} m; slit mouth at centre + (outer radius, 0)",
            h.reference_frame,
            h.casing.centre[0],
            h.casing.centre[1],
            h.casing.outer,
            h.casing.inner
        ),
    );
    m
}

/// `local_strain.parquet` (thesis figs 4.10-4.11): one row per frame and region.
pub fn write_local_strain(r: &Results, out: &Path) -> Result<Vec<String>, AnalyseError> {
    let Some(ls) = &r.local else {
        return Ok(Vec::new());
    };
    let mut m = provenance(r);
    m.insert(
        "measure".into(),
        "thesis 4.4.3: the bounding box of the particle centres at frame 0 split into 3 x 3 regions, numbered 1-9 row by row from the top left; in each a four-particle gauge at 90% of the region's width and height (eqs 2.26-2.27, as the specimen's); strains against frame 0, compression positive; the axial stress is the series' at the frame's time".into(),
    );
    let regions: Vec<String> = ls
        .regions
        .iter()
        .map(|g| {
            format!(
                "{{\"region\":{},\"bounds_m\":[{:e},{:e},{:e},{:e}],\"particles\":[{},{},{},{}]}}",
                g.number,
                g.bounds[0],
                g.bounds[1],
                g.bounds[2],
                g.bounds[3],
                g.particles[0],
                g.particles[1],
                g.particles[2],
                g.particles[3]
            )
        })
        .collect();
    m.insert("regions".into(), format!("[{}]", regions.join(",")));
    let n = ls.regions.len();
    let rows = || (0..ls.frame.len()).flat_map(move |f| (0..n).map(move |g| (f, g)));
    Table::default()
        .u64("frame", "1", rows().map(|(f, _)| ls.frame[f] as u64))
        .u64("step", "1", rows().map(|(f, _)| ls.step[f]))
        .f64("time", "s", rows().map(|(f, _)| ls.time[f]))
        .u64(
            "region",
            "1",
            rows().map(|(_, g)| u64::from(ls.regions[g].number)),
        )
        .f64("axial_stress_pa", "Pa", rows().map(|(f, _)| ls.stress[f]))
        .f64(
            "local_axial_strain",
            "1",
            rows().map(|(f, g)| ls.axial[f][g]),
        )
        .f64(
            "local_radial_strain",
            "1",
            rows().map(|(f, g)| ls.radial[f][g]),
        )
        .write(&out.join("local_strain.parquet"), "local_strain", &m)?;
    Ok(vec!["local_strain.parquet".into()])
}

/// `pattern.parquet` (one row), `fracture_width.parquet`, `slit_profile.parquet`,
/// `invaded_area.parquet` and the `/pattern` group of `analysis.h5`.
pub fn write_hydrofrac(r: &Results, out: &Path) -> Result<Vec<String>, AnalyseError> {
    let Some(h) = &r.hydrofrac else {
        return Ok(Vec::new());
    };
    let meta = pattern_meta(r, h);
    let mut files = Vec::new();
    let mut t = Table::default()
        .str("pattern", [h.pattern()])
        .str("rule", [h.rule.name])
        .str("rule_text", [h.rule.text.as_str()]);
    let cols = h.columns();
    for (name, units, v) in &cols {
        t = t.opt_f64(name, units, [v.is_finite().then_some(*v)]);
    }
    t.write(&out.join("pattern.parquet"), "pattern", &meta)?;
    files.push("pattern.parquet".into());

    let w = &h.widths;
    Table::default()
        .u64("frame", "1", w.iter().map(|x| x.frame as u64))
        .u64("step", "1", w.iter().map(|x| x.step))
        .f64("time", "s", w.iter().map(|x| x.time))
        .f64("point", "m", w.iter().map(|x| x.point))
        .u64("i", "1", w.iter().map(|x| x.i as u64))
        .u64("j", "1", w.iter().map(|x| x.j as u64))
        .f64("width_m", "m", w.iter().map(|x| x.width))
        .write(
            &out.join("fracture_width.parquet"),
            "fracture_width",
            &{
                let mut m = meta.clone();
                m.insert(
                    "measure".into(),
                    format!(
                        "thesis fig 6.33: centre distance minus radii of the sand particles nearest each point (slit mouth + (point, 0)) above and below the slit axis, chosen at frame {}",
                        h.reference_frame
                    ),
                );
                m
            },
        )?;
    files.push("fracture_width.parquet".into());

    if let Some(p) = &h.profile {
        let mut m = meta.clone();
        m.insert(
            "frame".into(),
            format!(
                "frame {} (step {}, time {:e} s, borehole pressure {:e} Pa): {}",
                p.frame, p.step, p.time, p.borehole_pressure, p.why
            ),
        );
        m.insert(
            "measure".into(),
            "thesis fig 6.37: pressure of the domains whose centroid lies on the +x side of the slit mouth within the band about the slit axis, against x - slit mouth x".into(),
        );
        Table::default()
            .f64("distance_m", "m", p.rows.iter().map(|x| x.0))
            .f64("pressure_pa", "Pa", p.rows.iter().map(|x| x.1))
            .write(&out.join("slit_profile.parquet"), "slit_profile", &m)?;
        files.push("slit_profile.parquet".into());
    }
    if !h.invaded_series.is_empty() {
        let v = &h.invaded_series;
        let mut m = meta.clone();
        m.insert(
            "measure".into(),
            format!(
                "apparent area of domains with saturation >= 0.999 and pressure >= {:e} Pa outside the borehole, per metre",
                h.invaded_threshold
            ),
        );
        Table::default()
            .u64("frame", "1", v.iter().map(|x| x.frame as u64))
            .u64("step", "1", v.iter().map(|x| x.step))
            .f64("time", "s", v.iter().map(|x| x.time))
            .f64("area_m2", "m2", v.iter().map(|x| x.area))
            .write(&out.join("invaded_area.parquet"), "invaded_area", &m)?;
        files.push("invaded_area.parquet".into());
    }

    use crate::archive::h5::{num_attr, str_attr};
    let path = out.join("analysis.h5");
    archive::write_atomic(&path, |tmp| {
        let e = ArchiveError::h5(&path);
        let f = hdf5::File::create(tmp).map_err(&e)?;
        str_attr(&f, "schema", "dempipe.analysis").map_err(&e)?;
        str_attr(&f, "schema_version", archive::SCHEMA_VERSION).map_err(&e)?;
        str_attr(&f, "dempipe_version", archive::DEMPIPE_VERSION).map_err(&e)?;
        for (k, v) in &provenance(r) {
            str_attr(&f, k, v).map_err(&e)?;
        }
        let g = f.create_group("pattern").map_err(&e)?;
        str_attr(&g, "pattern", h.pattern()).map_err(&e)?;
        str_attr(&g, "rule", h.rule.name).map_err(&e)?;
        str_attr(&g, "rule_text", &h.rule.text).map_err(&e)?;
        for k in ["rules", "curve_shape", "casing"] {
            str_attr(&g, k, &meta[k]).map_err(&e)?;
        }
        let mut units = BTreeMap::new();
        for (name, u, v) in &cols {
            num_attr(&g, name, *v).map_err(&e)?;
            units.insert(name.to_string(), u.to_string());
        }
        str_attr(
            &g,
            "units",
            &serde_json::to_string(&units).unwrap_or_default(),
        )
        .map_err(&e)?;
        f.flush().map_err(&e)?;
        Ok(())
    })?;
    files.push("analysis.h5".into());
    Ok(files)
}
