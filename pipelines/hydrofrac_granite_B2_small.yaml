# Hydraulic fracturing of Kurokamijima granite, thesis case B2 (table 5.2): model B (homogeneous: r 0.5-1.0 mm, about 18,500 particles at full size),
# high viscosity fluid (100 mPa.s), confining 10 MPa along x and 5 MPa along y by frictionless servo walls
# (fig 5.7), injection at a constant pressurization rate into the central borehole (r = 10 mm).
# Table 5.1 parameters (its column labels are swapped: this is model B). Small variant: 100 x 100 mm (a quarter of the particles), same borehole.
# Time compression 200 (DESIGN section 6): 600 MPa/s of a closed borehole and the viscosity
# over 200 keep injection against infiltration as at 600 MPa/s, over about 4e5 steps (the thesis
# injected over about 8e7 steps). With the high viscosity the fracture inflates the specimen
# faster than at 0.1 mPa.s; at 400 the servo walls lag (the y confinement doubled before
# breakdown) and the run is not quasi-static; 200 and 100 agree within 3% (docs/results.md).
name: hydrofrac_granite_B2_small
seed: 1
scene: hydrofrac_rock
specimen:
  shape: borehole
  width: 100 mm
  height: 100 mm
  borehole_radius: 10 mm
  rmin: 0.5 mm
  rmax: 1.0 mm
material:
  density: 2620 kg/m3
  young_modulus: 84 GPa
  stiffness_ratio: 0.7
  shear_strength: 249 MPa
  tensile_strength: 21 MPa
  friction: 0.5
  poisson_ratio: 0.25
platen:
  young_modulus: 200 GPa
  poisson_ratio: 0.3
loading:
  confining_x: 10 MPa
  confining_y: 5 MPa
  wall_friction: 0.0
  stop_below_peak: 0.7
  max_steps: 1200000
fluid:
  viscosity: 100 mPa.s
  bulk_modulus: 2 GPa
  initial_aperture: 5.775e-7 m
  assumed_porosity: 0.002
  initial_saturation: 0.1
  injection: pressure_rate
  pressurization_rate: 600 MPa/s
  time_compression: 200
  boundary: sealed
numerics:
  fluid_solver: implicit
record:
  series_every: 200
  frame_every: 10000
  checkpoint_every: 100000
