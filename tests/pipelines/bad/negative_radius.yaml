# expect: specimen.rmin: value -0.5 mm
scene: ucs
specimen:
  rmin: -0.5 mm
