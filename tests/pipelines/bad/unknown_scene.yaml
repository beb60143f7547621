# expect: scene: 'ucsx' is not one of: ucs, ucs_radial_control, tension, brazilian, relax
scene: ucsx
