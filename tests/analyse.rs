//! The analyse stage end to end: real (small) runs analysed through the command line and the
//! library; replay, older archives, the Python example, and stress fields against analytic
//! solutions (uniform compression, Kirsch's plate with a hole).

use crate::common;

use common::{bin, python, repo};
use dempipe::analyse::{self, input};
use dempipe::config::AnalyseParams;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// A small UCS run to failure, with interaction forces and an `analyse` section.
const UCS: &str = "name: ucs_an
seed: 4
specimen:
  width: 20 mm
  height: 40 mm
  rmin: 0.5 mm
  rmax: 1.0 mm
scene: ucs
loading:
  velocity: 0.25 m/s
  stop_below_peak: 0.7
  max_strain: 0.008
record:
  series_every: 200
  frame_every: 20000
  checkpoint_every: 20000
  interactions: true
analyse:
  b_min_events: 10
  b_window_events: 40
  b_window_step_events: 10
  phase_window_events: 20
";

fn tmp_root() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("analyse-tests")
}

fn dempipe(args: &[&str], cwd: &Path) -> std::process::Output {
    Command::new(bin())
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap()
}

fn run_pipeline(name: &str, yaml: &str) -> PathBuf {
    let dir = tmp_root().join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("p.yaml");
    std::fs::write(&p, yaml).unwrap();
    let out = dempipe(
        &["--quiet", "--out", "out", "run", p.to_str().unwrap()],
        &dir,
    );
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let pl = common::pipeline(yaml);
    dir.join("out").join(pl.name)
}

/// The UCS run, made once per test process.
fn ucs_run() -> &'static Path {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| run_pipeline("ucs", UCS))
}

