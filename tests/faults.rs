//! Output faults: an output root that cannot be written, a disk that fills during a run, and
//! paths with spaces and non-ASCII characters. Each fault gives a clear error naming the file,
//! never a panic, and leaves nothing half-written that looks valid. (A run directory of a newer
//! schema major version is refused in `tests/cli.rs`.)
//!
//! The read-only and full file systems are small tmpfs mounts made by the test, which needs root
//! (as the test machines run); without it the test fails saying so.

use crate::common;
use common::*;
use std::path::Path;
use std::process::{Command, Output};

const TINY: &str = "name: tiny
seed: 3
specimen: {width: 16 mm, height: 32 mm, rmin: 0.5 mm, rmax: 1.0 mm}
scene: ucs
loading: {velocity: 0.5 m/s, max_steps: 3000}
record: {series_every: 100, frame_every: 500, checkpoint_every: 1000, velocities: true}
";

fn run(pipeline: &Path, out: &Path) -> Output {
    Command::new(bin())
        .args(["--quiet", "--threads", "1", "--out"])
        .arg(out)
        .arg("run")
        .arg(pipeline)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// A tmpfs of `size` at `dir` (removed when the guard drops).
struct Mount(std::path::PathBuf);
impl Mount {
    fn new(dir: &Path, options: &str) -> Mount {
        std::fs::create_dir_all(dir).unwrap();
        let o = Command::new("mount")
            .args(["-t", "tmpfs", "-o", options, "tmpfs"])
            .arg(dir)
            .output()
            .expect("mount runs");
        assert!(
            o.status.success(),
            "cannot mount a tmpfs at {} (this test needs root): {}",
            dir.display(),
            stderr(&o)
        );
        Mount(dir.to_path_buf())
    }
}
impl Drop for Mount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// Files under `dir` whose names end in `.tmp` (a half-written file left behind).
fn leftovers(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(leftovers(&p));
            } else if p.to_string_lossy().ends_with(".tmp") {
                out.push(p.display().to_string());
            }
        }
    }
    out
}

#[test]
fn an_output_root_that_cannot_be_written_is_refused_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("tiny.yaml");
    std::fs::write(&p, TINY).unwrap();
    // Below a regular file.
    let file = tmp.path().join("a file");
    std::fs::write(&file, "x").unwrap();
    let o = run(&p, &file.join("out"));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("a file/out"),
        "the error names the path: {err}"
    );
    // On a read-only file system.
    let ro = tmp.path().join("ro");
    let _m = Mount::new(&ro, "ro,size=1m");
    let o = run(&p, &ro.join("out"));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains(&ro.join("out").display().to_string())
            && err.contains("Read-only file system"),
        "{err}"
    );
}

