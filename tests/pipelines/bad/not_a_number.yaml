# expect: 'fast' is not a number with an optional unit
scene: ucs
loading:
  velocity: fast
