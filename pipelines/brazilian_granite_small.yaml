# Small variant: Brazilian test of Kurokamijima granite: disc between platens, T = 2F/(pi d) (thesis fig 2.6c, eq 2.28).
name: brazilian_granite_small
seed: 1
specimen:
  shape: disc
  diameter: 50 mm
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
platen:
  young_modulus: 200 GPa
  poisson_ratio: 0.3
  friction: 0.5
scene: brazilian
loading:
  velocity: 0.1 m/s
  stop_below_peak: 0.7
  max_strain: 0.01
record:
  series_every: 200
  frame_every: 5000
  checkpoint_every: 20000
