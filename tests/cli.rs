//! End to end through the binary: bad pipelines, pack -> run -> inspect, archives checked against
//! `schemas/` by the real Python readers, thread-count determinism and resume.

use crate::common;
use common::*;
use std::path::Path;
use std::process::Command;

#[test]
fn bad_pipelines_give_their_expected_messages() {
    let dir = repo().join("tests/pipelines/bad");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .expect("first line '# expect: ...'");
        let out = Command::new(bin())
            .arg("validate")
            .arg(&path)
            .output()
            .unwrap();
        let all = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(out.status.code(), Some(1), "{}: {all}", path.display());
        assert!(!all.contains("panicked"), "{}: {all}", path.display());
        assert!(
            all.contains(expect),
            "{}: expected '{expect}' in:\n{all}",
            path.display()
        );
        n += 1;
    }
    assert!(n >= 8);
}

#[test]
fn shipped_pipelines_validate() {
    for entry in std::fs::read_dir(repo().join("pipelines")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "yaml") {
            let out = Command::new(bin())
                .arg("validate")
                .arg(&path)
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{}: {}",
                path.display(),
                String::from_utf8_lossy(&out.stdout)
            );
        }
    }
    // And against the published JSON schema of a pipeline (PyYAML comes with Snakemake).
    let check = "import glob, json, sys, jsonschema, yaml\n\
                 s = json.load(open(sys.argv[1]))\n\
                 for f in sorted(glob.glob(sys.argv[2] + '/*.yaml')):\n    \
                 jsonschema.validate(yaml.safe_load(open(f)), s)\n\
                 print('ok')";
    let out = run_ok(
        Command::new(python())
            .arg("-c")
            .arg(check)
            .arg(repo().join("schemas/pipeline.schema.json"))
            .arg(repo().join("pipelines")),
    );
    assert_eq!(out.trim(), "ok");
}

/// The shipped schema and key table are what the code generates: a default, range or key
/// changed in the code without regenerating them fails here (`dempipe validate --schema >
/// schemas/pipeline.schema.json`, `dempipe validate --keys > docs/keys.md`).
#[test]
fn shipped_schema_and_key_table_are_generated() {
    for (flag, file) in [
        ("--schema", "schemas/pipeline.schema.json"),
        ("--keys", "docs/keys.md"),
    ] {
        let generated = run_ok(Command::new(bin()).args(["validate", flag]));
        let shipped = std::fs::read_to_string(repo().join(file)).unwrap();
        assert!(
            generated == shipped,
            "{file} is not what `dempipe validate {flag}` prints: regenerate it"
        );
    }
    // The schema carries the resolver's defaults and ranges, and a validator applies them.
    let check = "import json, sys, jsonschema\n\
                 s = json.load(open(sys.argv[1]))\n\
                 sp = s['$defs']['RawSpecimen']['properties']\n\
                 assert sp['rmin']['default'] == 0.0005 and sp['rmin']['x-unit'] == 'm', sp['rmin']\n\
                 assert sp['width']['x-range'] == '>= 10 rmax', sp['width']\n\
                 bad = [{'scene': 'ucs', 'specimen': {'rmin': -1}}, {'scene': 'ucs', 'bogus': 1},\n       \
                 {'scene': 'ucs', 'specimen': {'fill': 'sideways'}}, {'scene': 'rotate'},\n       \
                 {'scene': 'ucs', 'calibrate': {}}, {'specimen': {}}]\n\
                 for b in bad:\n    \
                 try:\n        jsonschema.validate(b, s)\n        print('accepted', b); sys.exit(1)\n    \
                 except jsonschema.ValidationError:\n        pass\n\
                 jsonschema.validate({'scene': 'ucs', 'specimen': {'rmin': '0.4 mm'}}, s)\n\
                 print('ok')";
    let out = run_ok(
        Command::new(python())
            .arg("-c")
            .arg(check)
            .arg(repo().join("schemas/pipeline.schema.json")),
    );
    assert_eq!(out.trim(), "ok");
}

const TINY: &str = "name: tiny
seed: 3
specimen:
  width: 16 mm
  height: 32 mm
  rmin: 0.5 mm
  rmax: 1.0 mm
scene: ucs
loading:
  velocity: 0.5 m/s
  max_steps: 3000
record:
  series_every: 100
  frame_every: 500
  checkpoint_every: 1000
  mcap: true
";

