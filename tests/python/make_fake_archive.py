#!/usr/bin/env python3
"""Write a small fake dempipe archive that follows schemas/archive.schema.json.

Usage: make_fake_archive.py DIR [--corrupt NAME]   write the archive (optionally broken)
       make_fake_archive.py DIR --sand             a sand hydraulic-fracturing run instead
       make_fake_archive.py --self-test            run check_archive.py on a good archive
                                                   and on every corruption

Not part of the product: it documents the archive contract as code and tests the
checker. The fake is a dry scene with N=5 particles, F=3 frames and B=4 bonds. The sand
fake (--sand) has a casing ring (group 5) with its slit facing +x, a straight line of
cracks from the slit mouth along +x that opens over the frames, a pore network per frame
and a borehole pressure that peaks, drops and levels off: a linear fracture (LF).
"""
import argparse
import hashlib
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from mcap.writer import Writer

N, F, B = 5, 3, 4
SCHEMA_VERSION = "1.0.0"
PIPELINE_YAML = "scene: ucs\nseed: 42\nspecimen: {width: 0.05, height: 0.1}\n"
PROVENANCE = {
    "schema_version": SCHEMA_VERSION,
    "dempipe_version": "0.1.0",
    "pipeline_sha256": hashlib.sha256(PIPELINE_YAML.encode()).hexdigest(),
    "seed": "42",
    "created_utc": "2025-01-01T12:00:00Z",
}
CHECKER = Path(__file__).resolve().with_name("check_archive.py")


def root_attrs(f, schema):
    """Provenance attributes every HDF5 file carries."""
    f.attrs["schema"] = schema
    f.attrs["schema_version"] = SCHEMA_VERSION
    f.attrs["dempipe_version"] = PROVENANCE["dempipe_version"]
    f.attrs["pipeline_yaml"] = PIPELINE_YAML
    f.attrs["pipeline_sha256"] = PROVENANCE["pipeline_sha256"]
    f.attrs["seed"] = np.uint64(42)
    f.attrs["created_utc"] = PROVENANCE["created_utc"]
    f.attrs["inputs_sha256"] = json.dumps({"pipeline.yaml": PROVENANCE["pipeline_sha256"]})
    f.attrs["config_sha256"] = hashlib.sha256(b"resolved config").hexdigest()


def dataset(f, path, data, units, description, frames=False):
    """A dataset with its units and description; frames are chunked and extendable."""
    kw = {"chunks": True, "maxshape": (None,) + data.shape[1:]} if frames else {}
    d = f.create_dataset(path, data=data, **kw)
    d.attrs["units"] = units
    d.attrs["description"] = description
    return d


def particles():
    rng = np.random.default_rng(42)
    radius = rng.uniform(1e-3, 2e-3, N)
    position = np.stack([np.linspace(0, 0.04, N), np.full(N, 0.05)], axis=1)
    return radius, position


BOND_I = np.array([0, 1, 2, 3], np.uint32)
BOND_J = np.array([1, 2, 3, 4], np.uint32)


def write_pack(path):
    radius, position = particles()
    with h5py.File(path, "w") as f:
        root_attrs(f, "dempipe.pack")
        dataset(f, "/particles/radius", radius, "m", "Particle radius")
        dataset(f, "/particles/group", np.zeros(N, np.uint8), "1", "Material group index")
        dataset(f, "/particles/position", position, "m", "Particle centre (x, y)")
        dataset(f, "/bonds/i", BOND_I, "1", "First particle index of each bond")
        dataset(f, "/bonds/j", BOND_J, "1", "Second particle index of each bond")
        s = f.create_group("/specimen")
        s.attrs["shape"] = "rectangle"
        for k, v in {"width": 0.05, "height": 0.1, "porosity": 0.16, "rmin": 1e-3,
                     "rmax": 2e-3, "mean_coordination": 1.6}.items():
            s.attrs[k] = np.float64(v)
        s.attrs["n"] = np.uint64(N)


