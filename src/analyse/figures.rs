//! Figures of the analysis, each as PNG and SVG (plotters): stress-strain with AE counts (thesis
//! figs 3.3-3.4), crack and slip maps with circle size by magnitude (figs 3.5-3.6, 3.11),
//! frequency-magnitude per phase with the b-value record (fig 3.7), stress maps (figs 3.8, 5.14,
//! 6.17) and pressure-time when the run recorded a borehole pressure.
//!
//! Text needs a TrueType font, read at run time from `DEMPIPE_FONT` when set, else from the usual
//! system places (DejaVu or Liberation); without one the figures are skipped and the report says
//! so.

use super::input::Kind;
use super::Results;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

type Fallible = Result<(), Box<dyn std::error::Error>>;

const FONTS: [&str; 4] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
];

pub(crate) fn font_ready() -> bool {
    static READY: OnceLock<bool> = OnceLock::new();
    *READY.get_or_init(|| {
        let chosen = std::env::var("DEMPIPE_FONT").ok();
        for p in chosen.iter().map(|s| s.as_str()).chain(FONTS) {
            if let Ok(bytes) = std::fs::read(p) {
                // Registered once for the whole process, so leaking it is the intended lifetime.
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return true;
                }
            }
        }
        false
    })
}

const TENSILE: RGBColor = RGBColor(200, 30, 30);
const SHEAR: RGBColor = RGBColor(30, 60, 200);
const SLIP: RGBColor = RGBColor(120, 120, 120);

fn kind_colour(k: Kind) -> RGBColor {
    match k {
        Kind::Tensile => TENSILE,
        Kind::Shear => SHEAR,
        Kind::Slip => SLIP,
    }
}

/// Draw one figure into `name.png` and `name.svg` (each written to a temporary name, then
/// renamed into place).
macro_rules! both {
    ($out:expr, $files:expr, $name:expr, $size:expr, $draw:expr) => {{
        let png = $out.join(format!("{}.png", $name));
        let tmp = $out.join(format!(".{}.tmp.png", $name));
        {
            let root = BitMapBackend::new(&tmp, $size).into_drawing_area();
            root.fill(&WHITE)?;
            $draw(&root)?;
            root.present()?;
        }
        std::fs::rename(&tmp, &png)?;
        let svg = $out.join(format!("{}.svg", $name));
        let tmp = $out.join(format!(".{}.tmp.svg", $name));
        {
            let root = SVGBackend::new(&tmp, $size).into_drawing_area();
            root.fill(&WHITE)?;
            $draw(&root)?;
            root.present()?;
        }
        std::fs::rename(&tmp, &svg)?;
        $files.push(format!("{}.png", $name));
        $files.push(format!("{}.svg", $name));
    }};
}

/// Draw every figure the data allow; returns the file names written.
pub fn draw_all(r: &Results, out: &Path) -> Result<Vec<String>, String> {
    if !font_ready() {
        return Err("no TrueType font found (install fonts-dejavu-core)".into());
    }
    let mut files = Vec::new();
    draw_inner(r, out, &mut files).map_err(|e| e.to_string())?;
    Ok(files)
}

