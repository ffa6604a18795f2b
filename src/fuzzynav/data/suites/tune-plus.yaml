name: tune-plus
description: |
  The training suite of `fuzzynav tune --controller fuzzy-plus` (docs/tuning.md): `tune`
  on its first seed only (1000), 18 worlds, since fuzzy-plus runs about 40 times slower
  than fuzzy: one evaluation takes about 6.5 s on one core, so a budget of 300 takes about
  17 minutes on 2 cores.
config: default
seeds: [1000]
planners: [fuzzy-plus]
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