def write_run(path):
    radius, position = particles()
    t = np.arange(F, dtype=np.float64) * 1e-6
    with h5py.File(path, "w") as f:
        root_attrs(f, "dempipe.run")
        dataset(f, "/particles/id", np.arange(N, dtype=np.uint32), "1", "Particle id")
        dataset(f, "/particles/radius", radius, "m", "Particle radius")
        dataset(f, "/particles/mass", 2650 * np.pi * radius**2, "kg", "Particle mass")
        dataset(f, "/particles/group", np.zeros(N, np.uint8), "1", "Material group index")
        dataset(f, "/frames/step", np.arange(F, dtype=np.uint64) * 100, "1", "Step", frames=True)
        dataset(f, "/frames/time", t, "s", "Simulated time", frames=True)
        pos = position[None] + np.zeros((F, N, 2))
        pos[:, :, 1] -= t[:, None] * 0.01
        dataset(f, "/frames/position", pos, "m", "Particle centre", frames=True)
        vel = np.zeros((F, N, 2))
        vel[:, :, 1] = -0.01
        dataset(f, "/frames/velocity", vel, "m/s", "Particle velocity", frames=True)
        dataset(f, "/frames/rotation", np.zeros((F, N)), "rad", "Rotation", frames=True)
        dataset(f, "/frames/angular_velocity", np.zeros((F, N)), "rad/s", "Spin", frames=True)
        dataset(f, "/bonds/i", BOND_I, "1", "First particle index of each bond")
        dataset(f, "/bonds/j", BOND_J, "1", "Second particle index of each bond")
        dataset(f, "/bonds/broken_step", np.array([-1, 150, -1, -1], np.int64), "1",
                "Step at which the bond broke, -1 if intact")
        c = f.create_group("/checkpoint")
        c.attrs["step"] = np.uint64(200)
        c.create_dataset("state", data=np.zeros(8))  # opaque: no units needed
        r = f.create_group("/results")
        r.attrs["ucs_pa"] = 42.0e6
        r.attrs["young_modulus_pa"] = 20.0e9
        r.attrs["poisson_ratio"] = 0.22
        r.attrs["elastic_method"] = "ISRM secant to 50% of peak, plane strain"


def field(name, typ, units, nullable=False):
    return pa.field(name, typ, nullable=nullable, metadata={"units": units})


def write_parquet(path, schema_name, columns, **kw):
    """columns: [(pa.field, values)]; provenance goes to file key-value metadata."""
    meta = dict(PROVENANCE, schema=schema_name)
    schema = pa.schema([c[0] for c in columns], metadata=meta)
    table = pa.table([pa.array(v, c.type) for c, v in columns], schema=schema)
    pq.write_table(table, path, **kw)


def write_events(path):
    energy = np.array([2e-3, 5e-4, 1e-5, 3e-5])
    write_parquet(path, "dempipe.events", [
        (field("step", pa.uint64(), "1"), [150, 150, 170, 190]),
        (field("time", pa.float64(), "s"), [1.5e-6, 1.5e-6, 1.7e-6, 1.9e-6]),
        (field("kind", pa.string(), "1"), ["tensile", "shear", "slip", "slip"]),
        (field("x", pa.float64(), "m"), [0.015, 0.02, 0.0, 0.04]),
        (field("y", pa.float64(), "m"), [0.05, 0.05, 0.1, 0.1]),
        (field("energy_j", pa.float64(), "J/m"), energy),
        (field("magnitude", pa.float64(), "1"), np.log10(energy)),
        (field("i", pa.uint32(), "1"), [1, 2, 0, 4]),
        (field("j", pa.uint32(), "1", nullable=True), [2, 3, None, 4294967295]),
        (field("sigma_pa", pa.float64(), "Pa"), [5e6, 2e6, 1e5, 1e5]),
        (field("tau_pa", pa.float64(), "Pa"), [1e6, 8e6, 4e4, 4e4]),
        (field("angle_rad", pa.float64(), "rad"), [1.57, 0.78, 0.0, 0.0]),
    ])


def write_series(path):
    write_parquet(path, "dempipe.series", [
        (field("step", pa.uint64(), "1"), [0, 100, 200]),
        (field("time", pa.float64(), "s"), [0.0, 1e-6, 2e-6]),
        (field("axial_stress_pa", pa.float64(), "Pa"), [0.0, 2e7, 4.2e7]),
        (field("axial_strain", pa.float64(), "1"), [0.0, 1e-3, 2e-3]),
        (field("radial_strain", pa.float64(), "1"), [0.0, -2e-4, -5e-4]),
        (field("platen_force_n_per_m", pa.float64(), "N/m"), [0.0, 1e6, 2.1e6]),
        (field("cracks_tensile", pa.uint64(), "1"), [0, 0, 1]),
        (field("cracks_shear", pa.uint64(), "1"), [0, 0, 1]),
        (field("slips", pa.uint64(), "1"), [0, 0, 2]),
        (field("kinetic_energy_j", pa.float64(), "J/m"), [0.0, 1e-6, 3e-6]),
        (field("wall_work_j", pa.float64(), "J/m"), [0.0, 1e-3, 4e-3]),  # an extra scalar
    ])


