# Speed-FLC of fuzzy-plus: how fast to drive along the chosen heading (docs/navigator.md).
name: plus_speed
description: >-
  Forward speed (fuzzy-plus). Inputs: the free distance straight ahead of the robot's
  current heading, and the risk of the chosen heading (Risk-FLC). Output: speed as a
  fraction of the preferred speed, clipped to 1.
inputs:
  - name: free
    unit: units
    universe: [0, 30]
    terms:
      BLOCKED: [0, 0, 2]
      NEAR: [1, 4, 8]
      MID: [4, 10, 18]
      FAR: [10, 20, 30, 30]
  - name: risk
    unit: fraction
    universe: [0, 1]
    terms:
      LOW: [0, 0, 0.4]
      MED: [0.2, 0.5, 0.8]
      HIGH: [0.6, 1, 1]
outputs:
  - name: speed
    unit: fraction of the preferred speed (above 1 drives at the preferred speed)
    universe: [0, 1.2]
    terms:
      Z: [0, 0, 0.2]
      S: [0, 0.3, 0.6]
      M: [0.3, 0.6, 0.9]
      F: [0.8, 1.2, 1.2]        # its centroid is above 1: full speed
rules:
  # IF free is <row> AND risk is <column> THEN speed is <cell>
  speed:
    rows: free
    columns: risk
    header: [LOW, MED, HIGH]
    table:
      BLOCKED: [Z,   Z,   Z]
      NEAR:    [M,   S,   S]
      MID:     [F,   M,   S]
      FAR:     [F,   F,   M]
