# Fluid injection into sand: the failure pattern against fluid mobility k/mu and the injection rate
# (thesis chapter 6, tables 6.6 and 6.7). Permeability is set through the aperture w0 of a touching
# pair, calibrated on the base packing (5 mD: 5.10 um, 100 mD: 13.83 um), viscosity directly, the rate as the thesis gives it:
# MPa of borehole pressure per 1e7 steps.
#
#   dempipe sweep pipelines/sweeps/sand_mobility.yaml --jobs 4
#   dempipe sweep pipelines/sweeps/sand_mobility.yaml --emit snakemake wf/sand_mobility
name: sand_mobility
base: ../hydrofrac_sand_small.yaml
output: out
threads_per_run: 1
axes:
  - name: permeability_md
    key: fluid.initial_aperture
    values: [5, 100]
    set: ["5.10 um", "13.83 um"]
    units: mD
  - name: viscosity_mpas
    key: fluid.viscosity
    values: [1, 2, 10, 100, 1000]
    set: "{} mPa.s"
    units: mPa.s
  - name: rate_thesis
    key: fluid.thesis_rate
    values: [1, 5, 10, 30]
    set: "{}"
    units: MPa/1e7 steps
# Table 6.6's cells outside the grid, at the same four rates.
extra:
  - {permeability_md: 100, viscosity_mpas: 200, rate_thesis: [1, 5, 10, 30]}
  - {permeability_md: 5, viscosity_mpas: [5, 0.1, 0.05], rate_thesis: [1, 5, 10, 30]}
derived:
  mobility_md_per_mpas: permeability_md / viscosity_mpas
# Table 6.7: rows the rate, columns the mobility (descending) with the k and mu behind each.
map:
  rows: rate_thesis
  columns: mobility_md_per_mpas
  split: [permeability_md, viscosity_mpas]
