# expect: b_vlaue_window
scene: ucs
analyse:
  b_vlaue_window: count
