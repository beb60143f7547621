# Hydraulic fracturing of unconsolidated sand, small and coarse: the base of the mobility sweep
# (pipelines/sweeps/sand_mobility.yaml). 120 x 120 mm, radii 1.5-3 mm (about 740 particles), the
# cased borehole of fig 6.12 (20 mm bore, 2 mm casing, 0.5 mm slit facing +x), sand of table 6.2.
# w0 = 5.10 um gives 5 mD on this packing (13.83 um: 100 mD; pipelines/permeability_sand_small.yaml).
# Every cell loads the mechanics at the same compressed rate: time compression = 100 / thesis_rate.
# A run ends when the borehole pressure reaches an equilibrium (loading.plateau_steps, default
# 50,000 steps: the NF plateau or the plateau after breakdown), at the latest after 1.2 million steps.
name: hydrofrac_sand_small
seed: 1
scene: hydrofrac_sand
specimen:
  width: 120 mm
  height: 120 mm
  rmin: 1.5 mm
  rmax: 3.0 mm
material:
  bond: sand
  young_modulus: 500 MPa
  poisson_ratio: 0.2
  friction: 2.5
  bond_max_stress: 0.3 MPa
  bond_max_strain: 0.01
loading:
  confining_x: 3 MPa
  confining_y: 2 MPa
  max_steps: 1200000
  stop_below_peak: 0.3
fluid:
  viscosity: 100 mPa.s
  bulk_modulus: 0.02 GPa
  initial_aperture: 5.10 um
  gap_max: 0.15 mm
  assumed_porosity: 0.35
  initial_saturation: 1.0
  thesis_rate: 10
  compressed_rate: 100
record:
  series_every: 500
  frame_every: 10000
analyse: {}
