# expect: steps_not_whole.yaml:4:14: loading.max_steps: '1e3' is not a whole number
scene: ucs
loading:
  max_steps: 1e3