fn run_tiny(dir: &Path, yaml: &str, threads: usize) -> std::process::Output {
    let p = dir.join("tiny.yaml");
    std::fs::write(&p, yaml).unwrap();
    Command::new(bin())
        .args(["--quiet", "--threads", &threads.to_string(), "--out"])
        .arg(dir.join("out"))
        .arg("run")
        .arg(&p)
        .output()
        .unwrap()
}

/// `run_tiny` that must succeed (its stderr is the failure message).
fn run_tiny_ok(dir: &Path, yaml: &str, threads: usize) {
    let out = run_tiny(dir, yaml, threads);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Check a run directory against `schemas/` with the real readers (`flags` of check_archive.py).
fn check_archive(run_dir: &Path, flags: &[&str]) {
    let out = Command::new(python())
        .arg(repo().join("tests/python/check_archive.py"))
        .arg(run_dir)
        .args(flags)
        .output()
        .unwrap();
    let text = output_text(&out);
    assert!(out.status.success(), "archive check failed:\n{text}");
    assert!(text.contains(" 0 failed"), "{text}");
}

#[test]
fn pack_run_inspect_and_archives_match_the_schema() {
    let tmp = tempfile::tempdir().unwrap();
    run_tiny_ok(tmp.path(), TINY, 2);
    let run_dir = tmp.path().join("out/tiny");
    for f in [
        "pack.h5",
        "run.h5",
        "events.parquet",
        "series.parquet",
        "run.mcap",
        "run.xdmf",
    ] {
        assert!(run_dir.join(f).exists(), "{f} missing");
    }
    assert!(
        !run_dir.join("checkpoint.h5").exists(),
        "a finished run keeps no checkpoint file"
    );
    check_archive(&run_dir, &["--dry", "--h5dump", "--mcap"]);
    let insp = Command::new(bin())
        .arg("inspect")
        .arg(&run_dir)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&insp.stdout);
    assert!(insp.status.success());
    for needle in [
        "/frames/position",
        "schema_version = 1.6.0",
        "/results/",
        "ucs_pa",
        "elastic_method",
    ] {
        assert!(text.contains(needle), "inspect lacks {needle}:\n{text}");
    }
    assert!(!text.contains("/flow"), "a dry scene writes no /flow");
    // Dtypes in plain words, integers as integers.
    assert!(text.contains("/particles/group ["), "{text}");
    assert!(
        text.contains("] u8 [1]") && text.contains("] f64 [m]"),
        "{text}"
    );
    assert!(text.contains("@seed = 3\n"), "{text}");
    assert!(text.contains("column step u64 [1]"), "{text}");
    assert!(!text.contains("Ok(") && !text.contains("e0\n"), "{text}");
    // The JSON form agrees with h5py on every dataset's shape and dtype, and with pyarrow on
    // every column.
    let insp = Command::new(bin())
        .args(["inspect", "--json"])
        .arg(&run_dir)
        .output()
        .unwrap();
    assert!(insp.status.success());
    let json_path = tmp.path().join("inspect.json");
    std::fs::write(&json_path, &insp.stdout).unwrap();
    python_ok(
        r#"
import json, sys, h5py, pyarrow.parquet as pq
doc = json.load(open(sys.argv[1]))
names = {f["path"].rsplit("/", 1)[-1]: f for f in doc["files"]}
assert {"pack.h5", "run.h5", "events.parquet", "series.parquet", "run.mcap"} <= set(names), names
run = names["run.h5"]
assert run["attributes"]["seed"] == 3 and isinstance(run["attributes"]["seed"], int)
items = {i["path"]: i for i in run["items"]}
n = 0
with h5py.File(run["path"]) as f:
    def visit(name, obj):
        global n
        if isinstance(obj, h5py.Dataset) and not name.startswith("checkpoint"):
            it = items["/" + name]
            assert tuple(it["shape"]) == obj.shape, (name, it, obj.shape)
            want = "string" if obj.dtype.kind == "O" else obj.dtype.kind + str(8 * obj.dtype.itemsize)
            assert it["dtype"] == want, (name, it["dtype"], want)
            n += 1
    f.visititems(visit)
assert n >= 8, n
ev = names["events.parquet"]
t = pq.read_table(ev["path"])
assert ev["rows"] == t.num_rows
assert [c["name"] for c in ev["columns"]] == t.column_names
"#,
        &json_path,
    );
    // `analyse` takes any archive file of a run directory as that directory...
    let an = Command::new(bin())
        .args(["--quiet", "analyse"])
        .arg(run_dir.join("run.h5"))
        .output()
        .unwrap();
    assert!(
        an.status.success() && run_dir.join("analysis/report.md").exists(),
        "{}",
        String::from_utf8_lossy(&an.stderr)
    );
    // ...and refuses an archive file it does not know with what it expected.
    let odd = tmp.path().join("copy.h5");
    std::fs::copy(run_dir.join("run.h5"), &odd).unwrap();
    let an = Command::new(bin())
        .arg("analyse")
        .arg(&odd)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&an.stderr);
    assert_eq!(an.status.code(), Some(1), "{err}");
    assert!(
        err.contains("copy.h5: an HDF5 file, but not one of a run directory's files")
            && err.contains("run.h5, pack.h5"),
        "{err}"
    );
    // `inspect` takes archive files (any .h5 or .parquet) but says what it expected otherwise.
    let yaml = tmp.path().join("tiny.yaml");
    let o = Command::new(bin())
        .arg("inspect")
        .arg(&yaml)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("tiny.yaml: not an archive file; inspect takes a run directory"),
        "{err}"
    );
    // A second run reuses the fresh packing.
    let p = tmp.path().join("tiny.yaml");
    let again = Command::new(bin())
        .args(["--out"])
        .arg(tmp.path().join("out"))
        .arg("run")
        .arg(&p)
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&again.stderr).contains("is up to date"));
    // Changing the specimen makes it stale.
    std::fs::write(&p, TINY.replace("seed: 3", "seed: 4")).unwrap();
    let stale = Command::new(bin())
        .args(["--out"])
        .arg(tmp.path().join("out"))
        .arg("pack")
        .arg(&p)
        .output()
        .unwrap();
    assert!(
        String::from_utf8_lossy(&stale.stderr).contains("stale"),
        "{}",
        String::from_utf8_lossy(&stale.stderr)
    );
}

