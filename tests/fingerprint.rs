//! Archive fingerprints: one small run of every scene, hashed through the real readers and
//! compared with `tests/fingerprints.txt`. A change meant to keep the results (a restructuring,
//! a faster kernel) must leave every line equal; a change meant to alter them re-blesses the file
//! with `DEMPIPE_BLESS=1 cargo test --release --test integration fingerprint::` and says so in
//! its commit.

use crate::common;

use common::{bin, python, repo, run_ok};
use std::collections::BTreeMap;
use std::process::Command;

/// The runs: short, but each reaches the phase its scene is about (cracks under load, injection
/// with cracks, the sand's spring-held walls, the biaxial's axial phase, steady flow).
const RUNS: &[(&str, &str, &[&str])] = &[
    (
        "ucs",
        "name: ucs
seed: 3
scene: ucs
specimen: {width: 16 mm, height: 32 mm, rmin: 0.5 mm, rmax: 1.0 mm}
loading: {velocity: 8 m/s, max_steps: 8000}
record: {series_every: 100, frame_every: 1000, checkpoint_every: 100000}
",
        &["cracks_tensile", "ucs_pa"],
    ),
    (
        "ucs_radial_control",
        "name: ucs_radial_control
seed: 2
scene: ucs_radial_control
specimen: {width: 16 mm, height: 32 mm, rmin: 0.5 mm, rmax: 1.0 mm}
loading: {velocity: 8 m/s, radial_strain_rate: 40 1/s, max_steps: 16000, control_method: rollback, control_interval: 4000}
record: {series_every: 100, frame_every: 4000, checkpoint_every: 100000}
",
        &["cracks_tensile", "control_rollbacks"],
    ),
    (
        "tension",
        "name: tension
seed: 2
scene: tension
specimen: {width: 16 mm, height: 32 mm, rmin: 0.5 mm, rmax: 1.0 mm}
loading: {velocity: 2 m/s, grip_depth: 2 mm, max_steps: 3000}
record: {series_every: 100, frame_every: 1000, checkpoint_every: 100000}
",
        &["cracks_tensile", "tensile_strength_pa"],
    ),
    (
        "brazilian",
        "name: brazilian
seed: 4
scene: brazilian
specimen: {shape: disc, diameter: 20 mm, rmin: 0.5 mm, rmax: 1.0 mm}
loading: {velocity: 8 m/s, max_steps: 8000}
record: {series_every: 100, frame_every: 1000, checkpoint_every: 100000}
",
        &["cracks_tensile", "brazilian_strength_pa"],
    ),
    (
        "hydrofrac_rock",
        "name: hydrofrac_rock
seed: 5
scene: hydrofrac_rock
specimen: {shape: borehole, width: 50 mm, height: 50 mm, borehole_radius: 6 mm, rmin: 0.75 mm, rmax: 1.5 mm}
material: {young_modulus: 66 GPa, stiffness_ratio: 0.55, shear_strength: 157.5 MPa, tensile_strength: 15.8 MPa, friction: 0.5, poisson_ratio: 0.25}
loading: {confining_x: 10 MPa, confining_y: 5 MPa, confine_tolerance: 0.05, max_steps: 30000}
fluid: {viscosity: 0.1 mPa.s, initial_aperture: 7e-7 m, pressurization_rate: 25 MPa/s, time_compression: 100000}
record: {series_every: 100, frame_every: 10000, checkpoint_every: 100000}
",
        &["injection_start_step", "initiation_pressure_pa"],
    ),
    (
        "hydrofrac_sand",
        "name: hydrofrac_sand
seed: 2
scene: hydrofrac_sand
specimen: {width: 60 mm, height: 60 mm, rmin: 1 mm, rmax: 2 mm}
loading: {max_steps: 30000}
fluid: {viscosity: 100 mPa.s, initial_aperture: 5 um, gap_max: 0.1 mm, initial_saturation: 1.0, thesis_rate: 10, compressed_rate: 100}
record: {series_every: 200, frame_every: 10000, checkpoint_every: 100000}
",
        &["injection_start_step", "breakdown_pressure_pa"],
    ),
    (
        "biaxial",
        "name: biaxial
seed: 1
scene: biaxial
specimen: {width: 30 mm, height: 60 mm, rmin: 1.0 mm, rmax: 2.0 mm}
material: {bond: sand, density: 2660 kg/m3, young_modulus: 500 MPa, poisson_ratio: 0.2, friction: 2.5, bond_max_stress: 0.3 MPa, bond_max_strain: 0.01}
loading: {confining_x: 3 MPa, confining_y: 3 MPa, wall_friction: 0, velocity: 2 m/s, max_strain: 0.05, stop_below_peak: 0.9, max_steps: 60000}
numerics: {max_overlap: 0.45}
record: {series_every: 200, frame_every: 20000, checkpoint_every: 100000}
",
        &["peak_deviator_pa"],
    ),
    (
        "permeability",
        "name: permeability
seed: 1
scene: permeability
specimen: {width: 40 mm, height: 20 mm, rmin: 1.0 mm, rmax: 2.0 mm}
material: {bond: sand, density: 2660 kg/m3, young_modulus: 500 MPa, poisson_ratio: 0.2, friction: 2.5}
fluid: {viscosity: 1 mPa.s, bulk_modulus: 0.02 GPa, initial_aperture: 5 um, gap_max: 0.15 mm, assumed_porosity: 0.35}
record: {series_every: 1, frame_every: 10, checkpoint_every: 100000}
",
        &["permeability_m2"],
    ),
    (
        "relax",
        "name: relax
seed: 6
scene: relax
specimen: {width: 16 mm, height: 16 mm, rmin: 0.5 mm, rmax: 1.0 mm}
loading: {max_steps: 2000}
record: {series_every: 100, frame_every: 1000, checkpoint_every: 100000}
",
        &["steps"],
    ),
];

