"""Print a SHA-256 of a run directory's data, read through h5py and pyarrow: every dataset of
run.h5, the numeric and text results but the wall time, and every column of series.parquet and
events.parquet. Provenance (timestamps, host, versions) is left out: two runs of one build agree."""
import hashlib
import sys

import h5py
import pyarrow.parquet as pq

d = sys.argv[1]
h = hashlib.sha256()
with h5py.File(d + "/run.h5") as f:
    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            h.update(name.encode())
            h.update(obj[()].tobytes())
    f.visititems(visit)
    for k in sorted(f["results"].attrs):
        if k != "wall_seconds":
            h.update(k.encode())
            h.update(repr(f["results"].attrs[k]).encode())
for t in ("events", "series"):
    tab = pq.read_table(f"{d}/{t}.parquet")
    for c in tab.column_names:
        h.update(c.encode())
        h.update(repr(tab.column(c).to_pylist()).encode())
print(h.hexdigest())
