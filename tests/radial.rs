//! Radial-strain control (thesis chapter 4): the servo and the roll-back follow the set radial
//! strain rate, a roll-back leaves no trace, a brittle specimen is Class I under axial control,
//! and a radial control lost before the curve showed its class is reported as such.

use crate::common;

use common::{bin, python, run_ok};
use std::path::Path;
use std::process::Command;

/// A small specimen whose bonds cannot break (elastic throughout).
const ELASTIC: &str = "name: el
seed: 2
scene: ucs_radial_control
specimen: {width: 16 mm, height: 32 mm, rmin: 0.5 mm, rmax: 1.0 mm}
material: {tensile_strength: 100 GPa, shear_strength: 1000 GPa}
loading: {velocity: 0.5 m/s, radial_strain_rate: 4 1/s, max_steps: 80000, max_strain: 0.5}
record: {series_every: 500, frame_every: 20000, checkpoint_every: 100000}
";

fn run(dir: &Path, yaml: &str) -> std::path::PathBuf {
    let p = dir.join("p.yaml");
    std::fs::write(&p, yaml).unwrap();
    run_ok(
        Command::new(bin())
            .args(["--quiet", "--out"])
            .arg(dir.join("out"))
            .arg("run")
            .arg(&p),
    );
    let name = yaml.lines().next().unwrap().trim_start_matches("name: ");
    dir.join("out").join(name)
}

/// Python over the run directory; the script prints what the test reports.
fn check(dir: &Path, script: &str) -> String {
    run_ok(Command::new(python()).arg("-c").arg(script).arg(dir))
}

/// After a first interval, the radial strain stays within `tol` of its ideal value.
const FOLLOWS: &str = r#"
import sys, polars as pl, h5py
d, tol = sys.argv[1], float(sys.argv[2])
s = pl.read_parquet(d + '/series.parquet')
late = s.filter(pl.col("time") > 0.4 * s["time"].max())
e, ideal = late['radial_strain'].to_numpy(), late['ideal_radial_strain'].to_numpy()
err = abs(e - ideal).max() / abs(ideal).max()
assert err <= tol, (err, tol)
assert (ideal < 0).all() and ideal[-1] < 0.5 * ideal.min(), 'the ideal strain grows'
with h5py.File(d + '/run.h5') as f:
    r = dict(f['results'].attrs)
print('max error', err, 'rollbacks', r['control_rollbacks'], 'method', r['control_method'])
"#;

#[test]
fn the_servo_holds_the_radial_strain_on_its_set_rate() {
    let tmp = tempfile::tempdir().unwrap();
    let d = run(tmp.path(), ELASTIC);
    let out = run_ok(
        Command::new(python())
            .arg("-c")
            .arg(FOLLOWS)
            .arg(&d)
            .arg("0.05"),
    );
    assert!(out.contains("servo"), "{out}");
}

#[test]
fn the_rollback_holds_the_radial_strain_within_its_tolerance_and_leaves_no_trace() {
    let tmp = tempfile::tempdir().unwrap();
    let yaml = ELASTIC
        .replace(
            "max_strain: 0.5}",
            "max_strain: 0.5, control_method: rollback, control_interval: 2000}",
        )
        .replace("frame_every: 20000", "frame_every: 10000");
    let d = run(tmp.path(), &yaml);
    let out = run_ok(
        Command::new(python())
            .arg("-c")
            .arg(FOLLOWS)
            .arg(&d)
            .arg("0.06"),
    );
    assert!(out.contains("rollback"), "{out}");
    // Repeated intervals happened, and none of their cracks, slips or rows reached the archive:
    // the events equal the scene's counts, the rows are evenly spaced.
    let script = r#"
import sys, polars as pl, h5py, numpy as np
d = sys.argv[1]
with h5py.File(d + '/run.h5') as f:
    r = dict(f['results'].attrs)
ev = pl.read_parquet(d + '/events.parquet')
s = pl.read_parquet(d + '/series.parquet')
assert r['control_rollbacks'] > 0, r['control_rollbacks']
assert ev.height == r['cracks_tensile'] + r['cracks_shear'] + r['slips'], (ev.height, r)
st = s['step'].to_numpy()
assert (np.diff(st) == 500).all(), 'rows of a discarded attempt'
print(r['control_rollbacks'])
"#;
    check(&d, script);
}