fn draw_inner(r: &Results, out: &Path, files: &mut Vec<String>) -> Fallible {
    let s = &r.archive.series;
    if let Some((stress_name, _)) = s.stress_column() {
        let xname = if s.get("axial_strain").is_some() {
            "axial_strain"
        } else {
            "time"
        };
        both!(out, files, "stress_strain_ae", (1000, 800), |root| {
            stress_strain(root, r, stress_name, xname)
        });
    }
    if s.get("axial_stress_pa").is_some() && s.get("radial_strain").is_some() {
        both!(out, files, "complete_stress_strain", (1000, 700), |root| {
            complete_curve(root, r)
        });
    }
    if let Some(ls) = &r.local {
        both!(out, files, "local_strain", (1000, 700), |root| {
            local_strain(root, r, ls)
        });
    }
    both!(out, files, "crack_map", (1200, 700), |root| {
        event_map(root, r, true)
    });
    both!(out, files, "slip_map", (1200, 700), |root| {
        event_map(root, r, false)
    });
    both!(out, files, "b_value", (1200, 500), |root| {
        b_value(root, r)
    });
    for ff in &r.fields {
        let name = format!("stress_map_frame_{:05}", ff.frame);
        both!(out, files, name, (1200, 700), |root| stress_map(root, ff));
    }
    for (k, step, fl) in &r.flows {
        let name = format!("pressure_map_frame_{k:05}");
        both!(out, files, name, (800, 800), |root| pressure_map(
            root, *step, fl
        ));
    }
    if s.get("borehole_pressure_pa").is_some() {
        both!(out, files, "pressure_time", (1000, 500), |root| {
            pressure_time(root, r)
        });
    }
    if let Some(h) = &r.hydrofrac {
        both!(out, files, "pattern", (1400, 700), |root| pattern_figure(
            root, h
        ));
        if !h.widths.is_empty() {
            both!(out, files, "fracture_width", (1000, 700), |root| {
                width_figure(root, h)
            });
        }
        if let Some(p) = &h.profile {
            both!(out, files, "slit_profile", (900, 500), |root| {
                profile_figure(root, p)
            });
        }
    }
    Ok(())
}

