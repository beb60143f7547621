"""Loading-rate study (thesis fig 2.9 style): UCS, E and nu against platen velocity, with wall time.

    .venv/bin/python benches/loading_rate.py [--pipeline P] [--seeds 1,2] [--velocities 0.05,0.1,...]
        [--threads N] [--out DIR]

Writes DIR/loading_rate.md (the table) and DIR/loading_rate.png; each run's archives stay in DIR.
The error of each row is taken against the slowest loading of the same seed.
"""
import argparse, pathlib, re, subprocess, time
import h5py

ap = argparse.ArgumentParser()
ap.add_argument("--pipeline", default="pipelines/ucs_granite_small.yaml")
ap.add_argument("--seeds", default="1")
ap.add_argument("--velocities", default="0.05,0.1,0.2,0.4,0.8")
ap.add_argument("--threads", default="1")
ap.add_argument("--out", default="out/loading_rate")
ap.add_argument("--bin", default="target/release/dempipe")
a = ap.parse_args()
out = pathlib.Path(a.out); out.mkdir(parents=True, exist_ok=True)
base = pathlib.Path(a.pipeline).read_text()
rows = []
for seed in [int(s) for s in a.seeds.split(",")]:
    for v in sorted(float(x) for x in a.velocities.split(",")):
        name = f"v{v:g}_s{seed}"
        y = re.sub(r"(?m)^name: .*$", f"name: {name}", base)
        y = re.sub(r"(?m)^seed: .*$", f"seed: {seed}", y)
        y = re.sub(r"(?m)^  velocity: .*$", f"  velocity: {v} m/s", y)
        y = re.sub(r"(?m)^  frame_every: .*$", "  frame_every: 1000000", y)
        p = out / f"{name}.yaml"; p.write_text(y)
        t = time.time()
        r = subprocess.run([a.bin, "--quiet", "--threads", a.threads, "--out", str(out), "run", str(p)], capture_output=True, text=True)
        wall = time.time() - t
        if r.returncode != 0:
            print(name, "failed:", r.stderr.strip()); continue
        with h5py.File(out / name / "run.h5") as f:
            res = dict(f["results"].attrs)
        rows.append(dict(seed=seed, v=v, wall=wall, ucs=res.get("ucs_pa", float("nan")), E=res.get("young_modulus_pa", float("nan")),
                         nu=res.get("poisson_ratio", float("nan")), steps=res["steps"], n=res["particles"], dt=res["dt_s"]))
        print(rows[-1], flush=True)
lines = ["| seed | platen velocity (m/s) | strain rate (1/s) | UCS (MPa) | E (GPa) | nu | UCS error | E error | steps | wall time (s) | particle-steps/s |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
height = float(re.search(r"(?m)^  height: ([0-9.]+) mm", base).group(1)) * 1e-3
for r in rows:
    ref = min((q for q in rows if q["seed"] == r["seed"]), key=lambda q: q["v"])
    lines.append(f"| {r['seed']} | {r['v']:g} | {r['v']/height:.2g} | {r['ucs']/1e6:.1f} | {r['E']/1e9:.1f} | {r['nu']:.3f} | "
                 f"{100*(r['ucs']/ref['ucs']-1):+.1f}% | {100*(r['E']/ref['E']-1):+.1f}% | {int(r['steps'])} | {r['wall']:.0f} | {r['n']*r['steps']/r['wall']:.3g} |")
(out / "loading_rate.md").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
try:
    import matplotlib
    matplotlib.use("Agg"); import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.5))
    for s in sorted({r["seed"] for r in rows}):
        rs = [r for r in rows if r["seed"] == s]
        ax[0].plot([1/r["v"] for r in rs], [r["ucs"]/1e6 for r in rs], "o-", label=f"seed {s}")
        ax[1].plot([r["wall"] for r in rs], [r["ucs"]/1e6 for r in rs], "o-")
    ax[0].set_xlabel("1 / platen velocity (s/m)"); ax[0].set_ylabel("UCS (MPa)"); ax[0].legend()
    ax[1].set_xlabel("wall time (s)"); ax[1].set_ylabel("UCS (MPa)")
    fig.tight_layout(); fig.savefig(out / "loading_rate.png", dpi=120)
except ImportError:
    pass