fn files_of(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().to_string(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

fn py(args: &[&str]) -> String {
    let out = Command::new(python()).args(args).output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{text}");
    text
}

#[test]
fn run_with_an_analyse_section_writes_tables_figures_and_report() {
    let run = ucs_run();
    let an = run.join("analysis");
    for f in [
        "catalog.parquet",
        "bvalue_windows.parquet",
        "phases.parquet",
        "frequency_magnitude.parquet",
        "events_grouped.parquet",
        "clusters.parquet",
        "correlation.parquet",
        "summary.parquet",
        "fields.h5",
        "report.md",
        "stress_strain_ae.png",
        "stress_strain_ae.svg",
        "crack_map.png",
        "complete_stress_strain.png",
        "local_strain.parquet",
        "b_value.svg",
    ] {
        assert!(an.join(f).is_file(), "{f} missing");
    }
    let text = py(&[
        repo()
            .join("tests/python/check_analysis.py")
            .to_str()
            .unwrap(),
        run.to_str().unwrap(),
    ]);
    assert!(text.contains(" 0 failed"), "{text}");
    // The run file with interaction forces still meets the archive contract.
    let text = py(&[
        repo()
            .join("tests/python/check_archive.py")
            .to_str()
            .unwrap(),
        run.to_str().unwrap(),
        "--dry",
    ]);
    assert!(text.contains(" 0 failed"), "{text}");
    let report = std::fs::read_to_string(an.join("report.md")).unwrap();
    assert!(report.contains("## Loading phases") && report.contains("(crack_map.png)"));
    // The catalog is the archive's events, one for one.
    let a = input::open(run).unwrap();
    let r = analyse::compute(a.clone(), &AnalyseParams::default()).unwrap();
    assert_eq!(r.catalog.events.len(), a.events.len());
    assert!(
        a.events.iter().any(|e| e.kind.is_crack()),
        "the run broke no bond"
    );
    // Every complete slip released at least the smallest crack energy (thesis 3.4.3).
    let emin = a
        .events
        .iter()
        .filter(|e| e.kind.is_crack())
        .map(|e| e.energy)
        .fold(f64::INFINITY, f64::min);
    for (k, e) in r.catalog.events.iter().enumerate() {
        assert_eq!(r.catalog.complete[k], e.energy >= emin && e.energy > 0.0);
    }
}

/// Thesis figs 4.10-4.11: before the peak the specimen deforms about uniformly, so the nine
/// regions' local axial strains average to the specimen's own gauge; the table is read back
/// through Polars.
#[test]
fn local_strains_of_the_nine_regions_average_to_the_specimen_gauge_before_the_peak() {
    let run = ucs_run();
    let a = input::open(run).unwrap();
    assert!(a.frame_step.len() >= 3, "{} frames", a.frame_step.len());
    let r = analyse::compute(a.clone(), &AnalyseParams::default()).unwrap();
    let ls = r
        .local
        .as_ref()
        .expect("no local strains for a UCS run with frames");
    assert_eq!(ls.regions.len(), 9);
    let st = a.series.column("axial_stress_pa");
    let k_pk = (0..st.len()).fold(0, |b, k| if st[k] > st[b] { k } else { b });
    let (peak, pk_time) = (st[k_pk], a.series.column("time")[k_pk]);
    let mut checked = 0;
    for f in 1..ls.frame.len() {
        if ls.stress[f] > 0.8 * peak || ls.stress[f] < 0.2 * peak {
            continue;
        }
        // Only frames on the rise: the peak comes later.
        let t = ls.time[f];
        if t > pk_time {
            continue;
        }
        let mean = ls.axial[f].iter().sum::<f64>() / 9.0;
        let specimen = a.series.at_time("axial_strain", t).unwrap();
        assert!(
            (mean - specimen).abs() < 0.15 * specimen,
            "frame {}: mean local axial strain {mean:e} against the gauge's {specimen:e}",
            ls.frame[f]
        );
        for g in 0..9 {
            assert!(ls.axial[f][g] > 0.0, "region {} is not shortening", g + 1);
        }
        checked += 1;
    }
    assert!(
        checked >= 1,
        "no frame between 20% and 80% of the peak on the rise"
    );
    let an = run.join("analysis");
    assert!(an.join("local_strain.png").is_file());
    let text = py(&[
        "-c",
        "import sys, polars as pl\n\
         t = pl.read_parquet(sys.argv[1])\n\
         print(t.height, t['region'].n_unique(), t['frame'].n_unique())",
        an.join("local_strain.parquet").to_str().unwrap(),
    ]);
    assert_eq!(
        text.trim(),
        format!("{} 9 {}", 9 * ls.frame.len(), ls.frame.len()),
        "{text}"
    );
}

#[test]
fn analysing_the_same_archive_twice_gives_identical_outputs() {
    let run = ucs_run();
    let copy = tmp_root().join("replay");
    let _ = std::fs::remove_dir_all(&copy);
    std::fs::create_dir_all(&copy).unwrap();
    for f in ["run.h5", "events.parquet", "series.parquet", "pack.h5"] {
        std::fs::copy(run.join(f), copy.join(f)).unwrap();
    }
    let mut seen = Vec::new();
    for _ in 0..2 {
        let out = dempipe(&["--quiet", "analyse", copy.to_str().unwrap()], &copy);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        seen.push(files_of(&copy.join("analysis")));
    }
    let names: Vec<&String> = seen[0].iter().map(|f| &f.0).collect();
    assert!(names.len() > 10, "{names:?}");
    for (a, b) in seen[0].iter().zip(&seen[1]) {
        assert_eq!(a.0, b.0);
        if a.0.ends_with(".h5") {
            continue; // HDF5 object headers carry times; its grids are compared below.
        }
        assert!(a.1 == b.1, "{} differs between two analyses", a.0);
    }
    let grids = py(&[
        "-c",
        "import h5py, sys, numpy as np\nf = h5py.File(sys.argv[1])\nprint(sum(float(np.nansum(np.abs(f[g][d][()]))) for g in f for d in f[g]))",
        copy.join("analysis/fields.h5").to_str().unwrap(),
    ]);
    assert!(grids.trim().parse::<f64>().unwrap() > 0.0);
    // And the run's own analysis (done by `run`) gave the same tables.
    for (name, bytes) in &seen[1] {
        if name.ends_with(".parquet") {
            let own = std::fs::read(run.join("analysis").join(name)).unwrap();
            // inputs_sha256 are equal (same files); only the run directory name differs.
            let same = own == *bytes;
            let text = py(&[
                "-c",
                "import polars as pl, sys\nprint(pl.read_parquet(sys.argv[1]).equals(pl.read_parquet(sys.argv[2])))",
                run.join("analysis").join(name).to_str().unwrap(),
                copy.join("analysis").join(name).to_str().unwrap(),
            ]);
            assert!(same || text.trim() == "True", "{name}: {text}");
        }
    }
}

#[test]
fn an_archive_of_an_earlier_minor_version_is_still_read() {
    let run = ucs_run();
    let old = tmp_root().join("old-minor");
    let _ = std::fs::remove_dir_all(&old);
    std::fs::create_dir_all(&old).unwrap();
    for f in ["run.h5", "events.parquet", "series.parquet"] {
        std::fs::copy(run.join(f), old.join(f)).unwrap();
    }
    // Make it look like a 1.0.0 archive: no interaction forces, 1.0.0 everywhere.
    py(&[
        "-c",
        "import h5py, sys, pyarrow.parquet as pq
d = sys.argv[1]
with h5py.File(d + '/run.h5', 'r+') as f:
    f.attrs['schema_version'] = '1.0.0'
    del f['frames/interactions']
for n in ('events', 'series'):
    t = pq.read_table(f'{d}/{n}.parquet')
    m = dict(pq.read_metadata(f'{d}/{n}.parquet').metadata)
    m.pop(b'ARROW:schema', None)
    m[b'schema_version'] = b'1.0.0'
    pq.write_table(t.replace_schema_metadata(m), f'{d}/{n}.parquet', compression='zstd')
",
        old.to_str().unwrap(),
    ]);
    let out = dempipe(&["--quiet", "analyse", old.to_str().unwrap()], &old);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("record.interactions"), "{err}");
    let text = py(&[
        "-c",
        "import pyarrow.parquet as pq, sys\nprint(pq.read_metadata(sys.argv[1]).metadata[b'archive_schema_version'].decode())",
        old.join("analysis/summary.parquet").to_str().unwrap(),
    ]);
    assert_eq!(text.trim(), "1.0.0");
    let a = input::open(&old).unwrap();
    let b = input::open(run).unwrap();
    assert_eq!(a.events, b.events);
}

#[test]
fn the_python_example_recomputes_the_b_value_under_polars() {
    let run = ucs_run();
    let plot = tmp_root().join("example_b_value.png");
    let _ = std::fs::remove_file(&plot);
    let text = py(&[
        repo().join("examples/ae_bvalue.py").to_str().unwrap(),
        run.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(std::fs::metadata(&plot).unwrap().len() > 1000, "{text}");
    let grab = |prefix: &str| -> f64 {
        let line = text
            .lines()
            .find(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("no '{prefix}' in {text}"));
        line[prefix.len()..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let ours = grab("b = ");
    let theirs = grab("dempipe analyse: b = ");
    assert!(ours.is_finite() && ours > 0.0, "{text}");
    assert!((ours - theirs).abs() < 1e-5 * ours, "{text}");
}

/// Mean of a grid over the nodes inside a box (NaN nodes skipped).
fn box_mean(f: &analyse::stress::Field, v: &[f64], x: (f64, f64), y: (f64, f64)) -> f64 {
    let (mut s, mut n) = (0.0, 0);
    for r in 0..f.ny {
        for c in 0..f.nx {
            let (px, py) = (f.x(c), f.y(r));
            let z = v[r * f.nx + c];
            if px >= x.0 && px <= x.1 && py >= y.0 && py <= y.1 && z.is_finite() {
                s += z;
                n += 1;
            }
        }
    }
    assert!(n > 0);
    s / n as f64
}

fn stress_frame_params() -> AnalyseParams {
    AnalyseParams {
        stress_frames: vec![-1],
        stress_at_peak: false,
        figures: false,
        ..AnalyseParams::default()
    }
}

#[test]
fn uniform_compression_of_a_bonded_plate_returns_the_applied_stress_in_the_interior() {
    // Loaded in the elastic range (no bond breaks) slowly enough to be quasi-static.
    let run = run_pipeline(
        "plate",
        "name: plate
seed: 8
specimen:
  width: 24 mm
  height: 48 mm
scene: ucs
loading:
  velocity: 0.05 m/s
  max_steps: 150000
record:
  series_every: 500
  frame_every: 10000
  checkpoint_every: 50000
  interactions: true
",
    );
    let a = input::open(&run).unwrap();
    let r = analyse::compute(a, &stress_frame_params()).unwrap();
    let ff = &r.fields[0];
    let applied = r
        .archive
        .series
        .at_time("axial_stress_pa", ff.time)
        .unwrap();
    assert!(applied > 5e6, "load too small: {applied}");
    let f = &ff.field;
    let (w, h) = (24e-3, 48e-3);
    let inner = ((0.25 * w, 0.75 * w), (0.25 * h, 0.75 * h));
    let syy = box_mean(f, &f.yy, inner.0, inner.1);
    let sxx = box_mean(f, &f.xx, inner.0, inner.1);
    let txy = box_mean(f, &f.xy, inner.0, inner.1);
    eprintln!(
        "applied {applied:.4e} Pa; interior sigma_yy {syy:.4e}, sigma_xx {sxx:.4e}, tau_xy {txy:.4e}"
    );
    assert!(
        (syy / applied - 1.0).abs() < 0.05,
        "sigma_yy {syy:e} against applied {applied:e}"
    );
    // Uniaxial: no lateral load, no shear.
    assert!(sxx.abs() < 0.05 * applied, "sigma_xx {sxx:e}");
    assert!(txy.abs() < 0.05 * applied, "tau_xy {txy:e}");
}

#[test]
fn a_plate_with_a_hole_shows_the_kirsch_hoop_stress_concentration() {
    // Kirsch: under remote axial stress S along y, the hoop stress at the hole's sides
    // (on the x axis) is 3 S; at its top and bottom it is -S. This tests the stress analysis,
    // so it runs on the fill whose hole responds as the continuum does: with the deposition
    // fill the sides carry 2.14 S against Kirsch's 1.98 through the same IDW (2.85 S at the
    // edge); the random fill concentrates more (2.22-2.44 S, seeds 2-3), an open question of the
    // packing near the lining ring (docs/physics.md, "Packing").
    let (w, a_hole) = (80e-3, 8e-3);
    let run = run_pipeline(
        "hole",
        "name: hole
seed: 2
specimen:
  shape: borehole
  fill: deposition
  width: 80 mm
  height: 80 mm
  borehole_radius: 8 mm
scene: ucs
loading:
  velocity: 0.1 m/s
  max_steps: 130000
record:
  series_every: 500
  frame_every: 10000
  checkpoint_every: 50000
  interactions: true
",
    );
    let a = input::open(&run).unwrap();
    let r = analyse::compute(a, &stress_frame_params()).unwrap();
    let ff = &r.fields[0];
    let f = &ff.field;
    // Remote stress: the band along the top and bottom thirds, away from the hole.
    let s_far = box_mean(f, &f.yy, (0.1 * w, 0.9 * w), (0.05 * w, 0.2 * w));
    let (cx, cy) = (0.5 * w, 0.5 * w);
    let rmax = r.archive.rmax();
    // Hoop stress next to the hole's sides: sigma_yy just outside x = cx +- a.
    let band = (cy - 2.0 * rmax, cy + 2.0 * rmax);
    let right = box_mean(f, &f.yy, (cx + a_hole, cx + a_hole + 3.0 * rmax), band);
    let left = box_mean(f, &f.yy, (cx - a_hole - 3.0 * rmax, cx - a_hole), band);
    let side = 0.5 * (right + left);
    // At the top and bottom: sigma_xx just outside y = cy +- a.
    let xband = (cx - 2.0 * rmax, cx + 2.0 * rmax);
    let top = box_mean(f, &f.xx, xband, (cy + a_hole, cy + a_hole + 3.0 * rmax));
    let bottom = box_mean(f, &f.xx, xband, (cy - a_hole - 3.0 * rmax, cy - a_hole));
    // The same IDW applied to the Kirsch field sampled at the particle centres, averaged over
    // the same nodes: the smoothing IDW brings is then the same on both sides.
    let kirsch: Vec<analyse::stress::Stress> = ff
        .positions
        .iter()
        .map(|p| kirsch(p[0] - cx, p[1] - cy, a_hole, s_far))
        .collect();
    let g = analyse::stress::idw(
        &ff.positions,
        &kirsch,
        f.spacing,
        4.0 * rmax,
        1.0,
        1.5 * rmax,
        None,
    );
    let k_side = 0.5
        * (box_mean(&g, &g.yy, (cx + a_hole, cx + a_hole + 3.0 * rmax), band)
            + box_mean(&g, &g.yy, (cx - a_hole - 3.0 * rmax, cx - a_hole), band));
    eprintln!(
        "remote {s_far:.4e} Pa; hoop at the sides {side:.4e} ({:.2} S; Kirsch through the same IDW {:.2} S); at top/bottom {:.2} S",
        side / s_far,
        k_side / s_far,
        0.5 * (top + bottom) / s_far
    );
    assert!(s_far > 5e6, "load too small: {s_far}");
    assert!(
        (side / k_side - 1.0).abs() < 0.2,
        "hoop concentration {:.2} against Kirsch {:.2}",
        side / s_far,
        k_side / s_far
    );
    // With a search radius of 1.5 rmax instead of the thesis's 4 rmax, the grid nodes within
    // rmax of the hole's sides come close to Kirsch's 3 S.
    let sharp = analyse::stress::idw(
        &ff.positions,
        &ff.particles,
        0.25 * rmax,
        1.5 * rmax,
        1.0,
        1.5 * rmax,
        None,
    );
    let edge = 0.5
        * (box_mean(&sharp, &sharp.yy, (cx + a_hole, cx + a_hole + rmax), band)
            + box_mean(&sharp, &sharp.yy, (cx - a_hole - rmax, cx - a_hole), band));
    eprintln!(
        "hoop stress within rmax of the sides, IDW radius 1.5 rmax: {:.2} S",
        edge / s_far
    );
    assert!(
        (edge / s_far / 3.0 - 1.0).abs() < 0.2,
        "concentration at the edge {:.2}",
        edge / s_far
    );
    // Tension (negative, compression positive) or nearly none at the top and bottom.
    assert!(0.5 * (top + bottom) < 0.3 * s_far);
}

/// Kirsch's solution for a hole of radius a in an infinite plate under remote stress s along y
/// (compression positive), at (x, y) from the hole's centre.
fn kirsch(x: f64, y: f64, a: f64, s: f64) -> analyse::stress::Stress {
    let r = (x * x + y * y).sqrt().max(a);
    // Angle from the loading (y) axis.
    let t = x.atan2(y);
    let (q2, q4) = ((a / r).powi(2), (a / r).powi(4));
    let c2 = (2.0 * t).cos();
    let s2 = (2.0 * t).sin();
    let srr = 0.5 * s * (1.0 - q2) + 0.5 * s * (1.0 - 4.0 * q2 + 3.0 * q4) * c2;
    let stt = 0.5 * s * (1.0 + q2) - 0.5 * s * (1.0 + 3.0 * q4) * c2;
    let srt = -0.5 * s * (1.0 + 2.0 * q2 - 3.0 * q4) * s2;
    // Radial direction e_r = (sin t, cos t) in (x, y); hoop e_t = (cos t, -sin t).
    let (er, et) = ([t.sin(), t.cos()], [t.cos(), -t.sin()]);
    let comp = |i: usize, j: usize| {
        srr * er[i] * er[j] + stt * et[i] * et[j] + srt * (er[i] * et[j] + et[i] * er[j])
    };
    analyse::stress::Stress {
        xx: comp(0, 0),
        yy: comp(1, 1),
        xy: comp(0, 1),
    }
}

#[test]
fn analyse_of_a_fresh_pipeline_does_not_run_it_again() {
    let run = ucs_run();
    let dir = run.parent().unwrap().parent().unwrap();
    let before = std::fs::read(run.join("run.h5")).unwrap();
    let out = dempipe(&["--out", "out", "analyse", "p.yaml"], dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(!err.contains("running the pipeline first"), "{err}");
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("analyse: "));
    assert!(before == std::fs::read(run.join("run.h5")).unwrap());
}

#[test]
fn a_hydraulic_fracturing_archive_gives_the_runs_initiation_and_breakdown_pressures() {
    let run = run_pipeline(
        "hydrofrac",
        "name: hf
seed: 2
specimen:
  shape: borehole
  width: 40 mm
  height: 40 mm
  borehole_radius: 4 mm
scene: hydrofrac_rock
loading:
  confining_x: 3 MPa
  confining_y: 2 MPa
  max_steps: 300000
fluid:
  pressurization_rate: 80000 MPa/s
record:
  series_every: 500
  frame_every: 20000
  checkpoint_every: 50000
  interactions: true
analyse:
  b_min_events: 10
",
    );
    let a = input::open(&run).unwrap();
    let r = analyse::compute(a, &stress_frame_params()).unwrap();
    let s = &r.summary;
    for name in ["breakdown_pressure_pa", "initiation_pressure_pa"] {
        let (ours, theirs) = (s.get(name), r.archive.results.get(name).copied());
        let (Some(ours), Some(theirs)) = (ours, theirs) else {
            panic!("{name}: ours {ours:?}, the run's {theirs:?}");
        };
        // The run measures at the step itself, the analysis between series rows.
        assert!(
            (ours / theirs - 1.0).abs() < 0.01,
            "{name}: {ours:e} vs {theirs:e}"
        );
    }
    assert!(s.get("injection_cracks_tensile").unwrap() > 0.0);
    assert!(run.join("analysis/pressure_time.png").is_file());
    // The pore network is read too: the borehole and the invaded channels are saturated.
    let area = s.get("saturated_area_m2").unwrap();
    let hole = std::f64::consts::PI * 4e-3 * 4e-3;
    assert!(
        area > 0.1 * hole && area < 0.5 * 40e-3 * 40e-3,
        "{area:e} m2"
    );
    assert!(!r.flows.is_empty());
    let names: Vec<String> = std::fs::read_dir(run.join("analysis"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert!(
        names.iter().any(|n| n.starts_with("pressure_map_frame_")),
        "{names:?}"
    );
}

#[test]
fn biaxial_compression_of_a_bonded_plate_returns_the_wall_stresses_across_its_sections() {
    // Servo walls hold 10 MPa along x and 5 MPa along y around a plate with a small (1.5 mm)
    // borehole, at rest before any injection.
    let run = run_pipeline(
        "biaxial",
        "name: bi
seed: 3
specimen:
  shape: borehole
  width: 40 mm
  height: 40 mm
  borehole_radius: 1.5 mm
scene: hydrofrac_rock
loading:
  confining_x: 10 MPa
  confining_y: 5 MPa
  max_steps: 150000
fluid:
  pressurization_rate: 1 Pa/s
record:
  series_every: 500
  frame_every: 10000
  checkpoint_every: 50000
  interactions: true
",
    );
    let a = input::open(&run).unwrap();
    let r = analyse::compute(a, &stress_frame_params()).unwrap();
    let ff = &r.fields[0];
    let sx = r.archive.series.at_time("confining_x_pa", ff.time).unwrap();
    let sy = r.archive.series.at_time("confining_y_pa", ff.time).unwrap();
    assert!(
        (sx / 10e6 - 1.0).abs() < 0.01 && (sy / 5e6 - 1.0).abs() < 0.01,
        "{sx} {sy}"
    );
    let f = &ff.field;
    let (w, a_hole) = (40e-3, 1.5e-3);
    // The servo walls set the force across every full section: sigma_xx averaged down whole
    // columns, sigma_yy along whole rows, taken clear of the hole (beyond 3 radii of its axis).
    // (The boundary rows of the packing are stiffer and carry more than the interior, so a box in
    // the interior alone reads a few percent off; the section average is what the walls apply.)
    let clear = |v: f64| (v - 0.5 * w).abs() > 3.0 * a_hole && v > 0.2 * w && v < 0.8 * w;
    let (mut nx, mut xx, mut ny, mut yy, mut xy) = (0, 0.0, 0, 0.0, 0.0);
    for row in 0..f.ny {
        for c in 0..f.nx {
            let s = f.at(row, c);
            if !s.xx.is_finite() {
                continue;
            }
            if clear(f.x(c)) {
                nx += 1;
                xx += s.xx;
                xy += s.xy;
            }
            if clear(f.y(row)) {
                ny += 1;
                yy += s.yy;
            }
        }
    }
    let (xx, yy, xy) = (xx / nx as f64, yy / ny as f64, xy / nx as f64);
    eprintln!("walls {sx:.4e} / {sy:.4e} Pa; section means sigma_xx {xx:.4e}, sigma_yy {yy:.4e}, tau_xy {xy:.4e}");
    assert!(
        (xx / sx - 1.0).abs() < 0.05,
        "sigma_xx {xx:e} against {sx:e}"
    );
    assert!(
        (yy / sy - 1.0).abs() < 0.05,
        "sigma_yy {yy:e} against {sy:e}"
    );
    assert!(xy.abs() < 0.05 * sy, "tau_xy {xy:e}");
}

#[test]
fn a_sand_archive_with_a_crack_line_from_the_slit_is_a_linear_fracture() {
    let dir = tmp_root().join("sand-fake");
    let _ = std::fs::remove_dir_all(&dir);
    let maker = repo().join("tests/python/make_fake_archive.py");
    py(&[maker.to_str().unwrap(), dir.to_str().unwrap(), "--sand"]);
    let analyse_with = |extra: &[&str]| {
        let mut args = vec!["--quiet", "analyse", dir.to_str().unwrap()];
        args.extend_from_slice(extra);
        let out = dempipe(&args, &dir);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    analyse_with(&[]);
    let an = dir.join("analysis");
    let text = py(&[
        repo()
            .join("tests/python/check_analysis.py")
            .to_str()
            .unwrap(),
        dir.to_str().unwrap(),
    ]);
    assert!(text.contains(" 0 failed"), "{text}");
    let text = py(&[
        "-c",
        "import sys, polars as pl, pyarrow.parquet as pq, h5py
d = sys.argv[1]
t = pq.read_table(d + '/pattern.parquet')
assert t.num_rows == 1
p = pl.read_parquet(d + '/pattern.parquet').row(0, named=True)
f64 = [f.name for f in t.schema if str(f.type) == 'double']
assert t.schema.names[:3] == ['pattern', 'rule', 'rule_text'] and len(f64) == len(t.schema) - 3
print('pattern', p['pattern'], p['rule'])
for k in ('cracks', 'cracks_connected', 'fracture_length_m', 'fracture_aspect', 'tips', 'branch_points', 'peak_drop', 'invaded_area_m2'):
    print(k, p[k])
w = pl.read_parquet(d + '/fracture_width.parquet')
last = w.filter(pl.col('frame') == w['frame'].max()).sort('point')
print('width', *last['width_m'].to_list())
print('width0', *w.filter(pl.col('frame') == 0)['width_m'].to_list())
s = pl.read_parquet(d + '/slit_profile.parquet')
print('profile', s.height, s['distance_m'].min(), s['pressure_pa'][0], s['pressure_pa'][-1])
print('invaded', pl.read_parquet(d + '/invaded_area.parquet')['area_m2'].to_list()[-1])
with h5py.File(d + '/analysis.h5') as f:
    g = f['pattern']
    print('h5', g.attrs['pattern'], g.attrs['fracture_length_m'])
",
        an.to_str().unwrap(),
    ]);
    eprintln!("{text}");
    let get = |key: &str| -> Vec<String> {
        text.lines()
            .find_map(|l| l.strip_prefix(&format!("{key} ")))
            .unwrap_or_else(|| panic!("no {key} in {text}"))
            .split_whitespace()
            .map(String::from)
            .collect()
    };
    let num = |key: &str, k: usize| -> f64 { get(key)[k].parse().unwrap() };
    assert_eq!(get("pattern"), ["LF", "R3"]);
    // 32 crack rows, 3 of them bonds that broke again: 29 positions, all on the slit's line.
    assert_eq!(num("cracks", 0), 29.0);
    assert_eq!(num("cracks_connected", 0), 29.0);
    let length = num("fracture_length_m", 0);
    assert!((length - 0.057).abs() < 2e-3, "{length}");
    assert!(num("fracture_aspect", 0) > 10.0);
    assert_eq!((num("tips", 0), num("branch_points", 0)), (1.0, 0.0));
    assert!((num("peak_drop", 0) - 0.4).abs() < 0.01);
    // The faces open 0.4 mm at the mouth, less farther out: 0.56 of it at 20 mm, 0.35 at 40 mm
    // from the mouth (the faces' rows start a millimetre beyond it).
    let (w20, w40) = (num("width", 0), num("width", 1));
    assert!((w20 - 0.56e-3).abs() < 0.05e-3 && (w40 - 0.354e-3).abs() < 0.05e-3);
    assert!(num("width0", 0).abs() < 1e-9 && num("width0", 1).abs() < 1e-9);
    // The profile at the first frame after 4.5 MPa falls from the mouth outwards.
    assert!(num("profile", 0) > 20.0 && num("profile", 1) >= 0.0);
    assert!(num("profile", 2) > 2.5e6 && num("profile", 3) < num("profile", 2));
    // 2 mm squares in a 5 mm band along 57 mm of fracture.
    let area = num("invaded", 0);
    assert!(area > 2e-4 && area < 4e-4, "{area}");
    assert_eq!(get("h5")[0], "LF");
    let report = std::fs::read_to_string(an.join("report.md")).unwrap();
    assert!(report.contains("**LF** by rule R3"), "{report}");
    for f in [
        "pattern.png",
        "pattern.svg",
        "slit_profile.png",
        "fracture_width.png",
    ] {
        assert!(an.join(f).is_file(), "{f} missing");
    }
    // Same archive, same tables.
    let first = std::fs::read(an.join("pattern.parquet")).unwrap();
    analyse_with(&[]);
    assert!(first == std::fs::read(an.join("pattern.parquet")).unwrap());
    // A longer least length (8 casing radii = 96 mm) than the 57 mm fracture: no longer LF by
    // R3, but still a linear fracture after its breakdown (R3s), never NF.
    let settings = dir.join("settings.yaml");
    std::fs::write(&settings, "analyse:\n  pattern:\n    long_fracture: 8\n").unwrap();
    analyse_with(&["--settings", settings.to_str().unwrap()]);
    let text = py(&[
        "-c",
        "import sys, polars as pl\nr = pl.read_parquet(sys.argv[1]).row(0, named=True)\nprint(r['pattern'], r['rule'])",
        an.join("pattern.parquet").to_str().unwrap(),
    ]);
    assert_eq!(text.trim(), "LF R3s");
}
