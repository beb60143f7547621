# Uniaxial tension of the chapter-4 model (thesis table 4.2, Aspo diorite) by moving grip
# particles, on the 51 x 143 mm specimen of the compression tests. Table 4.3: 16.05 MPa.
# From table 4.2: size, radii; the material from pipelines/calibrate_diorite.yaml.
# Not in the table (our choice): grip speed 0.15 m/s (about 1 /s) and grip depth 3 mm (as
# tension_granite.yaml).
name: tension_diorite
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
scene: tension
loading:
  velocity: 0.15 m/s         # relative speed of the two grips
  grip_depth: 3 mm
  stop_below_peak: 0.3
  max_strain: 0.005
record:
  series_every: 200
  frame_every: 20000
  checkpoint_every: 100000
