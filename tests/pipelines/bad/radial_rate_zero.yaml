# expect: loading.radial_strain_rate
scene: ucs_radial_control
loading: {velocity: 0.1 m/s, radial_strain_rate: 0 1/s}
