# expect: fluid.compressed_rate: needs fluid.thesis_rate
scene: hydrofrac_sand
fluid:
  pressurization_rate: 1 MPa/s
  compressed_rate: 100
