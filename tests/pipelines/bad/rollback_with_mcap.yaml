# expect: record.mcap: true is not available under roll-back control
scene: ucs
loading:
  control: radial
  control_method: rollback
record:
  mcap: true
