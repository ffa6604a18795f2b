name: paper-literal
description: the paper's method as printed (SPEC's corrections kept), no remedies, unlimited wheel acceleration
robot:
  accel_max: .inf
navigator:
  remedies:
    oa_hold: 0.0
    closing_window: 0.0
    output_gain: 1.0
    closing_speed_cap: 0.0
    stop_distance: 0.0
