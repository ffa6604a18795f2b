# Risk-FLC of fuzzy-plus: how dangerous is one tracked body for one candidate heading?
# Inputs come from the closest point of approach (CPA) of the body's tracked motion
# relative to the robot driving along the candidate heading (docs/navigator.md).
# Terms are [a, b, c] triangles or [a, b, c, d] trapezoids; a == b (c == d) is a shoulder.
name: plus_risk
description: >-
  Collision risk of one tracked body for one candidate heading (fuzzy-plus). Inputs:
  the time to closest approach t_cpa and the miss distance (surface to surface at the
  closest approach, minus the passing margin of the manners when the body would pass
  on the robot's right). Output: risk in [0, 1].
inputs:
  - name: t_cpa
    unit: s
    universe: [0, 6]            # beyond the horizon clamps to 6
    terms:
      NOW: [0, 0, 1.5]
      SOON: [0.5, 2, 4]
      LATER: [2, 4, 6, 6]
  - name: miss
    unit: units
    universe: [0, 12]           # a body that already touches clamps to 0
    terms:
      HIT: [0, 0, 1.5]
      CLOSE: [0.5, 2, 4]
      CLEAR: [2, 4, 12, 12]
outputs:
  - name: risk
    unit: fraction
    universe: [0, 1]
    terms:
      NONE: [0, 0, 0.25]
      LOW: [0, 0.25, 0.5]
      MED: [0.25, 0.5, 0.75]
      HIGH: [0.5, 0.75, 1]
      VERY: [0.75, 1, 1]
rules:
  # IF t_cpa is <row> AND miss is <column> THEN risk is <cell>
  risk:
    rows: t_cpa
    columns: miss
    header: [HIT,  CLOSE, CLEAR]
    table:
      NOW:     [VERY, HIGH,  NONE]
      SOON:    [HIGH, MED,   NONE]
      LATER:   [MED,  LOW,   NONE]
