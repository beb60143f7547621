"""Error against run time of `numerics.fluid_every` (the pore network advancing once every N
mechanical steps, over all N): the breakdown and initiation pressures of hydrofrac case B1_small
and of the small sand LF cell (N = 1, 4), with their wall times. Prints a Markdown table.

    .venv/bin/python benches/fluid_every.py [OUT_DIR] [--sand]     (default out/fluid_every)

`--sand` adds the sand cell (it runs to its post-breakdown equilibrium, several minutes a run).
"""

import pathlib
import subprocess
import sys
import time

import h5py

root = pathlib.Path(__file__).resolve().parents[1]
args = [a for a in sys.argv[1:] if a != "--sand"]
out = pathlib.Path(args[0] if args else root / "out" / "fluid_every")
out.mkdir(parents=True, exist_ok=True)
exe = root / "target" / "release" / "dempipe"


def run(base, name, every):
    text = (root / "pipelines" / base).read_text()
    text = "\n".join(f"name: {name}" if line.startswith("name:") else line for line in text.split("\n"))
    if "numerics:" in text:
        text = text.replace("numerics:\n", f"numerics:\n  fluid_every: {every}\n", 1)
    else:
        text += f"numerics:\n  fluid_every: {every}\n"
    p = out / f"{name}.yaml"
    p.write_text(text)
    t = time.perf_counter()
    subprocess.run([exe, "--quiet", "--out", out, "run", p], check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    with h5py.File(out / name / "run.h5") as f:
        r = dict(f["results"].attrs)
    pat = ""
    pp = out / name / "analysis" / "pattern.parquet"
    if pp.exists():
        import polars as pl

        pat = pl.read_parquet(pp)["pattern"][0]
    return r, wall, pat


rows = []
cases = [
    ("hydrofrac_granite_B1_small.yaml", "B1_small", [1, 2, 4, 8]),
]
if "--sand" in sys.argv:
    cases.append(("hydrofrac_sand_small.yaml", "sand_small LF cell", [1, 4]))
for base, tag, everies in cases:
    ref = None
    for n in everies:
        r, wall, pat = run(base, f"{tag.split()[0]}_every{n}", n)
        bd = r.get("breakdown_pressure_pa", float("nan"))
        ini = r.get("initiation_pressure_pa", float("nan"))
        if ref is None:
            ref = (bd, wall)
        rows.append((tag, n, int(r["steps"]), wall, bd, ini, abs(bd - ref[0]) / ref[0], ref[1] / wall, pat))

print("| case | fluid_every | steps | wall (s) | breakdown (MPa) | initiation (MPa) | breakdown error | speed-up | pattern |")
print("|---|---|---|---|---|---|---|---|---|")
for tag, n, steps, wall, bd, ini, err, sp, pat in rows:
    print(f"| {tag} | {n} | {steps:,} | {wall:.1f} | {bd / 1e6:.3f} | {ini / 1e6:.3f} | {err:.2%} | {sp:.2f}x | {pat} |")
