#!/usr/bin/env python3
"""Recompute the AE b-value of a dempipe run from its archive with Polars, and plot it.

Usage: python examples/ae_bvalue.py RUN_DIR [--plot FILE.png]

Reads RUN_DIR/events.parquet and RUN_DIR/series.parquet, applies the thesis's completeness rule
(section 3.4.3: slip events with less energy than the smallest crack are left out), and prints the
Aki-Utsu b-value (thesis eq 3.5) with its standard error (Aki 1965, b / sqrt(n)):

    b = log10(e) / (mean(M) - Mc),   M = log10(E / 1 J/m),   Mc = log10(smallest crack energy)

Magnitudes are continuous, so no half-bin correction is applied to Mc. With --plot (matplotlib,
in the test requirements) it draws the cumulative frequency-magnitude curve and the axial stress record.
When RUN_DIR/analysis/summary.parquet exists, the b-value dempipe wrote is printed beside ours.
"""
import argparse
import math
import sys
from pathlib import Path

import polars as pl


def b_value(events: pl.DataFrame) -> dict:
    cracks = events.filter(pl.col("kind") != "slip")
    e_min = cracks["energy_j"].min()
    complete = events.filter(pl.col("energy_j") > 0)
    if e_min is not None:
        complete = complete.filter(pl.col("energy_j") >= e_min)
    m = complete.select(pl.col("energy_j").log10().alias("m"))["m"]
    mc = math.log10(e_min) if e_min is not None else m.min()
    n = m.len()
    b = math.log10(math.e) / (m.mean() - mc)
    return {"n": n, "mc": mc, "b": b, "se": b / math.sqrt(n)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--plot", type=Path, help="write a PNG (needs matplotlib)")
    opts = ap.parse_args(argv)
    events = pl.read_parquet(opts.run_dir / "events.parquet")
    series = pl.read_parquet(opts.run_dir / "series.parquet")
    counts = events.group_by("kind").len().sort("kind")
    print("events by kind:", dict(zip(counts["kind"], counts["len"])))
    r = b_value(events)
    print(f"b = {r['b']:.6f} +- {r['se']:.6f} (n = {r['n']}, Mc = {r['mc']:.6f})")
    summary = opts.run_dir / "analysis" / "summary.parquet"
    if summary.exists():
        s = pl.read_parquet(summary).filter(pl.col("name") == "b_value")
        if s.height:
            print(f"dempipe analyse: b = {s['value'][0]:.6f}")
    if opts.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        m = (
            events.filter(pl.col("energy_j") > 0)
            .select(pl.col("energy_j").log10().alias("m"))
            .filter(pl.col("m") >= r["mc"])
            .sort("m", descending=True)
            .with_row_index("n", offset=1)
        )
        fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
        a.semilogy(m["m"], m["n"], ".")
        a.set_xlabel("M = log10 E")
        a.set_ylabel("N(>= M)")
        a.set_title(f"b = {r['b']:.2f}")
        stress = next((c for c in series.columns if c.endswith("_stress_pa")), None)
        if stress:
            b.plot(series["time"], series[stress] / 1e6)
            b.set_xlabel("time [s]")
            b.set_ylabel(f"{stress} [MPa]")
        fig.tight_layout()
        fig.savefig(opts.plot)
        print(f"plot: {opts.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
