# Uniaxial compression under radial-strain control (thesis chapter 4, table 4.2, figs 4.3-4.4):
# the top platen is driven so that the lateral strain at the gauges grows at a set rate; past the
# peak it backs off and the curve turns back (Class II). Axial twin: ucs_axial_diorite.yaml.
# From table 4.2: size, radii, wall; the material from pipelines/calibrate_diorite.yaml.
# Not in the table (our choices): the rates (axial twin 2.1 /s; radial 0.5 /s, about nu times it).
name: ucs_radial_diorite
seed: 1
specimen:
  shape: rectangle
  width: 51 mm
  height: 143 mm
  rmin: 0.3 mm
  rmax: 0.6 mm
material:
  # Table 4.2 with Ep, the stiffness ratio and the strengths fitted to table 4.3's E, nu and UCS
  # (run first when stale). Table 4.2 as given: density 2742 kg/m3, Ep 146 GPa, stiffness
  # ratio 0.54 (not in the table), tau_c 245 MPa, sigma_c 60 MPa, friction 0.5, nu_p 0.2.
  calibration: calibrate_diorite.yaml
platen:
  young_modulus: 200 GPa
  poisson_ratio: 0.3
  friction: 0.3
scene: ucs_radial_control
loading:
  velocity: 0.3 m/s          # the platen's starting speed and the servo's unit
  radial_strain_rate: 0.5 1/s
  control_method: servo
  stop_below_peak: 0.3
  max_strain: 0.01           # of the radial strain under radial control
record:
  series_every: 500
  frame_every: 5000           # fine enough for the local strains of figs 4.10-4.11
  checkpoint_every: 100000
