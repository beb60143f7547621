# expect: calibrate.targets.friction_angle.value: 28.7 MPa: unit 'MPa' is a pressure or stress (Pa, kPa, MPa, GPa), expected an angle (deg, rad)
material:
  bond: sand
  friction: 2.5
calibrate:
  targets:
    friction_angle: {value: 28.7 MPa}
  free:
    friction: [0.1, 10]
