# expect: fluid: the ucs scene has no pore network
scene: ucs
fluid:
  viscosity: 1 mPa.s
