//! Which stages a command must run first. A stage is fresh when its archive records the SHA-256
//! of the config it depends on (plus the schema version) and that equals the current pipeline's:
//! `pack.h5` the packing's settings, `run.h5` the run's.

use crate::archive::h5::{self, PackMeasures, PackRecord, SpecimenInfo};
use crate::archive::{self, ArchiveError, Provenance};
use crate::config::{FillOrder, Pipeline, ShapeKind};
use crate::pack::{self, fabric::Fabric, PackParams, Packing};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

fn pack_provenance(pl: &Pipeline) -> Provenance {
    Provenance::new(
        "dempipe.pack",
        &pl.source_text,
        pl.seed,
        &pl.pack_config_text(),
    )
}

/// Write `pack.h5`.
fn save_pack(
    packing: &Packing,
    path: &Path,
    spec: &SpecimenInfo,
    prov: &Provenance,
) -> Result<(), ArchiveError> {
    let record = PackRecord {
        radius: packing.radius.clone(),
        position: packing.position.clone(),
        group: packing.group.clone(),
        bonds: packing.bonds.clone(),
        porosity: packing.porosity,
        mean_coordination: packing.mean_coordination,
    };
    let measures = PackMeasures {
        min_coordination: packing.min_coordination,
        fabric_phi: packing.fabric.phi,
        fabric_pairs: packing.fabric.pairs,
        fabric_rose: &packing.fabric.rose,
    };
    h5::write_pack(path, &record, &measures, spec, prov)
}

/// Read `pack.h5`: the packing (its fabric and smallest coordination measured again from the
/// stored pairs) and the config hash it was made with.
pub fn load_pack(path: &Path) -> Result<(Packing, String), ArchiveError> {
    let (r, config) = h5::read_pack(path)?;
    let mut count = vec![0u32; r.radius.len()];
    for &[i, j] in &r.bonds {
        count[i as usize] += 1;
        count[j as usize] += 1;
    }
    let packing = Packing {
        fabric: Fabric::of(&r.position, r.bonds.iter().copied()),
        min_coordination: pack::smallest_coordination(&count, &r.group),
        radius: r.radius,
        position: r.position,
        group: r.group,
        bonds: r.bonds,
        porosity: r.porosity,
        mean_coordination: r.mean_coordination,
    };
    Ok((packing, config))
}

/// Build pack.h5 unless it is fresh; returns its path.
pub fn ensure_pack(pl: &Pipeline, force: bool, quiet: bool) -> Result<PathBuf> {
    let dir = pl.run_dir();
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let path = dir.join("pack.h5");
    let prov = pack_provenance(pl);
    if !force && path.exists() {
        match h5::root_attr(&path, "config_sha256") {
            Ok(h) if h == prov.config_sha256 => {
                if !quiet {
                    eprintln!("pack: {} is up to date", path.display());
                }
                return Ok(path);
            }
            _ => {
                if !quiet {
                    eprintln!("pack: {} is stale, rebuilding", path.display());
                }
            }
        }
    }
    let t = std::time::Instant::now();
    // A bar for packings that take more than a few seconds (shown on a terminal only).
    let estimate = pl.specimen.estimated_particles();
    let bar = crate::progress::bar(
        !quiet && pl.specimen.estimated_pack_seconds() >= 2.0,
        estimate as u64,
        "pack: {elapsed_precise} [{bar:30}] about {pos}/{len} particles ETA {eta}",
    );
    let packing = pack::pack_reporting(&PackParams::of(pl), &|n| bar.set_position(n as u64))
        .with_context(|| format!("{}: specimen", pl.source_path.display()))?;
    bar.finish_and_clear();
    let s = &pl.specimen;
    let (w, h) = if s.shape == ShapeKind::Disc {
        (s.diameter, s.diameter)
    } else {
        (s.width, s.height)
    };
    let shape = match s.shape {
        ShapeKind::Rectangle => "rectangle",
        ShapeKind::Disc => "disc",
        ShapeKind::Borehole => "borehole",
        ShapeKind::Casing => "casing",
    };
    let info = SpecimenInfo {
        shape: shape.into(),
        width: w,
        height: h,
        rmin: s.rmin,
        rmax: s.rmax,
        fill: match s.fill {
            FillOrder::Random => "random",
            FillOrder::Deposition => "deposition",
            FillOrder::Radial => "radial",
        }
        .into(),
    };
    // Positions, radii, groups and bonds, with room to spare.
    let need = 64 * packing.radius.len() as u64 + 16 * packing.bonds.len() as u64;
    if let Some(dir) = path.parent() {
        archive::ensure_room(dir, need + archive::HEADROOM)?;
    }
    save_pack(&packing, &path, &info, &prov)?;
    if !quiet {
        eprintln!(
            "pack: {} particles, {} bonds, porosity {:.2}%, coordination {:.2} (min {}) in {:.2} s -> {}",
            packing.radius.len(),
            packing.bonds.len(),
            100.0 * packing.porosity,
            packing.mean_coordination,
            packing.min_coordination,
            t.elapsed().as_secs_f64(),
            path.display()
        );
        let f = &packing.fabric;
        let rose: Vec<String> = f.rose.iter().map(|r| format!("{r:.2}")).collect();
        eprintln!(
            "pack: fabric of the bonds ({} fill): phi_xx {:.3}, phi_yy {:.3}, phi_xy {:+.3}; rose per 15 deg from +x: {}",
            info.fill,
            f.phi[0],
            f.phi[1],
            f.phi[2],
            rose.join(" ")
        );
    }
    Ok(path)
}

/// Whether `run.h5` of this pipeline was made from its current run config (same SHA-256).
pub fn run_is_fresh(pl: &Pipeline) -> bool {
    let prov = Provenance::new(
        "dempipe.run",
        &pl.source_text,
        pl.seed,
        &pl.run_config_text(),
    );
    let run = pl.run_dir().join("run.h5");
    matches!(h5::root_attr(&run, "config_sha256"), Ok(h) if h == prov.config_sha256)
}

/// Whether the run is fresh and finished: its `/results` record why it stopped, and no error (a
/// run stopped by the stability guard is not finished).
pub fn run_is_finished(pl: &Pipeline) -> bool {
    let run = pl.run_dir().join("run.h5");
    run_is_fresh(pl)
        && h5::results_text(&run, "stop_reason").is_ok_and(|s| !s.is_empty())
        && h5::results_text(&run, "error").is_err()
}
