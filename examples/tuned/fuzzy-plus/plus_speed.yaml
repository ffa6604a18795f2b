# fuzzy system 'plus_speed' (fuzzynav); format: docs/controllers.md
name: plus_speed
description: >-
  Forward speed (fuzzy-plus). Inputs: the free distance straight ahead of the robot's current heading,
  and the risk of the chosen heading (Risk-FLC). Output: speed as a fraction of the preferred speed, clipped
  to 1.
inputs:
- name: free
  unit: units
  universe: [0, 30]
  terms:
    BLOCKED: [0, 0, 0.7338033073591793]
    NEAR: [0.13425108234382233, 3.516346705235223, 6.134956516692909]
    MID: [3.516346705235223, 7.458668905618937, 20.734015324604005]
    FAR: [7.458668905618937, 23.89360798181668, 30, 30]
- name: risk
  unit: fraction
  universe: [0, 1]
  terms:
    LOW: [0, 0, 0.505144454113222]
    MED: [0.43013963789644555, 0.5809092688795853, 0.8456114332911292]
    HIGH: [0.6606570535112776, 1, 1]
outputs:
- name: speed
  unit: >-
    fraction of the preferred speed (above 1 drives at the preferred speed)
  universe: [0, 1.2]
  terms:
    Z: [0, 0, 0.08278177111956286]
    S: [0, 0.2550575340492179, 0.6207519940187862]
    M: [0.2550575340492179, 0.6207519940187862, 0.8720530958735273]
    F: [0.8125099036715936, 1.2, 1.2]
rules:
  speed:
    rows: free
    columns: risk
    header: [LOW, MED, HIGH]
    table:
      BLOCKED: [Z, Z, Z]
      NEAR: [M, S, S]
      MID: [F, M, S]
      FAR: [F, F, M]
