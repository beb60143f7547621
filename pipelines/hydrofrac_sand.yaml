# The main job: hydraulic fracturing of unconsolidated sand through the slit of a cased borehole
# (thesis chapter 6, fig 6.12; sand of table 6.2). Thesis cell: k = 5 mD, mu = 100 mPa.s,
# q = 10 MPa per 1e7 steps (table 6.5: linear fracture, LF).
#
# Coarser than the thesis's model (radii 1-2 mm, about 4,650 particles, instead of 0.5-1 mm and
# 17,846) so that it finishes in minutes. The sand and w0 come from
# pipelines/calibrate_sand_5md.yaml: table 6.2's sand as the thesis gives it (our biaxial pair
# of it: docs/results.md) and w0 fitted to 5 mD on the permeameter with these grains; `run`
# fits w0 first when its calibration is missing. Physical time is compressed by 20 (DESIGN section 6):
# injection rate x 20, viscosity / 20; with 10 the pattern is the same (docs/results.md). The
# pores start saturated (table 6.2 has 10%; see the README, "Sand": at 10% the unsaturated pores
# at the slit's mouth soak up the fluid at zero pressure and no cell fractures at our time scale).
name: hydrofrac_sand
seed: 1
scene: hydrofrac_sand
specimen:
  width: 200 mm
  height: 200 mm
  rmin: 1.0 mm
  rmax: 2.0 mm
  borehole_radius: 10 mm
  casing_thickness: 2 mm
  slit_width: 0.5 mm
material:
  calibration: calibrate_sand_5md.yaml
platen:
  young_modulus: 200 GPa
  poisson_ratio: 0.3
loading:
  confining_x: 3 MPa
  confining_y: 2 MPa
  wall_support: spring
  wall_support_modulus: 100 MPa
  wall_friction: 0
  max_steps: 360000
  stop_below_peak: 0.3
fluid:
  viscosity: 100 mPa.s
  bulk_modulus: 0.02 GPa
  gap_max: 0.1 mm
  assumed_porosity: 0.35
  initial_saturation: 1.0
  boundary: drained
  thesis_rate: 10
  time_compression: 20
numerics:
  fluid_every: 4             # the network advances every 4 steps: faster, the same breakdown (docs/results.md)
                             # to 1e-4 and the same pattern (docs/results.md, "Sand: the main job")
record:
  series_every: 500
  frame_every: 10000
  checkpoint_every: 100000
analyse: {}
