name: standard
description: |
  The benchmark of docs/benchmark.md: every family, 30 seeds, all planners.
  A density grid for random disks (5 densities), 4200 runs, roughly 20 min on 2 cores.
config: default
seeds: 30
planners: [fuzzy, apf, vfh, dwa, orca, orca-oracle, goal]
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
