//! `calibrate.h5`: every trial of a calibration (its parameters, the macro-properties measured,
//! the error per target, each run's seed, stop kind and wall time) and the chosen set, with the
//! provenance every archive carries. Plain types in, plain types out: no physics here.

use super::h5::{annotate, num_attr, read_str_attr, str_attr, vec1, vlu, write_provenance};
use super::{ArchiveError, Provenance};
use hdf5::types::VarLenUnicode;
use hdf5::{File, Group};
use ndarray::Array2;
use std::path::Path;

type R<T> = Result<T, ArchiveError>;

/// One target as the file holds it.
#[derive(Debug, Clone)]
pub struct TargetRow {
    pub name: String,
    pub value: f64,
    pub tolerance: f64,
    /// relative or absolute.
    pub tolerance_kind: String,
    pub units: String,
}

/// One free parameter.
#[derive(Debug, Clone)]
pub struct FreeRow {
    /// The pipeline key it sets (`material.young_modulus`).
    pub key: String,
    pub lo: f64,
    pub hi: f64,
    pub start: f64,
    pub fitted: f64,
    pub units: String,
}

/// One run of one trial.
#[derive(Debug, Clone)]
pub struct RunRow {
    pub trial: u32,
    pub test: String,
    pub seed: u64,
    /// Per target; NaN where this test does not measure it.
    pub measured: Vec<f64>,
    pub stop_kind: String,
    pub wall_seconds: f64,
    /// Relative to the calibration's directory.
    pub run_dir: String,
}

/// A whole calibration.
#[derive(Debug, Clone)]
pub struct CalibrationFile {
    pub targets: Vec<TargetRow>,
    pub free: Vec<FreeRow>,
    /// [trial][free parameter], SI.
    pub params: Vec<Vec<f64>>,
    /// [trial][target], mean over the seeds.
    pub measured: Vec<Vec<f64>>,
    /// [trial][target]: fraction (or absolute for nu).
    pub error: Vec<Vec<f64>>,
    /// [trial]: worst error in units of its tolerance.
    pub score: Vec<f64>,
    pub runs: Vec<RunRow>,
    /// converged, unreachable, budget or failed.
    pub status: String,
    pub message: String,
    /// 1-based trial whose parameters are the fitted set.
    pub chosen_trial: u32,
    pub wall_seconds: f64,
}

fn matrix(
    g: &Group,
    name: &str,
    rows: &[Vec<f64>],
    cols: usize,
    units: &str,
    desc: &str,
) -> hdf5::Result<()> {
    let flat: Vec<f64> = rows.iter().flat_map(|r| r.iter().copied()).collect();
    let arr = Array2::from_shape_vec((rows.len(), cols), flat).expect("rectangular rows");
    let ds = g.new_dataset_builder().with_data(&arr).create(name)?;
    annotate(&ds, units, desc)
}

fn strings(g: &Group, name: &str, v: &[String], desc: &str) -> hdf5::Result<()> {
    let data: Vec<VarLenUnicode> = v.iter().map(|s| vlu(s)).collect();
    vec1(g, name, &data, "", desc)
}

