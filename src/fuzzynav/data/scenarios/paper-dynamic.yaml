# Zhao & Lee (2017), §5.3, Table 4, Figs. 11-12. M1-M4 are exactly Table 4; the
# robots are those of experiment 1; the two static disks are a reconstruction
# (the figure did not survive), fixed once and never moved. See docs/scenarios.md.
name: paper-dynamic
description: |-
  Paper experiment 3 (§5.3, Figs. 11-12): three robots, moving obstacles M1-M4 (Table 4), two static disks (reconstructed).
  Given by the paper: M1-M4 (radius, vertices, speed per segment as a multiple of
  v_max), the robots' starts and targets (the only ones the text gives: those of
  experiment 1), radius 4, the 100 x 100 plane. Reconstructed: the centres and radii of
  O1 and O2. Rationale: the moving obstacles' paths cover R3's whole horizontal path
  (except right next to its start), so both disks lie across the diagonal shared by R1
  and R2, one in each half (O1 just below it near the lower-left start, O2 just above
  it near the upper-right one): each of R1 and R2 meets both, and R3 meets the moving
  ones. Both keep clear of every moving obstacle's path (at least 5 units between
  surfaces: no obstacle passes through another), of the robots' starts and targets (at
  least 16 units between surfaces) and of the centre (50, 50).
reconstructed: true
arena: {width: 100, height: 100, walls: false}
time_limit: 150
seed: 0
robots:
  - {name: R1, start: [0, 0], target: [100, 100], radius: 4}
  - {name: R2, start: [100, 100], target: [0, 0], radius: 4}
  - {name: R3, start: [0, 50], target: [100, 50], radius: 4}
static_obstacles:
  - {name: O1, center: [22, 20], radius: 6}   # across the diagonal (R1, R2), lower half
  - {name: O2, center: [84, 86], radius: 5}   # across the diagonal (R1, R2), upper half
moving_obstacles:   # Table 4; speeds are multiples of v_max, one per segment
  - {name: M1, radius: 3.5, vertices: [[20, 70], [50, 20]], speeds: [0.9]}
  - {name: M2, radius: 4, vertices: [[70, 90], [70, 30]], speeds: [0.3]}
  - {name: M3, radius: 3, vertices: [[25, 40], [90, 70], [70, 15]], speeds: [0.75, 0.3, 0.35]}
  - {name: M4, radius: 4, vertices: [[45, 25], [100, 35], [40, 80]], speeds: [0.7, 0.6, 0.3]}
walls: []
