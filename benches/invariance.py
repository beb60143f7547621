"""Invariance study: a result must not change, beyond the seed-to-seed scatter, when the packing is
turned or mirrored or the confining stresses are swapped; a swap must turn the fracture by 90 deg.

    .venv/bin/python benches/invariance.py BASE.yaml VARIANT OUT_DIR [--seeds 1 2 3] [--jobs 2]
        [--bin target/release/dempipe]

VARIANT: `swap` (loading.confining_x <-> confining_y), `turned` or `mirrored`
(specimen.orientation). For each seed the base pipeline and its variant run (one thread each, JOBS
at a time); the table gives per seed the breakdown pressure (hydraulic fracturing) or the UCS, the
fracture orientation from +x and its acute angle to sigma_max, for both, and the mean change.
"""
import argparse, pathlib, re, subprocess, sys, time
from concurrent.futures import ThreadPoolExecutor
import h5py

ap = argparse.ArgumentParser()
ap.add_argument("base")
ap.add_argument("variant", choices=["swap", "turned", "mirrored"])
ap.add_argument("out")
ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
ap.add_argument("--jobs", type=int, default=2)
ap.add_argument("--bin", default="target/release/dempipe")
a = ap.parse_args()

base = pathlib.Path(a.base).read_text()
out = pathlib.Path(a.out)
out.mkdir(parents=True, exist_ok=True)
name = re.search(r"^name: (\S+)", base, re.M).group(1)


def quantity(key):
    m = re.search(rf"^  {key}: (.+)$", base, re.M)
    return m.group(1).strip() if m else None


def variant_text(seed, variant):
    t = re.sub(r"^seed: .*$", f"seed: {seed}", base, count=1, flags=re.M)
    t = re.sub(r"^name: .*$", f"name: {name}_s{seed}_{variant}", t, count=1, flags=re.M)
    if variant == "swap":
        cx, cy = quantity("confining_x"), quantity("confining_y")
        t = t.replace(f"  confining_x: {cx}\n", "  confining_x: @CY@\n")
        t = t.replace(f"  confining_y: {cy}\n", f"  confining_y: {cx}\n")
        t = t.replace("  confining_x: @CY@\n", f"  confining_x: {cy}\n")
    elif variant in ("turned", "mirrored"):
        t = t.replace("specimen:\n", f"specimen:\n  orientation: {variant}\n", 1)
    return t


def run(seed, variant):
    p = out / f"{name}_s{seed}_{variant}.yaml"
    p.write_text(variant_text(seed, variant))
    t0 = time.time()
    r = subprocess.run([a.bin, "--quiet", "--threads", "1", "--out", str(out), "run", str(p)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{p}: {r.stderr}")
    with h5py.File(out / p.stem / "run.h5", "r") as f:
        res = dict(f["results"].attrs)
    return seed, variant, res, time.time() - t0


def sigma_max_deg(text):
    cx, cy = quantity_of(text, "confining_x"), quantity_of(text, "confining_y")
    return 90.0 if (cx and cy and float(cy.split()[0]) > float(cx.split()[0])) else 0.0


def quantity_of(text, key):
    m = re.search(rf"^  {key}: (.+)$", text, re.M)
    return m.group(1).strip() if m else None


def angle(o, smax):
    d = (o - smax) % 180.0
    return min(d, 180.0 - d)


jobs = [(s, v) for s in a.seeds for v in ("base", a.variant)]
with ThreadPoolExecutor(a.jobs) as ex:
    done = list(ex.map(lambda sv: run(*sv), jobs))

key = "breakdown_pressure_pa" if "breakdown_pressure_pa" in done[0][2] else "ucs_pa"
label = "breakdown" if key == "breakdown_pressure_pa" else "UCS"
print(f"{name}, variant {a.variant}, seeds {a.seeds}")
print(f"| seed | {label} base / {a.variant} (MPa) | change | orientation base / {a.variant} (deg) "
      f"| angle to sigma_max base / {a.variant} (deg) | wall s |")
print("|---|---|---|---|---|---|")
changes = []
for s in a.seeds:
    b = next(d for d in done if d[0] == s and d[1] == "base")
    v = next(d for d in done if d[0] == s and d[1] == a.variant)
    xb, xv = b[2].get(key, float("nan")), v[2].get(key, float("nan"))
    ob = b[2].get("fracture_orientation_deg", float("nan"))
    ov = v[2].get("fracture_orientation_deg", float("nan"))
    sb = sigma_max_deg(variant_text(s, "base"))
    sv = sigma_max_deg(variant_text(s, a.variant))
    changes.append(xv / xb - 1.0)
    print(f"| {s} | {xb / 1e6:.2f} / {xv / 1e6:.2f} | {100 * (xv / xb - 1):+.1f}% | {ob:.1f} / {ov:.1f} "
          f"| {angle(ob, sb):.1f} / {angle(ov, sv):.1f} | {b[3]:.0f} / {v[3]:.0f} |")
print(f"mean change {100 * sum(changes) / len(changes):+.1f}%")
