# Cycle driver with its own gear choice (cycles without prescribed gears, e.g. WLTC until the
# UN GTR 15 Annex 2 gear calculation is used).
include: cycle_driver.yaml
gears: shift_rule
shift_rule:
  upshift_rpm:                 # economical shift points, later at high accelerator
    x: [0.0, 0.3, 0.6, 1.0]
    values: [1900, 2200, 3200, 5500]
  downshift_rpm:
    x: [0.0, 0.3, 0.6, 1.0]
    values: [1100, 1250, 1600, 2500]
  min_time_in_gear_s: 2.0
