#!/usr/bin/env python3
"""Check RUN_DIR/analysis/ against the "analysis_files" part of schemas/archive.schema.json.

Usage: check_analysis.py RUN_DIR

Every listed Parquet table must load in Polars and pyarrow, hold the listed columns with their
dtype and units (Arrow field metadata), and carry the provenance keys. Prints every failing check
and exits 1, or prints "check_analysis: N passed, 0 failed".
"""
import json
import sys
from pathlib import Path

import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq

SCHEMA = Path(__file__).resolve().parents[2] / "schemas" / "archive.schema.json"
ARROW = {"f64": pa.float64(), "u64": pa.uint64(), "i64": pa.int64(), "bool": pa.bool_()}
PROVENANCE = ["schema", "schema_version", "dempipe_version", "archive_schema_version",
              "archive_pipeline_sha256", "archive_created_utc", "inputs_sha256",
              "analyse_settings", "analyse_settings_sha256", "completeness_rule", "magnitude"]


def main(argv):
    run_dir = Path(argv[1])
    spec = json.loads(SCHEMA.read_text())["analysis_files"]
    passed, failed = 0, []

    def check(ok, msg):
        nonlocal passed
        if ok:
            passed += 1
        else:
            failed.append(msg)

    for name, fspec in spec.items():
        if not name.endswith(".parquet"):
            continue
        path = run_dir / "analysis" / name
        if not path.exists():
            # Tables of optional analyses (e.g. the fracture pattern) exist only when they apply.
            check(not fspec.get("required", True), f"{name}: missing")
            continue
        table = pq.read_table(path)
        pl.read_parquet(path)
        meta = {k.decode(): v.decode() for k, v in (pq.read_metadata(path).metadata or {}).items()}
        check(meta.get("schema") == f"dempipe.analysis.{name.removesuffix('.parquet')}",
              f"{name}: schema is {meta.get('schema')!r}")
        for key in PROVENANCE + fspec.get("metadata", []):
            check(key in meta, f"{name}: metadata {key!r} missing")
        for col in fspec["columns"]:
            cname, dtype, units = col.split(":", 2)
            units = units.split(" (")[0]
            if cname not in table.schema.names:
                check(False, f"{name}: column {cname} missing")
                continue
            f = table.schema.field(cname)
            if dtype == "string":
                check(pa.types.is_string(f.type) or pa.types.is_large_string(f.type),
                      f"{name}:{cname} is {f.type}")
            else:
                check(f.type == ARROW[dtype], f"{name}:{cname} is {f.type}, expected {dtype}")
            got = (f.metadata or {}).get(b"units", b"").decode()
            check(got == units, f"{name}:{cname} units {got!r}, expected {units!r}")
    for msg in failed:
        print(f"FAIL {msg}")
    print(f"check_analysis: {passed} passed, {len(failed)} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
