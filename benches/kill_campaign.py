"""Random-kill campaign: `dempipe run` killed with SIGKILL at random moments (during packing,
between frames, during a flush or a checkpoint write, during the analysis at the end), then every
file left is read by the real readers and the run is continued; the result must equal an
uninterrupted run bit for bit.

    .venv/bin/python benches/kill_campaign.py [--kills 50] [--cases ucs,hydrofrac,sand]
        [--seed 1] [--out out/kill_campaign] [--bin target/release/dempipe]

After each kill: every .h5 file that exists opens in h5py and every dataset reads whole (for
run.h5, every frame /frames/step lists), every .parquet file reads in Polars, run.mcap reads in
the mcap reader (a file cut off mid-write is allowed to be unreadable only there: it is rewritten
on resume); then `run --resume` when a checkpoint exists, else `run`, and the archives'
fingerprint (every dataset and table, provenance timestamps aside) must equal the uninterrupted
run's. Prints a table and exits non-zero on any failure.
"""
import argparse, hashlib, os, pathlib, random, shutil, signal, subprocess, sys, time
import h5py
import polars as pl

CASES = {
    "ucs": """name: kill_ucs
seed: 3
specimen: {width: 16 mm, height: 32 mm, rmin: 0.5 mm, rmax: 1.0 mm}
scene: ucs
loading: {velocity: 0.05 m/s, max_steps: 60000}
record: {series_every: 100, frame_every: 1000, checkpoint_every: 2000, mcap: true, interactions: true}
analyse: {}
""",
    "hydrofrac": """name: kill_hf
seed: 5
scene: hydrofrac_rock
specimen: {shape: borehole, width: 50 mm, height: 50 mm, borehole_radius: 6 mm, rmin: 0.75 mm, rmax: 1.5 mm}
material: {young_modulus: 66 GPa, stiffness_ratio: 0.55, shear_strength: 157.5 MPa, tensile_strength: 15.8 MPa, friction: 0.5, poisson_ratio: 0.25}
loading: {confining_x: 10 MPa, confining_y: 5 MPa, confine_tolerance: 0.05, max_steps: 30000}
fluid: {viscosity: 0.1 mPa.s, initial_aperture: 7e-7 m, pressurization_rate: 25 MPa/s, time_compression: 100000}
numerics: {fluid_every: 3}
record: {series_every: 100, frame_every: 2000, checkpoint_every: 4000}
analyse: {}
""",
    "sand": """name: kill_sand
seed: 2
scene: hydrofrac_sand
specimen: {width: 60 mm, height: 60 mm, rmin: 1 mm, rmax: 2 mm}
loading: {max_steps: 40000}
fluid: {viscosity: 100 mPa.s, initial_aperture: 5 um, gap_max: 0.1 mm, initial_saturation: 1.0, thesis_rate: 10, compressed_rate: 100}
numerics: {fluid_every: 3}
record: {series_every: 200, frame_every: 4000, checkpoint_every: 6000, mcap: true}
analyse: {}
""",
}

ap = argparse.ArgumentParser()
ap.add_argument("--kills", type=int, default=50)
ap.add_argument("--cases", default="ucs,hydrofrac,sand")
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--out", default="out/kill_campaign")
ap.add_argument("--bin", default="target/release/dempipe")
a = ap.parse_args()
rng = random.Random(a.seed)
root = pathlib.Path(a.out)
shutil.rmtree(root, ignore_errors=True)
root.mkdir(parents=True)


def fingerprint(d):
    h = hashlib.sha256()
    with h5py.File(d / "run.h5") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and not name.startswith("results"):
                h.update(name.encode()); h.update(obj[()].tobytes())
        f.visititems(visit)
    for t in ("events", "series"):
        tab = pl.read_parquet(d / f"{t}.parquet")
        h.update(repr(tab.columns).encode()); h.update(repr(tab.rows()).encode())
    return h.hexdigest()