def write_mcap(path, bad_json=False, version=SCHEMA_VERSION):
    def jschema(title, props):
        return json.dumps({"title": title, "type": "object", "required": list(props),
                           "properties": props}).encode()
    with open(path, "wb") as fh:
        w = Writer(fh)
        w.start(profile="", library="dempipe-fake")
        arr = {"type": "array"}
        topics = {
            "/particles": jschema("Particles", {"step": {"type": "integer"}, "positions": arr,
                                                "radii": arr}),
            "/bonds": jschema("Bonds", {"step": {"type": "integer"}, "broken": arr}),
            "/scalars": jschema("Scalars", {"step": {"type": "integer"},
                                            "values": {"type": "object"}}),
        }
        ch = {t: w.register_channel(t, "json", w.register_schema(t[1:], "jsonschema", s))
              for t, s in topics.items()}
        radius, position = particles()
        for k in range(F):
            ns = k * 1000
            msg = {"step": k * 100, "positions": position.tolist(), "radii": radius.tolist()}
            w.add_message(ch["/particles"], ns, json.dumps(msg).encode(), ns)
            data = b"{not json" if bad_json and k == 1 else \
                json.dumps({"step": k * 100, "values": {"axial_stress_pa": 2e7 * k}}).encode()
            w.add_message(ch["/scalars"], ns, data, ns)
        w.add_message(ch["/bonds"], 1500, json.dumps({"step": 150, "broken": [[1, 2]]}).encode(), 1500)
        w.add_metadata("dempipe", {"schema_version": version,
                                   "dempipe_version": PROVENANCE["dempipe_version"]})
        w.finish()


def write_archive(d):
    d.mkdir(parents=True, exist_ok=True)
    write_pack(d / "pack.h5")
    write_run(d / "run.h5")
    write_events(d / "events.parquet")
    write_series(d / "series.parquet")
    write_mcap(d / "run.mcap")


# ---------------------------------------------------------------- corruptions

def h5(d, name, fn):
    with h5py.File(d / name, "r+") as f:
        fn(f)


def retype(f, path, dtype, **kw):
    """Rewrite a dataset with another dtype or layout, keeping its attributes."""
    old = f[path]
    data, attrs = old[()], dict(old.attrs)
    del f[path]
    new = f.create_dataset(path, data=data.astype(dtype), **kw)
    new.attrs.update(attrs)


def rewrite_parquet(path, fn):
    """Apply fn to the table (keeping field and file metadata unless fn drops them)."""
    pq.write_table(fn(pq.read_table(path)), path)


def set_column(table, name, values=None, typ=None, units="keep"):
    i = table.schema.get_field_index(name)
    old = table.schema.field(i)
    md = old.metadata if units == "keep" else None
    f = pa.field(name, typ or old.type, old.nullable, md)
    col = pa.array(values, f.type) if values is not None else table.column(i).cast(f.type)
    return table.set_column(i, f, col)


def drop_meta(table, key):
    return table.replace_schema_metadata(
        {k: v for k, v in table.schema.metadata.items() if k != key.encode()})


