name: dev
description: |
  The development suite of fuzzy-plus (docs/navigator.md): the families and grids of
  `standard`, on seeds 1000-1009, which `standard` (seeds 0-29) never uses. Tune and
  develop here; report on `standard`.
config: default
seeds: [1000, 1001, 1002, 1003, 1004, 1005, 1006, 1007, 1008, 1009]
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
