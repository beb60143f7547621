# Calibration of the channel aperture at rest w0 to k = 100 mD (thesis table 6.2) with the
# permeameter of pipelines/permeability_sand.yaml (200 x 100 mm at rest, radii 1-2 mm and gap_max
# 0.1 mm as in the main job, P_in 0.2 / P_out 0.1 MPa, k by eq 5.12). k grows as w0^3, so one
# cube-root step lands within the tolerance. `dempipe calibrate pipelines/calibrate_sand_100md.yaml`.
name: calibrate_sand_100md
seed: 1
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
  bond_max_stress: 0.3 MPa
  bond_max_strain: 0.01
fluid:
  viscosity: 1 mPa.s
  bulk_modulus: 0.02 GPa
  initial_aperture: 10 um      # start
  gap_max: 0.1 mm
  assumed_porosity: 0.35
calibrate:
  targets:
    permeability: {value: 100 mD, tolerance: 0.02}
  free:
    initial_aperture: [0.5 um, 200 um]
