# Calibration of the sand model's mechanics to thesis table 6.2 (simulation: E 108.6 MPa,
# friction angle 28.71 deg) with the biaxial pair of pipelines/biaxial_sand.yaml and
# biaxial_sand_6mpa.yaml (frictionless servo side walls at 3 and 6 MPa, platen 0.2 m/s, run past
# the peak until the axial stress falls below 90% of it). E is the secant of the 3 MPa test; the
# friction angle that of the Mohr-Coulomb line through the two peaks. The trials run on half the
# specimen with two seeds. It ends as unreachable: E is within 10% at table 6.2's Ep, but the
# friction angle of these discs (which roll freely, as the thesis's do) saturates near 25 deg, and
# from mu = 4 (full size) or 5 (half) the 6 MPa test presses the soft grains beyond the contact
# law's range (the overlap guard); docs/results.md, "Calibration". The cohesion is not a target: the sand bonds (broken at
# 1% strain, no compression) do not move it. `dempipe calibrate pipelines/calibrate_sand.yaml`.
name: calibrate_sand
seed: 1
specimen:
  width: 100 mm
  height: 200 mm
  rmin: 1.0 mm
  rmax: 2.0 mm
material:
  bond: sand
  density: 2660 kg/m3
  young_modulus: 500 MPa     # start
  poisson_ratio: 0.2
  friction: 2.5              # start
  bond_max_stress: 0.3 MPa
  bond_max_strain: 0.01
loading:
  wall_friction: 0
  velocity: 0.2 m/s
  max_strain: 0.15
  stop_below_peak: 0.9
  max_steps: 4000000
record:
  series_every: 500
numerics:
  # 500 MPa grains at 6-20 MPa: Hertz overlaps beyond a quarter of the radius before the peak
  max_overlap: 0.45
calibrate:
  targets:
    young_modulus: {value: 108.6 MPa, tolerance: 0.1}
    friction_angle: {value: 28.71 deg, tolerance: 1 deg}
  free:
    young_modulus: [50 MPa, 5 GPa]
    friction: [0.1, 4]
  confining: [3 MPa, 6 MPa]
  # Trials on half the specimen, two seeds each (one seed scatters by about 2 deg).
  specimen: {width: 50 mm, height: 100 mm}
  seeds: [1, 2]
  max_trials: 8
  jobs: 2
