# OA-FLC: the obstacle-avoidance fuzzy controller of Zhao & Lee (2017), Table 1.
# Membership functions and rules exactly as in SPEC.md §5. Terms are
# [a, b, c] triangles or [a, b, c, d] trapezoids; a == b (c == d) is a shoulder.
name: oa_flc
description: >-
  Obstacle avoidance (Zhao & Lee 2017, Table 1). Inputs: the danger coefficient R
  (expected time to collision) and the bearing Phi of the sensor that measured it
  (positive to the robot's left). Outputs: left and right wheel speeds as fractions of
  v_max.
inputs:
  - name: R
    unit: s
    universe: [0, 6]            # [0, T_safe]; +inf (no danger) clamps to 6
    terms:
      S: [0, 0, 1]              # left shoulder at 0
      M: [0, 1, 2]              # "medium" of Table 3: 1 s
      B: [1, 2, 3]
      VB: [2, 3, 6, 6]          # right shoulder from 3 s on
  - name: Phi
    unit: deg
    universe: [-180, 180]       # periodic: [-180, 180), wrapped
    periodic: true
    terms:
      RB: [-180, -135, -90]     # right back
      R: [-135, -90, -45]       # right
      RF: [-90, -45, 0]         # right front
      F: [-45, 0, 45]           # front
      LF: [0, 45, 90]           # left front
      L: [45, 90, 135]          # left
      LB: [90, 135, 180]        # left back
      BK: [135, 180, 225]       # back (the paper's "B"), wraps around ±180
outputs:
  - name: v_L
    unit: fraction of v_max
    universe: [-1, 1]
    terms:
      NB: [-1, -1, -0.5]
      NS: [-1, -0.5, 0]
      Z: [-0.5, 0, 0.5]
      PS: [0, 0.5, 1]
      PB: [0.5, 1, 1]
  - name: v_R
    unit: fraction of v_max
    universe: [-1, 1]
    terms:  # the same terms as v_L
      NB: [-1, -1, -0.5]
      NS: [-1, -0.5, 0]
      Z: [-0.5, 0, 0.5]
      PS: [0, 0.5, 1]
      PB: [0.5, 1, 1]
rules:
  # IF R is <row> AND Phi is <column> THEN v_L is <cell>
  v_L:
    rows: R
    columns: Phi
    header: [RB, R,  RF, F,  LF, L,  LB, BK]
    table:
      S:    [PB, PB, NB, NB, NS, PB, PB, PS]
      M:    [PB, PB, NB, NB, PB, PB, PS, PS]
      B:    [PB, PB, NS, Z,  PB, PB, PS, PS]
      VB:   [PB, PB, PS, PS, PB, PB, PS, PS]
  # IF R is <row> AND Phi is <column> THEN v_R is <cell>
  v_R:
    rows: R
    columns: Phi
    header: [RB, R,  RF, F,  LF, L,  LB, BK]
    table:
      S:    [PB, PB, NS, NS, NB, PB, PB, PB]
      M:    [PS, PB, PB, Z,  NB, PB, PB, PB]
      B:    [PS, PB, PB, PB, NS, PB, PB, PB]
      VB:   [PS, PB, PB, PB, PS, PB, PB, PB]
