//! `dempipe calibrate` on the model itself: the scalings the fit relies on, a calibration that
//! recovers micro-parameters known in advance (and resumes after a kill to the same result), a
//! target out of reach, and w0 for a target permeability on the hexagonal lattice against the
//! analytic network conductance.

use crate::common;
use common::*;
use dempipe::archive::{calibration, h5};
use dempipe::calibrate::fit::{self, Next, Point, Problem};
use dempipe::config::calibrate::{FreeSpec, TargetSpec};
use dempipe::config::{Param, Target};
use dempipe::pack::lattice;
use dempipe::scene::Scene;
use std::collections::BTreeMap;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::Command;

/// A tiny UCS specimen (20 x 40 mm, 353 grains), deterministic for a seed: loaded at 0.4 m/s
/// (10 /s) for the scalings, four times faster where only a fixed model is needed (at 1.6 m/s
/// the strength scaling reads UCS x 1.74 and E x 1.11: the rate, not the model's statics).
const SPECIMEN: &str = "specimen: {width: 20 mm, height: 40 mm, rmin: 0.5 mm, rmax: 1.0 mm}
platen: {young_modulus: 200 GPa, poisson_ratio: 0.3, friction: 0.5}
loading: {velocity: 0.4 m/s, stop_below_peak: 0.6, max_strain: 0.01}
record: {series_every: 100, checkpoint_every: 100000, frames: false}
";
const FAST: &str = "specimen: {width: 20 mm, height: 40 mm, rmin: 0.5 mm, rmax: 1.0 mm}
platen: {young_modulus: 200 GPa, poisson_ratio: 0.3, friction: 0.5}
loading: {velocity: 1.6 m/s, stop_below_peak: 0.6, max_strain: 0.01}
record: {series_every: 100, checkpoint_every: 100000, frames: false}
";

fn material(ep: f64, alpha: f64, sigma: f64, tau: f64) -> String {
    format!(
        "material: {{density: 2620 kg/m3, young_modulus: {ep} GPa, stiffness_ratio: {alpha}, \
         tensile_strength: {sigma} MPa, shear_strength: {tau} MPa, friction: 0.3, \
         poisson_ratio: 0.3}}\n"
    )
}

/// E, nu and UCS of one tiny UCS run.
fn ucs(dir: &Path, name: &str, specimen: &str, m: &str) -> BTreeMap<String, f64> {
    let yaml = dir.join(format!("{name}.yaml"));
    std::fs::write(&yaml, format!("name: {name}\nscene: ucs\n{specimen}{m}")).unwrap();
    run_ok(
        Command::new(bin())
            .args(["--threads", "1", "-q", "run"])
            .arg(&yaml)
            .arg("--out")
            .arg(dir),
    );
    h5::results_numbers(&dir.join(name).join("run.h5")).unwrap()
}

#[test]
fn e_scales_with_ep_and_the_strengths_with_the_bond_strengths() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let base = ucs(d, "base", SPECIMEN, &material(60.0, 0.4, 20.0, 200.0));
    let stiff = ucs(d, "stiff", SPECIMEN, &material(120.0, 0.4, 20.0, 200.0));
    let strong = ucs(d, "strong", SPECIMEN, &material(60.0, 0.4, 40.0, 400.0));
    let r = |a: &BTreeMap<String, f64>, b: &BTreeMap<String, f64>, k: &str| b[k] / a[k];
    let nu = |a: &BTreeMap<String, f64>| a["poisson_ratio"];
    let report = format!("base {base:?}\nstiff {stiff:?}\nstrong {strong:?}");
    // Doubling Ep doubles E and leaves nu and the strength; doubling both bond strengths doubles
    // the UCS and leaves E and nu. Not exactly: the contacts are Hertzian (their stiffness grows
    // with the force, so a stronger rock meets stiffer contacts at failure), cracks come one by
    // one on 353 grains, and the loading rate differs against the wave speed. Measured on this
    // specimen: 1.93, +0.014, 1.07; 1.85, 0.98, +0.014 (docs/physics.md, "Calibration").
    assert!(
        (r(&base, &stiff, "young_modulus_pa") - 2.0).abs() < 0.1,
        "{report}"
    );
    assert!((nu(&stiff) - nu(&base)).abs() < 0.025, "{report}");
    assert!((r(&base, &stiff, "ucs_pa") - 1.0).abs() < 0.12, "{report}");
    assert!((r(&base, &strong, "ucs_pa") - 2.0).abs() < 0.25, "{report}");
    assert!(
        (r(&base, &strong, "young_modulus_pa") - 1.0).abs() < 0.04,
        "{report}"
    );
    assert!((nu(&strong) - nu(&base)).abs() < 0.025, "{report}");
}

