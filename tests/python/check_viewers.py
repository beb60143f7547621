"""Read a run the way particle viewers do and compare every value with run.h5 (via h5py).

    python check_viewers.py xdmf RUN_DIR            # run.xdmf through VTK's XDMF reader (ParaView's)
    python check_viewers.py lammps RUN_DIR DUMP     # a LAMMPS dump through OVITO's reader
    python check_viewers.py foxglove RUN_DIR SCHEMAS  # run.mcap against Foxglove's published JSON schemas

Prints one summary line; exits non-zero (with the first mismatch) on any difference.
"""
import sys
import h5py
import numpy as np


def xdmf(run_dir):
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy as arr

    r = vtk.vtkXdmfReader()
    r.SetFileName(f"{run_dir}/run.xdmf")
    r.UpdateInformation()
    times = r.GetOutputInformation(0).Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS())
    with h5py.File(f"{run_dir}/run.h5") as f:
        t = f["frames/time"][()]
        step = f["frames/step"][()]
        assert np.array_equal(np.asarray(times), t), (times, t)
        p = f["particles"]
        has_bonds = "bonds/by_break" in f
        if has_bonds:
            broken = f["bonds/broken_step"][()]
            pairs = np.stack([f["bonds/i"][()], f["bonds/j"][()]], axis=1)
        flow = f["flow"] if "flow" in f else None
        checked = {"frames": 0, "bond_cells": 0, "domains": 0}
        for k, tk in enumerate(times):
            r.UpdateTimeStep(tk)
            out = r.GetOutputDataObject(0)
            blocks = {}
            for b in range(out.GetNumberOfBlocks()):
                blocks[out.GetMetaData(b).Get(vtk.vtkCompositeDataSet.NAME())] = out.GetBlock(b)
            want = {"particles"} | ({"bonds"} if has_bonds else set()) | ({"pore_network"} if flow else set())
            assert set(blocks) == want, (k, set(blocks), want)
            g = blocks["particles"]
            pts = arr(g.GetPoints().GetData())
            assert np.array_equal(pts[:, :2], f["frames/position"][k]) and not pts[:, 2].any(), k
            pd = g.GetPointData()
            for name in ("radius", "mass", "id", "group"):
                assert np.array_equal(arr(pd.GetArray(name)), p[name][()]), (k, name)
            assert np.array_equal(arr(pd.GetArray("rotation")), f["frames/rotation"][k]), k
            if "frames/velocity" in f:
                v = arr(pd.GetArray("velocity"))
                assert np.array_equal(v[:, :2], f["frames/velocity"][k]) and not v[:, 2].any(), k
                assert np.array_equal(arr(pd.GetArray("angular_velocity")), f["frames/angular_velocity"][k])
            if has_bonds:
                b = blocks["bonds"]
                intact = pairs[(broken < 0) | (broken > step[k])]
                cells = b.GetNumberOfCells()
                assert cells == len(intact), (k, cells, len(intact))
                if cells:
                    conn = arr(b.GetCells().GetConnectivityArray()).reshape(-1, 2)
                    got = set(map(tuple, np.sort(conn, axis=1)))
                    assert got == set(map(tuple, np.sort(intact, axis=1))), k
                    assert np.array_equal(arr(b.GetPoints().GetData())[:, :2], f["frames/position"][k])
                checked["bond_cells"] += cells
            if flow:
                off = flow["frame_domain_offset"][()]
                d0, d1 = int(off[k]), int(off[k + 1])
                g = blocks["pore_network"]
                pts = arr(g.GetPoints().GetData()) if d1 > d0 else np.zeros((0, 3))
                assert np.array_equal(pts[:, :2], flow["domain/centroid"][d0:d1]), k
                for name in ("pressure", "saturation", "volume"):
                    if d1 > d0:
                        a = arr(g.GetPointData().GetArray(name))
                        assert np.array_equal(a, flow[f"domain/{name}"][d0:d1]), (k, name)
                checked["domains"] += d1 - d0
            checked["frames"] += 1
    assert checked["frames"] == len(t) and len(t) > 0
    print("xdmf ok:", checked)


def same(got, want):
    """OVITO's text parser is not correctly rounded, and it keeps some properties (Radius, Mass)
    in float32: allow one unit in the last place of the type OVITO holds (the file itself is
    checked exactly by `dump_text`)."""
    got = np.asarray(got)
    want = np.asarray(want, dtype=np.float64)
    ulp = np.spacing(np.abs(want).astype(got.dtype)).astype(np.float64)
    diff = np.abs(got.astype(np.float64) - want)
    return got.shape == want.shape and bool(np.all(diff <= ulp))


def dump_text(path):
    """The dump parsed by Python's float(), which is correctly rounded: {step: (columns, rows)}."""
    frames, lines, at = {}, open(path).read().split("\n"), 0
    while at < len(lines) and lines[at]:
        assert lines[at] == "ITEM: TIMESTEP", lines[at]
        step, n = int(lines[at + 1]), int(lines[at + 3])
        cols = lines[at + 8].split()[2:]
        rows = np.array([[float(x) for x in l.split()] for l in lines[at + 9 : at + 9 + n]])
        frames[step] = (cols, rows)
        at += 9 + n
    return frames


