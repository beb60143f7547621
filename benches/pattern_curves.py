"""Borehole pressure against time for each fracture pattern of a sand sweep (thesis fig 6.14).

    .venv/bin/python benches/pattern_curves.py out/sand_mobility --out docs/figures/sand_pattern_curves.png

For each pattern found in the sweep's summary.parquet, draws the pressure-time curves of its
cells, one panel per pattern, against the pressure a closed borehole would have reached since
injection began (q t: the thesis rate times the thesis steps, so cells of different rates share
one axis; q t = 10 MPa is 1e7 thesis steps at q = 10), so the shapes can be compared
with fig 6.14: NF a smooth rise to a plateau, CE a sudden change of slope, LF and BF a peak, a
drop and a plateau. Also prints, per pattern, the cells, the mean and range of the peak pressure.
"""

import argparse
import pathlib

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import polars as pl  # noqa: E402

ORDER = ["NF", "CE", "SF", "BF", "LF", "UN"]


def curve(run_dir, rate):
    s = pl.read_parquet(run_dir / "series.parquet")
    with h5py.File(run_dir / "run.h5", "r") as f:
        res = f["results"].attrs
        c = float(res.get("time_compression", 1.0))
        step = float(res.get("thesis_step_s", 3.6e-8))
    if "injecting" in s.columns:
        s = s.filter(pl.col("injecting") > 0)
    t = s["time"].to_numpy()
    if len(t) == 0:
        return None
    # Thesis steps: physical time is c times the simulated time; q is MPa per 1e7 of them.
    return (t - t[0]) * c / step / 1e7 * rate, s["borehole_pressure_pa"].to_numpy() / 1e6


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sweep", help="the sweep's output directory (summary.parquet, runs/)")
    ap.add_argument("--out", default="sand_pattern_curves.png")
    a = ap.parse_args()
    root = pathlib.Path(a.sweep)
    s = pl.read_parquet(root / "summary.parquet").filter(pl.col("pattern").is_not_null())
    found = [p for p in ORDER if p in s["pattern"].to_list()]
    fig, axes = plt.subplots(1, len(found), figsize=(3.2 * len(found), 3.2), sharey=True, squeeze=False)
    for ax, pat in zip(axes[0], found):
        rows = s.filter(pl.col("pattern") == pat).sort("mobility_md_per_mpas", descending=True)
        peaks = rows["breakdown_pressure_pa"].to_numpy() / 1e6
        print(f"{pat}: {rows.height} cells, peak {peaks.mean():.2f} MPa ({peaks.min():.2f}-{peaks.max():.2f})")
        for r in rows.iter_rows(named=True):
            cv = curve(root / "runs" / r["cell"], r["rate_thesis"])
            if cv is None:
                continue
            label = f"{r['permeability_md']:g} mD, {r['viscosity_mpas']:g} mPa.s, q {r['rate_thesis']:g}"
            ax.plot(cv[0], cv[1], lw=0.9, label=label)
        ax.set_title(f"{pat} ({rows.height} cells)")
        ax.set_xlabel("closed-borehole pressure q t [MPa]")
        ax.grid(alpha=0.3)
        if rows.height <= 6:
            ax.legend(fontsize=5)
    axes[0][0].set_ylabel("borehole pressure [MPa]")
    fig.tight_layout()
    fig.savefig(a.out, dpi=130)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
