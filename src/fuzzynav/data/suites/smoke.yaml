name: smoke
description: |
  Quick check of the whole benchmark: every family once, small, 3 seeds, all planners.
  Small layouts (2-4 robots), 189 runs: a few minutes at most on 2 cores.
config: default
seeds: 3
planners: [fuzzy, apf, vfh, dwa, orca, orca-oracle, goal]
wall_time_limit: 60
families:
  - family: circle
    grid: {n: [4]}
  - family: random
    grid: {n: [3], density: [0.08]}
  - family: moving
    grid: {n: [3], m: [2]}
  - family: random-walk
    grid: {n: [3], m: [2]}
  - family: polygons
    grid: {n: [3], k: [3]}
  - family: corridor
    grid: {n: [2]}
  - family: crossing
    grid: {streams: [2], per_stream: [2]}
  - family: moving-polygons
    grid: {n: [3], k: [2]}
  - family: crowd
    grid: {n: [3], k: [6]}
