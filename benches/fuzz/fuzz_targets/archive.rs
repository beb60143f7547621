//! Archive readers on damaged files: the first byte picks the file (run.h5, events.parquet,
//! series.parquet, checkpoint.h5), the rest replaces it in an otherwise whole run directory
//! (the seed corpus holds the real files, so mutations are truncations and bit flips of them);
//! then `analyse` (without figures), `inspect`, `export` and the checkpoint reader run on it.
//! Each must succeed or return an error naming the file, never panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

const FILES: [&str; 4] = ["run.h5", "events.parquet", "series.parquet", "checkpoint.h5"];

/// A whole tiny run directory (from DEMPIPE_FUZZ_RUN), copied once per process.
fn base() -> &'static (tempfile::TempDir, PathBuf) {
    static BASE: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    BASE.get_or_init(|| {
        // A panic that dempipe catches and reports as an error (`archive::guarded`) is not a
        // crash; every other panic still reaches libFuzzer's hook.
        dempipe::archive::quiet_guarded_panics();
        let src = PathBuf::from(std::env::var("DEMPIPE_FUZZ_RUN").expect("DEMPIPE_FUZZ_RUN: a run directory"));
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("run");
        std::fs::create_dir_all(&dir).unwrap();
        for f in FILES.iter().chain(["pack.h5"].iter()) {
            std::fs::copy(src.join(f), dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        }
        (tmp, dir)
    })
}

/// The file named by DEMPIPE_FUZZ_FILE, if set (one of `FILES`).
fn pinned() -> Option<usize> {
    static PIN: OnceLock<Option<usize>> = OnceLock::new();
    *PIN.get_or_init(|| {
        let name = std::env::var("DEMPIPE_FUZZ_FILE").ok()?;
        Some(FILES.iter().position(|f| *f == name).unwrap_or_else(|| panic!("DEMPIPE_FUZZ_FILE={name}: one of {FILES:?}")))
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&pick, rest)) = data.split_first() else { return };
    let (_, dir) = base();
    // DEMPIPE_FUZZ_FILE pins the file (a campaign per reader); else the first byte picks it.
    let name = match pinned() {
        Some(k) => FILES[k],
        None => FILES[pick as usize % FILES.len()],
    };
    let path = dir.join(name);
    let whole = std::fs::read(&path).unwrap();
    std::fs::write(&path, rest).unwrap();
    // Same path, maybe the same length and modification time as the last input.
    dempipe::archive::heap_check::forget();
    let names_it = |m: String| {
        assert!(m.contains(name) || m.contains(&dir.display().to_string()), "error without the file: {m}");
    };
    let params = dempipe::config::AnalyseParams { figures: false, ..Default::default() };
    // The analysis never reads the checkpoint; on the intact run it would only cost time.
    if name != "checkpoint.h5" {
        if let Err(e) = dempipe::analyse::analyse(dir, &params) {
            names_it(format!("{e:#}"));
        }
    }
    if let Err(e) = dempipe::cli::inspect::describe(&path) {
        names_it(format!("{e:#}"));
    }
    if name == "run.h5" {
        if let Err(e) = dempipe::export::lammps::write(dir, "all", &dir.join("run.lammpstrj")) {
            names_it(e.to_string());
        }
        if let Err(e) = dempipe::archive::xdmf::write(dir) {
            names_it(e.to_string());
        }
    }
    if name == "checkpoint.h5" {
        if let Err(e) = dempipe::archive::h5::read_checkpoint(&path, "dempipe.run") {
            names_it(e.to_string());
        }
    }
    std::fs::write(&path, whole).unwrap();
});
