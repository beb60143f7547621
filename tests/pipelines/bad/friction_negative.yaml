# expect: bad/friction_negative.yaml:4:13: material.friction: value -0.3 is outside the allowed range [0, inf)
scene: ucs
material:
  friction: -0.3