/// Thesis figs 6.20 and 6.29: cracks (the slit's fracture in red, others black) and slips
/// (green) over the pore pressure of the saturated domains at the last flow frame, the casing;
/// beside it the
/// pressure-time curve with its peak and kink.
fn pattern_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    h: &super::fracture::Hydrofrac,
) -> Fallible
where
    DB::ErrorType: 'static,
{
    let (left, right) = root.split_horizontally(760);
    let c = h.casing;
    let mut xs: Vec<f64> = vec![c.centre[0] - 2.0 * c.outer, c.centre[0] + 2.0 * c.outer];
    let mut ys: Vec<f64> = vec![c.centre[1] - 2.0 * c.outer, c.centre[1] + 2.0 * c.outer];
    for p in &h.cracks {
        xs.push(p[0]);
        ys.push(p[1]);
    }
    if let Some((_, _, fl)) = &h.last_flow {
        for p in fl.centroid.iter().filter(|p| p[0].is_finite()) {
            xs.push(p[0]);
            ys.push(p[1]);
        }
    }
    let (x0, x1) = range(xs.into_iter());
    let (y0, y1) = range(ys.into_iter());
    // Equal scales: widen the shorter side about its middle.
    let half = 0.5 * (x1 - x0).max(y1 - y0) * 1.02;
    let (mx, my) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (hi_p, step) = match &h.last_flow {
        Some((_, step, fl)) => (fl.pressure.iter().copied().fold(0.0, f64::max), *step),
        None => (0.0, 0),
    };
    let mut ch = ChartBuilder::on(&left)
        .caption(
            format!(
                "{} ({}): cracks (slit's fracture red, others black), slips (green), pore pressure 0 (blue) .. {:.2} MPa (red), step {step}",
                h.pattern(),
                h.rule.name,
                hi_p / 1e6
            ),
            ("sans-serif", 15),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(mx - half..mx + half, my - half..my + half)?;
    ch.configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .disable_mesh()
        .draw()?;
    if let Some((_, _, fl)) = &h.last_flow {
        ch.draw_series(
            (0..fl.pressure.len())
                .filter(|&k| fl.saturation[k] >= 0.999 && fl.centroid[k][0].is_finite())
                .map(|k| {
                    let p = fl.centroid[k];
                    Circle::new((p[0], p[1]), 3, heat(fl.pressure[k], 0.0, hi_p).filled())
                }),
        )?;
    }
    ch.draw_series(
        h.slips
            .iter()
            .map(|p| Circle::new((p[0], p[1]), 2, RGBColor(20, 150, 40).filled())),
    )?;
    let mut on = vec![false; h.cracks.len()];
    for &k in &h.net().connected {
        on[k] = true;
    }
    ch.draw_series(
        h.cracks
            .iter()
            .zip(&on)
            .filter(|(_, on)| !**on)
            .map(|(p, _)| Circle::new((p[0], p[1]), 2, BLACK.filled())),
    )?;
    ch.draw_series(
        h.cracks
            .iter()
            .zip(&on)
            .filter(|(_, on)| **on)
            .map(|(p, _)| Circle::new((p[0], p[1]), 2, TENSILE.filled())),
    )?;
    for r in [c.outer, c.inner] {
        ch.draw_series(LineSeries::new(
            (0..=72).map(|k| {
                let a = k as f64 * std::f64::consts::PI / 36.0;
                (c.centre[0] + r * a.cos(), c.centre[1] + r * a.sin())
            }),
            BLACK.stroke_width(2),
        ))?;
    }
    ch.draw_series(std::iter::once(TriangleMarker::new(
        (h.mouth[0], h.mouth[1]),
        6,
        BLACK.filled(),
    )))?;

    let (t, p) = &h.curve_rows;
    let (t0, t1) = range(t.iter().copied());
    let (_, p1) = range(p.iter().map(|v| v / 1e6));
    let shape = h.curve().map_or("no curve", |c| c.shape.name());
    let mut pc = ChartBuilder::on(&right)
        .caption(
            format!("borehole pressure: {shape} (peak black, kink orange)"),
            ("sans-serif", 15),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(t0..t1, 0.0..p1 * 1.05)?;
    pc.configure_mesh()
        .x_desc("time [s]")
        .y_desc("pressure [MPa]")
        .x_labels(5)
        .draw()?;
    pc.draw_series(LineSeries::new(
        t.iter().zip(p).map(|(&a, &b)| (a, b / 1e6)),
        &BLUE,
    ))?;
    if let Some(c) = h.curve() {
        pc.draw_series(std::iter::once(Circle::new(
            (c.peak_time, c.peak / 1e6),
            5,
            BLACK.filled(),
        )))?;
        if c.shape == super::pattern::CurveShape::Kink {
            pc.draw_series(std::iter::once(Circle::new(
                (c.kink_time, c.kink_pressure / 1e6),
                5,
                RGBColor(230, 130, 0).filled(),
            )))?;
        }
    }
    Ok(())
}

/// Thesis fig 6.32-6.33: fracture width at the measuring points, and the invaded area.
fn width_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    h: &super::fracture::Hydrofrac,
) -> Fallible
where
    DB::ErrorType: 'static,
{
    let panels = root.split_evenly((2, 1));
    let (t0, t1) = range(h.widths.iter().map(|w| w.time));
    let (w0, w1) = range(h.widths.iter().map(|w| w.width * 1e3));
    let mut ch = ChartBuilder::on(&panels[0])
        .caption(
            "fracture width across the slit axis (fig 6.33)",
            ("sans-serif", 16),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, w0.min(0.0)..w1 * 1.1)?;
    ch.configure_mesh()
        .x_desc("time [s]")
        .y_desc("width [mm]")
        .draw()?;
    let mut points: Vec<f64> = h.widths.iter().map(|w| w.point).collect();
    points.sort_by(f64::total_cmp);
    points.dedup();
    let colours = [BLUE, RED, GREEN, BLACK, MAGENTA, CYAN];
    for (k, &d) in points.iter().enumerate() {
        let c = colours[k % colours.len()];
        ch.draw_series(LineSeries::new(
            h.widths
                .iter()
                .filter(|w| w.point == d)
                .map(|w| (w.time, w.width * 1e3)),
            c.stroke_width(2),
        ))?
        .label(format!("{:.0} mm from the slit", d * 1e3))
        .legend(move |(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], c));
    }
    legend(&mut ch, SeriesLabelPosition::UpperLeft)?;
    let v = &h.invaded_series;
    let (a0, a1) = range(v.iter().map(|x| x.area * 1e4));
    let (s0, s1) = if v.is_empty() {
        (t0, t1)
    } else {
        range(v.iter().map(|x| x.time))
    };
    let mut ch = ChartBuilder::on(&panels[1])
        .caption(
            "fluid-invaded area outside the borehole",
            ("sans-serif", 16),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(s0..s1, a0.min(0.0)..a1 * 1.1)?;
    ch.configure_mesh()
        .x_desc("time [s]")
        .y_desc("area [cm2 per m]")
        .draw()?;
    ch.draw_series(LineSeries::new(
        v.iter().map(|x| (x.time, x.area * 1e4)),
        BLUE.stroke_width(2),
    ))?;
    Ok(())
}

/// Thesis fig 6.37: pore pressure against distance from the slit along its axis.
fn profile_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    p: &super::fracture::Profile,
) -> Fallible
where
    DB::ErrorType: 'static,
{
    let (d0, d1) = range(p.rows.iter().map(|x| x.0 * 1e3));
    let (_, p1) = range(p.rows.iter().map(|x| x.1 / 1e6));
    let mut ch = ChartBuilder::on(root)
        .caption(
            format!(
                "pressure along the slit axis, step {} (borehole {:.2} MPa)",
                p.step,
                p.borehole_pressure / 1e6
            ),
            ("sans-serif", 16),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(d0.min(0.0)..d1, 0.0..p1.max(1e-9) * 1.05)?;
    ch.configure_mesh()
        .x_desc("distance from the slit [mm]")
        .y_desc("pressure [MPa]")
        .draw()?;
    ch.draw_series(LineSeries::new(
        p.rows.iter().map(|x| (x.0 * 1e3, x.1 / 1e6)),
        &BLUE,
    ))?;
    ch.draw_series(
        p.rows
            .iter()
            .map(|x| Circle::new((x.0 * 1e3, x.1 / 1e6), 3, BLUE.filled())),
    )?;
    Ok(())
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi <= lo {
        return (lo - 0.5, lo + 0.5);
    }
    (lo, hi)
}

fn stress_strain<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    r: &Results,
    stress_name: &str,
    xname: &str,
) -> Fallible
where
    DB::ErrorType: 'static,
{
    let s = &r.archive.series;
    let x = s.column(xname);
    let y = s.mpa(stress_name);
    let panels = root.split_evenly((2, 1));
    let (x0, x1) = range(x.iter().copied());
    let (_, y1) = range(y.iter().copied());
    let top = ChartBuilder::on(&panels[0])
        .caption(
            format!("{} against {xname}", stress_name.trim_end_matches("_pa")),
            ("sans-serif", 20),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .right_y_label_area_size(60)
        .build_cartesian_2d(x0..x1, 0.0..y1 * 1.05)?;
    let (v0, v1) = range(s.column("volumetric_strain").iter().copied());
    let mut top = top.set_secondary_coord(x0..x1, v0..v1);
    top.configure_mesh()
        .x_desc(xname)
        .y_desc("stress [MPa]")
        .draw()?;
    top.draw_series(LineSeries::new(
        x.iter().copied().zip(y.iter().copied()),
        &BLACK,
    ))?
    .label("stress")
    .legend(|(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], BLACK));
    if let Some(v) = s.get("volumetric_strain") {
        top.configure_secondary_axes()
            .y_desc("volumetric strain")
            .draw()?;
        top.draw_secondary_series(LineSeries::new(
            x.iter().copied().zip(v.iter().copied()),
            &GREEN,
        ))?
        .label("volumetric strain")
        .legend(|(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], GREEN));
    }
    legend(&mut top, SeriesLabelPosition::MiddleRight)?;
    // AE counts per bin of the x axis, stacked tensile / shear / slip.
    let bins = r.params.rate_bins as usize;
    let w = (x1 - x0) / bins as f64;
    let mut counts = vec![[0u64; 3]; bins];
    for e in &r.catalog.events {
        if let Some(xv) = s.at_time(xname, e.time) {
            let b = (((xv - x0) / w).max(0.0) as usize).min(bins - 1);
            counts[b][e.kind as usize] += 1;
        }
    }
    let cmax = counts
        .iter()
        .map(|c| c.iter().sum::<u64>())
        .max()
        .unwrap_or(1)
        .max(1);
    let mut bottom = ChartBuilder::on(&panels[1])
        .caption(
            "AE events per bin (tensile, shear, slip)",
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .right_y_label_area_size(60)
        .build_cartesian_2d(x0..x1, 0u64..cmax + cmax / 10 + 1)?;
    bottom
        .configure_mesh()
        .x_desc(xname)
        .y_desc("events")
        .draw()?;
    for (k, kind) in [Kind::Tensile, Kind::Shear, Kind::Slip].iter().enumerate() {
        let c = kind_colour(*kind);
        bottom
            .draw_series(counts.iter().enumerate().map(|(b, n)| {
                let base: u64 = n[..k].iter().sum();
                let xa = x0 + b as f64 * w;
                Rectangle::new([(xa, base), (xa + w, base + n[k])], c.filled())
            }))?
            .label(kind.name())
            .legend(move |(a, b)| Rectangle::new([(a, b - 5), (a + 10, b + 5)], c.filled()));
    }
    // Phase boundaries.
    for p in r.phases.list.iter().skip(1) {
        if let Some(xv) = s.at_time(xname, p.time_start) {
            bottom.draw_series(LineSeries::new(
                vec![(xv, 0), (xv, cmax)],
                BLACK.stroke_width(2),
            ))?;
            bottom.draw_series(std::iter::once(Text::new(
                format!("phase {}", p.name),
                (xv, cmax),
                ("sans-serif", 15),
            )))?;
        }
    }
    legend(&mut bottom, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

/// Thesis figs 4.1 and 4.6: axial stress against the axial strain (right) and the radial
/// strain (left, expansion negative), with the post-peak class the run reported.
fn complete_curve<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, r: &Results) -> Fallible
where
    DB::ErrorType: 'static,
{
    let s = &r.archive.series;
    let ax = s.column("axial_strain");
    let ra = s.column("radial_strain");
    let st = s.mpa("axial_stress_pa");
    let pct = |v: &[f64]| -> Vec<f64> { v.iter().map(|e| 100.0 * e).collect() };
    let (ax, ra) = (pct(ax), pct(ra));
    let (x0, _) = range(ra.iter().copied());
    let (_, x1) = range(ax.iter().copied());
    let (_, y1) = range(st.iter().copied());
    let class = r
        .archive
        .result_texts
        .get("post_peak_class")
        .map_or(String::new(), |c| format!(": {c}"));
    let control = r
        .archive
        .result_texts
        .get("control_method")
        .map_or("axial control".to_string(), |m| {
            format!("radial control, {m}")
        });
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!("Complete stress-strain curve ({control}){class}"),
            ("sans-serif", 20),
        )
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0.min(0.0)..x1.max(0.0), 0.0..y1 * 1.05)?;
    chart
        .configure_mesh()
        .x_desc("strain [%] (radial left, expansion negative; axial right)")
        .y_desc("axial stress [MPa]")
        .draw()?;
    for (e, colour, name) in [(&ax, BLACK, "axial strain"), (&ra, BLUE, "radial strain")] {
        chart
            .draw_series(LineSeries::new(
                e.iter().copied().zip(st.iter().copied()),
                colour.stroke_width(2),
            ))?
            .label(name)
            .legend(move |(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], colour));
    }
    // Where radial control was lost: past it the curve is not the controlled one.
    let steps = s.column("step");
    let lost = (r.archive.results.get("control_lost_step"))
        .and_then(|&n| steps.iter().position(|&s| s >= n));
    if let (Some(&a), Some(&e), Some(&sk)) = (
        lost.and_then(|k| ax.get(k)),
        lost.and_then(|k| ra.get(k)),
        lost.and_then(|k| st.get(k)),
    ) {
        let at = [(a, sk), (e, sk)];
        chart
            .draw_series(at.map(|p| Cross::new(p, 8, RED.stroke_width(3))))?
            .label(format!("control lost ({sk:.1} MPa)"))
            .legend(|(a, b)| Cross::new((a + 10, b), 6, RED.stroke_width(3)));
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

/// Thesis fig 4.11: the axial stress against the local axial strain of each of the nine
/// regions, beside the specimen's own gauge (black).
fn local_strain<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    r: &Results,
    ls: &crate::analyse::local_strain::LocalStrains,
) -> Fallible
where
    DB::ErrorType: 'static,
{
    let s = &r.archive.series;
    let gauge: Vec<f64> = s.column("axial_strain").iter().map(|e| 100.0 * e).collect();
    let st = s.mpa("axial_stress_pa");
    let local_pct = |g: usize| -> Vec<(f64, f64)> {
        (0..ls.frame.len())
            .map(|f| (100.0 * ls.axial[f][g], ls.stress[f] / 1e6))
            .collect()
    };
    let all = (0..ls.regions.len()).flat_map(|g| local_pct(g).into_iter().map(|p| p.0));
    let (x0, x1) = range(all.chain(gauge.iter().copied()));
    let (_, y1) = range(st.iter().copied().chain(ls.stress.iter().map(|v| v / 1e6)));
    let mut chart = ChartBuilder::on(root)
        .caption(
            "Local axial strain of regions 1-9 (row by row from the top left; thesis fig 4.11)",
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0.min(0.0)..x1.max(0.0), 0.0..y1 * 1.05)?;
    chart
        .configure_mesh()
        .x_desc("local axial strain [%] (compression positive)")
        .y_desc("axial stress [MPa]")
        .draw()?;
    chart
        .draw_series(LineSeries::new(
            gauge.iter().copied().zip(st.iter().copied()),
            BLACK.stroke_width(2),
        ))?
        .label("specimen gauge")
        .legend(|(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], BLACK));
    for (g, reg) in ls.regions.iter().enumerate() {
        let colour = Palette99::pick(g).to_rgba();
        chart
            .draw_series(LineSeries::new(local_pct(g), colour.stroke_width(1)))?
            .label(format!("region {}", reg.number))
            .legend(move |(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], colour));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