pub fn write(path: &Path, c: &CalibrationFile, prov: &Provenance) -> R<()> {
    super::write_atomic(path, |tmp| {
        let e = ArchiveError::h5(path);
        let f = File::create(tmp).map_err(&e)?;
        write_provenance(&f, prov).map_err(&e)?;
        str_attr(&f, "status", &c.status).map_err(&e)?;
        str_attr(&f, "message", &c.message).map_err(&e)?;
        num_attr(&f, "chosen_trial", c.chosen_trial).map_err(&e)?;
        num_attr(&f, "trials", c.params.len() as u32).map_err(&e)?;
        num_attr(&f, "wall_seconds", c.wall_seconds).map_err(&e)?;
        let g = f.create_group("targets").map_err(&e)?;
        let names: Vec<String> = c.targets.iter().map(|t| t.name.clone()).collect();
        strings(&g, "name", &names, "Target macro-property").map_err(&e)?;
        let v: Vec<f64> = c.targets.iter().map(|t| t.value).collect();
        vec1(&g, "value", &v, "SI (see units)", "Target value").map_err(&e)?;
        let v: Vec<f64> = c.targets.iter().map(|t| t.tolerance).collect();
        vec1(
            &g,
            "tolerance",
            &v,
            "1 or SI",
            "Tolerance: a fraction (relative) or in the target's units (absolute)",
        )
        .map_err(&e)?;
        let v: Vec<String> = c.targets.iter().map(|t| t.tolerance_kind.clone()).collect();
        strings(&g, "tolerance_kind", &v, "relative or absolute").map_err(&e)?;
        let v: Vec<String> = c.targets.iter().map(|t| t.units.clone()).collect();
        strings(&g, "units", &v, "SI units of value").map_err(&e)?;
        let g = f.create_group("free").map_err(&e)?;
        let v: Vec<String> = c.free.iter().map(|p| p.key.clone()).collect();
        strings(&g, "key", &v, "Pipeline key of the free micro-parameter").map_err(&e)?;
        for (name, get, desc) in [
            (
                "lower",
                (|p: &FreeRow| p.lo) as fn(&FreeRow) -> f64,
                "Lower bound",
            ),
            ("upper", |p| p.hi, "Upper bound"),
            ("start", |p| p.start, "Value of the first trial"),
            ("fitted", |p| p.fitted, "Value of the chosen trial"),
        ] {
            let v: Vec<f64> = c.free.iter().map(get).collect();
            vec1(&g, name, &v, "SI (see units)", desc).map_err(&e)?;
        }
        let v: Vec<String> = c.free.iter().map(|p| p.units.clone()).collect();
        strings(&g, "units", &v, "SI units").map_err(&e)?;
        let g = f.create_group("trials").map_err(&e)?;
        let (np, nt) = (c.free.len(), c.targets.len());
        matrix(
            &g,
            "params",
            &c.params,
            np,
            "SI (see /free/units)",
            "[trial, free parameter]",
        )
        .map_err(&e)?;
        matrix(
            &g,
            "measured",
            &c.measured,
            nt,
            "SI (see /targets/units)",
            "[trial, target]: mean over the seeds",
        )
        .map_err(&e)?;
        matrix(&g, "error", &c.error, nt, "1 or SI", "[trial, target]: (measured - target) / target, or measured - target for absolute tolerances").map_err(&e)?;
        vec1(
            &g,
            "score",
            &c.score,
            "1",
            "Worst |error| / tolerance (at most 1: every target met)",
        )
        .map_err(&e)?;
        let g = f.create_group("runs").map_err(&e)?;
        let v: Vec<u32> = c.runs.iter().map(|r| r.trial).collect();
        vec1(&g, "trial", &v, "1", "1-based trial").map_err(&e)?;
        let v: Vec<String> = c.runs.iter().map(|r| r.test.clone()).collect();
        strings(&g, "test", &v, "Scene of the run").map_err(&e)?;
        let v: Vec<u64> = c.runs.iter().map(|r| r.seed).collect();
        vec1(&g, "seed", &v, "1", "Packing seed").map_err(&e)?;
        let rows: Vec<Vec<f64>> = c.runs.iter().map(|r| r.measured.clone()).collect();
        matrix(
            &g,
            "measured",
            &rows,
            nt,
            "SI (see /targets/units)",
            "[run, target]; NaN where the test does not measure it",
        )
        .map_err(&e)?;
        let v: Vec<String> = c.runs.iter().map(|r| r.stop_kind.clone()).collect();
        strings(
            &g,
            "stop_kind",
            &v,
            "How the run ended (/results/stop_kind of its run.h5)",
        )
        .map_err(&e)?;
        let v: Vec<f64> = c.runs.iter().map(|r| r.wall_seconds).collect();
        vec1(&g, "wall_seconds", &v, "s", "Wall time of the run").map_err(&e)?;
        let v: Vec<String> = c.runs.iter().map(|r| r.run_dir.clone()).collect();
        strings(&g, "run_dir", &v, "Run directory, relative to calibrate.h5").map_err(&e)?;
        f.flush().map_err(&e)?;
        Ok(())
    })
}

/// The fitted values: (pipeline key, value [SI]) in the file's order, with the status.
pub fn read_fitted(path: &Path) -> R<(Vec<(String, f64)>, String)> {
    let f = super::h5::open_checked(path, "dempipe.calibrate")?;
    let e = ArchiveError::h5(path);
    let g = f.group("free").map_err(&e)?;
    let keys: Vec<VarLenUnicode> = g.dataset("key").and_then(|d| d.read_raw()).map_err(&e)?;
    let vals: Vec<f64> = g.dataset("fitted").and_then(|d| d.read_raw()).map_err(&e)?;
    let mut out = Vec::new();
    for (k, v) in keys.iter().zip(vals) {
        let k = super::h5::text(k).map_err(|message| ArchiveError::Format {
            path: path.into(),
            message,
        })?;
        out.push((k, v));
    }
    let status = read_str_attr(&f, "status").map_err(&e)?;
    Ok((out, status))
}
