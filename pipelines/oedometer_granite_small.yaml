# Oedometric (uniaxial-strain) compression of Kurokamijima granite (table 3.1) in a lubricated rigid cell:
# K0 and the constrained modulus, against nu/(1 - nu) and E (1 - nu)/((1 + nu)(1 - 2 nu)) of ucs_granite_small.yaml.
name: oedometer_granite_small
seed: 1
specimen:
  shape: rectangle
  width: 50 mm
  height: 100 mm
  rmin: 0.5 mm
  rmax: 1.0 mm
material:
  density: 2620 kg/m3
  young_modulus: 87 GPa      # Ep
  stiffness_ratio: 0.54      # alpha = ks/kn
  shear_strength: 235 MPa    # tau_c
  tensile_strength: 26 MPa   # sigma_c
  friction: 0.3              # tan(phi_p)
  poisson_ratio: 0.3         # nu_p
platen:
  young_modulus: 200 GPa
  poisson_ratio: 0.3
scene: oedometer
loading:
  wall_friction: 0           # a lubricated cell (the default)
  velocity: 0.1 m/s          # top platen, axial strain rate 1 /s
  stop_below_peak: 0.6
  max_strain: 0.01
record:
  series_every: 200
  frame_every: 5000
  checkpoint_every: 20000
