# expect: bad/friction_negative.yaml:4:13: material.friction: value -0.3 (= -3e-1 1) is outside the allowed range [0e0, inf)
scene: ucs
material:
  friction: -0.3
