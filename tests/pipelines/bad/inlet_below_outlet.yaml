# expect: fluid.inlet_pressure: 5e4 Pa must exceed fluid.outlet_pressure (1e5 Pa)
scene: permeability
fluid:
  inlet_pressure: 0.05 MPa
  outlet_pressure: 0.1 MPa
