# expect: scene: 'ucsx' is not one of: ucs, ucs_radial_control, tension, oedometer, brazilian, relax
scene: ucsx
