# Uniaxial compression under axial control (thesis chapter 4, table 4.2): the twin of
# ucs_radial_diorite.yaml with a platen at constant speed; Class I past the peak.
# From table 4.2: size, radii, wall; the material from pipelines/calibrate_diorite.yaml.
name: ucs_axial_diorite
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
scene: ucs
loading:
  velocity: 0.3 m/s          # top platen, axial strain rate 2.1 /s
  stop_below_peak: 0.3
  max_strain: 0.01
record:
  series_every: 500
  frame_every: 5000           # fine enough for the local strains of figs 4.10-4.11
  checkpoint_every: 100000
