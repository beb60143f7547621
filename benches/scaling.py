"""Cost per particle-step against the number of particles: the thesis UCS specimen
(`pipelines/ucs_granite.yaml`, r 0.5-1 mm) with its width and height scaled (bench case `ucs@F`),
a few thousand steps each. Prints a Markdown table (N, set-up time with the packing, step wall
time, particle-steps/s, heap per particle, peak RSS) and the log-log slope of step wall time
against N from the smallest to the largest, and draws the figure.

    .venv/bin/python benches/scaling.py OUT.png [--threads T] [--scales 0.5,1,2,4,8] [--steps S]
        [--bin LABEL=PATH ...]

`--bin` (repeatable) times other bench binaries too, e.g. a copy of the build before: each size
runs every binary in turn, so that they see the same machine. Default: this checkout's build.
Run it on a quiet machine: the figure compares sizes, so nothing else may run meanwhile. The
step count is scaled so that every size costs about the same wall time (at least 2,000 steps).
"""
import math
import pathlib
import re
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

root = pathlib.Path(__file__).resolve().parents[1]
args = sys.argv[1:]
out = pathlib.Path(args[0])


def opt(name, default):
    return args[args.index(name) + 1] if name in args else default


threads = int(opt("--threads", "1"))
scales = [float(s) for s in opt("--scales", "0.5,1,2,4,8").split(",")]
steps_at_1 = int(opt("--steps", "16000"))

bins = [a.split("=", 1) for k, a in zip(args, args[1:]) if k == "--bin"]
if not bins:
    built = subprocess.run(
        ["cargo", "bench", "--bench", "dem", "--no-run", "--message-format=json"],
        cwd=root, capture_output=True, text=True, check=True,
    ).stdout
    bins = [["this build", [m.group(1) for m in re.finditer(r'"executable":"([^"]+/dem-[0-9a-f]+)"', built)][-1]]]

runs = [(f, label, exe) for f in scales for label, exe in bins]
rows = []
for f, label, exe in runs:
    steps = max(2000, int(steps_at_1 / (f * f)))
    r = subprocess.run(
        ["/usr/bin/time", "-f", "peak_rss_kb=%M", exe, f"ucs@{f:g}", str(threads), str(steps)],
        cwd=root, capture_output=True, text=True, check=True,
    )
    kv = dict(re.findall(r"(\w+)=([^\s]+)", r.stdout + r.stderr))
    row = {
        "build": label,
        "scale": f,
        "n": int(kv["particles"]),
        "steps": steps,
        "setup_s": float(kv["setup_s"]),
        "wall_s": float(kv["wall_s"]),
        "rate": float(kv["particle_steps_per_s"]),
        "heap_setup": float(kv["heap_setup_peak_b_per_particle"]),
        "heap_held": float(kv["heap_held_b_per_particle"]),
        "heap_peak": float(kv["heap_peak_b_per_particle"]),
        "rss_mb": int(kv["peak_rss_kb"]) / 1024,
    }
    row["us_per_step"] = row["wall_s"] / steps * 1e6
    rows.append(row)
    print(f"# {row}", file=sys.stderr, flush=True)

print(f"threads = {threads}")
print("| build | scale | particles | set-up with packing (s) | steps | wall (s) | us per step | particle-steps/s "
      "| heap per particle: set-up peak / held / stepping peak (B) | peak RSS (MB) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r['build']} | {r['scale']:g} | {r['n']:,} | {r['setup_s']:.2f} | {r['steps']:,} | {r['wall_s']:.2f} "
          f"| {r['us_per_step']:.0f} | {r['rate']:.3e} | {r['heap_setup']:.0f} / {r['heap_held']:.0f} / "
          f"{r['heap_peak']:.0f} | {r['rss_mb']:.0f} |")
print()

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
ax2b = ax2.twinx()
for k, (label, _) in enumerate(bins):
    mine = [r for r in rows if r["build"] == label]
    a, b = mine[0], mine[-1]
    slope = math.log(b["us_per_step"] / a["us_per_step"]) / math.log(b["n"] / a["n"])
    setup_slope = math.log(b["setup_s"] / a["setup_s"]) / math.log(b["n"] / a["n"])
    print(f"{label}: log-log slope of step wall time against N, {a['n']:,} to {b['n']:,}: {slope:.3f}; "
          f"of the set-up time (packing and build): {setup_slope:.3f}")
    n = [r["n"] for r in mine]
    c = f"C{k}"
    ax1.loglog(n, [r["us_per_step"] for r in mine], "o-", color=c, label=f"{label}: step (slope {slope:.2f})")
    ax1.loglog(n, [r["setup_s"] * 1e6 for r in mine], "s--", color=c, label=f"{label}: set-up with packing")
    ax2.semilogx(n, [r["rate"] for r in mine], "o-", color=c, label=f"{label}")
    ax2b.semilogx(n, [r["heap_setup"] for r in mine], "s:", color=c, lw=0.8)
n = [r["n"] for r in rows if r["build"] == bins[0][0]]
ref = rows[0]["us_per_step"]
ax1.loglog(n, [ref * x / n[0] for x in n], "k:", lw=0.8, label="slope 1")
ax1.set_xlabel("particles N")
ax1.set_ylabel("wall time (us)")
ax1.set_title(f"UCS specimen scaled, {threads} thread(s)")
ax1.legend(fontsize=7)
ax2.set_xlabel("particles N")
ax2.set_ylabel("particle-steps per second (solid)")
ax2.set_title("throughput; heap per particle, set-up peak (dotted)")
ax2b.axhline(1024, color="k", lw=0.8, ls="-.")
ax2b.set_ylabel("heap per particle (B); 1 KB dash-dot")
ax2.legend(loc="lower left", fontsize=8)
ax2.set_ylim(bottom=0)
ax2b.set_ylim(0, 1200)
fig.tight_layout()
fig.savefig(out, dpi=110)
