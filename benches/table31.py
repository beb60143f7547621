"""Thesis table 3.1 (granite): UCS, E, nu from ucs_granite.yaml and T from brazilian_granite.yaml,
mean over seeds, beside the thesis's simulated values.

    .venv/bin/python benches/table31.py [--seeds 1,2,3] [--velocity 0.1] [--suffix ""|_small]
        [--threads 1] [--out out/table31]
"""
import argparse, pathlib, re, subprocess, time, statistics
import h5py

ap = argparse.ArgumentParser()
ap.add_argument("--seeds", default="1,2,3")
ap.add_argument("--velocity", type=float, default=0.1)
ap.add_argument("--suffix", default="")
ap.add_argument("--threads", default="1")
ap.add_argument("--tests", default="ucs,brazilian")
ap.add_argument("--out", default="out/table31")
ap.add_argument("--bin", default="target/release/dempipe")
a = ap.parse_args()
out = pathlib.Path(a.out); out.mkdir(parents=True, exist_ok=True)
thesis = {"ucs_pa": 200.63e6, "young_modulus_pa": 69.25e9, "poisson_ratio": 0.244, "brazilian_strength_pa": 10.2e6}
got = {k: [] for k in thesis}
rows = []
for test in a.tests.split(","):
    base = pathlib.Path(f"pipelines/{test}_granite{a.suffix}.yaml").read_text()
    for seed in [int(s) for s in a.seeds.split(",")]:
        name = f"{test}{a.suffix}_v{a.velocity:g}_s{seed}"
        y = re.sub(r"(?m)^name: .*$", f"name: {name}", base)
        y = re.sub(r"(?m)^seed: .*$", f"seed: {seed}", y)
        y = re.sub(r"(?m)^  velocity: .*$", f"  velocity: {a.velocity} m/s", y)
        p = out / f"{name}.yaml"; p.write_text(y)
        t = time.time()
        r = subprocess.run([a.bin, "--quiet", "--threads", a.threads, "--out", str(out), "run", str(p)], capture_output=True, text=True)
        wall = time.time() - t
        if r.returncode != 0:
            print(name, "failed:", r.stderr.strip(), flush=True); continue
        with h5py.File(out / name / "run.h5") as f:
            res = dict(f["results"].attrs)
        for k in thesis:
            if k in res:
                got[k].append(float(res[k]))
        rows.append((name, wall, {k: float(res[k]) for k in thesis if k in res}, int(res["cracks_tensile"]), int(res["cracks_shear"]), int(res["steps"])))
        print(rows[-1], flush=True)
lines = ["| quantity | thesis (simulation) | dempipe mean | runs | difference |", "|---|---|---|---|---|"]
scale = {"ucs_pa": (1e6, "MPa"), "young_modulus_pa": (1e9, "GPa"), "poisson_ratio": (1, ""), "brazilian_strength_pa": (1e6, "MPa")}
for k, ref in thesis.items():
    if got[k]:
        m = statistics.mean(got[k]); s, u = scale[k]
        diff = f"{m - ref:+.3f}" if k == "poisson_ratio" else f"{100 * (m / ref - 1):+.1f}%"
        lines.append(f"| {k} | {ref / s:.4g} {u} | {m / s:.4g} {u} | {len(got[k])} | {diff} |")
lines.append("")
lines.append("| run | wall time (s) | steps | tensile cracks | shear cracks |")
lines.append("|---|---|---|---|---|")
for name, wall, res, ct, cs, st in rows:
    lines.append(f"| {name} | {wall:.0f} | {st} | {ct} | {cs} |")
(out / "table31.md").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