# name -> (what it breaks, text the checker's failure must contain)
CORRUPTIONS = {
    "missing_dataset": (lambda d: h5(d, "run.h5", lambda f: f.__delitem__("/frames/velocity")),
                        "run.h5:/frames/velocity: missing dataset"),
    "wrong_dtype": (lambda d: h5(d, "pack.h5", lambda f: retype(f, "/particles/radius", np.float32)),
                    "pack.h5:/particles/radius: dtype float32"),
    "missing_units": (lambda d: h5(d, "run.h5", lambda f: f["/frames/position"].attrs.__delitem__("units")),
                      "run.h5:/frames/position: missing string attribute 'units'"),
    "wrong_units": (lambda d: h5(d, "run.h5", lambda f: f["/particles/mass"].attrs.__setitem__("units", "g")),
                    "run.h5:/particles/mass: units 'g'"),
    "schema_version_2": (lambda d: h5(d, "run.h5", lambda f: f.attrs.__setitem__("schema_version", "2.0.0")),
                         "has major 2"),
    "size_mismatch": (lambda d: h5(d, "run.h5", lambda f: (f.__delitem__("/frames/rotation"),
                      dataset(f, "/frames/rotation", np.zeros((F, N + 1)), "rad", "Rotation", True))),
                      "run.h5:/frames/rotation: N = 6 here"),
    "not_extendable": (lambda d: h5(d, "run.h5", lambda f: retype(f, "/frames/step", np.uint64)),
                       "run.h5:/frames/step: must be chunked and extendable"),
    "bad_pipeline_sha": (lambda d: h5(d, "pack.h5", lambda f: f.attrs.__setitem__("pipeline_sha256", "0" * 64)),
                         "pack.h5:/@pipeline_sha256: is not the SHA-256 of pipeline_yaml"),
    "bond_out_of_range": (lambda d: h5(d, "pack.h5", lambda f: f["/bonds/j"].__setitem__(0, N)),
                          "pack.h5:/bonds/j: 1 values break rule 'index_into'"),
    "flow_in_dry": (lambda d: h5(d, "run.h5", lambda f: dataset(f, "/flow/pressure", np.zeros(2), "Pa", "p")),
                    "run.h5:/flow: must not exist in a dry scene"),
    "events_no_units": (lambda d: rewrite_parquet(d / "events.parquet", lambda t: set_column(t, "energy_j", units=None)),
                        "events.parquet:energy_j: no 'units' in Arrow field metadata"),
    "events_bad_kind": (lambda d: rewrite_parquet(d / "events.parquet",
                        lambda t: set_column(t, "kind", ["tensile", "crush", "slip", "slip"])),
                        "events.parquet:kind: values ['crush']"),
    "events_nan": (lambda d: rewrite_parquet(d / "events.parquet",
                   lambda t: set_column(t, "energy_j", [1e-3, float("nan"), 1e-5, 1e-5])),
                   "events.parquet:energy_j: 1 non-finite"),
    "series_wrong_dtype": (lambda d: rewrite_parquet(d / "series.parquet", lambda t: set_column(t, "step", typ=pa.int64())),
                           "series.parquet:step: pyarrow type int64"),
    "series_no_provenance": (lambda d: rewrite_parquet(d / "series.parquet", lambda t: drop_meta(t, "pipeline_sha256")),
                             "series.parquet:metadata[pipeline_sha256]: missing"),
    "mcap_bad_json": (lambda d: write_mcap(d / "run.mcap", bad_json=True),
                      "run.mcap:/scalars: 1 messages are not valid JSON"),
    "mcap_version_2": (lambda d: write_mcap(d / "run.mcap", version="2.0.0"),
                       "run.mcap:metadata[dempipe]: schema_version '2.0.0' has major 2"),
}


# ---------------------------------------------------------------- sand hydraulic fracturing

SAND_YAML = "name: sand_fake\nscene: hydrofrac_rock\nseed: 7\n"
SAND_F = 3
CASING_C = (0.05, 0.05)  # casing centre, offset from the specimen centre (0.06, 0.05)
CASING_R = 0.011  # ring of particles of radius 1 mm: outer radius 12 mm, inner 10 mm


def sand_particles():
    """Casing ring (group 5), then sand on a 2 mm grid over 120 mm x 100 mm, radius 1 mm."""
    cx, cy = CASING_C
    a = np.arange(36) * 2 * np.pi / 36
    ring = np.stack([cx + CASING_R * np.cos(a), cy + CASING_R * np.sin(a)], axis=1)
    xs, ys = np.meshgrid(np.arange(0.001, 0.12, 0.002), np.arange(0.001, 0.1, 0.002))
    grid = np.stack([xs.ravel(), ys.ravel()], axis=1)
    grid = grid[np.hypot(grid[:, 0] - cx, grid[:, 1] - cy) > CASING_R + 0.002]
    pos = np.concatenate([ring, grid])
    group = np.concatenate([np.full(len(ring), 5, np.uint8), np.zeros(len(grid), np.uint8)])
    return np.full(len(pos), 1e-3), group, pos


