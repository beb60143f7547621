# expect: seed_not_a_number.yaml:3:7: seed: 'banana' is not a whole number from 0 to 18446744073709551615
scene: ucs
seed: banana
