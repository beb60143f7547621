# Biaxial compression of the sand model (thesis 6.4.1, fig 6.8): 100 x 200 mm, frictionless servo
# side walls at 3 MPa, the top platen driven down after confinement. With biaxial_sand_6mpa.yaml
# the two Mohr circles give the friction angle and cohesion (benches/biaxial_sand.py; thesis
# table 6.2: E 108.6 MPa, 28.71 deg, 0.087 MPa). Radii 1-2 mm as in the main job.
name: biaxial_sand
seed: 1
scene: biaxial
specimen:
  width: 100 mm
  height: 200 mm
  rmin: 1.0 mm
  rmax: 2.0 mm
material:
  bond: sand
  density: 2660 kg/m3
  young_modulus: 500 MPa
  poisson_ratio: 0.2
  friction: 2.5
  bond_max_stress: 0.3 MPa
  bond_max_strain: 0.01
loading:
  confining_x: 3 MPa
  confining_y: 3 MPa
  wall_friction: 0
  velocity: 0.2 m/s
  max_strain: 0.15
  stop_below_peak: 0.9
  max_steps: 4000000
record:
  series_every: 500
  frame_every: 50000
numerics:
  # 500 MPa grains at 6-20 MPa: Hertz overlaps beyond a quarter of the radius before the peak
  max_overlap: 0.45
