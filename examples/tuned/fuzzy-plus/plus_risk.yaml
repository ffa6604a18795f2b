# fuzzy system 'plus_risk' (fuzzynav); format: docs/controllers.md
name: plus_risk
description: >-
  Collision risk of one tracked body for one candidate heading (fuzzy-plus). Inputs: the time to closest
  approach t_cpa and the miss distance (surface to surface at the closest approach, minus the passing
  margin of the manners when the body would pass on the robot's right). Output: risk in [0, 1].
inputs:
- name: t_cpa
  unit: s
  universe: [0, 6]
  terms:
    NOW: [0, 0, 0.7077414435800047]
    SOON: [0.26486484328392107, 1.2165708647555418, 4.512760904441755]
    LATER: [1.2165708647555418, 4.512760904441755, 6, 6]
- name: miss
  unit: units
  universe: [0, 12]
  terms:
    HIT: [0, 0, 0.301840155746667]
    CLOSE: [0.0945903769270507, 1.0556286320476134, 1.3958141566759426]
    CLEAR: [1.0556286320476134, 1.3958141566759426, 12, 12]
outputs:
- name: risk
  unit: fraction
  universe: [0, 1]
  terms:
    NONE: [0, 0, 0.550944461090097]
    LOW: [0, 0.550944461090097, 0.6856217960420506]
    MED: [0.550944461090097, 0.6856217960420506, 0.76784295891906]
    HIGH: [0.6856217960420506, 0.76784295891906, 1]
    VERY: [0.76784295891906, 1, 1]
rules:
  risk:
    rows: t_cpa
    columns: miss
    header: [HIT, CLOSE, CLEAR]
    table:
      NOW: [VERY, HIGH, NONE]
      SOON: [HIGH, MED, NONE]
      LATER: [MED, LOW, NONE]
