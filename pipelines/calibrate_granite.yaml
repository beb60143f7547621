# Calibration of Kurokamijima granite to the laboratory values of thesis table 3.1: E 69.25 GPa,
# nu 0.244, UCS 200.6 MPa, Brazilian tensile strength 10.2 MPa. The trials run the small UCS test
# (50 x 100 mm) and the Brazilian test on a 50 mm disc of the same grains; the start is table
# 3.1's micro-parameters. `dempipe calibrate pipelines/calibrate_granite.yaml`; pipelines that
# say `material: {calibration: calibrate_granite.yaml}` run with the fitted values.
name: calibrate_granite
seed: 1
specimen:
  width: 50 mm
  height: 100 mm
  rmin: 0.5 mm
  rmax: 1.0 mm
material:
  density: 2620 kg/m3
  young_modulus: 87 GPa      # Ep (start)
  stiffness_ratio: 0.54      # alpha = ks/kn (start)
  shear_strength: 235 MPa    # tau_c (start)
  tensile_strength: 26 MPa   # sigma_c (start)
  friction: 0.3
  poisson_ratio: 0.3
platen:
  young_modulus: 200 GPa
  poisson_ratio: 0.3
  friction: 0.5
loading:
  velocity: 0.4 m/s          # UCS within 1% of the slowest loading (docs/results.md)
  stop_below_peak: 0.6
  max_strain: 0.01
record:
  series_every: 200
  checkpoint_every: 20000
calibrate:
  targets:
    young_modulus: {value: 69.25 GPa, tolerance: 0.05}
    poisson_ratio: {value: 0.244, tolerance: 0.02}
    ucs: {value: 200.6 MPa, tolerance: 0.05}
    brazilian_strength: {value: 10.2 MPa, tolerance: 0.05}
  free:
    young_modulus: [20 GPa, 400 GPa]
    stiffness_ratio: [0.02, 1.0]
    tensile_strength: [2 MPa, 200 MPa]
    shear_strength: [20 MPa, 2 GPa]
  seeds: [1]
  max_trials: 30
