"""Figure of hydraulic-fracturing runs from their archives (thesis figs 5.12, 5.13, 5.15): for each
run the fluid pressure of the domains around the borehole at the frame before breakdown (and the
last frame) with the cracks (tensile dots, shear circles), and all runs' borehole pressure
against physical time (compressed time times the run's time compression).

    .venv/bin/python benches/plot_hydrofrac.py OUT.png RUN_DIR [RUN_DIR ...]
"""
import sys, pathlib
import h5py, numpy as np, polars as pl
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.collections import PolyCollection

out, dirs = sys.argv[1], [pathlib.Path(d) for d in sys.argv[2:]]
fig, axes = plt.subplots(1, len(dirs) + 1, figsize=(4.2 * (len(dirs) + 1), 4.4))


def domains(f, k):
    """Polygons (convex hull of the bounding particles) and pressures of flow frame k."""
    fl = f["flow"]
    pos = f["frames/position"][k]
    d0, d1 = fl["frame_domain_offset"][k], fl["frame_domain_offset"][k + 1]
    v0 = fl["frame_vertex_offset"][k]
    cnt = fl["domain/vertex_count"][d0:d1]
    verts = fl["domain/vertices"][v0:v0 + cnt.sum()]
    pres = fl["domain/pressure"][d0:d1]
    polys, vals, at = [], [], 0
    for n, p in zip(cnt, pres):
        pts = pos[verts[at:at + n]]
        at += n
        if n <= 12:  # pore cells; the merged borehole/fracture domains are drawn by their cracks
            c = pts.mean(axis=0)
            order = np.argsort(np.arctan2(pts[:, 1] - c[1], pts[:, 0] - c[0]))
            polys.append(pts[order] * 1e3)
            vals.append(p / 1e6)
    return polys, np.array(vals)


for ax, d in zip(axes[1:], dirs):
    s = pl.read_parquet(d / "series.parquet")
    e = pl.read_parquet(d / "events.parquet").filter(pl.col("kind") != "slip")
    with h5py.File(d / "run.h5") as f:
        res = dict(f["results"].attrs)
        steps = f["frames/step"][:]
        bd = res.get("breakdown_step", steps[-1])
        k = int(np.searchsorted(steps, bd, side="right")) - 1
        polys, vals = domains(f, k)
        w = f["frames/position"][k][:, 0].max() * 1e3
    pc = PolyCollection(polys, array=vals, cmap="Blues", edgecolors="none")
    pc.set_clim(0, max(vals.max(), 1e-3))
    ax.add_collection(pc)
    t = e.filter(pl.col("kind") == "tensile")
    sh = e.filter(pl.col("kind") == "shear")
    ax.scatter(t["x"] * 1e3, t["y"] * 1e3, s=4, c="k", label=f"tensile {len(t)}")
    ax.scatter(sh["x"] * 1e3, sh["y"] * 1e3, s=14, facecolors="none", edgecolors="r", label=f"shear {len(sh)}")
    c = w / 2
    ax.set_xlim(c - 0.3 * w, c + 0.3 * w); ax.set_ylim(c - 0.3 * w, c + 0.3 * w); ax.set_aspect("equal")
    ax.set_title(f"{d.name}\npore pressure at step {steps[k]} (MPa), all cracks", fontsize=8)
    ax.legend(loc="lower right", fontsize=7)
    fig.colorbar(pc, ax=ax, fraction=0.046)
    on = s.filter(pl.col("injecting") == 1)
    # Physical time since injection began: runs compressed by different factors compare.
    c_t = res.get("time_compression", 1.0)
    axes[0].plot((on["time"] - on["time"][0]) * c_t, on["borehole_pressure_pa"] / 1e6,
                 label=f"{d.name} (c = {c_t:g})")
axes[0].set_xlabel("physical time since injection began (s)")
axes[0].set_ylabel("borehole pressure (MPa)")
axes[0].legend(fontsize=7); axes[0].set_title("borehole pressure during injection", fontsize=9)
fig.tight_layout(); fig.savefig(out, dpi=110)
print(out)