/// The roll-back's saved state is the whole state: an interval run at one speed, then repeated
/// from the copy at another, ends bit for bit where a run at the second speed from the start of
/// the interval ends, cracks included.
#[test]
fn an_interval_repeated_from_a_snapshot_equals_one_run_at_the_corrected_speed() {
    use dempipe::pack::{pack, PackParams, Shape};
    let packing = pack(&PackParams::new(
        Shape::Rectangle {
            width: 0.016,
            height: 0.032,
        },
        0.5e-3,
        1.0e-3,
        3,
    ))
    .unwrap();
    let yaml = "scene: ucs_radial_control\nloading: {velocity: 8 m/s, control_method: rollback}\n";
    let mut s = common::scene(yaml, &packing);
    let advance = |s: &mut dempipe::scene::Scene, speed: f64, steps: u64| {
        s.protocol.radial.as_mut().unwrap().speed = speed;
        for _ in 0..steps {
            s.prepare_step();
            dempipe::integrate::step(s).unwrap();
        }
    };
    advance(&mut s, 8.0, 5000);
    let saved = s.snapshot().unwrap();
    advance(&mut s, 3.0, 3000);
    let mut repeated = saved.snapshot().unwrap();
    advance(&mut repeated, 12.0, 3000);
    let mut direct = saved;
    advance(&mut direct, 12.0, 3000);
    assert!(
        direct.cracks_tensile + direct.cracks_shear > 0,
        "the interval must crack"
    );
    assert_eq!(repeated.particles.pos, direct.particles.pos);
    assert_eq!(repeated.particles.vel, direct.particles.vel);
    assert_eq!(
        (
            repeated.cracks_tensile,
            repeated.cracks_shear,
            repeated.slips
        ),
        (direct.cracks_tensile, direct.cracks_shear, direct.slips)
    );
    assert_ne!(
        s.particles.pos, direct.particles.pos,
        "the speeds must differ in effect"
    );
}

/// A small brittle specimen (16 x 32 mm, 228 particles, the default material) under the radial
/// servo at its defaults.
const BRITTLE: &str = "name: br
seed: 2
scene: ucs_radial_control
specimen: {width: 16 mm, height: 32 mm, rmin: 0.5 mm, rmax: 1.0 mm}
loading: {velocity: 0.5 m/s, radial_strain_rate: 4 1/s, max_steps: 400000, max_strain: 0.05, stop_below_peak: 0.3}
record: {series_every: 1000, frame_every: 50000, checkpoint_every: 100000}
";

/// Fig 4.6: a brittle specimen keeps straining past its peak under axial control (Class I). Under
/// the radial servo its platen backs off past the peak and the axial strain falls, which alone
/// would read as Class II; but on this small specimen the radial strain leaves its line before
/// that (a burst of cracks, then the platen swinging), so the run must call the curve
/// uncontrolled, at the interval an independent reading of the archive finds.
#[test]
fn a_brittle_specimen_is_class_i_under_axial_control_and_a_lost_radial_control_is_reported() {
    let radial = BRITTLE;
    let axial = radial
        .replace("name: br", "name: br_axial")
        .replace("scene: ucs_radial_control", "scene: ucs")
        .replace(", radial_strain_rate: 4 1/s", "");
    let tmp = tempfile::tempdir().unwrap();
    let script = r#"
import sys, h5py, polars as pl, numpy as np
d = sys.argv[1]
with h5py.File(d + '/run.h5') as f:
    r = dict(f['results'].attrs)
s = pl.read_parquet(d + '/series.parquet')
st, ax = s['axial_stress_pa'].to_numpy(), s['axial_strain'].to_numpy()
k = int(np.argmax(st))
assert 'below 30% of its peak' in r['stop_reason'], r['stop_reason']
fall = (ax[k] - ax[k:].min()) / ax[k]
if r['scene'] == 'ucs':
    print(r['post_peak_class'], fall)
    sys.exit()
# The control's loss from the archive alone: the relative miss of the radial strain at each row
# (of the ideal value, or of one interval's set change while smaller), averaged per interval
# (steps in (k n, (k + 1) n], the start's row in none); lost at the first interval over twice
# the tolerance after one within it.
step, e2, ideal = s['step'].to_numpy(), s['radial_strain'].to_numpy(), s['ideal_radial_strain'].to_numpy()
n, tol = int(r['control_interval_steps']), r['control_tolerance']
span = r['radial_strain_rate_per_s'] * n * r['dt_s']
miss = np.abs(e2 - ideal) / np.maximum(np.abs(ideal), span)
held, lost = False, None
group = (step + n - 1) // n
for i in np.unique(group[step > 0]):
    rows = np.where((group == i) & (step > 0))[0]
    m = miss[rows].mean()
    if not held:
        held = m <= tol
    elif m > 2 * tol:
        lost = rows[0]
        break
assert lost is not None and r['control_lost_step'] == step[lost], (lost, r.get('control_lost_step'))
turned = lost > k and (ax[k] - ax[k:lost].min()) / ax[k] > 0.02
print(r['post_peak_class'], fall, 'lost at', step[lost], 'peak at', step[k], 'turned before', turned)
"#;
    let r = check(&run(tmp.path(), radial), script);
    let a = check(&run(tmp.path(), &axial), script);
    // The axial strain fell after the peak by more than the 2% that marks Class II, but the
    // control was lost before it could show it.
    let fall: f64 = r.split_whitespace().nth(1).unwrap().parse().unwrap();
    assert!(fall > 0.02, "radial: {r}");
    assert!(
        r.starts_with("uncontrolled ") && r.trim_end().ends_with("turned before False"),
        "radial: {r}"
    );
    assert!(a.starts_with("Class I "), "axial: {a}");
    // `analyse` draws the complete curve of an archived run.
    let d = tmp.path().join("out/br");
    run_ok(Command::new(bin()).args(["--quiet", "analyse"]).arg(&d));
    assert!(d.join("analysis/complete_stress_strain.png").is_file());
}