/// A calibration of E, nu and UCS on the tiny specimen.
fn calibration_text(
    name: &str,
    targets: &BTreeMap<String, f64>,
    start: &str,
    budget: u32,
) -> String {
    format!(
        "name: {name}\nseed: 1\n{FAST}{start}calibrate:\n  targets:\n    \
         young_modulus: {{value: {e}}}\n    \
         poisson_ratio: {{value: {nu}}}\n    \
         ucs: {{value: {ucs}, tolerance: 0.08}}\n  free:\n    \
         young_modulus: [10 GPa, 300 GPa]\n    stiffness_ratio: [0.05, 1.5]\n    \
         tensile_strength: [2 MPa, 200 MPa]\n    shear_strength: [20 MPa, 2 GPa]\n  \
         max_trials: {budget}\n  jobs: 1\n",
        e = targets["young_modulus_pa"],
        nu = targets["poisson_ratio"],
        ucs = targets["ucs_pa"],
    )
}

fn fitted(dir: &Path, log: &str) -> BTreeMap<String, f64> {
    let (v, status) = calibration::read_fitted(&dir.join("calibrate.h5")).unwrap();
    assert_eq!(status, "converged", "{}\n{log}", dir.display());
    v.into_iter().collect()
}

#[test]
fn a_calibration_recovers_known_micro_parameters_and_resumes_after_a_kill() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // The "laboratory": the model itself at known micro-parameters.
    let truth = ucs(d, "truth", FAST, &material(70.0, 0.35, 25.0, 250.0));
    // Start 30-50% off (the strengths keep their ratio: one strength target fixes one scale).
    let start = material(100.0, 0.55, 35.0, 350.0);
    let file = d.join("cal.yaml");
    std::fs::write(&file, calibration_text("cal", &truth, &start, 15)).unwrap();
    let out = Command::new(bin())
        .args(["--threads", "1", "calibrate"])
        .arg(&file)
        .arg("--out")
        .arg(d.join("a"))
        .output()
        .unwrap();
    let text = output_text(&out);
    assert!(out.status.success(), "{text}");
    // Within the tolerances (5% on E, 0.02 on nu, 8% on the UCS: on 353 grains the UCS scatters
    // by about 5% between neighbouring parameter sets, 238.7 MPa at the true strengths with Ep
    // 11% and alpha 0.05 off) the parameters are known to about: alpha 0.02 / |dnu/dalpha|
    // (about 0.1), Ep 15% (E within 5% and the E alpha costs), the strengths 10%.
    // The archive follows schemas/ (read by h5py and h5dump).
    let check = run_ok(
        Command::new(python())
            .arg(repo().join("tests/python/check_archive.py"))
            .arg(d.join("a/cal"))
            .args(["--calibration", "--h5dump"]),
    );
    assert!(check.contains(" 0 failed"), "{check}");
    // calibrated.yaml is a pipeline ready to run.
    run_ok(
        Command::new(bin())
            .arg("validate")
            .arg(d.join("a/cal/calibrated.yaml")),
    );
    let got = fitted(&d.join("a/cal"), &text);
    let rel = |k: &str, t: f64| (got[k] / t - 1.0).abs();
    assert!(
        rel("material.young_modulus", 70e9) < 0.15,
        "{got:?}\n{text}"
    );
    assert!(
        rel("material.tensile_strength", 25e6) < 0.1,
        "{got:?}\n{text}"
    );
    assert!(
        rel("material.shear_strength", 250e6) < 0.1,
        "{got:?}\n{text}"
    );
    assert!(
        (got["material.stiffness_ratio"] - 0.35).abs() < 0.1,
        "{got:?}\n{text}"
    );

    // Killed during its last trial (the whole process group, as Ctrl-C does, so the trial run
    // under way dies too), then run again: the same trials, the same result. To save time it
    // starts from a copy of the first n - 2 trial runs, which it replays.
    let b = d.join("b");
    let trials_a = trial_params(&d.join("a/cal/calibrate.h5")).len();
    assert!(trials_a >= 3, "{trials_a} trials");
    std::fs::create_dir_all(b.join("cal/trials/runs")).unwrap();
    for k in 1..=trials_a - 2 {
        let name = format!("t{k:02}_ucs_s1");
        let (from, to) = (
            d.join("a/cal/trials/runs").join(&name),
            b.join("cal/trials/runs").join(&name),
        );
        std::fs::create_dir_all(&to).unwrap();
        for f in std::fs::read_dir(&from).unwrap() {
            let f = f.unwrap().path();
            std::fs::copy(&f, to.join(f.file_name().unwrap())).unwrap();
        }
    }
    let mut child = Command::new(bin())
        .args(["--threads", "1", "-q", "calibrate"])
        .arg(&file)
        .arg("--out")
        .arg(&b)
        .process_group(0)
        .spawn()
        .unwrap();
    let before_last = b.join(format!(
        "cal/trials/runs/t{:02}_ucs_s1/run.h5",
        trials_a - 1
    ));
    let t0 = std::time::Instant::now();
    while !(before_last.exists() && h5::results_text(&before_last, "stop_reason").is_ok()) {
        assert!(
            t0.elapsed().as_secs() < 120,
            "trial {} never finished",
            trials_a - 1
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let group = format!("-{}", child.id());
    run_ok(Command::new("kill").args(["-KILL", "--", &group]));
    child.wait().unwrap();
    assert!(!b.join("cal/calibrate.h5").exists());
    run_ok(
        Command::new(bin())
            .args(["--threads", "1", "-q", "calibrate"])
            .arg(&file)
            .arg("--out")
            .arg(&b),
    );
    let read = |p: &Path| (trial_params(p), fitted(p.parent().unwrap(), ""));
    let (pa, fa) = read(&d.join("a/cal/calibrate.h5"));
    let n = pa.len();
    let (pb, fb) = read(&b.join("cal/calibrate.h5"));
    assert_eq!(pa, pb);
    assert_eq!(fa, fb);

    // A pipeline that names the calibration runs with the fitted values.
    let run = d.join("use.yaml");
    std::fs::write(
        &run,
        format!("name: use\nscene: ucs\n{FAST}material: {{calibration: cal.yaml}}\n"),
    )
    .unwrap();
    run_ok(
        Command::new(bin())
            .args(["--threads", "1", "-q", "run"])
            .arg(&run)
            .arg("--out")
            .arg(d.join("a")),
    );
    // It is the chosen trial's run again (the same pipeline but its name): the same UCS, bit for bit.
    let used = h5::results_numbers(&d.join("a/use/run.h5")).unwrap()["ucs_pa"];
    let chosen = h5::results_numbers(&d.join(format!("a/cal/trials/runs/t{n:02}_ucs_s1/run.h5")))
        .unwrap()["ucs_pa"];
    assert_eq!(used.to_bits(), chosen.to_bits(), "{used} vs {chosen}");
    // Its archive alone re-runs and re-analyses it: the stored pipeline has the calibration
    // resolved to the fitted values, so the calibration file need not be there.
    std::fs::rename(&file, d.join("cal.yaml.away")).unwrap();
    let stored = h5::root_attr(&d.join("a/use/run.h5"), "pipeline_yaml").unwrap();
    let pl = dempipe::config::parse(&stored, Path::new("stored.yaml")).unwrap();
    assert_eq!(
        pl.material.young_modulus.to_bits(),
        fa["material.young_modulus"].to_bits(),
        "{stored}"
    );
    let analysed = Command::new(bin())
        .arg("analyse")
        .arg(d.join("a/use"))
        .output()
        .unwrap();
    let log = output_text(&analysed);
    assert!(
        analysed.status.success() && !log.contains("does not parse"),
        "{log}"
    );
}

/// The trial parameters of a calibrate.h5 as h5py reads them (repr round-trips a float exactly).
fn trial_params(p: &Path) -> Vec<Vec<f64>> {
    let text = Command::new(python())
        .arg("-c")
        .arg(
            "import h5py, sys\nf = h5py.File(sys.argv[1], 'r')\n\
             for row in f['trials/params'][:]: print(' '.join(repr(float(x)) for x in row))",
        )
        .arg(p)
        .output()
        .unwrap();
    assert!(
        text.status.success(),
        "{}",
        String::from_utf8_lossy(&text.stderr)
    );
    String::from_utf8_lossy(&text.stdout)
        .lines()
        .map(|l| l.split(' ').map(|x| x.parse().unwrap()).collect())
        .collect()
}

#[test]
fn a_target_out_of_reach_ends_with_the_target_the_best_value_and_the_bound() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("far.yaml");
    std::fs::write(
        &file,
        format!(
            "name: far\n{FAST}{}calibrate:\n  targets:\n    poisson_ratio: {{value: 0.49}}\n  \
             free:\n    stiffness_ratio: [0.2, 1.0]\n  max_trials: 8\n",
            material(70.0, 0.3, 25.0, 250.0)
        ),
    )
    .unwrap();
    let out = Command::new(bin())
        .args(["--threads", "1", "calibrate"])
        .arg(&file)
        .arg("--out")
        .arg(tmp.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("(unreachable)")
            && err.contains("target poisson_ratio 0.4900 not reached (closest 0.")
            && err.contains("stiffness_ratio at its lower bound 0.2"),
        "{err}"
    );
    // The trials are archived all the same, the best of them chosen.
    let (v, status) = calibration::read_fitted(&tmp.path().join("far/calibrate.h5")).unwrap();
    assert_eq!(status, "unreachable");
    assert_eq!(v[0].0, "material.stiffness_ratio");
}

