# Uniaxial compression of Kurokamijima granite (thesis chapter 3, table 3.1, fig 2.6a), with the
# micro-parameters fitted to table 3.1 by pipelines/calibrate_granite.yaml (run first when stale).
name: ucs_granite
seed: 1
specimen:
  shape: rectangle
  width: 100 mm
  height: 200 mm
  rmin: 0.5 mm
  rmax: 1.0 mm
material:
  calibration: calibrate_granite.yaml
platen:
  young_modulus: 200 GPa
  poisson_ratio: 0.3
  friction: 0.5
scene: ucs
loading:
  velocity: 0.1 m/s          # top platen, axial strain rate 0.5 /s
  stop_below_peak: 0.6
  max_strain: 0.01
record:
  series_every: 200
  frame_every: 20000
  checkpoint_every: 100000