fn golden_path() -> std::path::PathBuf {
    repo().join("tests/fingerprints.txt")
}

fn golden() -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(golden_path()).unwrap_or_default();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| {
            let mut w = l.split_whitespace();
            Some((w.next()?.to_string(), w.next()?.to_string()))
        })
        .collect()
}

#[test]
fn every_scene_archives_the_same_bits_as_the_blessed_build() {
    let tmp = tempfile::tempdir().unwrap();
    let mut found = BTreeMap::new();
    let mut missing = Vec::new();
    for (name, yaml, need) in RUNS {
        let p = tmp.path().join(format!("{name}.yaml"));
        std::fs::write(&p, yaml).unwrap();
        run_ok(
            Command::new(bin())
                .args(["--quiet", "--threads", "2", "--out"])
                .arg(tmp.path().join("out"))
                .arg("run")
                .arg(&p),
        );
        let dir = tmp.path().join("out").join(name);
        let hash = run_ok(
            Command::new(python())
                .arg(repo().join("tests/python/fingerprint.py"))
                .arg(&dir),
        );
        found.insert(name.to_string(), hash.trim().to_string());
        // A fingerprint of a run that never reached its phase would guard little.
        let results = dempipe::archive::h5::results_numbers(&dir.join("run.h5")).unwrap();
        for k in *need {
            if !results.get(*k).is_some_and(|v| *v > 0.0) {
                missing.push(format!("{name}: {k} = {:?}", results.get(*k)));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "runs that did not reach their phase: {missing:?}"
    );
    if std::env::var_os("DEMPIPE_BLESS").is_some() {
        let mut text = String::from(
            "# Archive fingerprints of tests/fingerprint.rs (scene, SHA-256 of tests/python/fingerprint.py).\n",
        );
        for (k, v) in &found {
            text.push_str(&format!("{k} {v}\n"));
        }
        std::fs::write(golden_path(), text).unwrap();
        return;
    }
    let want = golden();
    let differ: Vec<String> = found
        .iter()
        .filter(|(k, v)| want.get(*k) != Some(*v))
        .map(|(k, v)| format!("{k}: {v}, blessed {:?}", want.get(k)))
        .collect();
    assert!(
        differ.is_empty(),
        "archives differ from tests/fingerprints.txt (re-bless with DEMPIPE_BLESS=1 only if the change is meant to alter results):\n{}",
        differ.join("\n")
    );
    assert_eq!(
        want.len(),
        RUNS.len(),
        "tests/fingerprints.txt lists other scenes"
    );
}
