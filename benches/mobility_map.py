"""Compare a sand mobility sweep with the thesis, cell by cell (tables 6.4-6.7).

    .venv/bin/python benches/mobility_map.py out/sand_mobility/summary.parquet

Reads the sweep's summary and pipelines/sweeps/thesis_patterns.csv, prints a Markdown table of the
thesis's 44 cells (k, mu, rate, thesis pattern, ours, agreement, breakdown pressure), the share
that agrees (a thesis "A/B" agrees with A or B), the mean breakdown pressure per pattern, and
the map of patterns against mobility k/mu for each rate.
"""

import argparse
import csv
import pathlib
import sys

import polars as pl

HERE = pathlib.Path(__file__).resolve().parent


def thesis_cells(path):
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    head, body = rows[0], rows[1:]
    return [dict(zip(head, r)) for r in body]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("summary")
    ap.add_argument("--thesis", default=str(HERE.parent / "pipelines/sweeps/thesis_patterns.csv"))
    a = ap.parse_args()
    s = pl.read_parquet(a.summary)
    ref = thesis_cells(a.thesis)
    out, agree, have = [], 0, 0
    for r in ref:
        k, mu, q = float(r["permeability_md"]), float(r["viscosity_mpas"]), float(r["rate_thesis"])
        row = s.filter(
            (pl.col("permeability_md") == k)
            & (pl.col("viscosity_mpas") == mu)
            & (pl.col("rate_thesis") == q)
        )
        ours = row["pattern"][0] if len(row) and row["pattern"][0] is not None else "-"
        pb = row["breakdown_pressure_pa"][0] if len(row) else None
        ok = ours in r["pattern"].split("/")
        if ours != "-":
            have += 1
            agree += ok
        out.append((k, mu, q, k / mu, r["pattern"], ours, ok, pb))
    print("| k [mD] | mu [mPa.s] | q [MPa/1e7 steps] | k/mu | thesis | ours | agree | breakdown [MPa] |")
    print("|---|---|---|---|---|---|---|---|")
    for k, mu, q, m, t, o, ok, pb in sorted(out, key=lambda x: (x[2], -x[3])):
        pbs = f"{pb / 1e6:.2f}" if pb is not None else "-"
        print(f"| {k:g} | {mu:g} | {q:g} | {m:g} | {t} | {o} | {'yes' if ok else 'no'} | {pbs} |")
    print(f"\nagreement: {agree} of {have} cells run ({100.0 * agree / max(have, 1):.0f}%), {len(ref)} thesis cells")
    fin = s.filter(pl.col("status") == "finished")
    by = (
        fin.group_by("pattern")
        .agg(
            pl.len().alias("cells"),
            (pl.col("breakdown_pressure_pa").mean() / 1e6).alias("mean_breakdown_mpa"),
            (pl.col("wall_seconds").mean()).alias("mean_wall_s"),
        )
        .sort("pattern")
    )
    print("\nall cells of the sweep by pattern:")
    print(by)
    wall = fin["wall_seconds"].sum()
    print(f"\nwall time of all {len(fin)} finished runs (one thread each): {wall:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
