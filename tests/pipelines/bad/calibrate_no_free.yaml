# expect: calibrate.free: no free parameter
calibrate:
  targets:
    young_modulus: {value: 69 GPa}
