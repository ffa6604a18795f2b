# TO-FLC: the target-orientation fuzzy controller of Zhao & Lee (2017), Table 2.
# Membership functions and rules exactly as in SPEC.md §5. Terms are
# [a, b, c] triangles or [a, b, c, d] trapezoids; a == b (c == d) is a shoulder.
name: to_flc
description: >-
  Target orientation (Zhao & Lee 2017, Table 2). Inputs: the distance D to the target
  in robot radii and the heading error Psi = (odometry heading) - (bearing of the
  target), wrapped to [-180, 180). Outputs: left and right wheel speeds as fractions
  of v_max.
inputs:
  - name: D
    unit: robot radii
    universe: [0, 30]           # beyond 30 radii clamps to 30
    terms:
      VS: [0, 0, 2]             # left shoulder at 0
      S: [0, 2, 5]
      M: [2, 5, 10]
      B: [5, 10, 20]
      VB: [10, 20, 30, 30]      # right shoulder from 20 radii on
  - name: Psi
    unit: deg
    universe: [-180, 180]       # not periodic: NB and PB are shoulders at -+180
    terms:
      NB: [-180, -180, -60]
      NM: [-180, -60, -20]
      NS: [-60, -20, 0]
      Z: [-10, 0, 10]           # narrow: ±10 deg
      PS: [0, 20, 60]
      PM: [20, 60, 180]
      PB: [60, 180, 180]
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
  # IF D is <row> AND Psi is <column> THEN v_L is <cell>
  v_L:
    rows: D
    columns: Psi
    header: [NB, NM, NS, Z,  PS, PM, PB]
    table:
      VS:   [NB, NB, NS, PS, PS, PB, PB]
      S:    [NB, NS, Z,  PB, PB, PB, PB]
      M:    [NB, NS, Z,  PB, PB, PB, PB]
      B:    [NB, NB, NS, PB, PB, PB, PB]
      VB:   [NB, NB, NB, PB, PB, PB, PB]
  # IF D is <row> AND Psi is <column> THEN v_R is <cell>
  v_R:
    rows: D
    columns: Psi
    header: [NB, NM, NS, Z,  PS, PM, PB]
    table:
      VS:   [PB, PB, PS, PS, NS, NB, NB]
      S:    [PB, PB, PB, PB, Z,  NS, NB]
      M:    [PB, PB, PB, PB, Z,  NS, NB]
      B:    [PB, PB, PB, PB, NS, NB, NB]
      VB:   [PB, PB, PB, PB, NB, NB, NB]
