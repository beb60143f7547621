# expect: analyse.slip_onset_share
scene: ucs
analyse:
  slip_onset_share: 1.5