/// Everything but provenance timestamps, via the real readers.
fn fingerprint(run_dir: &Path) -> String {
    let script = r#"
import sys, hashlib, h5py, pyarrow.parquet as pq
d = sys.argv[1]
h = hashlib.sha256()
with h5py.File(d + '/run.h5') as f:
    def visit(name, obj):
        if isinstance(obj, h5py.Dataset) and not name.startswith('results'):
            h.update(name.encode()); h.update(obj[()].tobytes())
    f.visititems(visit)
for t in ('events', 'series'):
    tab = pq.read_table(f'{d}/{t}.parquet')
    for c in tab.column_names:
        h.update(c.encode()); h.update(repr(tab.column(c).to_pylist()).encode())
print(h.hexdigest())
"#;
    let out = Command::new(python())
        .arg("-c")
        .arg(script)
        .arg(run_dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

#[test]
fn one_and_two_threads_give_bit_identical_archives() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    run_tiny_ok(a.path(), TINY, 1);
    run_tiny_ok(b.path(), TINY, 2);
    assert_eq!(
        fingerprint(&a.path().join("out/tiny")),
        fingerprint(&b.path().join("out/tiny"))
    );
}

/// A specimen large enough that every parallel loop of the step is cut into several pieces
/// (about 800 particles and 1,600 bonds; pieces of 512), loaded fast enough to crack: 1, 2 and 3
/// threads give the same archive, events included.
#[test]
fn a_specimen_cut_into_many_pieces_gives_the_same_archive_on_1_2_and_3_threads() {
    let yaml = TINY
        .replace("width: 16 mm", "width: 30 mm")
        .replace("height: 32 mm", "height: 60 mm")
        .replace("velocity: 0.5 m/s", "velocity: 8 m/s")
        .replace("max_steps: 3000", "max_steps: 16000");
    let dirs: Vec<_> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
    for (t, d) in dirs.iter().enumerate() {
        run_tiny_ok(d.path(), &yaml, t + 1);
    }
    let run = |d: &tempfile::TempDir| d.path().join("out/tiny");
    let h = hdf5::File::open(run(&dirs[0]).join("run.h5")).unwrap();
    let n = h.dataset("particles/id").unwrap().size();
    assert!(
        n > 512,
        "only {n} particles: the loops are not cut into pieces"
    );
    let out = Command::new(python())
        .arg("-c")
        .arg("import sys, pyarrow.parquet as pq; print(pq.read_table(sys.argv[1]).num_rows)")
        .arg(run(&dirs[0]).join("events.parquet"))
        .output()
        .unwrap();
    let rows: usize = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
    assert!(rows > 20, "only {rows} events: the run did not crack");
    let first = fingerprint(&run(&dirs[0]));
    for d in &dirs[1..] {
        assert_eq!(first, fingerprint(&run(d)));
    }
}

#[test]
fn resumed_run_equals_uninterrupted_run() {
    let yaml = TINY
        .replace("max_steps: 3000", "max_steps: 60000")
        .replace("checkpoint_every: 1000", "checkpoint_every: 2000")
        .replace("velocity: 0.5 m/s", "velocity: 0.05 m/s")
        // Interaction forces recorded too: a resume must carry them over frame for frame.
        .replace("  mcap: true\n", "  interactions: true\n");
    // A checkpoint continues only its own run: other loading is refused; a higher cap is not,
    // and the run resumed under it equals one made with that cap from the start.
    let other = yaml.replace("velocity: 0.05 m/s", "velocity: 0.06 m/s");
    let longer = yaml.replace("max_steps: 60000", "max_steps: 70000");
    assert!(other != yaml && longer != yaml);
    assert_resume_equals_uninterrupted_with(&yaml, &longer, "tiny", Some(&other));
}

/// Run `yaml` once to the end; run it again, kill it hard once it has written a checkpoint and
/// resume it: both archives must agree in every bit (provenance timestamps aside).
fn assert_resume_equals_uninterrupted(yaml: &str, name: &str) {
    assert_resume_equals_uninterrupted_with(yaml, yaml, name, None)
}

/// As above, the interrupted run started as `first` and resumed as `resumed` (the uninterrupted
/// run is made from `resumed`); with `refused`, a resume under those settings is tried first and
/// must fail, keeping the checkpoint.
fn assert_resume_equals_uninterrupted_with(
    first: &str,
    resumed: &str,
    name: &str,
    refused: Option<&str>,
) {
    let yaml = first;
    let full = tempfile::tempdir().unwrap();
    run_tiny_ok(full.path(), resumed, 2);
    let cut = tempfile::tempdir().unwrap();
    let p = cut.path().join("tiny.yaml");
    std::fs::write(&p, yaml).unwrap();
    let mut child = Command::new(bin())
        .args(["--quiet", "--out"])
        .arg(cut.path().join("out"))
        .arg("run")
        .arg(&p)
        .spawn()
        .unwrap();
    let cp = cut.path().join(format!("out/{name}/checkpoint.h5"));
    let t0 = std::time::Instant::now();
    while !cp.exists() && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(
        !status.success(),
        "the run finished before it could be interrupted"
    );
    assert!(cp.exists());
    let resume = |text: &str| {
        std::fs::write(&p, text).unwrap();
        Command::new(bin())
            .args(["--quiet", "--out"])
            .arg(cut.path().join("out"))
            .arg("run")
            .arg(&p)
            .arg("--resume")
            .output()
            .unwrap()
    };
    if let Some(other) = refused {
        let out = resume(other);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success()
                && err.contains("other settings")
                && err.contains("checkpoint.h5"),
            "{err}"
        );
        assert!(cp.exists(), "a refused resume must keep the checkpoint");
    }
    let out = resume(resumed);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        fingerprint(&full.path().join(format!("out/{name}"))),
        fingerprint(&cut.path().join(format!("out/{name}")))
    );
}

