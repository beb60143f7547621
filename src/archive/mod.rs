//! Archives (DESIGN section 7, schema version 1): provenance shared by every file, version checks,
//! atomic file replacement, and the HDF5, Parquet and MCAP writers and readers. Sits at the end of
//! the flow (record -> **archive**); analyses read only what is here. It imports nothing else of
//! the crate: its writers take plain records of their own (`h5::PackRecord`, `h5::FrameState`,
//! `tables::EventRow`, ...), which the stages that hold the simulation's state fill.

/// A struct of named values kept in an archive as one attribute each (units in the name), so
/// that a reader takes every value by its name, never by its position. Steps and counts are
/// stored as f64 too: exact below 2^53.
macro_rules! named_scalars {
    ($(#[$m:meta])* $v:vis struct $name:ident { $($(#[$fm:meta])* $f:ident: $key:literal),+ $(,)? }) => {
        $(#[$m])*
        #[derive(Debug, Clone, Copy, Default, PartialEq)]
        $v struct $name { $($(#[$fm])* pub $f: f64),+ }
        impl $name {
            /// (attribute name, value) of every field.
            pub fn named(&self) -> Vec<(&'static str, f64)> {
                vec![$(($key, self.$f)),+]
            }
            /// Every field from `get(attribute name)`.
            pub fn from_named<E>(
                mut get: impl FnMut(&'static str) -> Result<f64, E>,
            ) -> Result<Self, E> {
                Ok($name { $($f: get($key)?),+ })
            }
        }
    };
}
pub(crate) use named_scalars;

pub mod calibration;
pub mod checkpoint;
pub mod frames;
pub mod h5;
pub mod heap_check;
pub mod mcap_stream;
pub mod tables;
pub mod xdmf;

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Archive schema version written by this build.
pub const SCHEMA_VERSION: &str = "1.6.0";
pub const SCHEMA_MAJOR: u64 = 1;
pub const DEMPIPE_VERSION: &str = env!("CARGO_PKG_VERSION");

#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    // The cause is part of the message, not a `source`, so a printed chain names it once.
    #[error("{path}: {error}")]
    Hdf5 { path: PathBuf, error: hdf5::Error },
    #[error("{path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{path}: {message}")]
    Format { path: PathBuf, message: String },
    #[error(
        "{path}: only {free} bytes are free on its file system and the next write needs about \
         {need}; stopped before the disk is full (the archives flushed so far are intact): free \
         some space and continue with `dempipe run --resume`"
    )]
    Full { path: PathBuf, free: u64, need: u64 },
    #[error("{path}: schema_version {found} has major version {major}; this dempipe reads major version {SCHEMA_MAJOR} only")]
    Version {
        path: PathBuf,
        found: String,
        major: u64,
    },
}

impl ArchiveError {
    pub fn h5(path: &Path) -> impl Fn(hdf5::Error) -> ArchiveError + '_ {
        move |error| ArchiveError::Hdf5 {
            path: path.to_path_buf(),
            error,
        }
    }
    pub fn io(path: &Path) -> impl Fn(std::io::Error) -> ArchiveError + '_ {
        move |error| ArchiveError::Io {
            path: path.to_path_buf(),
            error,
        }
    }
    /// The message without the leading path, for callers that name the file themselves.
    pub fn detail(&self) -> String {
        let text = self.to_string();
        let path = match self {
            ArchiveError::Hdf5 { path, .. }
            | ArchiveError::Io { path, .. }
            | ArchiveError::Format { path, .. }
            | ArchiveError::Full { path, .. }
            | ArchiveError::Version { path, .. } => path,
        };
        let prefix = format!("{}: ", path.display());
        text.strip_prefix(&prefix)
            .map(str::to_string)
            .unwrap_or(text)
    }
}

/// Refuse a write of about `need` bytes into `dir` unless its file system has that much free.
/// HDF5 does not fail cleanly when the disk fills under it (it can crash while closing the file),
/// so a run stops with this error before that can happen. Where the free space cannot be read,
/// the write goes ahead.
pub fn ensure_room(dir: &Path, need: u64) -> Result<(), ArchiveError> {
    let Ok(st) = rustix::fs::statvfs(dir) else {
        return Ok(());
    };
    let free = st.f_bavail.saturating_mul(st.f_frsize);
    if free < need {
        return Err(ArchiveError::Full {
            path: dir.to_path_buf(),
            free,
            need,
        });
    }
    Ok(())
}

/// Headroom kept free beyond the estimate of the next write [bytes]: the end of a stopped run
/// (results, tables, run.xdmf) must still fit.
pub const HEADROOM: u64 = 1 << 20;

thread_local! {
    static GUARDED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Run a third-party reader that may panic on a damaged file (the parquet crate asserts on some,
/// found by fuzzing); its panic comes back as `Err` with the panic's message, and the panic hook
/// installed by `quiet_guarded_panics` prints nothing for it.
pub fn guarded<T>(read: impl FnOnce() -> T + std::panic::UnwindSafe) -> Result<T, String> {
    GUARDED.with(|g| g.set(true));
    let r = std::panic::catch_unwind(read);
    GUARDED.with(|g| g.set(false));
    r.map_err(|p| {
        p.downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_default()
    })
}

/// Keep the default panic report for every panic but those inside `guarded`.
pub fn quiet_guarded_panics() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !GUARDED.with(|g| g.get()) {
            default(info)
        }
    }));
}

