# expect: calibrate.targets.ucs.tolerance
calibrate:
  targets:
    ucs: {value: 200 MPa, tolerance: 5}
  free:
    tensile_strength: [2 MPa, 200 MPa]
