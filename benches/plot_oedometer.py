"""Figure of an oedometer run from its archive: axial and lateral stress against the gauge axial
strain with the cumulative cracks, and the stress path (lateral against axial stress) with the
elastic K0 of /results.

    .venv/bin/python benches/plot_oedometer.py RUN_DIR [OUT.png]
"""
import sys, pathlib
import h5py
import polars as pl
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

d = pathlib.Path(sys.argv[1])
out = sys.argv[2] if len(sys.argv) > 2 else str(d / "oedometer.png")
s = pl.read_parquet(d / "series.parquet")
with h5py.File(d / "run.h5") as f:
    res = dict(f["results"].attrs)
ax_mpa = s["axial_stress_pa"] / 1e6
lat_mpa = s["lateral_stress_pa"] / 1e6
fig, ax = plt.subplots(1, 2, figsize=(11, 4.8))
ax[0].plot(s["axial_strain"] * 100, ax_mpa, "k-", label="axial stress")
ax[0].plot(s["axial_strain"] * 100, lat_mpa, "b-", label="lateral stress")
ax[0].set_xlabel("gauge axial strain (%)")
ax[0].set_ylabel("stress (MPa)")
ax[0].legend(loc="upper left", fontsize=8)
c = ax[0].twinx()
c.plot(s["axial_strain"] * 100, s["cracks_tensile"] + s["cracks_shear"], "r--", label="cracks")
c.set_ylabel("cumulative cracks")
c.legend(loc="lower right", fontsize=8)
ax[1].plot(ax_mpa, lat_mpa, "k-", label="stress path")
if "k0" in res:
    k0 = float(res["k0"])
    top = float(ax_mpa.max())
    ax[1].plot([0, top], [0, k0 * top], "b:", label=f"elastic K0 = {k0:.3f}")
if "crack_initiation_axial_stress_pa" in res:
    ax[1].axvline(float(res["crack_initiation_axial_stress_pa"]) / 1e6, color="r", ls="--",
                  lw=0.8, label="first broken bond")
ax[1].set_xlabel("axial stress (MPa)")
ax[1].set_ylabel("lateral stress (MPa)")
ax[1].legend(loc="upper left", fontsize=8)
fig.tight_layout()
fig.savefig(out, dpi=110)
print(out)
