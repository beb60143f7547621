# expect: loading.plateau_share
scene: hydrofrac_sand
specimen: {shape: casing}
loading:
  plateau_share: 1.5
