# expect: numerics.max_overlap: value 0.6 is outside the allowed range (0, 0.5]
scene: biaxial
material: {bond: sand}
numerics:
  max_overlap: 0.6