/// A fluid scene resumed after injection started, from a checkpoint between two fluid steps
/// (fluid every 3rd step, checkpoints every 14,000): pore network, flow frames, borehole
/// pressure and cracks continue bit for bit.
#[test]
fn resumed_hydrofrac_run_equals_uninterrupted_run() {
    let yaml = TINY_HYDROFRAC
        .replace(
            "record: {series_every: 100, frame_every: 10000, checkpoint_every: 10000}",
            "numerics: {fluid_every: 3}\nrecord: {series_every: 100, frame_every: 2000, checkpoint_every: 14000}",
        );
    assert!(yaml.contains("checkpoint_every: 14000"));
    assert_resume_equals_uninterrupted(&yaml, "tiny_hf");
}

/// The sand scene resumed during injection: spring-held walls, the rigid casing, re-forming sand
/// springs and a network that has regrouped and been triangulated again.
#[test]
fn resumed_sand_run_equals_uninterrupted_run() {
    let yaml = TINY_SAND.replace(
        "record: {series_every: 200, frame_every: 10000, checkpoint_every: 10000}",
        "numerics: {fluid_every: 3}\nrecord: {series_every: 200, frame_every: 4000, checkpoint_every: 14000}",
    );
    assert!(yaml.contains("checkpoint_every: 14000"));
    assert_resume_equals_uninterrupted(&yaml, "tiny_sand");
}

