# expect: bad_yaml.yaml:3:11: material: error: line 3 column 11: expected mapping start
scene: ucs
material: [unclosed