#[test]
fn w0_for_a_target_permeability_on_the_hexagonal_lattice_is_the_analytic_one() {
    // Equal touching discs: k = w0^3 / (24 sqrt(3) r) (tests/flow.rs), so the w0 of a target k
    // is (24 sqrt(3) r k)^(1/3). The calibration measures k by eq 5.12 on the permeameter.
    const R: f64 = 1e-3;
    let (nx, ny) = (120, 30);
    let pack = lattice::hexagonal(nx, ny, R);
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for x in &pack.position {
        for a in 0..2 {
            lo[a] = lo[a].min(x[a] - R);
            hi[a] = hi[a].max(x[a] + R);
        }
    }
    let measure = |w0: f64| -> f64 {
        let yaml = format!(
            "scene: permeability\nspecimen: {{width: {} m, height: {} m, rmin: 1 mm, rmax: 1 mm}}\n\
             fluid: {{viscosity: 1 mPa.s, initial_aperture: {w0} m}}\n\
             loading: {{max_steps: 100000, steady_tolerance: 1e-9}}\n",
            hi[0] - lo[0],
            hi[1] - lo[1]
        );
        let mut s = Scene::build(&pipeline(&yaml), &pack).expect("scene");
        for _ in 0..5000 {
            dempipe::integrate::step(&mut s).expect("step");
            let f = s.flow.as_ref().unwrap();
            if f.ledger.boundary_in > 0.0
                && (f.ledger.boundary_in - f.ledger.boundary_out).abs()
                    < 1e-9 * f.ledger.boundary_in
            {
                return s.reading().permeability;
            }
        }
        panic!("no steady state at w0 = {w0}");
    };
    // 5 mD. Eq 5.12 divides by the nominal height, which includes the half-discs of the top and
    // bottom rows that carry no flow: the honeycomb's height is (ny - 1) sqrt(3) r of it.
    let k_target = 5.0 * 9.869_233e-16;
    let flowing = (ny - 1) as f64 * 3f64.sqrt() * R / (hi[1] - lo[1]);
    let exact = (24.0 * 3f64.sqrt() * R * k_target / flowing).cbrt();
    let pr = Problem {
        targets: vec![TargetSpec {
            target: Target::Permeability,
            value: k_target,
            tolerance: 0.002,
        }],
        free: vec![FreeSpec {
            param: Param::InitialAperture,
            lo: 1e-7,
            hi: 1e-4,
        }],
        start: vec![20e-6],
        granular: false,
    };
    let mut h: Vec<Point> = Vec::new();
    let w0 = loop {
        match fit::next(&pr, &h) {
            Next::Try(p) => {
                assert!(h.len() < 4, "{h:?}");
                let k = measure(p[0]);
                h.push(Point {
                    params: p,
                    measured: vec![k],
                });
            }
            Next::Converged => break h.last().unwrap().params[0],
            other => panic!("{other:?}"),
        }
    };
    let err = (w0 - exact).abs() / exact;
    eprintln!(
        "w0 {w0:e} m, analytic {exact:e} m ({:+.3}%), {} trials",
        100.0 * (w0 / exact - 1.0),
        h.len()
    );
    assert!(
        err < 0.01,
        "w0 {w0:e} m, analytic {exact:e} m ({:.2}%), {} trials",
        100.0 * err,
        h.len()
    );
    // And k follows w0^3 exactly on the lattice (every channel has w = w0).
    let (k1, k2) = (h[0].measured[0], measure(0.5 * h[0].params[0]));
    assert!((k1 / k2 - 8.0).abs() < 1e-6 * 8.0, "{k1:e} {k2:e}");
}

