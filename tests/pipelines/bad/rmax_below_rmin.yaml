# expect: specimen.rmax: rmax (5e-4 m) must be >= rmin (1e-3 m)
scene: ucs
specimen:
  rmin: 1.0 mm
  rmax: 0.5 mm
