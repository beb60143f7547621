# expect: radial control applies to the ucs scene, not tension
scene: tension
loading:
  control: radial