/// A trial run that stops (here on the overlap guard) ends the calibration with exit status 1,
/// the run's own error and the trial's parameters.
#[test]
fn a_trial_run_that_fails_ends_the_calibration_with_its_cause_and_parameters() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(
        d.join("guard.yaml"),
        format!(
            "name: guard\n{FAST}numerics: {{max_overlap: 0.0001}}\n{}calibrate:\n  targets:\n    \
             young_modulus: {{value: 40 GPa}}\n  free:\n    young_modulus: [10 GPa, 300 GPa]\n  \
             jobs: 1\n",
            material(80.0, 0.35, 25.0, 250.0)
        ),
    )
    .unwrap();
    let out = calibrate_in(d, "guard.yaml");
    let err = output_text(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("trial 1 (young_modulus = 80.0000 GPa): run t01_ucs_s1 failed: ")
            && err.contains("overlap")
            && !err.contains("failed: error:")
            && err.contains("stderr.txt"),
        "{err}"
    );
}

/// `dempipe calibrate` on `file` in `dir`, with its output in `dir/out`.
fn calibrate_in(dir: &Path, file: &str) -> std::process::Output {
    Command::new(bin())
        .args(["--threads", "1", "calibrate"])
        .arg(dir.join(file))
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap()
}

/// A calibration may start from another one's fitted material (`material.calibration`): the
/// upstream one is fitted first, the trials of the second run with its values, its archive lists
/// the upstream archive among its inputs, and a second call finds both up to date.
/// Calibrations that name each other in a circle are refused.
#[test]
fn a_calibration_starts_from_the_material_another_one_fitted() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(
        d.join("stiffness.yaml"),
        format!(
            "name: stiffness\n{SPECIMEN}{}calibrate:\n  targets:\n    young_modulus: {{value: 40 GPa}}\n  \
             free:\n    young_modulus: [10 GPa, 300 GPa]\n  jobs: 1\n",
            material(80.0, 0.35, 25.0, 250.0)
        ),
    )
    .unwrap();
    std::fs::write(
        d.join("strength.yaml"),
        format!(
            "name: strength\n{SPECIMEN}material: {{calibration: stiffness.yaml}}\ncalibrate:\n  \
             targets:\n    ucs: {{value: 150 MPa, tolerance: 0.1}}\n  free:\n    \
             tensile_strength: [2 MPa, 200 MPa]\n    shear_strength: [20 MPa, 2 GPa]\n  jobs: 1\n"
        ),
    )
    .unwrap();
    let out = calibrate_in(d, "strength.yaml");
    let text = output_text(&out);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("calibrating it first"), "{text}");
    let ep = fitted(&d.join("out/stiffness"), &text)["material.young_modulus"];
    let strengths = fitted(&d.join("out/strength"), &text);
    // Every trial of the second calibration runs with the first one's Ep.
    let trial = dempipe::config::load(&d.join("out/strength/trials/t01_ucs_s1.yaml")).unwrap();
    assert_eq!(trial.material.young_modulus.to_bits(), ep.to_bits());
    let check = run_ok(
        Command::new(python())
            .arg("-c")
            .arg(
                "import h5py, json, sys\nf = h5py.File(sys.argv[1], 'r')\n\
                 print(sorted(json.loads(f.attrs['inputs_sha256']).keys()))",
            )
            .arg(d.join("out/strength/calibrate.h5")),
    );
    assert!(check.contains("stiffness/calibrate.h5"), "{check}");
    // Fresh now: a second call runs nothing.
    let again = calibrate_in(d, "strength.yaml");
    let again = output_text(&again);
    assert!(
        again.contains("is up to date") && !again.contains("trial 1:"),
        "{again}"
    );
    assert!(strengths["material.tensile_strength"] > 0.0);

    // A circle.
    for (name, other) in [("a", "b"), ("b", "a")] {
        std::fs::write(
            d.join(format!("{name}.yaml")),
            format!(
                "name: {name}\n{FAST}material: {{calibration: {other}.yaml}}\ncalibrate:\n  \
                 targets:\n    ucs: {{value: 150 MPa}}\n  free:\n    \
                 tensile_strength: [2 MPa, 200 MPa]\n"
            ),
        )
        .unwrap();
    }
    let out = calibrate_in(d, "a.yaml");
    let err = output_text(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("name each other in a circle"), "{err}");
}
