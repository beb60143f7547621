# expect: seed_negative.yaml:3:7: seed: '-1' is not a whole number from 0 to 18446744073709551615
scene: ucs
seed: -1
