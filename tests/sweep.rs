//! `dempipe sweep` end to end: a 2 x 2 grid plus one extra cell of a tiny UCS pipeline, the
//! summary read back by the Python readers, resumption, bad sweep files, and the emitted Snakemake
//! workflow run by the real `snakemake`.

use crate::common;
use common::*;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::SystemTime;

const CELLS: [&str; 5] = [
    "seed-1_velocity_m_s-0.5",
    "seed-1_velocity_m_s-1",
    "seed-2_velocity_m_s-0.5",
    "seed-2_velocity_m_s-1",
    "seed-5_velocity_m_s-0.25",
];

fn grid() -> PathBuf {
    repo().join("tests/pipelines/sweep_tiny_grid.yaml")
}

fn sweep(out: &Path, sweep_file: &Path, extra: &[&str]) -> Output {
    Command::new(bin())
        .arg("--quiet")
        .arg("--out")
        .arg(out)
        .arg("sweep")
        .arg(sweep_file)
        .args(extra)
        .output()
        .unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn sweep_ok(out: &Path, extra: &[&str]) -> String {
    let o = sweep(out, &grid(), extra);
    assert!(o.status.success(), "{}", text(&o));
    String::from_utf8_lossy(&o.stdout).to_string()
}

/// summary.parquet through polars and pyarrow: rows sorted by cell, units, file metadata.
fn read_summary(path: &Path) -> Value {
    let o = Command::new(python())
        .arg(repo().join("tests/python/read_summary.py"))
        .arg(path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn mtimes(runs: &Path) -> BTreeMap<String, SystemTime> {
    CELLS
        .iter()
        .filter_map(|c| {
            let m = std::fs::metadata(runs.join(c).join("run.h5")).ok()?;
            Some((c.to_string(), m.modified().unwrap()))
        })
        .collect()
}

#[test]
fn sweep_runs_every_cell_and_the_summary_has_one_row_each() {
    let tmp = tempfile::tempdir().unwrap();
    let stdout = sweep_ok(tmp.path(), &["--jobs", "2"]);
    assert!(stdout.contains("5 cells: 5 run, 0 skipped"), "{stdout}");
    let dir = tmp.path().join("tiny_grid");
    for c in CELLS {
        assert!(dir.join("cells").join(format!("{c}.yaml")).exists(), "{c}");
        assert!(dir.join("runs").join(c).join("run.h5").exists(), "{c}");
    }
    let s = read_summary(&dir.join("summary.parquet"));
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows.len(), CELLS.len());
    let expect = [(1.0, 0.5), (1.0, 1.0), (2.0, 0.5), (2.0, 1.0), (5.0, 0.25)];
    for ((r, c), (seed, v)) in rows.iter().zip(CELLS).zip(expect) {
        assert_eq!(r["cell"], c);
        assert_eq!(r["status"], "finished", "{r}");
        assert_eq!(r["seed"].as_f64(), Some(seed), "{r}");
        assert_eq!(r["velocity_m_s"].as_f64(), Some(v), "{r}");
        assert_eq!(r["speed_per_seed"].as_f64(), Some(v / seed), "{r}");
        assert_eq!(r["steps"].as_f64(), Some(1500.0), "{r}");
        assert!(r["particles"].as_f64().unwrap() > 100.0, "{r}");
        assert!(
            r["pattern"].is_null() && r["breakdown_pressure_pa"].is_null(),
            "{r}"
        );
    }
    // Different seeds pack differently: the cells really ran their own pipelines (seeds 1, 2
    // and 5; counts may agree by chance, the porosities do not).
    let porosity = |c: &str| -> String {
        let o = Command::new(python())
            .arg("-c")
            .arg("import sys, h5py; print(repr(h5py.File(sys.argv[1])['specimen'].attrs['porosity']))")
            .arg(dir.join("runs").join(c).join("pack.h5"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", text(&o));
        String::from_utf8_lossy(&o.stdout).trim().to_string()
    };
    let seeds: std::collections::BTreeSet<String> = [CELLS[0], CELLS[2], CELLS[4]]
        .iter()
        .map(|c| porosity(c))
        .collect();
    assert_eq!(seeds.len(), 3, "{seeds:?}");
    // Every column the schema requires, with its units; the others are the allowed extras.
    let schema: Value = serde_json::from_str(
        &std::fs::read_to_string(repo().join("schemas/archive.schema.json")).unwrap(),
    )
    .unwrap();
    let spec = &schema["sweep_files"]["summary.parquet"];
    let mut listed = Vec::new();
    for c in spec["columns"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        listed.push(name);
        assert_eq!(s["units"][name], c["units"], "{name}");
        assert!(rows[0].get(name).is_some(), "{name} missing");
    }
    let extras: Vec<&String> = s["units"]
        .as_object()
        .unwrap()
        .keys()
        .filter(|k| !listed.contains(&k.as_str()))
        .collect();
    assert_eq!(extras, ["seed", "speed_per_seed", "velocity_m_s"]);
    assert_eq!(s["units"]["velocity_m_s"], "m/s");
    assert_eq!(s["units"]["speed_per_seed"], "m/s/1");
    assert_eq!(s["units"]["wall_seconds"], "s");
    assert_eq!(s["meta"]["schema"], "dempipe.sweep.summary");
    let sha = dempipe::archive::sha256_hex(&std::fs::read(grid()).unwrap());
    assert_eq!(s["meta"]["sweep_sha256"].as_str(), Some(sha.as_str()));
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        md.contains("| velocity_m_s \\ speed_per_seed | 1 | 0.5 | 0.5 | 0.25 | 0.05 |"),
        "{md}"
    );
    // The whole sweep is one dataset: the gathered tables hold each cell's rows exactly, led by
    // the cell and its axis values, and the example answers its question from them.
    let csv = tmp.path().join("bvalue.csv");
    let o = Command::new(python())
        .arg(repo().join("examples/sweep_bvalue.py"))
        .arg(&dir)
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let check = r#"
import sys, polars as pl, pyarrow.parquet as pq
d = sys.argv[1]
for t in ("events", "series"):
    all = pl.read_parquet(f"{d}/{t}.parquet")
    assert all.columns[:3] == ["cell", "seed", "velocity_m_s"], all.columns
    meta = pq.read_metadata(f"{d}/{t}.parquet").metadata
    assert meta[b"schema"] == f"dempipe.sweep.{t}".encode() and meta[b"cells"] == b"5", meta
    assert pq.read_schema(f"{d}/{t}.parquet").field("velocity_m_s").metadata[b"units"] == b"m/s"
    s = pl.read_parquet(f"{d}/summary.parquet")
    n = 0
    for row in s.iter_rows(named=True):
        own = pl.read_parquet(f"{d}/runs/{row['cell']}/{t}.parquet")
        part = all.filter(pl.col("cell") == row["cell"])
        assert (part["seed"] == row["seed"]).all() and (part["velocity_m_s"] == row["velocity_m_s"]).all()
        assert part.drop("cell", "seed", "velocity_m_s").equals(own), (t, row["cell"])
        n += own.height
    assert n == all.height and (t == "events" or n > 0), (t, n, all.height)
b = pl.read_csv(sys.argv[2])
assert b["events"].sum() == pl.read_parquet(f"{d}/events.parquet").height, b
print("ok")
"#;
    let o = Command::new(python())
        .arg("-c")
        .arg(check)
        .arg(&dir)
        .arg(&csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn a_second_sweep_skips_finished_cells_and_reruns_a_deleted_one_alone() {
    let tmp = tempfile::tempdir().unwrap();
    sweep_ok(tmp.path(), &[]);
    let runs = tmp.path().join("tiny_grid/runs");
    let before = mtimes(&runs);
    assert_eq!(before.len(), CELLS.len());
    let stdout = sweep_ok(tmp.path(), &[]);
    assert!(stdout.contains("5 cells: 0 run, 5 skipped"), "{stdout}");
    assert_eq!(mtimes(&runs), before, "a fresh run was redone");

    std::fs::remove_file(runs.join(CELLS[2]).join("run.h5")).unwrap();
    let stdout = sweep_ok(tmp.path(), &[]);
    assert!(stdout.contains("5 cells: 1 run, 4 skipped"), "{stdout}");
    let after = mtimes(&runs);
    assert_eq!(after.len(), CELLS.len());
    for c in CELLS {
        if c == CELLS[2] {
            assert_ne!(after[c], before[c]);
        } else {
            assert_eq!(after[c], before[c], "{c} was rerun");
        }
    }
    // --summarize alone runs nothing, and a missing run shows as missing.
    std::fs::remove_file(runs.join(CELLS[0]).join("run.h5")).unwrap();
    let stdout = sweep_ok(tmp.path(), &["--summarize"]);
    assert!(!stdout.contains("run,"), "{stdout}");
    assert!(!runs.join(CELLS[0]).join("run.h5").exists());
    let s = read_summary(&tmp.path().join("tiny_grid/summary.parquet"));
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows[0]["status"], "missing");
    assert!(rows[0]["steps"].is_null());
    assert_eq!(rows[1]["status"], "finished");
}

/// A sweep file next to a copy of the tiny base, run through the binary; returns its output.
fn bad_sweep(body: &str) -> (String, Option<i32>) {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::copy(
        repo().join("tests/pipelines/sweep_tiny.yaml"),
        tmp.path().join("sweep_tiny.yaml"),
    )
    .unwrap();
    let file = tmp.path().join("bad_sweep.yaml");
    std::fs::write(&file, format!("name: bad\nbase: sweep_tiny.yaml\n{body}")).unwrap();
    let o = sweep(&tmp.path().join("out"), &file, &[]);
    let all = text(&o);
    assert!(!all.contains("panicked"), "{all}");
    assert!(
        !tmp.path().join("out/bad/runs").exists(),
        "nothing runs before every cell is valid: {all}"
    );
    (all, o.status.code())
}

#[test]
fn bad_sweep_files_fail_naming_the_file_and_the_key() {
    let axis = "axes:\n  - name: seed\n    key: seed\n    values: [1, 2]\n";
    let (all, code) = bad_sweep(&format!("{axis}jobs: 3\n"));
    assert_eq!(code, Some(1), "{all}");
    assert!(
        all.contains("bad_sweep.yaml") && all.contains("unknown field `jobs`"),
        "{all}"
    );

    let (all, code) = bad_sweep(&format!(
        "{axis}  - name: velocity_m_s\n    key: loading.velocity\n    values: [0.5, 1, 2]\n    set: [\"0.5 m/s\", \"1 m/s\"]\n"
    ));
    assert_eq!(code, Some(1), "{all}");
    assert!(
        all.contains("bad_sweep.yaml:10:")
            && all.contains("axes[1].set")
            && all.contains("has 2 entries but values has 3"),
        "{all}"
    );

    // Valid as a sweep, but a value makes the cell pipeline invalid: the cell, the pipeline key
    // and the axis that set it are named.
    let (all, code) = bad_sweep(&format!(
        "{axis}  - name: velocity_m_s\n    key: loading.velocity\n    values: [0.5, -1]\n    set: \"{{}} m/s\"\n"
    ));
    assert_eq!(code, Some(1), "{all}");
    assert!(
        all.contains("cell seed-1_velocity_m_s--1")
            && all.contains("seed-1_velocity_m_s--1.yaml")
            && all.contains("loading.velocity")
            && all.contains("set by axis velocity_m_s at")
            && all.contains("bad_sweep.yaml:8:"),
        "{all}"
    );
    assert!(
        !all.contains("velocity_m_s-0.5.yaml"),
        "valid cells are not reported: {all}"
    );

    // A key the pipeline does not have.
    let (all, code) =
        bad_sweep("axes:\n  - name: speed\n    key: loading.speed\n    values: [1]\n");
    assert_eq!(code, Some(1), "{all}");
    assert!(
        all.contains("unknown field `speed`") && all.contains("set by axis speed"),
        "{all}"
    );
}

/// The `snakemake` of the project's environment (installed by requirements-test.txt).
fn snakemake() -> Option<PathBuf> {
    let py = python();
    let beside = py.parent().map(|d| d.join("snakemake"));
    if let Some(p) = beside.filter(|p| p.exists()) {
        return Some(p);
    }
    std::env::var_os("PATH").and_then(|path| {
        std::env::split_paths(&path)
            .map(|d| d.join("snakemake"))
            .find(|p| p.exists())
    })
}

#[test]
fn the_snakemake_workflow_gives_the_same_summary_as_the_local_sweep() {
    // The test set-up installs snakemake: its absence is a broken set-up, not a reason to pass.
    let snakemake = snakemake().expect(
        "no snakemake executable beside the test Python or on PATH (make test installs \
         requirements-test.txt)",
    );
    let tmp = tempfile::tempdir().unwrap();
    let local = tmp.path().join("local");
    let cluster = tmp.path().join("cluster");
    let wf = tmp.path().join("wf");
    sweep_ok(&local, &[]);
    let stdout = sweep_ok(&cluster, &["--emit", "snakemake", wf.to_str().unwrap()]);
    assert!(stdout.contains("5 cells; workflow in"), "{stdout}");
    assert!(
        !cluster.join("tiny_grid/runs").exists(),
        "emitting runs nothing"
    );
    let snakefile = std::fs::read_to_string(wf.join("Snakefile")).unwrap();
    assert!(
        snakefile.contains("config.setdefault(\"dempipe\""),
        "{snakefile}"
    );
    let o = Command::new(&snakemake)
        .arg("-s")
        .arg(wf.join("Snakefile"))
        .args(["--cores", "2"])
        .current_dir(tmp.path())
        .env("PATH", {
            // snakemake runs its jobs with `bash`; keep the caller's PATH.
            std::env::var_os("PATH").unwrap_or_default()
        })
        .output()
        .unwrap();
    assert!(o.status.success(), "snakemake failed:\n{}", text(&o));
    let a = read_summary(&local.join("tiny_grid/summary.parquet"));
    let b = read_summary(&cluster.join("tiny_grid/summary.parquet"));
    let strip = |v: &Value| -> Vec<Value> {
        v["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                let mut r = r.clone();
                r.as_object_mut().unwrap().remove("wall_seconds");
                r
            })
            .collect()
    };
    assert_eq!(strip(&a).len(), CELLS.len());
    assert_eq!(strip(&a), strip(&b));
    // The local sweep sees the workflow's runs as finished and fresh.
    let stdout = sweep_ok(&cluster, &[]);
    assert!(stdout.contains("5 cells: 0 run, 5 skipped"), "{stdout}");
}

#[test]
fn a_failing_cell_keeps_its_stderr_and_does_not_stop_the_others() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::copy(
        repo().join("tests/pipelines/sweep_tiny.yaml"),
        tmp.path().join("sweep_tiny.yaml"),
    )
    .unwrap();
    // Valid pipelines both, but a 1 s step exceeds the critical one: that run fails at build.
    let file = tmp.path().join("dt.yaml");
    std::fs::write(
        &file,
        "name: dt\nbase: sweep_tiny.yaml\naxes:\n  - {name: dt_s, key: numerics.dt, values: [1e-9, 1], set: \"{} s\", units: s}\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    for attempt in 0..2 {
        let o = sweep(&out, &file, &[]);
        let all = text(&o);
        assert_eq!(o.status.code(), Some(1), "{all}");
        let counts = if attempt == 0 {
            "2 cells: 1 run, 0 skipped (finished and fresh), 1 failed"
        } else {
            "2 cells: 0 run, 1 skipped (finished and fresh), 1 failed"
        };
        assert!(all.contains(counts), "{all}");
        assert!(all.contains("1 of 2 cells failed: dt_s-1 "), "{all}");
    }
    let stderr = std::fs::read_to_string(out.join("dt/runs/dt_s-1/stderr.txt")).unwrap();
    assert!(
        stderr.contains("exceeds the critical time step"),
        "{stderr}"
    );
    let s = read_summary(&out.join("dt/summary.parquet"));
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows[0]["cell"], "dt_s-1");
    assert_eq!(rows[0]["status"], "failed");
    assert_eq!(rows[1]["cell"], "dt_s-1e-9");
    assert_eq!(rows[1]["status"], "finished");
}

#[test]
fn the_summary_takes_pattern_and_features_from_the_analysis() {
    let tmp = tempfile::tempdir().unwrap();
    sweep_ok(tmp.path(), &[]);
    let dir = tmp.path().join("tiny_grid");
    let analysis = dir.join("runs").join(CELLS[1]).join("analysis");
    std::fs::create_dir_all(&analysis).unwrap();
    let script = "import sys, pyarrow as pa, pyarrow.parquet as pq\n\
        f = pa.field('branch_count', pa.float64(), metadata={'units': '1'})\n\
        t = pa.table({'pattern': ['branched'], 'rule': ['more than 2 branches'], 'branch_count': [3.0]})\n\
        t = t.cast(pa.schema([t.schema.field('pattern'), t.schema.field('rule'), f]))\n\
        pq.write_table(t, sys.argv[1], compression='zstd')\n";
    let o = Command::new(python())
        .args(["-c", script])
        .arg(analysis.join("pattern.parquet"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let stdout = sweep_ok(tmp.path(), &["--summarize"]);
    assert!(!stdout.contains("run,"), "{stdout}");
    let s = read_summary(&dir.join("summary.parquet"));
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows[1]["pattern"], "branched");
    assert_eq!(rows[1]["pattern_rule"], "more than 2 branches");
    assert_eq!(rows[1]["feature_branch_count"].as_f64(), Some(3.0));
    assert_eq!(s["units"]["feature_branch_count"], "1");
    for k in [0, 2, 3, 4] {
        assert!(rows[k]["pattern"].is_null() && rows[k]["feature_branch_count"].is_null());
    }
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(md.contains("| 1 | branched | - |"), "{md}");
    assert!(dir.join("mobility_map.svg").exists());
}

/// Every shipped sweep file expands (emitting its workflow runs nothing) into cell pipelines that
/// validate.
#[test]
fn shipped_sweeps_expand_into_valid_pipelines() {
    let mut sweeps = 0;
    for entry in std::fs::read_dir(repo().join("pipelines/sweeps")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "yaml") {
            continue;
        }
        sweeps += 1;
        let tmp = tempfile::tempdir().unwrap();
        let wf = tmp.path().join("wf");
        let o = sweep(
            tmp.path(),
            &path,
            &["--emit", "snakemake", wf.to_str().unwrap()],
        );
        assert!(o.status.success(), "{}: {}", path.display(), text(&o));
        let cells: Vec<PathBuf> = std::fs::read_dir(tmp.path())
            .unwrap()
            .flat_map(|d| {
                std::fs::read_dir(d.unwrap().path().join("cells"))
                    .into_iter()
                    .flatten()
            })
            .map(|c| c.unwrap().path())
            .collect();
        assert!(!cells.is_empty(), "{}: no cells", path.display());
        for cell in cells {
            let v = Command::new(bin())
                .arg("validate")
                .arg(&cell)
                .output()
                .unwrap();
            assert!(v.status.success(), "{}: {}", cell.display(), text(&v));
        }
    }
    assert!(sweeps >= 4);
}
