//! `run.xdmf`: an XDMF 2 description of the frames already in `run.h5` (no data copied), for
//! ParaView, VisIt and other VTK-based tools. Three temporal collections, one grid per frame:
//!
//! - `particles`: the particle centres as points (`Polyvertex`) with `radius`, `id`, `group`,
//!   `mass`, `rotation` and, where recorded, `velocity` and `angular_velocity` as point data;
//! - `bonds` (rock scenes): the bonds intact in that frame as two-point lines, from
//!   `/bonds/by_break`, whose rows are ordered so that frame k's intact bonds are its first rows;
//! - `pore_network` (scenes with fluid): each domain as a point at its centroid with `pressure`,
//!   `saturation` and `volume`.

use super::{h5, ArchiveError};
use std::fmt::Write;
use std::path::Path;

/// Name of the file beside `run.h5`.
pub const FILE: &str = "run.xdmf";

fn hdf(file: &str, path: &str, dims: &str, number: &str, precision: u8) -> String {
    format!(
        "<DataItem Dimensions=\"{dims}\" NumberType=\"{number}\" Precision=\"{precision}\" \
         Format=\"HDF\">{file}:{path}</DataItem>"
    )
}

fn join(v: &[usize]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

/// Rows `[start, start + count)` of a dataset of shape `whole = [rows, cols...]`, as an item of
/// dimensions `dims`.
fn slab(
    file: &str,
    path: &str,
    whole: &[usize],
    start: usize,
    count: usize,
    dims: &[usize],
    num: (&str, u8),
) -> String {
    let rank = whole.len();
    let mut origin = vec![0; rank];
    origin[0] = start;
    let mut size = whole.to_vec();
    size[0] = count;
    format!(
        "<DataItem ItemType=\"HyperSlab\" Dimensions=\"{}\" Type=\"HyperSlab\">\
         <DataItem Dimensions=\"3 {rank}\" Format=\"XML\">{} {} {}</DataItem>{}</DataItem>",
        join(dims),
        join(&origin),
        join(&vec![1; rank]),
        join(&size),
        hdf(file, path, &join(whole), num.0, num.1)
    )
}

/// Rows `[start, start + count)` of a dataset of shape `[rows, cols...]`.
fn rows(
    file: &str,
    path: &str,
    whole: &[usize],
    start: usize,
    count: usize,
    num: (&str, u8),
) -> String {
    let mut dims = whole.to_vec();
    dims[0] = count;
    slab(file, path, whole, start, count, &dims, num)
}

/// The frame-k slice of a per-frame dataset `[F, N(, 2)]`, as an `[N(, 2)]` item.
fn frame(file: &str, path: &str, whole: &[usize], k: usize) -> String {
    slab(file, path, whole, k, 1, &whole[1..], ("Float", 8))
}

fn attribute(name: &str, item: &str) -> String {
    format!("<Attribute Name=\"{name}\" Center=\"Node\">{item}</Attribute>")
}

/// A two-component point attribute (VTK pads it to three, z = 0).
fn vector(name: &str, item: &str) -> String {
    format!(
        "<Attribute Name=\"{name}\" AttributeType=\"Vector\" Center=\"Node\">{item}</Attribute>"
    )
}

/// Write `run_dir/run.xdmf` for the `run.h5` there (through a temporary file and a rename).
/// Returns the number of frames described.
pub fn write(run_dir: &Path) -> Result<usize, ArchiveError> {
    let path = run_dir.join("run.h5");
    let e = ArchiveError::h5(&path);
    let f = h5::open_checked(&path, "dempipe.run")?;
    let file = "run.h5";
    let n = f.dataset("particles/radius").map_err(&e)?.size();
    let Ok(fr) = f.group("frames") else {
        return Err(ArchiveError::Format {
            path: path.clone(),
            message: "the run recorded no frames (record.frame_every: 0); no run.xdmf".into(),
        });
    };
    let step: Vec<u64> = fr.dataset("step").and_then(|d| d.read_raw()).map_err(&e)?;
    let time: Vec<f64> = fr.dataset("time").and_then(|d| d.read_raw()).map_err(&e)?;
    // A frame cut off by an interruption is described only once all its datasets hold it.
    let mut frames = step.len().min(time.len());
    let mut per_frame = vec![("position", 2usize), ("rotation", 0)];
    if fr.link_exists("velocity") {
        per_frame.push(("velocity", 2));
        per_frame.push(("angular_velocity", 0));
    }
    for (name, _) in &per_frame {
        frames = frames.min(fr.dataset(name).map_err(&e)?.shape()[0]);
    }
    let whole = |name: &str| -> Result<Vec<usize>, ArchiveError> {
        Ok(fr.dataset(name).map_err(&e)?.shape())
    };
    // Bonds: how many of `by_break`'s rows are intact at each frame's step.
    let bonds = match f.dataset("bonds/by_break") {
        Ok(ds) => {
            let broken: Vec<i64> = f
                .dataset("bonds/broken_step")
                .and_then(|d| d.read_raw())
                .map_err(&e)?;
            let mut order: Vec<i64> = broken
                .iter()
                .map(|&s| if s < 0 { i64::MAX } else { s })
                .collect();
            order.sort_unstable_by(|a, b| b.cmp(a));
            Some((ds.shape(), order))
        }
        Err(_) => None,
    };
    let flow = f.group("flow").ok().and_then(|g| {
        let off: Vec<u64> = g
            .dataset("frame_domain_offset")
            .and_then(|d| d.read_raw())
            .ok()?;
        g.dataset("domain/centroid").ok().map(|c| (off, c.shape()))
    });

    let mut x = String::new();
    let _ = writeln!(x, "<?xml version=\"1.0\" ?>");
    let _ = writeln!(
        x,
        "<!-- dempipe run: frames of run.h5 (particles, intact bonds, pore network) -->"
    );
    let _ = writeln!(x, "<Xdmf Version=\"2.0\">\n<Domain>");
    let _ = writeln!(
        x,
        "<Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">"
    );
    for (k, t) in time.iter().enumerate().take(frames) {
        let _ = writeln!(
            x,
            "<Grid Name=\"particles {k}\" GridType=\"Uniform\"><Time Value=\"{t:e}\"/>"
        );
        let _ = writeln!(x, "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" NodesPerElement=\"1\"/>");
        let _ = writeln!(
            x,
            "<Geometry GeometryType=\"XY\">{}</Geometry>",
            frame(file, "/frames/position", &whole("position")?, k)
        );
        for (name, num, prec) in [
            ("radius", "Float", 8),
            ("mass", "Float", 8),
            ("id", "UInt", 4),
            ("group", "UChar", 1),
        ] {
            let _ = writeln!(
                x,
                "{}",
                attribute(
                    name,
                    &hdf(
                        file,
                        &format!("/particles/{name}"),
                        &n.to_string(),
                        num,
                        prec
                    )
                )
            );
        }
        for (name, cols) in &per_frame[1..] {
            let item = frame(file, &format!("/frames/{name}"), &whole(name)?, k);
            let a = if *cols == 2 {
                vector(name, &item)
            } else {
                attribute(name, &item)
            };
            let _ = writeln!(x, "{a}");
        }
        let _ = writeln!(x, "</Grid>");
    }
    let _ = writeln!(x, "</Grid>");
    if let Some((shape, order)) = &bonds {
        let _ = writeln!(
            x,
            "<Grid Name=\"bonds\" GridType=\"Collection\" CollectionType=\"Temporal\">"
        );
        for k in 0..frames {
            // Intact at step s: never broken, or broken after s.
            let intact = order.partition_point(|&b| b > step[k] as i64);
            let _ = writeln!(
                x,
                "<Grid Name=\"bonds {k}\" GridType=\"Uniform\"><Time Value=\"{:e}\"/>",
                time[k]
            );
            if intact == 0 {
                let _ = writeln!(
                    x,
                    "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"0\"/>"
                );
            } else {
                let _ = writeln!(
                    x,
                    "<Topology TopologyType=\"Polyline\" NumberOfElements=\"{intact}\" NodesPerElement=\"2\">{}</Topology>",
                    rows(file, "/bonds/by_break", shape, 0, intact, ("UInt", 4))
                );
            }
            let _ = writeln!(
                x,
                "<Geometry GeometryType=\"XY\">{}</Geometry>",
                frame(file, "/frames/position", &whole("position")?, k)
            );
            let _ = writeln!(x, "</Grid>");
        }
        let _ = writeln!(x, "</Grid>");
    }
    if let Some((off, cshape)) = &flow {
        let _ = writeln!(
            x,
            "<Grid Name=\"pore_network\" GridType=\"Collection\" CollectionType=\"Temporal\">"
        );
        for k in 0..frames.min(off.len().saturating_sub(1)) {
            let (d0, d1) = (off[k] as usize, off[k + 1] as usize);
            let nd = d1 - d0;
            let _ = writeln!(
                x,
                "<Grid Name=\"pore_network {k}\" GridType=\"Uniform\"><Time Value=\"{:e}\"/>",
                time[k]
            );
            let _ = writeln!(x, "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{nd}\" NodesPerElement=\"1\"/>");
            let _ = writeln!(
                x,
                "<Geometry GeometryType=\"XY\">{}</Geometry>",
                rows(file, "/flow/domain/centroid", cshape, d0, nd, ("Float", 8))
            );
            for name in ["pressure", "saturation", "volume"] {
                let _ = writeln!(
                    x,
                    "{}",
                    attribute(
                        name,
                        &rows(
                            file,
                            &format!("/flow/domain/{name}"),
                            &[cshape[0]],
                            d0,
                            nd,
                            ("Float", 8)
                        )
                    )
                );
            }
            let _ = writeln!(x, "</Grid>");
        }
        let _ = writeln!(x, "</Grid>");
    }
    let _ = writeln!(x, "</Domain>\n</Xdmf>");
    let out = run_dir.join(FILE);
    super::write_atomic(&out, |tmp| {
        std::fs::write(tmp, &x).map_err(ArchiveError::io(tmp))
    })?;
    Ok(frames)
}
