"""Trace the strength gap (fidelity issue, item 3): one bond-model reading at a time on the small
UCS and Brazilian tests, several seeds, with the AE numbers of each UCS run.

    .venv/bin/python benches/strength_trace.py [--seeds 1,2,3] [--variants base,radius,damped]
        [--velocity 0.4] [--jobs 2] [--out out/strength_trace] [--bin target/release/dempipe]

Variants: base (eqs 2.12-2.13 as written), radius (`material.bond_section: radius`), damped
(`material.bond_break_force: spring_and_dashpot`). Writes OUT/strength_trace.md.
"""
import argparse, pathlib, re, subprocess, time, statistics
from concurrent.futures import ThreadPoolExecutor
import h5py
import pyarrow.parquet as pq

VARIANTS = {
    "base": "",
    "radius": "  bond_section: radius\n",
    "damped": "  bond_break_force: spring_and_dashpot\n",
}
ap = argparse.ArgumentParser()
ap.add_argument("--seeds", default="1,2,3")
ap.add_argument("--variants", default="base,radius,damped")
ap.add_argument("--velocity", type=float, default=0.4)
ap.add_argument("--jobs", type=int, default=2)
ap.add_argument("--out", default="out/strength_trace")
ap.add_argument("--bin", default="target/release/dempipe")
a = ap.parse_args()
out = pathlib.Path(a.out)
out.mkdir(parents=True, exist_ok=True)
seeds = [int(s) for s in a.seeds.split(",")]


def job(variant, test, seed):
    base = pathlib.Path(f"pipelines/{test}_granite_small.yaml").read_text()
    name = f"{test}_{variant}_s{seed}"
    y = re.sub(r"(?m)^name: .*$", f"name: {name}", base)
    y = re.sub(r"(?m)^seed: .*$", f"seed: {seed}", y)
    y = re.sub(r"(?m)^  velocity: .*$", f"  velocity: {a.velocity} m/s", y)
    y = y.replace("material:\n", "material:\n" + VARIANTS[variant], 1)
    p = out / f"{name}.yaml"
    p.write_text(y)
    t = time.time()
    cmd = [a.bin, "--quiet", "--threads", "1", "--out", str(out)]
    r = subprocess.run(cmd + ["run", str(p)], capture_output=True, text=True)
    if r.returncode != 0:
        return name, None, r.stderr.strip()
    wall = time.time() - t
    with h5py.File(out / name / "run.h5") as f:
        res = {k: float(v) for k, v in f["results"].attrs.items() if not isinstance(v, (str, bytes))}
    if test == "ucs":
        r = subprocess.run(cmd + ["analyse", str(out / name)], capture_output=True, text=True)
        if r.returncode != 0:
            return name, None, r.stderr.strip()
        t = pq.read_table(out / name / "analysis" / "summary.parquet").to_pylist()
        res.update({row["name"]: row["value"] for row in t})
    res["wall_s"] = wall
    return name, res, ""


jobs = [(v, t, s) for v in a.variants.split(",") for t in ("ucs", "brazilian") for s in seeds]
with ThreadPoolExecutor(a.jobs) as ex:
    done = list(ex.map(lambda j: job(*j), jobs))
got = {}
for (v, t, s), (name, res, err) in zip(jobs, done):
    if res is None:
        print(name, "failed:", err, flush=True)
        continue
    got[(v, t, s)] = res

keys = [
    ("ucs", "ucs_pa", 1e-6, "UCS (MPa)", 1),
    ("ucs", "young_modulus_pa", 1e-9, "E (GPa)", 2),
    ("ucs", "poisson_ratio", 1, "nu", 3),
    ("brazilian", "brazilian_strength_pa", 1e-6, "T (MPa)", 2),
    ("ucs", "tensile_share_of_cracks_before_phase_iii", 1, "tensile share before III", 3),
    ("ucs", "completeness_magnitude", 1, "Mc", 2),
    ("ucs", "phase_i_b_value", 1, "phase-I b", 2),
]


def cell(v, test, key, scale, digits):
    xs = [got[(v, test, s)].get(key) for s in seeds if (v, test, s) in got]
    xs = [x * scale for x in xs if x is not None]
    if not xs:
        return "-"
    each = ", ".join(f"{x:.{digits}f}" for x in xs)
    return f"{statistics.mean(xs):.{digits}f} ({each})"


lines = [
    f"Small UCS and Brazilian (50 x 100 mm and 50 mm disc, r 0.5-1 mm), platens {a.velocity} m/s, "
    f"seeds {a.seeds}, one thread per run; mean (each seed).",
    "",
    "| variant | " + " | ".join(k[3] for k in keys) + " |",
    "|---|" + "---|" * len(keys),
]
for v in a.variants.split(","):
    lines.append(f"| {v} | " + " | ".join(cell(v, *k[:2], k[2], k[4]) for k in keys) + " |")
lines += ["", "| run | wall (s) | steps |", "|---|---|---|"]
for (v, t, s), res in got.items():
    lines.append(f"| {t}_{v}_s{s} | {res['wall_s']:.0f} | {res.get('steps', 0):.0f} |")
(out / "strength_trace.md").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
