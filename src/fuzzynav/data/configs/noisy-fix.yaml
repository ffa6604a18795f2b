name: noisy-fix
description: noisy (sensor noise 0.5 units, encoder noise 2 % per wheel) with a position fix every 1 s (std 0.5 units per axis)
sensors:
  noise: 0.5
  position_fix:
    enabled: true
    period: 1.0
    noise: 0.5
robot:
  encoder_noise: 0.02
