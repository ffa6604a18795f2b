# fuzzy system 'plus_heading' (fuzzynav); format: docs/controllers.md
name: plus_heading
description: >-
  Preference for one candidate heading (fuzzy-plus). Inputs: the free distance the robot's disk can travel
  along it before touching a sensed point (the whole way to the sub-goal counts as far), and its deviation
  from the bearing of the sub-goal. Output: preference in [0, 1].
inputs:
- name: free
  unit: units
  universe: [0, 30]
  terms:
    BLOCKED: [0, 0, 4.271797926991533]
    NEAR: [0.39641217558173836, 6.222484640313641, 13.632116349013991]
    MID: [6.222484640313641, 14.191054143496284, 25.30027606381942]
    FAR: [14.191054143496284, 27.275158663475562, 30, 30]
- name: deviation
  unit: deg
  universe: [0, 180]
  terms:
    Z: [0, 0, 31.70282378291162]
    S: [0, 31.70282378291162, 45.951458822307934]
    M: [31.70282378291162, 74.56194203736555, 108.88299989216422]
    B: [74.56194203736555, 119.94808819724174, 180]
    BACK: [119.94808819724174, 180, 180]
outputs:
- name: preference
  unit: fraction
  universe: [0, 1]
  terms:
    VL: [0, 0, 0.38009027855622823]
    L: [0, 0.38009027855622823, 0.6689848038775855]
    M: [0.38009027855622823, 0.6689848038775855, 0.8120064195748404]
    H: [0.6689848038775855, 0.8120064195748404, 1]
    VH: [0.8120064195748404, 1, 1]
rules:
  preference:
    rows: free
    columns: deviation
    header: [Z, S, M, B, BACK]
    table:
      BLOCKED: [VL, VL, VL, VL, VL]
      NEAR: [M, L, L, VL, VL]
      MID: [H, M, L, VL, VL]
      FAR: [VH, H, M, VL, VL]
