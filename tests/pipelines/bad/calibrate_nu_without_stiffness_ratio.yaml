# expect: calibrate.targets.poisson_ratio: needs stiffness_ratio
calibrate:
  targets:
    young_modulus: {value: 69 GPa}
    poisson_ratio: {value: 0.25}
  free:
    young_modulus: [20 GPa, 400 GPa]
