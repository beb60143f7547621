# Brazilian test of the chapter-4 model (thesis table 4.2, Aspo diorite): a disc of 96 mm with
# about as many particles as the 51 x 143 mm compression specimen (the thesis's own choice),
# T = 2F/(pi d) (eq 2.28). Table 4.3: 15.51 MPa (laboratory 15.50).
# From table 4.2: diameter, radii, density, frictions, wall and particle moduli, strengths.
# Not in the table (our choice): stiffness_ratio 0.54 (as ucs_axial_diorite.yaml), platen speed
# 0.1 m/s (as brazilian_granite.yaml).
name: brazilian_diorite
seed: 1
specimen:
  shape: disc
  diameter: 96 mm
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
scene: brazilian
loading:
  velocity: 0.1 m/s
  stop_below_peak: 0.7
  max_strain: 0.01
record:
  series_every: 200
  frame_every: 20000
  checkpoint_every: 100000
