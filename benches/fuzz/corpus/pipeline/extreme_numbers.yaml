name: t
seed: 1
specimen: {width: 1e308 mm, height: -0 mm, rmin: .nan mm, rmax: inf mm}
material: {young_modulus: 1 PPa}
