# Zhao & Lee (2017), §5.2, Figs. 9-10. The robots are the paper's; the obstacle
# coordinates and radii are a reconstruction (the figure did not survive), fixed
# once before any tuning and never moved afterwards. See docs/scenarios.md.
name: paper-static
description: |-
  Paper experiment 2 (§5.2, Figs. 9-10): three robots, eight static disks O1-O8 (reconstructed layout).
  Given by the paper: the robots' starts and targets (those of experiment 1), radius 4,
  the 100 x 100 plane, eight static disks of different radii. Reconstructed: the
  centres and radii of O1-O8. Rationale: the paper's figure shows the robots avoiding
  obstacles lying across their straight-line paths, so two disks lie across each half
  of the diagonal shared by R1 and R2 (O1, O3 below the centre, O6, O8 above it) and
  one across each half of R3's horizontal path (O2, O7); O4 and O5 sit in the open
  areas above and below, where detours go. Radii 3-8. Every gap between obstacle
  surfaces is at least 14 units (a robot is 8 wide), every obstacle surface is at
  least 16 units from any start or target, and at least 17 units from the centre
  (50, 50), where all three straight paths cross, so the robots still meet there.
reconstructed: true
arena: {width: 100, height: 100, walls: false}
time_limit: 150
seed: 0
robots:
  - {name: R1, start: [0, 0], target: [100, 100], radius: 4}
  - {name: R2, start: [100, 100], target: [0, 0], radius: 4}
  - {name: R3, start: [0, 50], target: [100, 50], radius: 4}
static_obstacles:
  - {name: O1, center: [16, 20], radius: 3}   # across the diagonal (R1, R2), lower half
  - {name: O2, center: [22, 54], radius: 4}   # across the horizontal (R3), left half
  - {name: O3, center: [36, 33], radius: 5}   # across the diagonal, lower half, near the centre
  - {name: O4, center: [30, 80], radius: 5}   # open area above both paths
  - {name: O5, center: [62, 20], radius: 8}   # open area below both paths
  - {name: O6, center: [66, 70], radius: 6}   # across the diagonal, upper half, near the centre
  - {name: O7, center: [78, 45], radius: 6}   # across the horizontal, right half
  - {name: O8, center: [88, 84], radius: 3}   # across the diagonal, upper half
moving_obstacles: []
walls: []
