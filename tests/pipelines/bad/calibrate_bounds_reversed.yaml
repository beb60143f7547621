# expect: calibrate.free.young_modulus: bounds reversed or empty: lower 400 GPa is not below upper 20 GPa
calibrate:
  targets:
    young_modulus: {value: 69 GPa}
  free:
    young_modulus: [400 GPa, 20 GPa]
