# Thesis case A1 (table 5.2) on three packings: the seed changes only the particle arrangement
# (radii and positions of the constructive packing), everything else is the pipeline's. Run to its
# own stop (borehole pressure below 70% of its peak). The summary lists breakdown, initiation,
# crack counts and the fracture orientation of each packing (docs/results.md, hydraulic fracturing in
# granite; figure and table by benches/granite_seeds.py).
#
#   dempipe sweep pipelines/sweeps/granite_seeds_A1.yaml --jobs 2
name: granite_seeds_A1
base: ../hydrofrac_granite_A1.yaml
output: out
threads_per_run: 1
axes:
  - name: seed
    key: seed
    values: [1, 2, 3]
