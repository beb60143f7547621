# Uniaxial compression under radial-strain control (thesis chapter 4, table 4.2, figs 4.3-4.4):
# the top platen is driven so that the lateral strain at the gauges grows at a set rate; past the
# peak it backs off and the curve turns back (Class II). Axial twin: ucs_axial_diorite.yaml.
# From table 4.2: size, radii, density, frictions, wall and particle moduli, strengths.
# Not in the table (our choices): stiffness_ratio 0.54 (the project's default, as in chapter 3),
# the rates (axial twin 2.1 /s; radial 0.5 /s, about nu times it).
name: ucs_radial_diorite
seed: 1
specimen:
  shape: rectangle
  width: 51 mm
  height: 143 mm
  rmin: 0.3 mm
  rmax: 0.6 mm
material:
  density: 2742 kg/m3
  young_modulus: 146 GPa     # Ep
  stiffness_ratio: 0.54      # not in table 4.2
  shear_strength: 245 MPa    # tau_c
  tensile_strength: 60 MPa   # sigma_c
  friction: 0.5
  poisson_ratio: 0.2         # nu_p
platen:
  young_modulus: 200 GPa
  poisson_ratio: 0.3
  friction: 0.3
scene: ucs_radial_control
loading:
  velocity: 0.3 m/s          # the platen's starting speed and the servo's unit
  radial_strain_rate: 0.5 1/s
  control_method: servo
  stop_below_peak: 0.3
  max_strain: 0.01           # of the radial strain under radial control
record:
  series_every: 500
  frame_every: 5000           # fine enough for the local strains of figs 4.10-4.11
  checkpoint_every: 100000
