# expect: material.young_modulus: the calibration starts from this value, 8.7e10 Pa, which is outside the bounds of calibrate.free.young_modulus [1e11, 4e11] Pa
calibrate:
  targets:
    young_modulus: {value: 69 GPa}
  free:
    young_modulus: [100 GPa, 400 GPa]
