# Uniaxial tension of the chapter-4 model (thesis table 4.2, Aspo diorite) by moving grip
# particles, on the 51 x 143 mm specimen of the compression tests. Table 4.3: 16.05 MPa.
# From table 4.2: size, radii, density, friction, particle moduli, strengths.
# Not in the table (our choice): stiffness_ratio 0.54 (as ucs_axial_diorite.yaml), grip speed
# 0.15 m/s (about 1 /s) and grip depth 3 mm (as tension_granite.yaml).
name: tension_diorite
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
scene: tension
loading:
  velocity: 0.15 m/s         # relative speed of the two grips
  grip_depth: 3 mm
  stop_below_peak: 0.3
  max_strain: 0.005
record:
  series_every: 200
  frame_every: 20000
  checkpoint_every: 100000
