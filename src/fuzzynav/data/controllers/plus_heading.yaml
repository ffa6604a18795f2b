# Heading-FLC of fuzzy-plus: how good is one candidate heading, before the risk of
# moving bodies is counted? (docs/navigator.md)
name: plus_heading
description: >-
  Preference for one candidate heading (fuzzy-plus). Inputs: the free distance the
  robot's disk can travel along it before touching a sensed point (the whole way to the
  sub-goal counts as far), and its deviation from the bearing of the sub-goal. Output:
  preference in [0, 1].
inputs:
  - name: free
    unit: units
    universe: [0, 30]           # rho; free beyond the sub-goal reads 30
    terms:
      BLOCKED: [0, 0, 3]
      NEAR: [1, 5, 10]
      MID: [5, 12, 20]
      FAR: [12, 25, 30, 30]
  - name: deviation
    unit: deg
    universe: [0, 180]
    terms:
      Z: [0, 0, 20]
      S: [0, 20, 45]
      M: [20, 60, 100]
      B: [60, 120, 180]
      BACK: [120, 180, 180]
outputs:
  - name: preference
    unit: fraction
    universe: [0, 1]
    terms:
      VL: [0, 0, 0.25]
      L: [0, 0.25, 0.5]
      M: [0.25, 0.5, 0.75]
      H: [0.5, 0.75, 1]
      VH: [0.75, 1, 1]
rules:
  # IF free is <row> AND deviation is <column> THEN preference is <cell>
  preference:
    rows: free
    columns: deviation
    header: [Z,  S,  M,  B,  BACK]
    table:
      BLOCKED: [VL, VL, VL, VL, VL]
      NEAR:    [M,  L,  L,  VL, VL]
      MID:     [H,  M,  L,  VL, VL]
      FAR:     [VH, H,  M,  VL, VL]
