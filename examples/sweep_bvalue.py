#!/usr/bin/env python3
"""One question across a whole sweep in one Polars query: the AE b-value of each failure pattern.

Usage: python examples/sweep_bvalue.py SWEEP_DIR [--csv OUT.csv]

SWEEP_DIR/events.parquet holds every finished cell's events, each row led by its `cell` and the
cell's axis values; SWEEP_DIR/summary.parquet gives each cell's pattern. Per pattern (cells
without one are "none"): cells, events, cracks, and the Aki-Utsu b-value (thesis eq 3.5) of the
complete events, b = log10(e) / (mean(M) - Mc), with the thesis's completeness rule applied per
cell (Mc = the cell's smallest crack magnitude; slips below it are left out).
"""
import argparse
import math

import polars as pl

ap = argparse.ArgumentParser()
ap.add_argument("sweep_dir")
ap.add_argument("--csv")
a = ap.parse_args()

events = pl.scan_parquet(f"{a.sweep_dir}/events.parquet")
patterns = pl.scan_parquet(f"{a.sweep_dir}/summary.parquet").select("cell", "pattern")
crack = pl.col("kind") != "slip"
mc = pl.col("magnitude").filter(crack).min().over("cell")
table = (
    events.join(patterns, on="cell", how="left")
    .with_columns(pl.col("pattern").fill_null("none"), mc.alias("mc"))
    .group_by("pattern")
    .agg(
        pl.col("cell").n_unique().alias("cells"),
        pl.len().alias("events"),
        crack.sum().alias("cracks"),
        (math.log10(math.e) / (pl.col("magnitude") - pl.col("mc")).filter(pl.col("magnitude") >= pl.col("mc")).mean()).alias("b_value"),
    )
    .sort("pattern")
    .collect()
)
pl.Config.set_tbl_rows(-1)
print(table)
if a.csv:
    table.write_csv(a.csv)
