"""Error against run time of the pressure solvers (explicit sub-stepped vs implicit backward Euler):
the permeability test (pipelines/permeability_granite.yaml at half size, 100 x 50 mm) over several
fluid time steps and bulk moduli, and the breakdown pressure of hydrofrac case B1_small with both
solvers. Writes a Markdown table and a figure.

    .venv/bin/python benches/flow_solvers.py [OUT_DIR]     (default out/flow_solvers)
"""
import pathlib, subprocess, sys, time
import h5py
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

root = pathlib.Path(__file__).resolve().parents[1]
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else root / "out" / "flow_solvers")
out.mkdir(parents=True, exist_ok=True)
exe = root / "target" / "release" / "dempipe"
base = (root / "pipelines" / "permeability_granite.yaml").read_text()


def run(name, text):
    p = out / f"{name}.yaml"
    p.write_text(text.replace("name: permeability_granite", f"name: {name}", 1)
                 .replace("name: hydrofrac_granite_B1_small", f"name: {name}", 1))
    t = time.perf_counter()
    subprocess.run([exe, "--quiet", "--out", out, "run", p], check=True)
    wall = time.perf_counter() - t
    with h5py.File(out / name / "run.h5") as f:
        return dict(f["results"].attrs), wall


def variant(kf, solver, dt=None, tol="1e-6"):
    t = base.replace("bulk_modulus: 2 GPa", f"bulk_modulus: {kf}")
    t = t.replace("width: 200 mm", "width: 100 mm").replace("height: 100 mm", "height: 50 mm")
    t = t.replace("steady_tolerance: 1e-6", f"steady_tolerance: {tol}")
    t = t.replace("max_steps: 100000", "max_steps: 2000000")
    t = t.replace("series_every: 1", "series_every: 10").replace("frame_every: 1000", "frame_every: 1000000")
    t += f"numerics:\n  fluid_solver: {solver}\n"
    if dt:
        t += f"  fluid_dt: {dt}\n"
    return t


ref, _ = run("perm_reference", variant("2 GPa", "implicit", "1e4 s", "1e-9"))
k_ref = ref["permeability_m2"]
rows = []
for kf in ["0.02 GPa", "0.2 GPa", "2.1 GPa"]:
    cases = [("explicit", None)] + [("implicit", dt) for dt in ["1 s", "1e2 s", "1e4 s"]]
    for solver, dt in cases:
        name = f"perm_{solver}_{kf.split()[0]}_{(dt or 'auto').split()[0]}"
        r, wall = run(name, variant(kf, solver, dt))
        err = abs(r["permeability_m2"] - k_ref) / k_ref
        rows.append(("permeability", kf, solver, f"{r['dt_s']:.3g}", int(r["steps"]), wall, err))

b1 = (root / "pipelines" / "hydrofrac_granite_B1_small.yaml").read_text()
bd = {}
for solver in ["implicit", "explicit"]:
    r, wall = run(f"b1_{solver}", b1.replace("fluid_solver: implicit", f"fluid_solver: {solver}"))
    bd[solver] = r["breakdown_pressure_pa"]
    rows.append(("B1_small breakdown", "2 GPa", solver, f"{r['dt_s']:.3g}", int(r["steps"]), wall, None))

lines = ["| test | Kf | solver | dt (s) | steps | wall (s) | error of k |", "|---|---|---|---|---|---|---|"]
for t, kf, s, dt, n, wall, err in rows:
    e = f"{err:.2e}" if err is not None else (
        f"breakdown {bd[s] / 1e6:.2f} MPa ({abs(bd[s] - bd['implicit']) / bd['implicit']:.2%} from implicit)")
    lines.append(f"| {t} | {kf} | {s} | {dt} | {n} | {wall:.2f} | {e} |")
(out / "flow_solvers.md").write_text(f"reference k = {k_ref:.6e} m2\n\n" + "\n".join(lines) + "\n")
print("\n".join(lines))

fig, ax = plt.subplots(figsize=(6, 4))
for kf in ["0.02 GPa", "0.2 GPa", "2.1 GPa"]:
    for s, m in [("explicit", "o"), ("implicit", "s")]:
        pts = [(w, max(e, 1e-12)) for t, k, so, _, _, w, e in rows if t == "permeability" and k == kf and so == s]
        if pts:
            ax.loglog(*zip(*pts), m + "-", label=f"{s}, Kf {kf}")
ax.set_xlabel("wall time (s)"); ax.set_ylabel("relative error of k"); ax.legend(fontsize=7)
ax.set_title("permeability test: error against run time", fontsize=9)
fig.tight_layout(); fig.savefig(out / "flow_solvers.png", dpi=110)
print(out / "flow_solvers.png")
