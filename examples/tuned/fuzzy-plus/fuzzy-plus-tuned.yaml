name: fuzzy-plus-tuned
description: ''
dt: 0.1
robot:
  v_max: 4.0
  wheel_base: 8.0
  axle_offset: 0.0
  accel_max: 8.0
  encoder_noise: 0.0
sensors:
  range: 30.0
  beam_half_angle: 11.25
  noise: 0.0
  dropout: 0.0
  position_fix:
    enabled: false
    period: 1.0
    noise: 0.5
navigator:
  D_safe: 15.0
  T_safe: 6.0
  R_medium: 1.0
  closing_speed_eps: 1.0e-06
  static_speed: 0.5
  goal_tolerance: 1.0
  oa_flc: oa_flc
  to_flc: to_flc
  plus_heading: plus_heading.yaml
  plus_risk: plus_risk.yaml
  plus_speed: plus_speed.yaml
  remedies:
    oa_hold: 0.0
    closing_window: 0.0
    output_gain: 1.2
    closing_speed_cap: 8.0
    full_sectors: false
    stop_distance: 0.5
    stop_patience: 1.0
    stop_clear: 2.0
    stop_turn_max: 3.0
    stop_go: 4.0
    stop_speed: 0.5
