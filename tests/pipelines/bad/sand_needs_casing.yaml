# expect: the hydrofrac_sand scene needs shape: casing
scene: hydrofrac_sand
specimen:
  shape: borehole
