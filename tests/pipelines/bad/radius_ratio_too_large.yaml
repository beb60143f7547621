# expect: specimen.rmin: rmin 0.0001 mm with rmax 1.0 mm (radius ratio 10000) would fill this specimen with about 1.2e7 particles
scene: ucs
specimen:
  width: 50 mm
  height: 100 mm
  rmin: 0.0001 mm
  rmax: 1.0 mm