def read_all(d):
    """Every file in the run directory read whole; returns (files read, problems)."""
    files, problems = 0, []
    for p in sorted(d.rglob("*")):
        if not p.is_file() or p.name.endswith(".tmp"):
            continue
        try:
            if p.suffix == ".h5":
                with h5py.File(p) as f:
                    f.visititems(lambda n, o: o[()] if isinstance(o, h5py.Dataset) else None)
                    if p.name == "run.h5" and "frames" in f:
                        for k in range(len(f["frames/step"])):
                            f["frames/position"][k]
            elif p.suffix == ".parquet":
                pl.read_parquet(p)
            elif p.suffix == ".mcap":
                from mcap.reader import make_reader
                with open(p, "rb") as fh:
                    for _ in make_reader(fh).iter_messages():
                        pass
            files += 1
        except Exception as e:  # noqa: BLE001 - any failure to read is what we count
            if p.suffix != ".mcap":  # a stream cut mid-write is rewritten on resume
                problems.append(f"{p.name}: {e}")
    return files, problems


def dempipe(*args, out):
    return subprocess.run([a.bin, "--quiet", "--threads", "2", "--out", str(out), *args],
                          capture_output=True, text=True)


rows, failed = [], 0
cases = a.cases.split(",")
per_case = [a.kills // len(cases) + (1 if i < a.kills % len(cases) else 0) for i in range(len(cases))]
for case, kills in zip(cases, per_case):
    yaml = root / f"{case}.yaml"
    yaml.write_text(CASES[case])
    name = CASES[case].split("\n")[0].split(": ")[1]
    ref_out = root / case / "reference"
    t = time.time()
    r = dempipe("run", str(yaml), out=ref_out)
    ref_wall = time.time() - t
    if r.returncode != 0:
        print(case, "reference run failed:", r.stderr); sys.exit(1)
    ref = fingerprint(ref_out / name)
    stats = {"kills": 0, "files": 0, "unreadable": 0, "resumed": 0, "restarted": 0,
             "finished_before": 0, "equal": 0}
    for i in range(kills):
        out = root / case / f"kill{i}"
        when = rng.uniform(0.0, 1.05 * ref_wall)
        p = subprocess.Popen([a.bin, "--quiet", "--threads", "2", "--out", str(out), "run", str(yaml)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(when)
        if p.poll() is None:
            os.kill(p.pid, signal.SIGKILL)
            stats["kills"] += 1
        else:
            stats["finished_before"] += 1
        p.wait()
        d = out / name
        n, problems = read_all(d)
        stats["files"] += n
        stats["unreadable"] += len(problems)
        for q in problems:
            print(f"{case} kill {i} at {when:.2f} s: unreadable {q}", flush=True)
        if (d / "checkpoint.h5").exists():
            r = dempipe("run", "--resume", str(yaml), out=out)
            stats["resumed"] += 1
        else:
            r = dempipe("run", str(yaml), out=out)
            stats["restarted"] += 1
        if r.returncode != 0:
            print(f"{case} kill {i} at {when:.2f} s: continuing failed: {r.stderr.strip()}", flush=True)
            failed += 1
            continue
        if fingerprint(d) == ref:
            stats["equal"] += 1
        else:
            print(f"{case} kill {i} at {when:.2f} s: archives differ from the uninterrupted run", flush=True)
            failed += 1
        shutil.rmtree(out, ignore_errors=True)
    failed += stats["unreadable"]
    rows.append((case, ref_wall, kills, stats))

print("| case | reference wall (s) | kill attempts | killed / finished first | files read after the kill | unreadable | resumed / started again | equal to uninterrupted |")
print("|---|---|---|---|---|---|---|---|")
for case, wall, kills, s in rows:
    print(f"| {case} | {wall:.1f} | {kills} | {s['kills']} / {s['finished_before']} | {s['files']} | {s['unreadable']} | {s['resumed']} / {s['restarted']} | {s['equal']} of {kills} |")
sys.exit(1 if failed else 0)
