"""Figure in the style of thesis fig 2.8 from a run's archive: crack map (tensile / shear) and
axial stress with cumulative crack counts against axial strain.

    .venv/bin/python benches/plot_ucs.py RUN_DIR [OUT.png]
"""
import sys, pathlib
import polars as pl
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

d = pathlib.Path(sys.argv[1])
out = sys.argv[2] if len(sys.argv) > 2 else str(d / "ucs.png")
s = pl.read_parquet(d / "series.parquet")
e = pl.read_parquet(d / "events.parquet")
fig, ax = plt.subplots(1, 2, figsize=(10, 5), gridspec_kw={"width_ratios": [1, 1.4]})
for kind, color in [("tensile", "tab:blue"), ("shear", "tab:red")]:
    k = e.filter(pl.col("kind") == kind)
    ax[0].scatter(k["x"] * 1e3, k["y"] * 1e3, s=3, c=color, label=f"{kind} ({len(k)})")
ax[0].set_aspect("equal"); ax[0].set_xlabel("x (mm)"); ax[0].set_ylabel("y (mm)"); ax[0].legend(loc="upper right", fontsize=8)
ax[0].set_title("cracks")
ax[1].plot(s["axial_strain"] * 100, s["axial_stress_pa"] / 1e6, "k-", label="axial stress")
ax[1].set_xlabel("axial strain (%)"); ax[1].set_ylabel("axial stress (MPa)")
a2 = ax[1].twinx()
a2.plot(s["axial_strain"] * 100, s["cracks_tensile"] + s["cracks_shear"], "b-", label="cracks")
a2.plot(s["axial_strain"] * 100, s["slips"], "g--", label="slip AE")
a2.set_ylabel("cumulative count"); a2.legend(loc="upper left", fontsize=8)
fig.tight_layout(); fig.savefig(out, dpi=110)
print(out)