/// Under roll-back an attempt's rows are provisional, so a stop one of them meets waits for the
/// interval's end: the brittle specimen's burst stops the run at an interval's end (inside an
/// attempt it stopped at step 113,000, of intervals of 2,469 steps, one transit), and its events and rows
/// are those of judged intervals only.
#[test]
fn under_rollback_a_run_stops_only_at_an_intervals_end() {
    let yaml = BRITTLE.replace("name: br", "name: brr").replace(
        "stop_below_peak: 0.3}",
        "stop_below_peak: 0.3, control_method: rollback, control_interval: 2469}",
    );
    let tmp = tempfile::tempdir().unwrap();
    let script = r#"
import sys, h5py, polars as pl
d = sys.argv[1]
with h5py.File(d + '/run.h5') as f:
    r = dict(f['results'].attrs)
assert 'below 30% of its peak' in r['stop_reason'], r['stop_reason']
n, steps = int(r['control_interval_steps']), int(r['steps'])
assert steps % n == 0, (steps, n)
ev = pl.read_parquet(d + '/events.parquet')
assert ev.height == r['cracks_tensile'] + r['cracks_shear'] + r['slips'], (ev.height, r)
print(steps, n)
"#;
    check(&run(tmp.path(), &yaml), script);
}

/// Continuous checks (thesis 4.2.2, "the error ... is calculated every loading step"): on the
/// elastic specimen with intervals of several wave transits and a 1.5% tolerance, every series
/// row from one transit into an interval (once an interval ended within the tolerance) is within
/// the tolerance; judged at interval ends only, the same rows wander past it.
#[test]
fn continuous_checks_hold_every_row_after_the_wave_within_the_tolerance() {
    let script = r#"
import sys, h5py, polars as pl, numpy as np
d = sys.argv[1]
with h5py.File(d + '/run.h5') as f:
    r = dict(f['results'].attrs)
s = pl.read_parquet(d + '/series.parquet')
n, transit, tol = int(r['control_interval_steps']), int(r['control_transit_steps']), r['control_tolerance']
assert n >= 3 * transit, (n, transit)
span = r['radial_strain_rate_per_s'] * n * r['dt_s']
st, e2, ide = s['step'].to_numpy(), s['radial_strain'].to_numpy(), s['ideal_radial_strain'].to_numpy()
miss = np.abs(e2 - ide) / np.maximum(np.abs(ide), span)
armed = st[np.where((st % n == 0) & (st > 0) & (miss <= tol))[0][0]]
rows = (st > armed) & ((st % n >= transit) | (st % n == 0))
assert rows.sum() > 50, rows.sum()
print(r['control_check'], miss[rows].max() / tol, r['control_misses'], r['control_rollbacks'])
"#;
    let tmp = tempfile::tempdir().unwrap();
    let mut worst = Vec::new();
    for check_at in ["continuous", "end"] {
        let yaml = ELASTIC
            .replace("name: el", &format!("name: el_{check_at}"))
            .replace(
                "max_strain: 0.5}",
                &format!("max_strain: 0.5, control_method: rollback, control_interval: 8000, control_check: {check_at}, control_tolerance: 0.015}}"),
            );
        let out = check(&run(tmp.path(), &yaml), script);
        let f: Vec<&str> = out.split_whitespace().collect();
        assert_eq!(f[0], check_at, "{out}");
        worst.push((
            f[1].parse::<f64>().unwrap(),
            f[2].parse::<f64>().unwrap(),
            out.clone(),
        ));
    }
    // Continuous: no miss accepted, every row within the tolerance; at the ends only, not.
    assert!(
        worst[0].1 == 0.0 && worst[0].0 <= 1.0,
        "continuous: {}",
        worst[0].2
    );
    assert!(worst[1].0 > 1.0, "end: {}", worst[1].2);
}
