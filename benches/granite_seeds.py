"""Fracture of the granite hydraulic-fracturing cases on several packings (seeds): for each run the
cracks coloured by the borehole pressure when they formed, and a table of breakdown, orientation
and the pressure at which the borehole wall first cracks on its x sides (where sigma_max's
hoop stress is least compressive) and at its top and bottom (where a continuum's hoop stress
turns tensile only at P = 3 sigma_x - sigma_y), with the packing's bond fabric: the share of bonds
within 15 deg of 0 (x), 60, 90 (y) and 120 deg (1/6 each if isotropic) and the fabric tensor's
xx and yy components (mean of n n over bonds; 0.5 each if isotropic).

    .venv/bin/python benches/granite_seeds.py OUT.png [LABEL=]RUN_DIR [[LABEL=]RUN_DIR ...]

RUN_DIR holds run.h5, series.parquet and events.parquet (a pipeline's run or a sweep cell's);
LABEL (default: the directory's name) heads its panel and table row.
"""
import sys, pathlib
import h5py, numpy as np, polars as pl
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

out = sys.argv[1]
runs = [a.split("=", 1) if "=" in a else [pathlib.Path(a).name, a] for a in sys.argv[2:]]
labels, dirs = [r[0] for r in runs], [pathlib.Path(r[1]) for r in runs]
cols = min(len(dirs), 3)
rows = (len(dirs) + cols - 1) // cols
fig, axes = plt.subplots(rows, cols, figsize=(4.4 * cols, 4.2 * rows), squeeze=False)
print("| run | seed | breakdown (MPa) | orientation, all cracks / to the peak (deg) | "
      "wall cracks on the x sides: first at (MPa) | top and bottom: first at (MPa) | bonds near 0 / 60 / 90 / 120 deg | fabric xx / yy |")
print("|---|---|---|---|---|---|---|---|")


def fabric(pack):
    """Bond directions of the packing (pack.h5): shares near 0, 60, 90, 120 deg; Fxx, Fyy."""
    with h5py.File(pack, "r") as f:
        pos, i, j = f["particles/position"][:], f["bonds/i"][:], f["bonds/j"][:]
    d = pos[j] - pos[i]
    n = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    th = np.degrees(np.arctan2(n[:, 1], n[:, 0])) % 180
    near = [(np.abs((th - a + 90) % 180 - 90) < 15).mean() for a in (0, 60, 90, 120)]
    return near, (n[:, 0] ** 2).mean(), (n[:, 1] ** 2).mean()


for ax, label, d in zip(axes.flat, labels, dirs):
    with h5py.File(d / "run.h5", "r") as f:
        res = dict(f["results"].attrs)
        seed = f.attrs.get("seed")
        rad = f["particles/radius"][:]
        pos = f["frames/position"][0]
        lining = f["particles/group"][:] == 2
    lo, hi = (pos - rad[:, None]).min(axis=0), (pos + rad[:, None]).max(axis=0)
    centre = (lo + hi) / 2
    ev = pl.read_parquet(d / "events.parquet").filter(pl.col("kind").is_in(["tensile", "shear"]))
    s = pl.read_parquet(d / "series.parquet")
    step = ev["step"].to_numpy()
    p = np.interp(step, s["step"].to_numpy(), s["borehole_pressure_pa"].to_numpy()) / 1e6
    x, y = ev["x"].to_numpy() - centre[0], ev["y"].to_numpy() - centre[1]
    # Borehole radius from its lining ring (group 2); the wall's cracks lie within 1.5 of it.
    bore = (np.hypot(*(pos[lining] - centre).T) - rad[lining]).min()
    wall = np.hypot(x, y) < 1.5 * bore
    th = np.arctan2(y, x)
    sides, poles = wall & (np.abs(np.cos(th)) > 0.8), wall & (np.abs(np.sin(th)) > 0.8)
    pre = step <= res["breakdown_step"]
    xy = np.c_[x[pre], y[pre]]
    xy = xy - xy.mean(axis=0)
    _, v = np.linalg.eigh(xy.T @ xy)
    to_peak = (np.degrees(np.arctan2(v[1, 1], v[0, 1])) + 90) % 180 - 90
    first = lambda m: f"{p[m].min():.1f} ({m.sum()} cracks)" if m.any() else "none"
    bd = res["breakdown_pressure_pa"] / 1e6
    near, fxx, fyy = fabric(d / "pack.h5")
    print(f"| {label} | {seed} | {bd:.2f} | {res['fracture_orientation_deg']:.1f} / {to_peak:.1f} | "
          f"{first(sides)} | {first(poles)} | {' / '.join(f'{x:.1%}' for x in near)} | "
          f"{fxx:.2f} / {fyy:.2f} |")
    sc = ax.scatter(x * 1e3, y * 1e3, c=p, s=4, cmap="plasma", vmin=0, vmax=max(bd, 1))
    ax.add_patch(plt.Circle((0, 0), bore * 1e3, fill=False, color="k", lw=0.8))
    half = (hi - lo).max() / 2 * 1e3
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.set_aspect("equal")
    ax.set_title(f"{label} seed {seed}: {bd:.1f} MPa, {res['fracture_orientation_deg']:.0f} deg", fontsize=8)
    ax.set_xlabel("x (mm), sigma_max along x")
    fig.colorbar(sc, ax=ax, label="borehole pressure at the crack (MPa)", shrink=0.8)
for ax in list(axes.flat)[len(dirs):]:
    ax.axis("off")
fig.tight_layout()
fig.savefig(out, dpi=110)
