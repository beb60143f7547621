//! Shared helpers for the integration tests.
#![allow(dead_code)]

use dempipe::config::{self, Pipeline};
use dempipe::pack::Packing;
use dempipe::scene::Scene;
use std::path::{Path, PathBuf};

pub fn pipeline(yaml: &str) -> Pipeline {
    config::parse(yaml, Path::new("test.yaml")).unwrap_or_else(|e| panic!("{:?}", e))
}

/// Two touching discs of radius r on the x axis, bonded.
pub fn two_discs(r: f64) -> Packing {
    Packing {
        radius: vec![r, r],
        position: vec![[0.0, 0.0], [2.0 * r, 0.0]],
        group: vec![0, 0],
        bonds: vec![[0, 1]],
        porosity: 0.0,
        mean_coordination: 1.0,
        min_coordination: 1,
        fabric: dempipe::pack::fabric::Fabric::of(&[[0.0, 0.0], [2.0 * r, 0.0]], [[0, 1]]),
    }
}

pub fn scene(yaml: &str, pack: &Packing) -> Scene {
    Scene::build(&pipeline(yaml), pack).expect("scene")
}

/// Deterministic pseudo-random numbers in [-1, 1) for initial conditions.
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_dempipe"))
}

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The project's Python with h5py, polars, pyarrow and mcap (installed by `make test`).
pub fn python() -> PathBuf {
    let p = std::env::var_os("DEMPIPE_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join(".venv/bin/python"));
    assert!(
        p.exists(),
        "{} not found: run the tests with `make test`, which installs the Python readers",
        p.display()
    );
    p
}

/// Run a command that must succeed (its stdout and stderr are the failure message); returns its
/// stdout.
pub fn run_ok(cmd: &mut std::process::Command) -> String {
    let out = cmd.output().expect("command starts");
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// A finished command's stdout and stderr together (for failure messages).
pub fn output_text(out: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}
