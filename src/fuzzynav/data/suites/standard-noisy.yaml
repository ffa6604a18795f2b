name: standard-noisy
description: |
  The `standard` suite's families, grids and seeds on the `noisy` configuration (sensor noise 0.5 units, encoder noise 2 %):
  the noise table of docs/navigator.md, for the paper's navigator and fuzzy-plus.
config: noisy
seeds: 30
planners: [fuzzy, fuzzy-plus]
wall_time_limit: 120
families:
  - family: circle
    grid: {n: [4, 8, 12]}
  - family: random
    grid: {n: [4], density: [0.04, 0.08, 0.12, 0.16, 0.2]}
  - family: moving
    grid: {n: [4], m: [2, 4, 6]}
  - family: random-walk
    grid: {n: [4], m: [2, 4]}
  - family: polygons
    grid: {n: [4], k: [3, 6]}
  - family: corridor
    grid: {n: [2, 4, 6]}
  - family: crossing
    grid: {streams: [2, 4], per_stream: [3]}
