# Permeability test of the small sand model (thesis 6.4.1, fig 5.10): P_in 0.2 MPa, P_out 0.1 MPa
# across a 200 x 100 mm specimen at rest with the radii (1.5-3 mm) and gap_max (0.15 mm) of
# pipelines/hydrofrac_sand_small.yaml: w0 = 5.10 um gives 5.0 mD; 13.83 um gives 100 mD (k grows
# as w0^3).
name: permeability_sand_small
seed: 1
scene: permeability
specimen:
  width: 200 mm
  height: 100 mm
  rmin: 1.5 mm
  rmax: 3.0 mm
material:
  bond: sand
  density: 2660 kg/m3
  young_modulus: 500 MPa
  poisson_ratio: 0.2
  friction: 2.5
fluid:
  viscosity: 1 mPa.s
  bulk_modulus: 0.02 GPa
  initial_aperture: 5.10 um
  gap_max: 0.15 mm
  assumed_porosity: 0.35
