# Calibration of the chapter-4 diorite model (thesis table 4.2) to table 4.3's simulated values
# under axial control: E 67.63 GPa, nu 0.276, UCS 195.47 MPa. The thesis calibrated on the
# axial-control UCS test (its fig 4.5) and left the stiffness ratio out of table 4.2; here Ep,
# the stiffness ratio and the two bond strengths (jointly, at table 4.2's ratio tau_c / sigma_c
# = 245 / 60) are fitted, the rest is table 4.2's. The trials run the half-size specimen
# (25.5 x 71.5 mm, about 2,300 particles) on two packings, to 60% of the peak past it.
# `dempipe calibrate pipelines/calibrate_diorite.yaml`; the fitted values are in
# out/calibrate_diorite/calibrated.yaml.
name: calibrate_diorite
seed: 1
specimen:
  shape: rectangle
  width: 25.5 mm
  height: 71.5 mm
  rmin: 0.3 mm
  rmax: 0.6 mm
material:
  density: 2742 kg/m3
  young_modulus: 146 GPa     # Ep (start: table 4.2)
  stiffness_ratio: 0.54      # alpha = ks/kn (start: not in table 4.2; the project default)
  shear_strength: 245 MPa    # tau_c (start: table 4.2)
  tensile_strength: 60 MPa   # sigma_c (start: table 4.2)
  friction: 0.5
  poisson_ratio: 0.2
platen:
  young_modulus: 200 GPa
  poisson_ratio: 0.3
  friction: 0.3
loading:
  velocity: 0.15 m/s         # axial strain rate 2.1 /s, as the chapter-4 pipelines
  stop_below_peak: 0.6
  max_strain: 0.01
record:
  series_every: 500
  checkpoint_every: 100000
calibrate:
  targets:
    young_modulus: {value: 67.63 GPa, tolerance: 0.05}
    poisson_ratio: {value: 0.276, tolerance: 0.02}
    ucs: {value: 195.47 MPa, tolerance: 0.05}
  free:
    young_modulus: [20 GPa, 400 GPa]
    stiffness_ratio: [0.02, 1.0]
    tensile_strength: [5 MPa, 600 MPa]
    shear_strength: [20 MPa, 2.5 GPa]
  seeds: [1, 2]
  max_trials: 12
