"""The stiff and extreme suite: shipped small pipelines pushed to the edges a user may reach.
Each case must either run stable to its end (or its step cap) with finite results, or stop with
the stability guard's message naming the cause; none may produce NaN silently.

    .venv/bin/python benches/extreme.py [--cases all|NAME,...] [--steps 400000] [--jobs 1]
        [--out out/extreme] [--bin target/release/dempipe]

Prints a table (case, outcome, particles, dt, steps, wall time, what was checked) and exits
non-zero if a case crashed, failed without a clear message, or left a NaN or an infinity in its
series, results or last frame.
"""
import argparse, math, pathlib, re, subprocess, sys, time
from concurrent.futures import ThreadPoolExecutor
import h5py
import numpy as np
import polars as pl

UCS, HF, SAND = "ucs_granite_small", "hydrofrac_granite_B1_small", "hydrofrac_sand_small"
# name: (base pipeline, {dotted key: value}, what it probes)
CASES = {
    "table4.2_stiff": (UCS, {"material.young_modulus": "146 GPa", "material.density": "2742 kg/m3",
                             "material.tensile_strength": "60 MPa", "material.shear_strength": "245 MPa",
                             "material.friction": "0.5", "material.poisson_ratio": "0.2",
                             "platen.young_modulus": "200 GPa", "platen.friction": "0.3",
                             "specimen.rmin": "0.3 mm", "specimen.rmax": "0.6 mm",
                             "specimen.width": "25 mm", "specimen.height": "50 mm"},
                       "Ep 146 GPa, 200 GPa platens, r 0.3-0.6 mm (thesis table 4.2)"),
    "water_kf_2.1GPa": (HF, {"fluid.bulk_modulus": "2.1 GPa"}, "real water in the borehole and pores"),
    "viscosity_0.05": (HF, {"fluid.viscosity": "0.05 mPa.s"}, "thinnest fluid"),
    "viscosity_1000": (HF, {"fluid.viscosity": "1000 mPa.s"}, "thickest fluid"),
    "radius_ratio_5": (UCS, {"specimen.rmin": "0.2 mm"}, "rmax / rmin = 5"),
    "radius_ratio_10": (UCS, {"specimen.rmin": "0.1 mm"}, "rmax / rmin = 10"),
    "radius_ratio_20": (UCS, {"specimen.rmin": "0.05 mm"}, "rmax / rmin = 20"),
    "slit_0.05mm": (SAND, {"specimen.slit_width": "0.05 mm"}, "a slit a tenth of the shipped one"),
    "friction_0": (UCS, {"material.friction": "0"}, "frictionless particles"),
    "friction_10": (UCS, {"material.friction": "10"}, "particle friction 10"),
    "confinement_0.1MPa": (HF, {"loading.confining_x": "0.1 MPa", "loading.confining_y": "0.05 MPa"}, "almost unconfined"),
    "confinement_100MPa": (HF, {"loading.confining_x": "100 MPa", "loading.confining_y": "50 MPa"}, "deep confinement"),
    "safety_0.95": (UCS, {"numerics.safety": "0.95"}, "time step at 0.95 of the critical one"),
}

ap = argparse.ArgumentParser()
ap.add_argument("--cases", default="all")
ap.add_argument("--steps", type=int, default=400000)
ap.add_argument("--jobs", type=int, default=1)
ap.add_argument("--out", default="out/extreme")
ap.add_argument("--bin", default="target/release/dempipe")
a = ap.parse_args()
out = pathlib.Path(a.out)
out.mkdir(parents=True, exist_ok=True)
names = list(CASES) if a.cases == "all" else a.cases.split(",")


def set_key(text, key, value):
    """Set `section.key: value` in a block-style pipeline (the section exists or is appended)."""
    section, k = key.split(".")
    lines = text.split("\n")
    try:
        start = lines.index(f"{section}:")
    except ValueError:
        return text.rstrip("\n") + f"\n{section}:\n  {k}: {value}\n"
    end = start + 1
    while end < len(lines) and lines[end].startswith("  "):
        end += 1
    for i in range(start + 1, end):
        if re.match(rf"  {k}:", lines[i]):
            lines[i] = f"  {k}: {value}"
            return "\n".join(lines)
    lines.insert(end, f"  {k}: {value}")
    return "\n".join(lines)


def finite_report(d):
    """Names of arrays with a NaN or an infinity: series columns, /results numbers, last frame."""
    bad = []
    if (d / "series.parquet").exists():
        s = pl.read_parquet(d / "series.parquet")
        for c in s.columns:
            if s[c].dtype.is_float() and not np.isfinite(s[c].to_numpy()).all():
                bad.append(f"series.{c}")
    with h5py.File(d / "run.h5") as f:
        for k, v in f["results"].attrs.items():
            if isinstance(v, (float, np.floating)) and not math.isfinite(v):
                bad.append(f"results.{k}")
        if "frames" in f and len(f["frames/step"]):
            if not np.isfinite(f["frames/position"][-1]).all():
                bad.append("frames.position")
    return bad


def job(name):
    base, keys, what = CASES[name]
    text = pathlib.Path(f"pipelines/{base}.yaml").read_text()
    text = re.sub(r"(?m)^name: .*$", f"name: {name}", text)
    for k, v in keys.items():
        text = set_key(text, k, v)
    text = set_key(text, "loading.max_steps", str(a.steps))
    if base == UCS:
        # To the collapse within the cap (0.8 m/s: UCS within 2% of slow loading, docs/results.md).
        text = set_key(text, "loading.velocity", "0.8 m/s")
    text = re.sub(r"(?m)^analyse: \{\}\n?", "", text)
    p = out / f"{name}.yaml"
    p.write_text(text)
    t = time.time()
    r = subprocess.run([a.bin, "--quiet", "--threads", "1", "--out", str(out), "run", str(p)],
                       capture_output=True, text=True)
    wall = time.time() - t
    d = out / name
    row = {"case": name, "what": what, "wall": wall, "code": r.returncode, "err": r.stderr.strip()}
    try:
        with h5py.File(d / "run.h5") as f:
            res = f["results"].attrs
            row["particles"] = int(res["particles"])
            row["dt"] = float(res["dt_s"])
            row["steps"] = int(res["steps"])
            row["stop"] = str(res.get("stop_reason", ""))
        row["nonfinite"] = finite_report(d)
    except (OSError, KeyError) as e:
        row["nonfinite"] = [f"run.h5 unreadable: {e}"]
    return row


with ThreadPoolExecutor(a.jobs) as ex:
    rows = list(ex.map(job, names))
bad = 0
print("| case | probes | outcome | particles | dt (s) | steps | wall (s) | NaN or inf |")
print("|---|---|---|---|---|---|---|---|")
for r in rows:
    guard = "stability guard" in r["err"] or "guard" in r["err"].lower()
    if r["code"] == 0:
        outcome = "ran: " + r.get("stop", "")
    elif r["code"] == 1 and r["err"]:
        outcome = "stopped: " + r["err"].replace("error: ", "").splitlines()[0][:160]
    else:
        outcome = f"CRASHED (exit {r['code']}): {r['err'][:160]}"
    ok = r["code"] in (0, 1) and not r["nonfinite"] and (r["code"] == 0 or r["err"])
    bad += not ok
    print(f"| {r['case']} | {r['what']} | {outcome} | {r.get('particles', '-')} | "
          f"{r.get('dt', float('nan')):.3g} | {r.get('steps', '-')} | {r['wall']:.0f} | "
          f"{', '.join(r['nonfinite']) or 'none'} |", flush=True)
sys.exit(1 if bad else 0)
