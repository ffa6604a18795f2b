name: dynamic
description: |
  Worlds closer to real (docs/benchmark.md, "Dynamic worlds"): rigid polygons that
  translate and turn (`moving-polygons`) and reactive pedestrians moved by a social-force
  model, a quarter of them blind to the robots (`crowd`), on the `continuous`
  configuration (swept collision checks), 30 seeds, every planner. 1,350 runs.
config: continuous
seeds: 30
planners: [fuzzy, fuzzy-tuned, fuzzy-plus, apf, vfh, dwa, orca, orca-oracle, goal]
wall_time_limit: 120
families:
  - family: moving-polygons
    grid: {n: [4], k: [3, 6]}
  - family: crowd
    grid: {n: [4], k: [8, 16]}
  - family: moving
    grid: {n: [4], m: [4]}
