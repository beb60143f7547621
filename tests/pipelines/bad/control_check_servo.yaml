# expect: loading.control_check
scene: ucs_radial_control
loading: {velocity: 0.1 m/s, control_method: servo, control_check: continuous}
