# expect: specimen.rmin: radius ratio 100 would take the packing about 10 h for about 9.5e5 particles
scene: ucs
specimen:
  width: 200 mm
  height: 200 mm
  rmin: 0.01 mm
  rmax: 1.0 mm
