# Uniaxial compression under axial control (thesis chapter 4, table 4.2): the twin of
# ucs_radial_diorite.yaml with a platen at constant speed; Class I past the peak.
# From table 4.2: size, radii, density, frictions, wall and particle moduli, strengths.
# Not in the table (our choice): stiffness_ratio 0.54 (the project default, as in chapter 3).
name: ucs_axial_diorite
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
scene: ucs
loading:
  velocity: 0.3 m/s          # top platen, axial strain rate 2.1 /s
  stop_below_peak: 0.3
  max_strain: 0.01
record:
  series_every: 500
  frame_every: 5000           # fine enough for the local strains of figs 4.10-4.11
  checkpoint_every: 100000
