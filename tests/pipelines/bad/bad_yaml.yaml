# expect: bad_yaml.yaml
scene: ucs
material: [unclosed
