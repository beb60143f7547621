"""Print a sweep's summary.parquet as JSON: rows (polars), field units and file metadata (pyarrow)."""
import json
import sys

import polars as pl
import pyarrow.parquet as pq

path = sys.argv[1]
df = pl.read_parquet(path)
schema = pq.read_schema(path)
units = {f.name: (f.metadata or {}).get(b"units", b"").decode() for f in schema}
meta = {k.decode(): v.decode() for k, v in (pq.read_metadata(path).metadata or {}).items()
        if not k.startswith(b"ARROW")}
print(json.dumps({"rows": df.sort("cell").to_dicts(), "units": units, "meta": meta}))