/// The biaxial test resumed in its axial phase: the top platen left servo control, the gauges
/// were placed at the start of axial loading.
#[test]
fn resumed_biaxial_run_equals_uninterrupted_run() {
    let yaml = "\
name: tiny_bi
seed: 1
scene: biaxial
specimen: {width: 30 mm, height: 60 mm, rmin: 1.0 mm, rmax: 2.0 mm}
material: {bond: sand, density: 2660 kg/m3, young_modulus: 500 MPa, poisson_ratio: 0.2, friction: 2.5, bond_max_stress: 0.3 MPa, bond_max_strain: 0.01}
loading: {confining_x: 3 MPa, confining_y: 3 MPa, wall_friction: 0, velocity: 0.4 m/s, max_strain: 0.05, stop_below_peak: 0.9, max_steps: 400000}
numerics: {max_overlap: 0.45}
record: {series_every: 100, frame_every: 5000, checkpoint_every: 20000}
";
    assert_resume_equals_uninterrupted(yaml, "tiny_bi");
}

/// Radial control resumed in the middle of a control interval (the servo's memory and the
/// platen's speed are in the checkpoint), and under roll-back at an interval's end, judged at
/// the ends or continuously.
#[test]
fn resumed_radial_control_run_equals_uninterrupted_run() {
    let servo = "\
name: tiny_rc
seed: 2
scene: ucs_radial_control
specimen: {width: 16 mm, height: 32 mm, rmin: 0.5 mm, rmax: 1.0 mm}
material: {tensile_strength: 100 GPa, shear_strength: 1000 GPa}
loading: {velocity: 0.5 m/s, radial_strain_rate: 4 1/s, max_steps: 80000, max_strain: 0.5}
record: {series_every: 500, frame_every: 20000, checkpoint_every: 11000}
";
    assert_resume_equals_uninterrupted(servo, "tiny_rc");
    // Roll-back judged at the ends, and continuous: whether the checks are armed is in the
    // checkpoint too (at 1% the resumed interval repeats inside itself, so a resume that forgot
    // the arming differs; at 1.5% it did not).
    for (control, every) in [
        ("control_interval: 2000", 10000),
        (
            "control_interval: 8000, control_check: continuous, control_tolerance: 0.01",
            16000,
        ),
    ] {
        let rollback = servo
            .replace(
                "max_strain: 0.5}",
                &format!("max_strain: 0.5, control_method: rollback, {control}}}"),
            )
            .replace(
                "checkpoint_every: 11000",
                &format!("checkpoint_every: {every}"),
            );
        assert_resume_equals_uninterrupted(&rollback, "tiny_rc");
    }
}

#[test]
fn an_archive_of_an_unknown_major_version_is_refused_clearly() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("tiny.yaml");
    std::fs::write(&p, TINY).unwrap();
    let out = tmp.path().join("out");
    let pack = Command::new(bin())
        .arg("--quiet")
        .arg("--out")
        .arg(&out)
        .arg("pack")
        .arg(&p)
        .output()
        .unwrap();
    assert!(pack.status.success());
    let h5 = out.join("tiny/pack.h5");
    // Stale by its hash, so pack must rebuild it rather than read it...
    set_h5_attrs(&h5, &[("config_sha256", "x"), ("schema_version", "2.0.0")]);
    let again = Command::new(bin())
        .arg("--out")
        .arg(&out)
        .arg("pack")
        .arg(&p)
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&again.stderr).contains("stale"));
    // ...while a fresh file of major version 2 is refused by the reader, with the reason.
    set_h5_attrs(&h5, &[("schema_version", "2.0.0")]);
    let run = Command::new(bin())
        .arg("--out")
        .arg(&out)
        .arg("run")
        .arg(&p)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{err}");
    assert!(
        err.contains("schema_version 2.0.0 has major version 2"),
        "{err}"
    );
    let insp = Command::new(bin())
        .arg("inspect")
        .arg(&h5)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&insp.stderr);
    assert_eq!(insp.status.code(), Some(1));
    assert!(
        err.contains("schema_version 2.0.0 has major version 2")
            && err.contains("reads major version 1"),
        "{err}"
    );
}

