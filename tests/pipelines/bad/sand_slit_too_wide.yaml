# expect: specimen.slit_width
scene: hydrofrac_sand
specimen:
  rmin: 1 mm
  slit_width: 3 mm
