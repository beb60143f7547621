# expect: the ucs_radial_control scene is radially controlled
scene: ucs_radial_control
loading:
  control: axial
