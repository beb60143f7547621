# expect: unknown field `youngs_modulus`
scene: ucs
material:
  youngs_modulus: 87 GPa
