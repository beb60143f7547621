#!/usr/bin/env python3
"""Check a dempipe run directory against schemas/archive.schema.json.

Usage: check_archive.py DIR [--dry] [--h5dump] [--mcap] [--calibration] [--schema FILE]

  --dry     the scene is dry: run.h5 must have no /flow group
  --h5dump  also read run.h5 back with the h5dump tool (fails if it is missing)
  --mcap    also check DIR/run.mcap
  --calibration  DIR is a calibration directory: check its calibrate.h5

The list of groups, datasets, attributes and columns comes from the schema file;
this script only knows how to check each kind of rule. Prints every failing check
and exits 1, or prints "check_archive: N passed, 0 failed" and exits 0.
"""
import argparse
import hashlib
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import polars as pl
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
from mcap.reader import make_reader

DEFAULT_SCHEMA = Path(__file__).resolve().parents[2] / "schemas" / "archive.schema.json"

# dtype name -> (numpy kind, width in bytes)
NUMERIC = {"f64": ("f", 8), "f32": ("f", 4), "u8": ("u", 1), "u32": ("u", 4),
           "u64": ("u", 8), "i64": ("i", 8)}
ARROW = {"f64": pa.float64(), "f32": pa.float32(), "u8": pa.uint8(), "u32": pa.uint32(),
         "u64": pa.uint64(), "i64": pa.int64()}
POLARS = {"f64": pl.Float64, "f32": pl.Float32, "u8": pl.UInt8, "u32": pl.UInt32,
          "u64": pl.UInt64, "i64": pl.Int64}

SHA256 = re.compile(r"^[0-9a-f]{64}$")
SEMVER = re.compile(r"^(\d+)\.(\d+)\.(\d+)([-+][0-9A-Za-z.+-]*)?$")
ISO_UTC = re.compile(r"^\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d+)?(Z|\+00:00)$")
BLOCK = 1 << 22  # elements read at a time from large datasets


class Report:
    def __init__(self):
        self.passed = 0
        self.failures = []

    def check(self, ok, where, msg):
        """Count one check; remember `where: msg` if it failed. Returns ok."""
        if ok:
            self.passed += 1
        else:
            self.failures.append(f"{where}: {msg}")
        return bool(ok)


def text(value):
    """An attribute or metadata value as str, or None if it is not text."""
    if isinstance(value, (bytes, np.bytes_)):
        try:
            return bytes(value).decode("utf-8")
        except UnicodeDecodeError:
            return None
    return value if isinstance(value, str) else None


def ordered(values, order):
    """True if a 1-D array is 'increasing' or 'nondecreasing'."""
    a, b = values[:-1], values[1:]
    return bool(np.all(b > a) if order == "increasing" else np.all(b >= a))


def same_units(got, want, dimensionless):
    return got == want or (got in dimensionless and want in dimensionless)


def format_error(fmt, value):
    """None if the text `value` matches `fmt`, else a short reason."""
    if fmt == "semver":
        ok = SEMVER.match(value)
    elif fmt == "sha256":
        ok = SHA256.match(value)
    elif fmt == "iso8601_utc":
        ok = ISO_UTC.match(value)
    elif fmt == "u64_text":
        ok = value.isdigit() and int(value) < 2**64
    elif fmt == "sha256_map_json":
        try:
            m = json.loads(value)
        except ValueError as e:
            return f"not JSON ({e})"
        ok = isinstance(m, dict) and all(isinstance(v, str) and SHA256.match(v) for v in m.values())
    else:
        return f"unknown format {fmt!r} in schema"
    return None if ok else f"{value[:80]!r} is not {fmt}"


def check_version(rep, where, value, want_major):
    """schema_version must be semver with the checker's major number."""
    m = SEMVER.match(value or "")
    if not rep.check(m, where, f"schema_version {value!r} is not semver"):
        return
    rep.check(int(m.group(1)) == want_major, where,
              f"schema_version {value!r} has major {m.group(1)}; this checker reads "
              f"major {want_major} only")


# ---------------------------------------------------------------- HDF5

