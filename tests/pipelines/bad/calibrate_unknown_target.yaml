# expect: unknown field `density`
calibrate:
  targets:
    density: {value: 2600 kg/m3}
  free:
    young_modulus: [20 GPa, 400 GPa]
