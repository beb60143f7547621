# expect: calibrate.targets.friction_angle: needs friction (the particles' friction sets the assembly's) in calibrate.free
material:
  bond: sand
  young_modulus: 500 MPa
calibrate:
  targets:
    young_modulus: {value: 108.6 MPa}
    friction_angle: {value: 28.7 deg}
  free:
    young_modulus: [50 MPa, 5 GPa]
