# expect: fluid.viscosity: 100 MPa: unit 'MPa' is a pressure or stress (Pa, kPa, MPa, GPa), expected a viscosity (Pa.s, mPa.s, cP)
scene: hydrofrac_rock
fluid:
  viscosity: 100 MPa
