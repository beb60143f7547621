# Brazilian test of the chapter-4 model (thesis table 4.2, Aspo diorite): a disc of 96 mm with
# about as many particles as the 51 x 143 mm compression specimen (the thesis's own choice),
# T = 2F/(pi d) (eq 2.28). Table 4.3: 15.51 MPa (laboratory 15.50).
# From table 4.2: diameter, radii, wall; the material from pipelines/calibrate_diorite.yaml.
# Not in the table (our choice): platen speed 0.1 m/s (as brazilian_granite.yaml).
name: brazilian_diorite
seed: 1
specimen:
  shape: disc
  diameter: 96 mm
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
scene: brazilian
loading:
  velocity: 0.1 m/s
  stop_below_peak: 0.7
  max_strain: 0.01
record:
  series_every: 200
  frame_every: 20000
  checkpoint_every: 100000