/// `tests/python/check_viewers.py MODE... RUN_DIR`: must succeed and print `expect`.
fn viewer_ok(mode: &[&str], run_dir: &Path, expect: &str) -> String {
    let out = run_ok(
        Command::new(python())
            .arg(repo().join("tests/python/check_viewers.py"))
            .arg(mode[0])
            .arg(run_dir)
            .args(&mode[1..]),
    );
    assert!(out.contains(expect), "{out}");
    out
}

/// A run opens in ParaView (VTK's XDMF reader on run.xdmf: every frame's particles, their
/// velocities, and the bonds intact in that frame), in OVITO (`export --format lammps-dump`) and
/// in Foxglove's 3D and Plot panels (run.mcap), with the values of run.h5; bad export requests
/// are refused with what was expected.
#[test]
fn a_run_opens_in_paraview_and_ovito() {
    let tmp = tempfile::tempdir().unwrap();
    let yaml = TINY
        .replace(
            "velocity: 0.5 m/s\n  max_steps: 3000",
            "velocity: 2 m/s\n  max_steps: 60000",
        )
        .replace("frame_every: 500", "frame_every: 4000\n  velocities: true");
    assert!(yaml.contains("max_steps: 60000") && yaml.contains("velocities: true"));
    run_tiny_ok(tmp.path(), &yaml, 2);
    let run_dir = tmp.path().join("out/tiny");
    let out = viewer_ok(&["xdmf"], &run_dir, "xdmf ok");
    // Bonds broke during the run, so later frames draw fewer of them.
    python_ok(
        "import sys, h5py\nf = h5py.File(sys.argv[1])\nb = f['bonds/broken_step'][()]\nassert (b > 0).sum() >= 10, (b > 0).sum()",
        &run_dir.join("run.h5"),
    );
    assert!(!out.contains("'bond_cells': 0"), "{out}");
    let dump = tmp.path().join("two frames.lammpstrj");
    let exp = run_ok(
        Command::new(bin())
            .args(["export", "--frames", "0,last", "--output"])
            .arg(&dump)
            .arg(run_dir.join("events.parquet")),
    );
    assert!(exp.contains("export: 2 frames of"), "{exp}");
    let mut args = vec!["lammps"];
    let dump_text = dump.to_string_lossy().to_string();
    args.push(&dump_text);
    viewer_ok(&args, &run_dir, "lammps ok: 2 frames");
    // Foxglove: every scene message is valid under Foxglove's own published schema, the discs
    // are where run.h5 has the particles, and each crack has its segment.
    let schemas = std::env::var("DEMPIPE_FOXGLOVE_SCHEMAS")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| repo().join(".venv/foxglove-schemas"));
    assert!(
        schemas.join("SceneUpdate.json").exists(),
        "Foxglove's JSON schemas are missing at {} (make setup-test installs them)",
        schemas.display()
    );
    let schemas_text = schemas.to_string_lossy().to_string();
    viewer_ok(&["foxglove", &schemas_text], &run_dir, "foxglove ok: ");
    // `export --format xdmf` rewrites the same file the run wrote.
    let before = std::fs::read(run_dir.join("run.xdmf")).unwrap();
    run_ok(
        Command::new(bin())
            .args(["export", "--format", "xdmf"])
            .arg(&run_dir),
    );
    assert_eq!(before, std::fs::read(run_dir.join("run.xdmf")).unwrap());
    for (args, expect) in [
        (
            vec!["--frames", "9999"],
            "frame 9999 does not exist (the run has ",
        ),
        (vec!["--frames", "x"], "'x' is not a frame index"),
    ] {
        let o = Command::new(bin())
            .arg("export")
            .args(&args)
            .arg(&run_dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains(expect), "{expect} not in {err}");
    }
    let o = Command::new(bin())
        .arg("export")
        .arg(tmp.path().join("tiny.yaml"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("export takes a run directory"), "{err}");
}

