# expect: material.tensile_strength: 26 mm: unit 'mm' is a length (m, mm, um, cm, km), expected a pressure
scene: ucs
material:
  tensile_strength: 26 mm