def lammps(run_dir, dump):
    from ovito.io import import_file

    with h5py.File(f"{run_dir}/run.h5") as f:
        step = list(f["frames/step"][()])
        for s, (cols, rows) in dump_text(dump).items():
            k = step.index(s)
            c = {name: rows[:, i] for i, name in enumerate(cols)}
            assert np.array_equal(c["x"], f["frames/position"][k][:, 0]), s
            assert np.array_equal(c["y"], f["frames/position"][k][:, 1]), s
            assert np.array_equal(c["radius"], f["particles/radius"][()]), s
            assert np.array_equal(c["rotation"], f["frames/rotation"][k]), s
            if "vx" in c:
                assert np.array_equal(c["vx"], f["frames/velocity"][k][:, 0]), s
                assert np.array_equal(c["omegaz"], f["frames/angular_velocity"][k]), s
    pipe = import_file(dump)
    with h5py.File(f"{run_dir}/run.h5") as f:
        step = list(f["frames/step"][()])
        p = f["particles"]
        vel = "frames/velocity" in f
        n = pipe.source.num_frames
        assert n > 0
        for fr in range(n):
            data = pipe.compute(fr)
            k = step.index(int(data.attributes["Timestep"]))
            ps = data.particles
            assert np.array_equal(np.asarray(ps.identifiers), p["id"][()].astype(np.int64) + 1), fr
            assert np.array_equal(np.asarray(ps.particle_types), p["group"][()].astype(np.int32) + 1), fr
            pos = np.asarray(ps.positions)
            assert same(pos[:, :2], f["frames/position"][k]) and not pos[:, 2].any(), fr
            assert same(ps["Radius"], p["radius"][()]), fr
            assert same(ps["Mass"], p["mass"][()]), fr
            assert same(ps["rotation"], f["frames/rotation"][k]), fr
            if vel:
                v = np.asarray(ps["Velocity"])
                assert same(v[:, :2], f["frames/velocity"][k]), fr
                w = np.asarray(ps["Angular Velocity"])
                assert same(w[:, 2], f["frames/angular_velocity"][k]), fr
    print(f"lammps ok: {n} frames")


def foxglove(run_dir, schemas):
    """Every /scene and /tf message validates against the schema Foxglove publishes for its name
    (SCHEMAS/<Name>.json, from the @foxglove/schemas package); the discs sit where run.h5 puts
    the particles, one crack segment per crack of events.parquet, the scalars are the series."""
    import json
    import jsonschema
    import polars as pl
    from mcap.reader import make_reader

    official = {}
    for name in ("SceneUpdate", "FrameTransform"):
        doc = json.load(open(f"{schemas}/{name}.json"))
        jsonschema.validators.validator_for(doc).check_schema(doc)
        official[f"foxglove.{name}"] = jsonschema.validators.validator_for(doc)(doc)
    with open(f"{run_dir}/run.mcap", "rb") as fh:
        reader = make_reader(fh)
        meta = {m.name: m.metadata for m in reader.iter_metadata()}["dempipe"]
        per_step = int(meta["log_ns_per_step"])
        frames, segments, tf, rows = [], 0, 0, []
        for schema, channel, m in reader.iter_messages():
            msg = json.loads(m.data)
            if schema.name in official:
                errors = list(official[schema.name].iter_errors(msg))
                assert not errors, (channel.topic, errors[0].message, list(errors[0].path))
            typed = json.loads(schema.data)
            assert typed["title"] == schema.name and typed["properties"], schema.name
            if channel.topic == "/scene":
                for e in msg["entities"]:
                    step = int(next(kv["value"] for kv in e["metadata"] if kv["key"] == "step")) if e["id"] == "particles" else int(e["id"].split()[1])
                    assert m.log_time == step * per_step, (m.log_time, step)
                    if e["id"] == "particles":
                        frames.append((step, e["cylinders"]))
                    else:
                        n = sum(len(l["points"]) for l in e["lines"]) // 2
                        assert n == int(e["metadata"][0]["value"]), e["id"]
                        segments += n
            elif channel.topic == "/tf":
                tf += 1
            elif channel.topic == "/scalars":
                assert all(t["type"] in ("integer", "number") or "null" in t["type"] for t in typed["properties"].values())
                rows.append(msg)
    assert tf == 1, tf
    with h5py.File(f"{run_dir}/run.h5") as f:
        step = list(f["frames/step"][()])
        assert [s for s, _ in frames] == step, ([s for s, _ in frames], step)
        radius = f["particles/radius"][()]
        for k, (_, discs) in enumerate(frames):
            pos = np.array([[c["pose"]["position"]["x"], c["pose"]["position"]["y"]] for c in discs])
            assert np.array_equal(pos, f["frames/position"][k]), k
            assert np.array_equal(np.array([c["size"]["x"] for c in discs]), 2 * radius), k
    ev = pl.read_parquet(f"{run_dir}/events.parquet")
    cracks = ev.filter(pl.col("kind") != "slip").height
    assert segments == cracks, (segments, cracks)
    series = pl.read_parquet(f"{run_dir}/series.parquet")
    assert len(rows) == series.height, (len(rows), series.height)
    got = np.array([[r[c] if r[c] is not None else np.nan for c in series.columns] for r in rows], dtype=float)
    assert np.array_equal(got, series.to_numpy().astype(float), equal_nan=True)
    print(f"foxglove ok: {len(frames)} frames, {segments} cracks, {len(rows)} scalar rows")


if __name__ == "__main__":
    if sys.argv[1] == "xdmf":
        xdmf(sys.argv[2])
    elif sys.argv[1] == "foxglove":
        foxglove(sys.argv[2], sys.argv[3])
    else:
        lammps(sys.argv[2], sys.argv[3])