/// Overwrite string attributes of an HDF5 file's root with h5py.
fn set_h5_attrs(path: &Path, attrs: &[(&str, &str)]) {
    let mut script = String::from("import h5py, sys\nwith h5py.File(sys.argv[1], 'r+') as f:\n");
    for (k, v) in attrs {
        script.push_str(&format!("    f.attrs['{k}'] = '{v}'\n"));
    }
    python_ok(&script, path);
}

/// Run a Python script on `arg` with the project's Python; it must succeed.
fn python_ok(script: &str, arg: &Path) {
    run_ok(Command::new(python()).arg("-c").arg(script).arg(arg));
}

const TINY_HYDROFRAC: &str = "\
name: tiny_hf
seed: 5
scene: hydrofrac_rock
specimen: {shape: borehole, width: 50 mm, height: 50 mm, borehole_radius: 6 mm, rmin: 0.75 mm, rmax: 1.5 mm}
material: {young_modulus: 66 GPa, stiffness_ratio: 0.55, shear_strength: 157.5 MPa, tensile_strength: 15.8 MPa, friction: 0.5, poisson_ratio: 0.25}
loading: {confining_x: 10 MPa, confining_y: 5 MPa, confine_tolerance: 0.05, max_steps: 30000}
fluid: {viscosity: 0.1 mPa.s, initial_aperture: 7e-7 m, pressurization_rate: 25 MPa/s, time_compression: 100000}
record: {series_every: 100, frame_every: 10000, checkpoint_every: 10000}
";

/// A fluid scene: run.h5 has a /flow group whose CSR layout is consistent, it matches the
/// schema, the series balance fluid volume, and the borehole pressurizes once injection starts.
#[test]
fn hydrofrac_archive_has_a_consistent_flow_group() {
    let tmp = tempfile::tempdir().unwrap();
    run_tiny_ok(tmp.path(), TINY_HYDROFRAC, 2);
    let run_dir = tmp.path().join("out/tiny_hf");
    check_archive(&run_dir, &["--h5dump"]);
    let script = r#"
import sys, h5py, numpy as np, polars as pl
d = sys.argv[1]
with h5py.File(d + '/run.h5') as f:
    fl = f['flow']
    nf = len(fl['step'])
    assert nf == len(f['frames/step']) and nf >= 3, nf
    do, vo, co = (fl[k][:] for k in ('frame_domain_offset', 'frame_vertex_offset', 'frame_channel_offset'))
    assert len(do) == nf + 1 and do[-1] == len(fl['domain/pressure']), (len(do), do[-1])
    assert vo[-1] == len(fl['domain/vertices']) and co[-1] == len(fl['channel/i'])
    vc = fl['domain/vertex_count'][:]
    for k in range(nf):
        assert vc[do[k]:do[k + 1]].sum() == vo[k + 1] - vo[k]
    assert (fl['domain/vertices'][:] < len(f['particles/id'])).all()
s = pl.read_parquet(d + '/series.parquet')
inj, dr, st = (s[c].to_numpy() for c in ('injected_volume_m2', 'drained_volume_m2', 'stored_volume_m2'))
err = np.abs((inj - dr) - (st - st[0])).max()
assert err <= 1e-9 * max(inj.max(), st[0]), err
on = s.filter(pl.col('injecting') == 1)
assert on.height > 10, on.height
p = on['borehole_pressure_pa'].to_numpy()
assert p[-1] > p[0] + 1e5, (p[0], p[-1])
print('ok')
"#;
    python_ok(script, &run_dir);
    // ParaView's reader sees the pore network's domains with their pressures, frame by frame.
    viewer_ok(&["xdmf"], &run_dir, "'domains': ");
    // The same scene on one thread is bit-identical.
    let one = tempfile::tempdir().unwrap();
    run_tiny_ok(one.path(), TINY_HYDROFRAC, 1);
    assert_eq!(
        fingerprint(&run_dir),
        fingerprint(&one.path().join("out/tiny_hf"))
    );
}

