# A 2 x 2 sweep of the tiny UCS pipeline over the packing seed and the platen velocity, plus one
# extra cell.
name: tiny_grid
base: sweep_tiny.yaml
threads_per_run: 1
axes:
  - name: seed
    key: seed
    values: [1, 2]
  - name: velocity_m_s
    key: loading.velocity
    values: [0.5, 1]
    set: "{} m/s"
    units: m/s
extra:
  - {seed: 5, velocity_m_s: 0.25}
derived:
  speed_per_seed: velocity_m_s / seed
map: {rows: velocity_m_s, columns: speed_per_seed, split: [seed]}
