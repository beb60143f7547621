# Brazilian test of Kurokamijima granite: disc between platens, T = 2F/(pi d) (thesis fig 2.6c,
# eq 2.28), with the micro-parameters fitted to table 3.1 by pipelines/calibrate_granite.yaml.
name: brazilian_granite
seed: 1
specimen:
  shape: disc
  diameter: 100 mm
  rmin: 0.5 mm
  rmax: 1.0 mm
material:
  calibration: calibrate_granite.yaml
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
  frame_every: 20000
  checkpoint_every: 100000
