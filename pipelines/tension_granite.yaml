# Uniaxial tension of Kurokamijima granite by moving grip particles (thesis fig 2.6b, table 3.1).
name: tension_granite
seed: 1
specimen:
  shape: rectangle
  width: 100 mm
  height: 200 mm
  rmin: 0.5 mm
  rmax: 1.0 mm
material:
  density: 2620 kg/m3
  young_modulus: 87 GPa
  stiffness_ratio: 0.54
  shear_strength: 235 MPa
  tensile_strength: 26 MPa
  friction: 0.3
  poisson_ratio: 0.3
scene: tension
loading:
  velocity: 0.1 m/s          # relative speed of the two grips
  grip_depth: 3 mm
  stop_below_peak: 0.3
  max_strain: 0.005
record:
  series_every: 200
  frame_every: 20000
  checkpoint_every: 100000
