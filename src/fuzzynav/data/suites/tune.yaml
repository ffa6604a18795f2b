name: tune
description: |
  The training suite of `fuzzynav tune` (docs/tuning.md): the families and grids of `dev`
  but `crossing` (held out: the family tuning never sees), on seeds 1000-1003 (`dev`'s
  first four; `standard` uses 0-29). 72 worlds; one evaluation of `fuzzy` takes about a
  second on one core.
config: default
seeds: [1000, 1001, 1002, 1003]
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