/// Check a `schema_version` string against the major version this build reads.
pub fn check_version(path: &Path, found: &str) -> Result<(), ArchiveError> {
    let major = found.split('.').next().and_then(|m| m.parse::<u64>().ok());
    match major {
        Some(SCHEMA_MAJOR) => Ok(()),
        Some(major) => Err(ArchiveError::Version {
            path: path.to_path_buf(),
            found: found.into(),
            major,
        }),
        None => Err(ArchiveError::Format {
            path: path.to_path_buf(),
            message: format!("schema_version '{found}' is not a semantic version"),
        }),
    }
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    let d = Sha256::digest(bytes);
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of a file, read in a stream (run files of long runs are large).
pub fn file_sha256(path: &Path) -> Result<String, ArchiveError> {
    let mut f = std::fs::File::open(path).map_err(ArchiveError::io(path))?;
    let mut h = Sha256::new();
    std::io::copy(&mut f, &mut h).map_err(ArchiveError::io(path))?;
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// What every archive file records about how it was made.
#[derive(Debug, Clone)]
pub struct Provenance {
    pub schema: &'static str,
    pub pipeline_yaml: String,
    pub pipeline_sha256: String,
    pub seed: u64,
    pub created_utc: String,
    /// SHA-256 of the config section(s) this stage depends on, plus the schema version.
    pub config_sha256: String,
    /// name -> SHA-256 of input archives.
    pub inputs: BTreeMap<String, String>,
}

impl Provenance {
    pub fn new(schema: &'static str, yaml: &str, seed: u64, config_text: &str) -> Provenance {
        Provenance {
            schema,
            pipeline_yaml: yaml.to_string(),
            pipeline_sha256: sha256_hex(yaml.as_bytes()),
            seed,
            created_utc: now_utc(),
            config_sha256: sha256_hex(
                format!("{config_text}\nschema_version={SCHEMA_VERSION}").as_bytes(),
            ),
            inputs: BTreeMap::new(),
        }
    }
    pub fn inputs_json(&self) -> String {
        serde_json::to_string(&self.inputs).unwrap_or_else(|_| "{}".into())
    }
    pub fn with_schema(&self, schema: &'static str) -> Provenance {
        Provenance {
            schema,
            ..self.clone()
        }
    }
}

pub fn now_utc() -> String {
    let now = time::OffsetDateTime::now_utc();
    now.format(&time::format_description::well_known::Rfc3339)
        .unwrap_or_else(|_| "1970-01-01T00:00:00Z".into())
}

/// Write a file through a temporary sibling and a rename, so readers never see half a file.
pub fn write_atomic<F>(path: &Path, write: F) -> Result<(), ArchiveError>
where
    F: FnOnce(&Path) -> Result<(), ArchiveError>,
{
    let tmp = tmp_path(path);
    let _ = std::fs::remove_file(&tmp);
    // A failed write (a full disk, say) leaves no half-written file behind.
    let done =
        write(&tmp).and_then(|()| std::fs::rename(&tmp, path).map_err(ArchiveError::io(path)));
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}

pub fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|s| s.to_os_string())
        .unwrap_or_default();
    name.push(".tmp");
    path.with_file_name(name)
}
