# expect: calibrate.confining: the low confining stress 6 MPa is not below the high one 3 MPa
material:
  bond: sand
  young_modulus: 500 MPa
  friction: 2.5
calibrate:
  targets:
    friction_angle: {value: 28.7 deg}
  free:
    friction: [0.1, 10]
  confining: [6 MPa, 3 MPa]
