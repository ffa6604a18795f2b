# Zhao & Lee (2017), §5.1, Figs. 7-8. Everything here is given by the paper.
name: paper-no-obstacles
description: |-
  Paper experiment 1 (§5.1, Figs. 7-8): three robots, no obstacles; they meet near the centre.
  Paper-exact: starts, targets, radius 4 and the 100 x 100 plane (not walled) are all
  given in the text.
reconstructed: false
arena: {width: 100, height: 100, walls: false}
time_limit: 150
seed: 0
robots:
  - {name: R1, start: [0, 0], target: [100, 100], radius: 4}
  - {name: R2, start: [100, 100], target: [0, 0], radius: 4}
  - {name: R3, start: [0, 50], target: [100, 50], radius: 4}
static_obstacles: []
moving_obstacles: []
walls: []
