# Permeability test (thesis fig 5.10, eq 5.12): a 200 x 100 mm specimen of model B at rest, pore
# pressure 0.2 MPa on the left edge and 0.1 MPa on the right, sealed top and bottom; run until
# inflow equals outflow, then k = Q mu W / (H (P_in - P_out)).
name: permeability_granite
seed: 1
scene: permeability
specimen:
  shape: rectangle
  width: 200 mm
  height: 100 mm
  rmin: 0.5 mm
  rmax: 1.0 mm
material:
  young_modulus: 84 GPa
  stiffness_ratio: 0.7
  shear_strength: 249 MPa
  tensile_strength: 21 MPa
  friction: 0.5
  poisson_ratio: 0.25
fluid:
  viscosity: 1 mPa.s
  bulk_modulus: 2 GPa
  initial_aperture: 5.775e-7 m
  assumed_porosity: 0.002
  inlet_pressure: 0.2 MPa
  outlet_pressure: 0.1 MPa
loading:
  steady_tolerance: 1e-6
  max_steps: 100000
record:
  series_every: 1
  frame_every: 1000