/// `numerics.fluid_every`: the network advancing every 4th step over 4 steps keeps the volume
/// balance exact and follows the every-step borehole pressure while it rises (within 2% of its
/// peak), and really solves less often.
#[test]
fn a_fluid_step_every_few_mechanical_steps_tracks_the_every_step_run() {
    let every = tempfile::tempdir().unwrap();
    run_tiny_ok(every.path(), TINY_HYDROFRAC, 2);
    let few = tempfile::tempdir().unwrap();
    let yaml = TINY_HYDROFRAC.replace("record: {", "numerics: {fluid_every: 4}\nrecord: {");
    run_tiny_ok(few.path(), &yaml, 2);
    let script = r#"
import sys, h5py, numpy as np, polars as pl
a, b = sys.argv[1], sys.argv[2]
def load(d):
    s = pl.read_parquet(d + '/series.parquet')
    with h5py.File(d + '/run.h5') as f:
        it = f['results'].attrs['fluid_solver_iterations']
    return s, it
(sa, ia), (sb, ib) = load(a), load(b)
inj, dr, st = (sb[c].to_numpy() for c in ('injected_volume_m2', 'drained_volume_m2', 'stored_volume_m2'))
err = np.abs((inj - dr) - (st - st[0])).max()
assert err <= 1e-9 * max(inj.max(), st[0]), err
n = min(sa.height, sb.height)
pa, pb = sa['borehole_pressure_pa'].to_numpy()[:n], sb['borehole_pressure_pa'].to_numpy()[:n]
k = int(np.argmax(pa))
assert pa[k] > 1e6, pa[k]
dev = np.abs(pa[:k] - pb[:k]).max() / pa[k]
assert dev <= 0.02, dev
assert ib < 0.5 * ia, (ia, ib)
print('ok', dev, ia, ib)
"#;
    run_ok(
        Command::new(python())
            .arg("-c")
            .arg(script)
            .arg(every.path().join("out/tiny_hf"))
            .arg(few.path().join("out/tiny_hf")),
    );
}

const TINY_SAND: &str = "\
name: tiny_sand
seed: 2
scene: hydrofrac_sand
specimen: {width: 60 mm, height: 60 mm, rmin: 1 mm, rmax: 2 mm}
loading: {max_steps: 40000}
fluid: {viscosity: 100 mPa.s, initial_aperture: 5 um, gap_max: 0.1 mm, initial_saturation: 1.0, thesis_rate: 10, compressed_rate: 100}
record: {series_every: 200, frame_every: 10000, checkpoint_every: 10000}
analyse: {}
";

/// The sand scene end to end: no rock bonds archived, a rigid casing, the thesis rate and the time
/// compression recorded, fluid volume balanced, a pattern written, 1 and 2 threads bit-identical.
#[test]
fn sand_run_records_the_thesis_rate_and_a_pattern() {
    let tmp = tempfile::tempdir().unwrap();
    run_tiny_ok(tmp.path(), TINY_SAND, 2);
    let run_dir = tmp.path().join("out/tiny_sand");
    check_archive(&run_dir, &[]);
    let script = r#"
import sys, h5py, numpy as np, polars as pl
d = sys.argv[1]
with h5py.File(d + '/run.h5') as f:
    r = f['results'].attrs
    assert 'bonds' not in f, 'sand archives no rock bonds'
    assert r['bonds'] == 0
    assert abs(r['thesis_rate_mpa_per_1e7_steps'] - 10) < 1e-9, r['thesis_rate_mpa_per_1e7_steps']
    assert abs(r['time_compression'] - 10) < 1e-12
    assert abs(r['pressurization_rate_pa_per_s'] - 1e7 / (1e7 * 3.6e-8)) < 1e-3
    assert r['casing_distortion_m'] < 1e-12, r['casing_distortion_m']
    assert 0 <= r['max_kinetic_share'] < 1, r['max_kinetic_share']
    assert (f['particles/group'][:] == 5).sum() > 20
s = pl.read_parquet(d + '/series.parquet')
inj, dr, st = (s[c].to_numpy() for c in ('injected_volume_m2', 'drained_volume_m2', 'stored_volume_m2'))
err = np.abs((inj - dr) - (st - st[0])).max()
assert err <= 1e-9 * max(inj.max(), st[0]), err
on = s.filter(pl.col('injecting') == 1)
assert on.height > 10 and on['borehole_pressure_pa'].max() > 1e5, on.height
p = pl.read_parquet(d + '/analysis/pattern.parquet')
assert p.height == 1 and p['pattern'][0] in ('NF', 'SF', 'CE', 'LF', 'BF', 'UN'), p
print('ok', p['pattern'][0], p['rule'][0])
"#;
    python_ok(script, &run_dir);
    let one = tempfile::tempdir().unwrap();
    run_tiny_ok(one.path(), TINY_SAND, 1);
    assert_eq!(
        fingerprint(&run_dir),
        fingerprint(&one.path().join("out/tiny_sand"))
    );
}
