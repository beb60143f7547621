# Base pipeline of the sweep tests: a tiny UCS specimen loaded for 1500 steps (well under a second).
name: sweep_tiny
seed: 3
specimen:
  width: 16 mm
  height: 32 mm
  rmin: 0.5 mm
  rmax: 1.0 mm
scene: ucs
loading:
  velocity: 0.5 m/s
  max_steps: 1500
record:
  series_every: 100
  frame_every: 500
  checkpoint_every: 1000
