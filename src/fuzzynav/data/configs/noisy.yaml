name: noisy
description: the defaults with sensor noise (sigma 0.5 units) and encoder noise (2 % per wheel) on
sensors:
  noise: 0.5
robot:
  encoder_noise: 0.02
