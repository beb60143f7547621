# expect: scene: a calibration file has no scene
scene: ucs
calibrate:
  targets:
    young_modulus: {value: 69 GPa}
  free:
    young_modulus: [20 GPa, 400 GPa]