def write_sand(d):
    d.mkdir(parents=True, exist_ok=True)
    radius, group, pos0 = sand_particles()
    n = len(pos0)
    mouth = (CASING_C[0] + CASING_R + 1e-3, CASING_C[1])
    # The fracture: the row of particles just above (y = cy + 1 mm) and below the slit axis
    # from the mouth out 70 mm; at the last frame each face moves 0.4 mm away, less farther out.
    length = 0.07
    face = [k for k in range(n) if group[k] == 0 and abs(abs(pos0[k, 1] - mouth[1]) - 1e-3) < 1e-6
            and mouth[0] <= pos0[k, 0] <= mouth[0] + length]
    frames = np.repeat(pos0[None], SAND_F, axis=0)
    for f, share in enumerate([0.0, 0.5, 1.0]):
        for k in face:
            side = np.sign(pos0[k, 1] - mouth[1])
            frames[f, k, 1] += side * share * 4e-4 * (1.0 - (pos0[k, 0] - mouth[0]) / length)
    t_end = 2.0
    ftime = np.array([0.0, 1.0, 2.0])
    # Cracks: the bond across the axis at each face column, in order from the mouth; the first
    # three bonds break twice (sand bonds form again on contact), so 3 rows are repeats.
    above = sorted([k for k in face if pos0[k, 1] > mouth[1]], key=lambda k: pos0[k, 0])
    below = {round(pos0[k, 0], 6): k for k in face if pos0[k, 1] < mouth[1]}
    pairs = [(k, below[round(pos0[k, 0], 6)]) for k in above]
    rows = [(c, i, j) for c, (i, j) in enumerate(pairs)] + [(len(pairs) + c, *pairs[c]) for c in range(3)]
    ev_t = [0.9 + 0.01 * c for c, _, _ in rows]
    ev_x = [pos0[i, 0] for _, i, _ in rows]
    ne = len(rows)
    write_parquet(d / "events.parquet", "dempipe.events", [
        (field("step", pa.uint64(), "1"), [int(t * 1e4) for t in ev_t]),
        (field("time", pa.float64(), "s"), ev_t),
        (field("kind", pa.string(), "1"), ["tensile"] * ne),
        (field("x", pa.float64(), "m"), ev_x),
        (field("y", pa.float64(), "m"), [mouth[1]] * ne),
        (field("energy_j", pa.float64(), "J/m"), [1e-6] * ne),
        (field("magnitude", pa.float64(), "1"), [-6.0] * ne),
        (field("i", pa.uint32(), "1"), [i for _, i, _ in rows]),
        (field("j", pa.uint32(), "1", nullable=True), [j for _, _, j in rows]),
        (field("sigma_pa", pa.float64(), "Pa"), [-3e5] * ne),
        (field("tau_pa", pa.float64(), "Pa"), [0.0] * ne),
        (field("angle_rad", pa.float64(), "rad"), [1.57] * ne),
    ], compression="zstd")
    # Borehole pressure: confinement until 0.2 s, a rise at 5 MPa/s to 5 MPa at 1.2 s, a drop
    # to 3 MPa by 1.4 s, then a plateau.
    t = np.linspace(0.0, t_end, 401)
    p = np.where(t < 0.2, 0.0, np.where(t < 1.2, 5e6 * (t - 0.2),
                 np.where(t < 1.4, 5e6 - 1e7 * (t - 1.2), 3e6)))
    write_parquet(d / "series.parquet", "dempipe.series", [
        (field("step", pa.uint64(), "1"), (t * 1e4).round().astype(np.uint64)),
        (field("time", pa.float64(), "s"), t),
        (field("borehole_pressure_pa", pa.float64(), "Pa"), p),
        (field("injecting", pa.uint64(), "1"), (t >= 0.2).astype(np.uint64)),
        (field("confining_x_pa", pa.float64(), "Pa"), np.full(len(t), 3e6)),
        (field("confining_y_pa", pa.float64(), "Pa"), np.full(len(t), 2e6)),
    ], compression="zstd")
    # Pore network: the borehole (the ring's vertices) at the borehole pressure, and a domain
    # per 2 mm grid square of sand, saturated at a pressure falling linearly from the mouth to
    # the fracture tip in a band of 3 mm about the axis once the fracture opened.
    sand = [k for k in range(n) if group[k] == 0]
    index = {(round(pos0[k, 0], 6), round(pos0[k, 1], 6)): k for k in sand}
    squares = []
    for (x, y), k in index.items():
        q = [index.get((round(x + dx, 6), round(y + dy, 6))) for dx, dy in
             ((0, 0), (0.002, 0), (0.002, 0.002), (0, 0.002))]
        if all(v is not None for v in q):
            squares.append((x + 0.001, y + 0.001, q))
    squares.sort()
    ring = [k for k in range(n) if group[k] == 5]
    counts, verts, pres, sat, vol = [], [], [], [], []
    off_d, off_v = [0], [0]
    for f in range(SAND_F):
        pb = float(np.interp(ftime[f], t, p))
        counts.append(len(ring)); verts += ring; pres.append(pb); sat.append(1.0)
        vol.append(np.pi * 0.01 ** 2)
        for x, y, q in squares:
            dist = x - mouth[0]
            inside = f > 0 and 0 <= dist <= length and abs(y - mouth[1]) <= 0.003
            counts.append(4); verts += q
            pres.append(pb * (1 - dist / length) if inside else 0.0)
            sat.append(1.0 if inside else 0.1)
            vol.append(4e-6)
        off_d.append(len(counts)); off_v.append(len(verts))
    with h5py.File(d / "run.h5", "w") as fh:
        root_attrs(fh, "dempipe.run")
        fh.attrs["pipeline_yaml"] = SAND_YAML
        fh.attrs["pipeline_sha256"] = hashlib.sha256(SAND_YAML.encode()).hexdigest()
        dataset(fh, "/particles/id", np.arange(n, dtype=np.uint32), "1", "Particle id")
        dataset(fh, "/particles/radius", radius, "m", "Particle radius")
        dataset(fh, "/particles/mass", 2660 * np.pi * radius**2, "kg", "Particle mass")
        dataset(fh, "/particles/group", group, "1", "Material group index")
        dataset(fh, "/frames/step", (ftime * 1e4).astype(np.uint64), "1", "Step", frames=True)
        dataset(fh, "/frames/time", ftime, "s", "Simulated time", frames=True)
        dataset(fh, "/frames/position", frames, "m", "Particle centre", frames=True)
        dataset(fh, "/flow/step", (ftime * 1e4).astype(np.uint64), "1", "Step", frames=True)
        for name, v in (("frame_domain_offset", off_d), ("frame_vertex_offset", off_v)):
            dataset(fh, f"/flow/{name}", np.array(v, np.uint64), "1", "CSR offsets", frames=True)
        dataset(fh, "/flow/frame_channel_offset", np.zeros(SAND_F + 1, np.uint64), "1", "CSR", frames=True)
        dataset(fh, "/flow/domain/pressure", np.array(pres), "Pa", "Pressure", frames=True)
        dataset(fh, "/flow/domain/saturation", np.array(sat), "1", "Saturation", frames=True)
        dataset(fh, "/flow/domain/volume", np.array(vol), "m2", "Volume", frames=True)
        dataset(fh, "/flow/domain/vertex_count", np.array(counts, np.uint32), "1", "Count", frames=True)
        dataset(fh, "/flow/domain/vertices", np.array(verts, np.uint32), "1", "Vertices", frames=True)
        r = fh.create_group("/results")
        r.attrs["breakdown_pressure_pa"] = 5.0e6