/// The legend every figure uses: black border on a light background, at `pos`.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    pos: SeriesLabelPosition,
) -> Fallible
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .position(pos)
        .draw()?;
    Ok(())
}

fn event_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    r: &Results,
    cracks: bool,
) -> Fallible
where
    DB::ErrorType: 'static,
{
    let cat = &r.catalog;
    let (x0, x1) = range(cat.events.iter().map(|e| e.x));
    let (y0, y1) = range(cat.events.iter().map(|e| e.y));
    let (m0, m1) = range(cat.magnitude.iter().copied().filter(|m| *m >= cat.mc));
    let phases = &r.phases.list;
    let panels = root.split_evenly((1, phases.len().max(1)));
    for (p, area) in phases.iter().zip(panels.iter()) {
        let what = if cracks {
            "tensile (filled) and shear (open) cracks"
        } else {
            "slips"
        };
        let mut ch = ChartBuilder::on(area)
            .caption(format!("phase {}: {what}", p.name), ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        ch.configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .x_labels(4)
            .draw()?;
        let pi = r.phases.list.iter().position(|q| q == p).unwrap_or(0);
        let sel = (0..cat.events.len()).filter(|&k| {
            let e = &cat.events[k];
            e.kind.is_crack() == cracks && cat.complete[k] && r.phases.of(e.time) == pi
        });
        ch.draw_series(sel.map(|k| {
            let e = &cat.events[k];
            // Circle radius grows with magnitude: 1 px at Mc, 12 px at the largest event.
            let size = 1.0 + 11.0 * ((cat.magnitude[k] - m0) / (m1 - m0)).clamp(0.0, 1.0);
            let c = kind_colour(e.kind);
            let style = if e.kind == Kind::Shear {
                c.stroke_width(1)
            } else {
                c.filled()
            };
            Circle::new((e.x, e.y), size.round() as i32, style)
        }))?;
    }
    Ok(())
}

fn b_value<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, r: &Results) -> Fallible
where
    DB::ErrorType: 'static,
{
    let cat = &r.catalog;
    let panels = root.split_evenly((1, 2));
    let colours = [
        RGBColor(40, 120, 40),
        RGBColor(200, 120, 0),
        RGBColor(180, 0, 0),
    ];
    let (m0, m1) = range(cat.magnitude.iter().copied().filter(|m| *m >= cat.mc));
    let n_all = cat.complete.iter().filter(|&&c| c).count().max(1) as f64;
    let mut fmd = ChartBuilder::on(&panels[0])
        .caption(
            "cumulative frequency-magnitude per phase",
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(m0..m1, 0.0..n_all.log10() + 0.2)?;
    fmd.configure_mesh()
        .x_desc("magnitude M = log10 E")
        .y_desc("log10 N(>= M)")
        .draw()?;
    for (p, ph) in r.phases.list.iter().enumerate() {
        let mags: Vec<f64> = (0..cat.events.len())
            .filter(|&k| cat.complete[k] && r.phases.of(cat.events[k].time) == p)
            .map(|k| cat.magnitude[k])
            .collect();
        let c = colours[p % 3];
        let pts: Vec<(f64, f64)> = super::bvalue::cumulative(&mags, 0.1)
            .into_iter()
            .filter(|(_, n)| *n > 0)
            .map(|(m, n)| (m, (n as f64).log10()))
            .collect();
        let label = match r.phase_b[p] {
            Some(b) => format!("phase {}: b = {:.2} +- {:.2}", ph.name, b.b, b.se_aki),
            None => format!("phase {}: too few events", ph.name),
        };
        fmd.draw_series(pts.iter().map(|&(m, n)| Circle::new((m, n), 3, c.filled())))?
            .label(label)
            .legend(move |(a, b)| Circle::new((a + 5, b), 4, c.filled()));
        if let Some(b) = r.phase_b[p] {
            // log10 N = a - b (M - Mc), through N(Mc) = n.
            let a = (b.n as f64).log10();
            fmd.draw_series(LineSeries::new(
                [(cat.mc, a), (m1, a - b.b * (m1 - cat.mc))],
                c.stroke_width(1),
            ))?;
        }
    }
    legend(&mut fmd, SeriesLabelPosition::MiddleRight)?;
    let w: Vec<_> = r.windows.iter().filter(|w| w.value.is_some()).collect();
    let (t0, t1) = (
        r.catalog.time_start,
        r.catalog.time_end.max(r.catalog.time_start + 1e-300),
    );
    let (b0, b1) = range(w.iter().flat_map(|w| {
        let v = w.value.expect("filtered");
        [v.b - v.se_aki, v.b + v.se_aki]
    }));
    let mut ch = ChartBuilder::on(&panels[1])
        .caption(
            "b-value in sliding windows (+- Aki s.e.)",
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(t0..t1, (b0 - 0.1).max(0.0)..b1 + 0.1)?;
    ch.configure_mesh()
        .x_desc("time at window end [s]")
        .y_desc("b")
        .x_labels(5)
        .draw()?;
    ch.draw_series(w.iter().map(|w| {
        let v = w.value.expect("filtered");
        ErrorBar::new_vertical(w.time_end, v.b - v.se_aki, v.b, v.b + v.se_aki, BLUE, 6)
    }))?;
    ch.draw_series(LineSeries::new(
        w.iter().map(|w| (w.time_end, w.value.expect("filtered").b)),
        &BLUE,
    ))?;
    for p in r.phases.list.iter().skip(1) {
        ch.draw_series(LineSeries::new(
            [
                (p.time_start, (b0 - 0.1).max(0.0)),
                (p.time_start, b1 + 0.1),
            ],
            BLACK.stroke_width(2),
        ))?;
    }
    Ok(())
}

/// Blue (low) to red (high).
fn heat(v: f64, lo: f64, hi: f64) -> RGBColor {
    let t = if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let c = HSLColor(0.66 * (1.0 - t), 0.9, 0.5).to_rgba();
    RGBColor(c.0, c.1, c.2)
}

fn stress_map<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, ff: &super::FrameField) -> Fallible
where
    DB::ErrorType: 'static,
{
    let f = &ff.field;
    let [s1, s3, _, tm] = f.principal();
    let panels = root.split_evenly((1, 3));
    let x1 = f.x(f.nx.saturating_sub(1)) + f.spacing;
    let y1 = f.y(f.ny.saturating_sub(1)) + f.spacing;
    for ((name, v), area) in [("sigma_1", &s1), ("sigma_3", &s3), ("tau_max", &tm)]
        .iter()
        .zip(panels.iter())
    {
        let (lo, hi) = range(v.iter().copied());
        let mut ch = ChartBuilder::on(area)
            .caption(
                format!(
                    "{name} [MPa], step {}: {:.1} (blue) .. {:.1} (red)",
                    ff.step,
                    lo / 1e6,
                    hi / 1e6
                ),
                ("sans-serif", 14),
            )
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(f.x0..x1, f.y0..y1)?;
        ch.configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .x_labels(4)
            .disable_mesh()
            .draw()?;
        let h = f.spacing;
        ch.draw_series(
            (0..f.ny)
                .flat_map(|r| (0..f.nx).map(move |c| (r, c)))
                .filter_map(|(r, c)| {
                    let z = v[r * f.nx + c];
                    z.is_finite().then(|| {
                        let (x, y) = (f.x(c) - 0.5 * h, f.y(r) - 0.5 * h);
                        Rectangle::new([(x, y), (x + h, y + h)], heat(z, lo, hi).filled())
                    })
                }),
        )?;
    }
    Ok(())
}

fn pressure_time<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, r: &Results) -> Fallible
where
    DB::ErrorType: 'static,
{
    let s = &r.archive.series;
    let t = s.column("time");
    let p = s.mpa("borehole_pressure_pa");
    let (t0, t1) = range(t.iter().copied());
    let (p0, p1) = range(p.iter().copied());
    let mut ch = ChartBuilder::on(root)
        .caption(
            "borehole pressure (initiation: red, breakdown: black)",
            ("sans-serif", 20),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, p0.min(0.0)..p1 * 1.05)?;
    ch.configure_mesh()
        .x_desc("time [s]")
        .y_desc("pressure [MPa]")
        .draw()?;
    ch.draw_series(LineSeries::new(
        t.iter().copied().zip(p.iter().copied()),
        &BLUE,
    ))?;
    for (name, colour) in [("initiation", RED), ("breakdown", BLACK)] {
        if let (Some(tt), Some(pp)) = (
            r.summary.get(&format!("{name}_time_s")),
            r.summary.get(&format!("{name}_pressure_pa")),
        ) {
            ch.draw_series(std::iter::once(Circle::new(
                (tt, pp / 1e6),
                5,
                colour.filled(),
            )))?
            .label(name)
            .legend(move |(a, b)| Circle::new((a + 5, b), 4, colour.filled()));
        }
    }
    legend(&mut ch, SeriesLabelPosition::MiddleRight)?;
    Ok(())
}

fn pressure_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    step: u64,
    fl: &super::input::FlowFrame,
) -> Fallible
where
    DB::ErrorType: 'static,
{
    let (x0, x1) = range(fl.centroid.iter().map(|c| c[0]));
    let (y0, y1) = range(fl.centroid.iter().map(|c| c[1]));
    let (lo, hi) = range(fl.pressure.iter().copied());
    let mut ch = ChartBuilder::on(root)
        .caption(
            format!(
                "pore pressure [MPa], step {step}: {:.2} (blue) .. {:.2} (red)",
                lo / 1e6,
                hi / 1e6
            ),
            ("sans-serif", 16),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    ch.configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .disable_mesh()
        .draw()?;
    ch.draw_series(
        fl.centroid
            .iter()
            .zip(&fl.pressure)
            .filter(|(c, _)| c[0].is_finite())
            .map(|(c, &p)| Circle::new((c[0], c[1]), 3, heat(p, lo, hi).filled())),
    )?;
    Ok(())
}
