# Permeability test of the sand model (thesis 6.4.1, fig 5.10): P_in 0.2 MPa, P_out 0.1 MPa across
# a 200 x 100 mm specimen at rest. w0 = 4.75 um gives 5.0 mD on the main job's packing (radii
# 1-2 mm, gap_max 0.1 mm); 12.90 um gives 100 mD. The thesis's 11.83 / 22.02 um are for its own
# network; ours has other channels and domains, hence other w0 (k grows as w0^3).
name: permeability_sand
seed: 1
scene: permeability
specimen:
  width: 200 mm
  height: 100 mm
  rmin: 1.0 mm
  rmax: 2.0 mm
material:
  bond: sand
  density: 2660 kg/m3
  young_modulus: 500 MPa
  poisson_ratio: 0.2
  friction: 2.5
fluid:
  viscosity: 1 mPa.s
  bulk_modulus: 0.02 GPa
  initial_aperture: 4.75 um
  gap_max: 0.1 mm
  assumed_porosity: 0.35
