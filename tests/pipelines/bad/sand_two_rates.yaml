# expect: fluid.thesis_rate: give either fluid.thesis_rate
scene: hydrofrac_sand
fluid:
  thesis_rate: 10
  pressurization_rate: 1 MPa/s
