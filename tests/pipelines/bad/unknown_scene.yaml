# expect: scene: 'ucsx' is not one of: ucs, tension, brazilian, relax
scene: ucsx
