# expect: numerics.fluid_every: value 0 is outside the allowed range [1, inf)
scene: hydrofrac_rock
specimen: {shape: borehole}
numerics:
  fluid_every: 0
