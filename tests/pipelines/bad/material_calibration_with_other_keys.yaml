# expect: material.young_modulus: the material comes from the calibration
scene: ucs
material:
  calibration: ../../../pipelines/calibrate_granite.yaml
  young_modulus: 80 GPa