#[test]
fn a_full_disk_stops_the_run_with_a_clear_error_and_it_resumes_once_there_is_room() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("tiny.yaml");
    // Frames of about 12 kB each (234 particles, velocities): 2.5 MB fill up within the run.
    std::fs::write(
        &p,
        TINY.replace("max_steps: 3000", "max_steps: 40000")
            .replace("frame_every: 500", "frame_every: 100"),
    )
    .unwrap();
    let small = tmp.path().join("small");
    let _m = Mount::new(&small, "size=2500k");
    let o = run(&p, &small);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let dir = small.join("tiny");
    assert!(
        err.contains(&dir.display().to_string())
            && err.contains("bytes are free on its file system")
            && err.contains("dempipe run --resume"),
        "{err}"
    );
    assert_eq!(
        leftovers(&small),
        Vec::<String>::new(),
        "half-written files left"
    );
    // run.h5 is readable, does not claim a finished run, and every frame it holds is whole.
    let check = "import sys, h5py\nf = h5py.File(sys.argv[1])\nr = f['results'].attrs\nassert not r.get('stop_reason') and 'bytes are free' in r['error'], dict(r)\nn = len(f['frames/step'])\nassert n >= 3 and f['frames/position'][n - 1].shape[1] == 2, n\n";
    run_ok(
        Command::new(python())
            .arg("-c")
            .arg(check)
            .arg(dir.join("run.h5")),
    );
    // A second run stops the same way instead of taking the run for finished...
    let again = run(&p, &small);
    assert_eq!(again.status.code(), Some(1), "{}", stderr(&again));
    assert!(
        stderr(&again).contains("bytes are free"),
        "{}",
        stderr(&again)
    );
    // ...and once there is room, `run --resume` finishes it as if nothing had happened.
    let o = Command::new("mount")
        .args(["-o", "remount,size=32m"])
        .arg(&small)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let resumed = Command::new(bin())
        .args(["--quiet", "--threads", "1", "--out"])
        .arg(&small)
        .args(["run", "--resume"])
        .arg(&p)
        .output()
        .unwrap();
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let whole = tmp.path().join("whole");
    let o = run(&p, &whole);
    assert!(o.status.success(), "{}", stderr(&o));
    let same = "import sys, h5py, numpy as np\na, b = (h5py.File(x) for x in sys.argv[1:3])\nfor k in ('frames/step', 'frames/position', 'frames/velocity', 'bonds/broken_step'):\n    assert np.array_equal(a[k][()], b[k][()]), k\n";
    run_ok(
        Command::new(python())
            .arg("-c")
            .arg(same)
            .arg(dir.join("run.h5"))
            .arg(whole.join("tiny/run.h5")),
    );
}

#[test]
fn paths_with_spaces_and_non_ascii_characters_work_end_to_end() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("Prüfung Ø 1/été 2026");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("tiny run ü.yaml");
    std::fs::write(&p, TINY).unwrap();
    let out = dir.join("out dir ñ");
    let o = run(&p, &out);
    assert!(o.status.success(), "{}", stderr(&o));
    let run_dir = out.join("tiny");
    for f in [
        "pack.h5",
        "run.h5",
        "events.parquet",
        "series.parquet",
        "run.xdmf",
    ] {
        assert!(run_dir.join(f).exists(), "{f}");
    }
    run_ok(
        Command::new(python())
            .arg(repo().join("tests/python/check_archive.py"))
            .arg("--dry")
            .arg(&run_dir),
    );
    run_ok(
        Command::new(bin())
            .args(["--quiet", "analyse"])
            .arg(run_dir.join("run.h5")),
    );
    run_ok(Command::new(bin()).arg("export").arg(&run_dir));
    run_ok(Command::new(bin()).arg("inspect").arg(&run_dir));
    run_ok(
        Command::new(python())
            .arg(repo().join("tests/python/check_viewers.py"))
            .arg("xdmf")
            .arg(&run_dir),
    );
}

/// The short form of `benches/kill_campaign.py`: a tiny UCS killed with SIGKILL at four random
/// moments (packing, frames, checkpoints, analysis); each time every file left reads whole in
/// h5py, Polars and the mcap reader, and the continued run equals the uninterrupted one.
#[test]
fn a_run_killed_at_random_moments_leaves_readable_files_and_resumes_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_ok(
        Command::new(python())
            .arg(repo().join("benches/kill_campaign.py"))
            .args(["--kills", "4", "--cases", "ucs", "--seed", "7", "--out"])
            .arg(tmp.path().join("kc"))
            .arg("--bin")
            .arg(bin()),
    );
    assert!(
        out.contains("| ucs |") && out.contains("| 0 | ") && out.contains("4 of 4"),
        "{out}"
    );
}