def check_attr(rep, where, obj, spec, dims, ctx):
    """Check one HDF5 attribute of `obj`; returns its value (text for strings)."""
    name = spec["name"]
    where = f"{where}@{name}"
    if name not in obj.attrs:
        rep.check(not spec.get("required", True), where, "missing attribute")
        return None
    aid = obj.attrs.get_id(name)
    value = obj.attrs[name]
    if spec["dtype"] == "string":
        if not rep.check(h5py.check_string_dtype(aid.dtype) is not None and aid.shape == (),
                         where, f"expected a scalar string, got {aid.dtype} shape {aid.shape}"):
            return None
        value = text(value)
        if not rep.check(value is not None, where, "string is not UTF-8"):
            return None
    else:
        kind, size = NUMERIC[spec["dtype"]]
        shape = tuple(spec.get("shape", []))
        if not rep.check(aid.dtype.kind == kind and aid.dtype.itemsize == size and aid.shape == shape,
                         where, f"expected {spec['dtype']} shape {list(shape)}, "
                                f"got {aid.dtype} shape {list(aid.shape or ())}"):
            return None
    if "const" in spec:
        rep.check(value == spec["const"], where, f"is {value!r}, expected {spec['const']!r}")
    if "format" in spec:
        err = format_error(spec["format"], value)
        rep.check(err is None, where, err)
    if "sha256_of" in spec:
        src = ctx.get(spec["sha256_of"])
        if src is not None:
            rep.check(hashlib.sha256(src.encode("utf-8")).hexdigest() == value, where,
                      f"is not the SHA-256 of {spec['sha256_of']}")
    if "equals_dim" in spec and spec["equals_dim"] in dims:
        rep.check(int(value) == dims[spec["equals_dim"]], where,
                  f"is {value}, but {spec['equals_dim']} = {dims[spec['equals_dim']]}")
    return value