def self_test():
    flags = ["--dry", "--mcap"] + (["--h5dump"] if shutil.which("h5dump") else [])
    if "--h5dump" not in flags:
        print("self-test: h5dump not found, skipping its check")
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        def run(name, want_fail, expect=""):
            d = Path(tmp) / name
            write_archive(d)
            if name in CORRUPTIONS:
                CORRUPTIONS[name][0](d)
            r = subprocess.run([sys.executable, str(CHECKER), str(d), *flags],
                               capture_output=True, text=True)
            out = r.stdout + r.stderr
            good = (r.returncode == 1 and expect in out) if want_fail else r.returncode == 0
            summary = out.strip().splitlines()[-1] if out.strip() else "(no output)"
            print(f"{'ok  ' if good else 'BAD '} {name:22} exit {r.returncode}  {summary}")
            if want_fail and good:
                print("        " + next(l for l in out.splitlines() if expect in l))
            if not good:
                print(out)
            return good
        ok &= run("good", False)
        for name, (_, expect) in CORRUPTIONS.items():
            ok &= run(name, True, expect)
    print("self-test:", "all as expected" if ok else "UNEXPECTED RESULTS")
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", type=Path, nargs="?", help="directory to write")
    ap.add_argument("--corrupt", choices=sorted(CORRUPTIONS), help="break the archive this way")
    ap.add_argument("--self-test", action="store_true", help="check good and corrupt archives")
    ap.add_argument("--sand", action="store_true", help="a sand hydraulic-fracturing run (LF)")
    a = ap.parse_args()
    if a.self_test:
        return self_test()
    if a.dir is None:
        ap.error("DIR is required")
    if a.sand:
        write_sand(a.dir)
        return 0
    write_archive(a.dir)
    if a.corrupt:
        CORRUPTIONS[a.corrupt][0](a.dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
