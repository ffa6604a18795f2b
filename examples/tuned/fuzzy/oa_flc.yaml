# fuzzy system 'oa_flc' (fuzzynav); format: docs/controllers.md
name: oa_flc
description: >-
  Obstacle avoidance (Zhao & Lee 2017, Table 1). Inputs: the danger coefficient R (expected time to collision)
  and the bearing Phi of the sensor that measured it (positive to the robot's left). Outputs: left and
  right wheel speeds as fractions of v_max.
inputs:
- name: R
  unit: s
  universe: [0, 6]
  terms:
    S: [0, 0, 0.7269250491290034]
    M: [0, 0.7269250491290034, 1.495774729269622]
    B: [0.7269250491290034, 1.495774729269622, 3.1508607429188213]
    VB: [1.495774729269622, 3.1508607429188213, 6, 6]
- name: Phi
  unit: deg
  universe: [-180, 180]
  periodic: true
  terms:
    RB: [-180, -151.21790626637144, -111.87113112357086]
    R: [-151.21790626637144, -111.87113112357086, -78.41578782759534]
    RF: [-111.87113112357086, -78.41578782759534, -69.60433396707624]
    F: [-78.41578782759534, -69.60433396707624, 44.94594580569429]
    LF: [-69.60433396707624, 44.94594580569429, 121.91705101782844]
    L: [44.94594580569429, 121.91705101782844, 140.60360271145396]
    LB: [121.91705101782844, 140.60360271145396, 180]
    BK: [140.60360271145396, 180, 208.78209373362856]
outputs:
- name: v_L
  unit: fraction of v_max
  universe: [-1, 1]
  terms:
    NB: [-1, -1, -0.8767578911894731]
    NS: [-1, -0.8767578911894731, -0.5340448675128718]
    Z: [-0.8767578911894731, -0.5340448675128718, 0.7509865916836298]
    PS: [-0.5340448675128718, 0.7509865916836298, 1]
    PB: [0.7509865916836298, 1, 1]
- name: v_R
  unit: fraction of v_max
  universe: [-1, 1]
  terms:
    NB: [-1, -1, -0.8435280357504783]
    NS: [-1, -0.8435280357504783, -0.16278906394436232]
    Z: [-0.8435280357504783, -0.16278906394436232, 0.10700328461674213]
    PS: [-0.16278906394436232, 0.10700328461674213, 1]
    PB: [0.10700328461674213, 1, 1]
rules:
  v_L:
    rows: R
    columns: Phi
    header: [RB, R, RF, F, LF, L, LB, BK]
    table:
      S: [PB, PB, NB, NB, NS, PB, PB, PS]
      M: [PB, PB, NB, NB, PB, PB, PS, PS]
      B: [PB, PB, NS, Z, PB, PB, PS, PS]
      VB: [PB, PB, PS, PS, PB, PB, PS, PS]
  v_R:
    rows: R
    columns: Phi
    header: [RB, R, RF, F, LF, L, LB, BK]
    table:
      S: [PB, PB, NS, NS, NB, PB, PB, PB]
      M: [PS, PB, PB, Z, NB, PB, PB, PB]
      B: [PS, PB, PB, PB, NS, PB, PB, PB]
      VB: [PS, PB, PB, PB, PS, PB, PB, PB]