def blocks(dset):
    """Yield a dataset's values in slices along its first axis."""
    if dset.size == 0:
        return
    step = max(1, BLOCK // max(1, dset.size // dset.shape[0]))
    for a in range(0, dset.shape[0], step):
        yield dset[a:a + step]


def check_dataset_shape(rep, where, d, item, dims, dimensionless):
    """dtype, rank, symbolic sizes, units, description, chunking. Returns ok."""
    rep.check(bool(text(d.attrs.get("description"))), where,
              "missing or empty string attribute 'description'")
    if item["dtype"] == "string":
        ok = rep.check(h5py.check_string_dtype(d.dtype) is not None, where,
                       f"dtype {d.dtype}, expected strings")
    else:
        kind, size = NUMERIC[item["dtype"]]
        ok = rep.check(d.dtype.kind == kind and d.dtype.itemsize == size, where,
                       f"dtype {d.dtype}, expected {item['dtype']}")
    want = item["shape"]
    if rep.check(len(d.shape) == len(want), where, f"rank {len(d.shape)} {list(d.shape)}, "
                                                   f"expected {len(want)} {want}"):
        for got, sym in zip(d.shape, want):
            if isinstance(sym, int):
                ok &= rep.check(got == sym, where, f"size {got}, expected {sym}")
            else:
                dims.setdefault(sym, got)
                ok &= rep.check(got == dims[sym], where,
                                f"{sym} = {got} here, but {sym} = {dims[sym]} elsewhere in the file")
    else:
        ok = False
    units = text(d.attrs.get("units"))
    if rep.check(units is not None, where, "missing string attribute 'units'"):
        rep.check(same_units(units, item["units"], dimensionless), where,
                  f"units {units!r}, expected {item['units']!r}")
    if item.get("extendable"):
        rep.check(d.chunks is not None and d.maxshape[0] is None, where,
                  f"must be chunked and extendable along axis 0 (chunks={d.chunks}, "
                  f"maxshape={d.maxshape})")
    return ok


def check_dataset_values(rep, where, d, item, dims):
    """Value rules: finite, positive, min, order, index_into."""
    bad = {"finite": 0, "positive": 0, "min": 0, "index_into": 0}
    limit = dims.get(item.get("index_into"))
    for v in blocks(d):
        if item.get("finite"):
            bad["finite"] += int(np.count_nonzero(~np.isfinite(v)))
        if item.get("positive"):
            bad["positive"] += int(np.count_nonzero(~(v > 0)))
        if "min" in item:
            bad["min"] += int(np.count_nonzero(v < item["min"]))
        if limit is not None:
            bad["index_into"] += int(np.count_nonzero(v >= limit))
    for rule, n in bad.items():
        if rule in item:
            extra = f" (>= {item['index_into']} = {limit})" if rule == "index_into" else \
                f" (< {item['min']})" if rule == "min" else ""
            rep.check(n == 0, where, f"{n} values break rule '{rule}'{extra}")
    if "order" in item and d.ndim == 1:
        rep.check(ordered(d[()], item["order"]), where, f"values are not {item['order']}")


def check_hdf5(rep, directory, fname, fspec, schema, opts):
    """Check one HDF5 file; returns (dims, root attribute values) or None."""
    path = directory / fname
    if not rep.check(path.is_file(), fname, "file missing"):
        return None
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        rep.check(False, fname, f"cannot open with h5py: {e}")
        return None
    dimless = schema["dimensionless_units"]
    dims, root = {}, {}
    with f:
        for spec in schema["provenance"]["hdf5_root_attributes"]:
            if spec["name"] == "schema":
                spec = dict(spec, const=fspec["schema"])
            root[spec["name"]] = check_attr(rep, f"{fname}:/", f, spec, dims, root)
        if root.get("schema_version") is not None:
            check_version(rep, f"{fname}:/@schema_version", root["schema_version"],
                          schema["_major"])
        listed, opaque, deferred = set(), [], []
        for item in fspec["items"]:
            p = item["path"]
            where = f"{fname}:{p}"
            listed.add(p)
            obj = f.get(p)
            if item.get("absent_when") == "dry" and opts.dry:
                rep.check(obj is None, where, "must not exist in a dry scene (--dry)")
                continue
            if obj is None:
                rep.check(not item["required"], where, f"missing {item['kind']}")
                continue
            cls = h5py.Group if item["kind"] == "group" else h5py.Dataset
            if not rep.check(isinstance(obj, cls), where, f"is not a {item['kind']}"):
                continue
            if item.get("opaque"):
                opaque.append(p.rstrip("/") + "/")
            for spec in item.get("attributes", []):
                check_attr(rep, where, obj, spec, dims, {})
            if "min_attributes" in item:
                rep.check(len(obj.attrs) >= item["min_attributes"], where,
                          f"has {len(obj.attrs)} attributes, expected >= {item['min_attributes']}")
            if cls is h5py.Dataset and check_dataset_shape(rep, where, obj, item, dims, dimless):
                deferred.append((where, p, item))
        # value rules last, once every symbolic size is known
        for where, p, item in deferred:
            check_dataset_values(rep, where, f[p], item, dims)

        # every other dataset still needs units and a description
        def visit(name, obj):
            p = "/" + name
            if isinstance(obj, h5py.Dataset) and p not in listed and \
                    not any(p.startswith(o) for o in opaque):
                for key in ("units", "description"):
                    rep.check(text(obj.attrs.get(key)) is not None, f"{fname}:{p}",
                              f"missing string attribute {key!r}")
        f.visititems(visit)
    return dims, root


def check_h5dump(rep, path, fspec, steps=True):
    """Read run.h5 (or, steps=False, another file's listing) back with the HDF5 command-line tool."""
    exe = shutil.which("h5dump")
    if not rep.check(exe, "h5dump", "h5dump not found on PATH (install hdf5-tools)"):
        return
    r = subprocess.run([exe, "-H", str(path)], capture_output=True, text=True)
    if rep.check(r.returncode == 0, f"h5dump -H {path.name}", f"exit {r.returncode}: {r.stderr[-300:]}"):
        for item in fspec["items"]:
            if item["required"]:
                tag = f'{"GROUP" if item["kind"] == "group" else "DATASET"} "{item["path"].rsplit("/", 1)[-1]}"'
                rep.check(tag in r.stdout, f"h5dump -H {path.name}", f"does not list {item['path']}")
    if not steps:
        return
    r = subprocess.run([exe, "-d", "/frames/step", str(path)], capture_output=True, text=True)
    where = f"h5dump -d /frames/step {path.name}"
    if not rep.check(r.returncode == 0 and 'DATASET "/frames/step"' in r.stdout, where,
                     f"exit {r.returncode}: {r.stderr[-300:]}"):
        return
    m = re.search(r"DATA \{(.*?)\n\s*\}", r.stdout, re.S)
    body = re.sub(r"\(\d+(,\d+)*\):", " ", m.group(1)) if m else ""
    dumped = [int(x) for x in re.split(r"[\s,]+", body) if x]
    with h5py.File(path, "r") as f:
        stored = [int(x) for x in f["/frames/step"][()]] if "/frames/step" in f else None
    rep.check(dumped == stored, where, f"values {dumped[:5]}... differ from h5py's {str(stored)[:40]}")


# ---------------------------------------------------------------- Parquet

def arrow_matches(t, dtype):
    if dtype == "string":
        if pa.types.is_dictionary(t):
            t = t.value_type
        return pa.types.is_string(t) or pa.types.is_large_string(t) or pa.types.is_string_view(t)
    return t == ARROW[dtype]


def polars_matches(t, dtype):
    if dtype == "string":
        return t == pl.String or t == pl.Categorical
    return t == POLARS[dtype]


def check_parquet(rep, directory, fname, fspec, schema, run):
    path = directory / fname
    if not rep.check(path.is_file(), fname, "file missing"):
        return
    try:
        table = pq.read_table(path)
        raw = pq.read_metadata(path).metadata or {}
        df = pl.read_parquet(path)
        pl_schema = pl.read_parquet_schema(path)
        pl_meta = pl.read_parquet_metadata(path)
    except Exception as e:  # any reader error is a failed archive
        rep.check(False, fname, f"cannot read with pyarrow and polars: {e}")
        return
    meta = {k.decode(): v.decode("utf-8", "replace") for k, v in raw.items()}
    arrow_schema_meta = {k.decode() for k in (table.schema.metadata or {})}

    # file-level key-value metadata, identical through both readers
    for spec in schema["provenance"]["parquet_file_metadata"]:
        name, where = spec["name"], f"{fname}:metadata[{spec['name']}]"
        value = meta.get(name)
        if value is None:
            hint = " (found only in the Arrow schema metadata)" if name in arrow_schema_meta else ""
            rep.check(not spec["required"], where, "missing file key-value metadata" + hint)
            continue
        rep.check(pl_meta.get(name) == value, where, f"polars reads {pl_meta.get(name)!r}, "
                                                     f"pyarrow reads {value!r}")
        if name == "schema":
            rep.check(value == fspec["schema"], where, f"is {value!r}, expected {fspec['schema']!r}")
        if name == "schema_version":
            check_version(rep, where, value, schema["_major"])
        elif "format" in spec:
            err = format_error(spec["format"], value)
            rep.check(err is None, where, err)
        if spec.get("match_run") and run and run[1].get(name) is not None:
            want = str(run[1][name]) if name != "seed" else str(int(run[1][name]))
            rep.check(value == want, where, f"is {value!r}, but run.h5 has {want!r}")

    # columns: dtype through both readers, units through pyarrow, value rules
    dims = run[0] if run else {}
    dimless = schema["dimensionless_units"]
    specs = {c["name"]: c for c in fspec["columns"]}
    extra = fspec.get("extra_columns")
    for name in table.column_names:
        if name not in specs:
            where = f"{fname}:{name}"
            if rep.check(extra is not None, where, "column not in the schema"):
                t = table.schema.field(name).type
                rep.check(any(arrow_matches(t, d) for d in extra["dtypes"]), where,
                          f"extra column type {t}, allowed {extra['dtypes']}")
    for field in table.schema:
        md = field.metadata or {}
        rep.check(text(md.get(b"units")) is not None, f"{fname}:{field.name}",
                  "no 'units' in Arrow field metadata")
    for spec in fspec["columns"]:
        name, where = spec["name"], f"{fname}:{spec['name']}"
        if name not in table.column_names:
            rep.check(not spec["required"], where, "missing column")
            continue
        field = table.schema.field(name)
        ok = rep.check(arrow_matches(field.type, spec["dtype"]), where,
                       f"pyarrow type {field.type}, expected {spec['dtype']}")
        ok &= rep.check(polars_matches(pl_schema.get(name), spec["dtype"]), where,
                        f"polars type {pl_schema.get(name)}, expected {spec['dtype']}")
        units = text((field.metadata or {}).get(b"units"))
        if units is not None:
            rep.check(same_units(units, spec["units"], dimless), where,
                      f"units {units!r}, expected {spec['units']!r}")
        if not ok:
            continue
        col = table.column(name)
        if not spec.get("nullable"):
            rep.check(col.null_count == 0, where, f"{col.null_count} nulls in a non-nullable column")
        if "enum" in spec:
            seen = set(pc.unique(col.cast(pa.string())).to_pylist()) - {None}
            rep.check(seen <= set(spec["enum"]), where,
                      f"values {sorted(seen - set(spec['enum']))} not in {spec['enum']}")
        values = col.drop_null().to_numpy() if spec["dtype"] != "string" else None
        if "order" in spec and values is not None:
            rep.check(ordered(values, spec["order"]), where, f"values are not {spec['order']}")
        if "index_into" in spec and values is not None and spec["index_into"] in dims:
            n = dims[spec["index_into"]]
            if "sentinel" in spec:
                values = values[values != spec["sentinel"]]
            bad = np.count_nonzero(values >= n)
            rep.check(bad == 0, where, f"{bad} values >= {spec['index_into']} = {n}")
    if fspec.get("all_finite"):
        for field in table.schema:
            if pa.types.is_floating(field.type):
                col = table.column(field.name)
                bad = col.null_count + int(pc.sum(pc.invert(pc.is_finite(col.drop_null()))).as_py() or 0)
                rep.check(bad == 0, f"{fname}:{field.name}", f"{bad} non-finite or null values")

    # the two readers agree on every value
    rep.check(df.columns == table.column_names and df.height == table.num_rows, fname,
              f"polars sees {df.shape}, pyarrow sees {(table.num_rows, table.num_columns)}")
    for name in set(df.columns) & set(table.column_names):
        a, b = df[name], pl.from_arrow(table.column(name))
        if a.dtype == pl.Categorical or b.dtype == pl.Categorical:
            a, b = a.cast(pl.String), b.cast(pl.String)
        rep.check(a.equals(b, check_dtypes=False, check_names=False, null_equal=True),
                  f"{fname}:{name}", "polars and pyarrow read different values")


# ---------------------------------------------------------------- MCAP

def check_mcap(rep, path, fspec, schema, dims):
    if not rep.check(path.is_file(), path.name, "file missing (--mcap)"):
        return
    try:
        with open(path, "rb") as fh:
            reader = make_reader(fh)
            summary = reader.get_summary()
            if not rep.check(summary is not None, path.name, "no summary section"):
                return
            required = {}  # schema id -> keys every message must have
            for sid, s in summary.schemas.items():
                where = f"{path.name}:schema[{s.name}]"
                rep.check(s.encoding == fspec["schema_encoding"], where,
                          f"encoding {s.encoding!r}, expected {fspec['schema_encoding']!r}")
                try:
                    doc = json.loads(s.data)
                except ValueError:
                    doc = None
                if rep.check(isinstance(doc, dict), where, "schema data is not a JSON object"):
                    required[sid] = doc.get("required", [])
            topics = {c.topic: c for c in summary.channels.values()}
            for t in fspec["topics"]:
                where = f"{path.name}:{t['topic']}"
                c = topics.get(t["topic"])
                if not rep.check(c is not None or not t["required"], where, "missing channel"):
                    continue
                if c is not None:
                    rep.check(c.message_encoding == fspec["message_encoding"], where,
                              f"message encoding {c.message_encoding!r}")
                    rep.check(c.schema_id in summary.schemas, where, "channel has no schema")
            counts, bad, missing = {}, {}, {}
            for s, c, m in reader.iter_messages():
                counts[c.topic] = counts.get(c.topic, 0) + 1
                try:
                    msg = json.loads(m.data)
                except ValueError:
                    bad[c.topic] = bad.get(c.topic, 0) + 1
                    continue
                keys = required.get(c.schema_id, [])
                if keys and not (isinstance(msg, dict) and all(k in msg for k in keys)):
                    missing[c.topic] = missing.get(c.topic, 0) + 1
            rep.check(sum(counts.values()) > 0, path.name, "no messages")
            for topic in topics:
                rep.check(bad.get(topic, 0) == 0, f"{path.name}:{topic}",
                          f"{bad.get(topic, 0)} messages are not valid JSON")
                rep.check(missing.get(topic, 0) == 0, f"{path.name}:{topic}",
                          f"{missing.get(topic, 0)} messages lack keys required by their schema")
            for t in fspec["topics"]:
                if "per_frame" in t and t["per_frame"] in dims:
                    n, want = counts.get(t["topic"], 0), dims[t["per_frame"]]
                    rep.check(n == want, f"{path.name}:{t['topic']}",
                              f"{n} messages, expected one per frame ({want})")
            records = {md.name: md.metadata for md in reader.iter_metadata()}
            for spec in fspec["metadata"]:
                where = f"{path.name}:metadata[{spec['name']}]"
                md = records.get(spec["name"])
                if not rep.check(md is not None or not spec["required"], where, "missing record"):
                    continue
                for key in spec.get("keys", []) if md is not None else []:
                    value = md.get(key["name"])
                    if rep.check(value is not None or not key["required"], where,
                                 f"missing key {key['name']!r}") and key["name"] == "schema_version":
                        check_version(rep, where, value, schema["_major"])
    except Exception as e:  # a reader error is a failed archive
        rep.check(False, path.name, f"cannot read with the mcap reader: {e}")


# ---------------------------------------------------------------- main

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", type=Path, help="run directory")
    ap.add_argument("--dry", action="store_true", help="assert run.h5 has no /flow group")
    ap.add_argument("--h5dump", action="store_true", help="also read run.h5 with h5dump")
    ap.add_argument("--mcap", action="store_true", help="also check run.mcap")
    ap.add_argument("--calibration", action="store_true",
                    help="DIR is a calibration directory (calibrate.h5)")
    ap.add_argument("--schema", type=Path, default=DEFAULT_SCHEMA, help="schema JSON file")
    opts = ap.parse_args(argv)

    schema = json.loads(opts.schema.read_text())
    schema["_major"] = int(SEMVER.match(schema["schema_version"]).group(1))
    files = schema["files"]
    rep = Report()
    if not rep.check(opts.dir.is_dir(), str(opts.dir), "not a directory"):
        return finish(rep)
    if opts.calibration:
        for n, s in schema["calibration_files"].items():
            if n.startswith("$"):
                continue
            check_hdf5(rep, opts.dir, n, s, schema, opts)
            for attr in ("status", "message"):
                with h5py.File(opts.dir / n, "r") as f:
                    rep.check(text(f.attrs.get(attr)) is not None, f"{n}:/@{attr}",
                              "missing string attribute")
        if opts.h5dump:
            check_h5dump(rep, opts.dir / "calibrate.h5", schema["calibration_files"]["calibrate.h5"],
                         steps=False)
        return finish(rep)

    found = {n: check_hdf5(rep, opts.dir, n, s, schema, opts)
             for n, s in files.items() if s["format"] == "hdf5"}
    pack, run = found.get("pack.h5"), found.get("run.h5")
    if pack and run:
        for d in schema["shared_dims"]:
            if d in pack[0] and d in run[0]:
                rep.check(pack[0][d] == run[0][d], "pack.h5 vs run.h5",
                          f"{d} = {pack[0][d]} in pack.h5 but {run[0][d]} in run.h5")
    for n, s in files.items():
        if s["format"] == "parquet":
            check_parquet(rep, opts.dir, n, s, schema, run)
    if opts.h5dump:
        check_h5dump(rep, opts.dir / "run.h5", files["run.h5"])
    if opts.mcap:
        check_mcap(rep, opts.dir / "run.mcap", files["run.mcap"], schema, run[0] if run else {})
    return finish(rep)


def finish(rep):
    for msg in rep.failures:
        print(f"FAIL {msg}")
    print(f"check_archive: {rep.passed} passed, {len(rep.failures)} failed")
    return 1 if rep.failures else 0


if __name__ == "__main__":
    sys.exit(main())