/// The short form of `benches/extreme.py`: stiff grains and platens (thesis table 4.2), real
/// water, the thinnest and thickest fluids, radius ratios 5 and 10, a 0.05 mm slit, particle
/// friction 0 and 10, confinement 0.1 and 100 MPa and a time step at 0.95 of the critical one,
/// each for 3,000 steps: every case runs stable or stops with the guard's message, and none
/// leaves a NaN or an infinity in its series, results or last frame.
#[test]
fn extreme_inputs_run_stable_or_stop_with_a_clear_message() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = "table4.2_stiff,water_kf_2.1GPa,viscosity_0.05,viscosity_1000,radius_ratio_5,\
                 radius_ratio_10,slit_0.05mm,friction_0,friction_10,confinement_0.1MPa,\
                 confinement_100MPa,safety_0.95";
    let out = run_ok(
        Command::new(python())
            .current_dir(repo())
            .arg("benches/extreme.py")
            .args(["--cases", cases, "--steps", "3000", "--jobs", "2", "--out"])
            .arg(tmp.path())
            .arg("--bin")
            .arg(bin()),
    );
    assert_eq!(out.matches("| none |").count(), 12, "{out}");
    assert!(!out.contains("CRASHED"), "{out}");
}

/// The run.h5 of the tiny UCS run in `dir`.
fn tiny_run(dir: &Path) -> std::path::PathBuf {
    let p = dir.join("tiny.yaml");
    std::fs::write(&p, TINY).unwrap();
    let o = run(&p, &dir.join("out"));
    assert!(o.status.success(), "{}", stderr(&o));
    dir.join("out/tiny/run.h5")
}

/// Found by fuzzing: a damaged `run.h5` whose pipeline text is not UTF-8 (the HDF5 binding
/// trusted it, handing the YAML parser an invalid string) is refused with the file named; the
/// other readers do not fall over either.
#[test]
fn a_run_file_with_damaged_text_is_refused_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let h5 = tiny_run(tmp.path());
    let damage = "import sys, h5py, numpy as np\nwith h5py.File(sys.argv[1], 'r+') as f:\n    del f.attrs['pipeline_yaml']\n    f.attrs.create('pipeline_yaml', np.array(b'name: \\xff\\xfe tiny', dtype=h5py.string_dtype('utf-8')))\n";
    run_ok(Command::new(python()).arg("-c").arg(damage).arg(&h5));
    let an = Command::new(bin())
        .arg("analyse")
        .arg(&h5)
        .output()
        .unwrap();
    let err = stderr(&an);
    assert_eq!(an.status.code(), Some(1), "{err}");
    assert!(err.contains("run.h5") && err.contains("not UTF-8"), "{err}");
    for args in [vec!["inspect"], vec!["inspect", "--json"], vec!["export"]] {
        let o = Command::new(bin()).args(&args).arg(&h5).output().unwrap();
        assert!(
            o.status.code() == Some(0)
                || (o.status.code() == Some(1) && stderr(&o).contains("run.h5")),
            "{args:?}: {}",
            stderr(&o)
        );
    }
}

/// HDF5 2.2.0 loops for ever on a global heap collection holding an empty free-space object
/// (h5py hangs on such a file too); every reader refuses it at once instead, naming the file.
#[test]
fn a_run_file_on_which_hdf5_would_loop_is_refused_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let h5 = tiny_run(tmp.path());
    let mut bytes = std::fs::read(&h5).unwrap();
    let at = memchr::memmem::find(&bytes, b"GCOL").expect("a global heap collection") + 16;
    // The first object becomes index 0 (free space) of size 0.
    bytes[at..at + 2].fill(0);
    bytes[at + 8..at + 16].fill(0);
    std::fs::write(&h5, &bytes).unwrap();
    for args in [
        vec!["analyse"],
        vec!["inspect"],
        vec!["inspect", "--json"],
        vec!["export"],
    ] {
        let mut child = Command::new(bin())
            .args(&args)
            .arg(&h5)
            .stderr(std::process::Stdio::piped())
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let start = std::time::Instant::now();
        while child.try_wait().unwrap().is_none() {
            if start.elapsed().as_secs() > 60 {
                child.kill().unwrap();
                panic!("{args:?} still reading the damaged file after 60 s");
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let o = child.wait_with_output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains("run.h5") && err.contains("loop for ever"),
            "{args:?}: {err}"
        );
        assert_eq!(
            err.matches("run.h5").count(),
            1,
            "{args:?} names the file once: {err}"
        );
    }
}
