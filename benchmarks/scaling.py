"""Scaling in the number of robots, and the memory cost of each log level.

Each measurement runs in a fresh subprocess (so peak RSS is that run's own), after a
warm-up run that loads numba's cached kernels. Two scenes, both with obstacles:

- ``circle``: N robots on a circle swapping to the antipodes (spacing ~12.6 units
  along the circle), with N/10 static disks scattered inside it;
- ``random``: N robots at a fixed density (one per 40 x 40 units) that swap places
  (targets are a random permutation of the starts), and N/4 static disks at random
  (a jittered lattice: no overlaps at the start).

The sim runs a fixed number of ticks with the outcomes-only log (``log_every=0``) for
the scaling table; the log-level table runs one scene with each level.

Usage: ``python benchmarks/scaling.py [--quick]`` prints JSON lines; ``run.py`` calls
:func:`bench_scaling` and :func:`bench_log_levels`.
"""

from __future__ import annotations

import json
import subprocess
import sys
from typing import Any

_CHILD = r"""
import json, math, resource, sys, time
import numpy as np
from fuzzynav.scenario import ArenaSpec, RobotSpec, Scenario, StaticObstacleSpec
from fuzzynav.simulate import run

def circle(n, ticks, seed=0):
    rad = max(2.0 * n, 40.0)
    side = 2 * rad + 60.0
    c = side / 2
    robots = []
    for i in range(n):
        a = 2 * math.pi * i / n
        ca, sa = math.cos(a), math.sin(a)
        robots.append(RobotSpec(name=f"r{i}", start=(c + rad * ca, c + rad * sa),
                                target=(c - rad * ca, c - rad * sa)))
    rng = np.random.default_rng(seed)
    obs = []
    while len(obs) < n // 10:
        r = (rad - 15.0) * math.sqrt(rng.random())
        a = rng.uniform(0, 2 * math.pi)
        obs.append(StaticObstacleSpec(name=f"o{len(obs)}", radius=5.0,
                                      center=(c + r * math.cos(a), c + r * math.sin(a))))
    return Scenario(name=f"circle-{n}", arena=ArenaSpec(width=side, height=side),
                    time_limit=ticks * 0.1, robots=robots, static_obstacles=obs)

def random_scene(n, ticks, seed=0):
    side = 40.0 * math.sqrt(n)
    rng = np.random.default_rng(seed)
    k = n // 4
    # rejection-free placement: a jittered lattice of n + k cells, shuffled
    m = math.ceil(math.sqrt(n + k))
    cell = side / m
    idx = rng.permutation(m * m)[: n + k]
    pts = np.stack([(idx % m + 0.5) * cell, (idx // m + 0.5) * cell], axis=1)
    pts += rng.uniform(-0.2, 0.2, pts.shape) * cell
    targets = pts[rng.permutation(n)]  # robots swap places: targets are free
    robots = [RobotSpec(name=f"r{i}", start=tuple(pts[i]), target=tuple(targets[i]))
              for i in range(n)]
    obs = [StaticObstacleSpec(name=f"o{j}", radius=5.0, center=tuple(pts[n + j]))
           for j in range(k)]
    return Scenario(name=f"random-{n}", arena=ArenaSpec(width=side, height=side),
                    time_limit=ticks * 0.1, robots=robots, static_obstacles=obs)

scene, n, ticks, log_every = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
controller = sys.argv[5]
make = circle if scene == "circle" else random_scene
run(make(10, 5), controller=controller)  # warm-up: numba cache load, imports
rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
s = make(n, ticks)
t0 = time.perf_counter()
traj = run(s, log_every=log_every, controller=controller)
wall = time.perf_counter() - t0
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
nbytes = sum(getattr(traj, f).nbytes for f in ("pose", "odom", "wheels", "command", "readings",
             "R", "Phi", "phi", "Psi", "D", "branch", "special", "obstacles", "clearance"))
ticks_run = int(round(traj.t[-1] / 0.1))
print(json.dumps({"scene": scene, "n": n, "ticks": ticks_run, "log_every": log_every,
                  "controller": controller, "controller_s": traj.controller_seconds,
                  "wall": wall, "rows": len(traj.t), "log_bytes": nbytes,
                  "maxrss_kib": rss, "maxrss_before_kib": rss0}))
"""


def measure(
    scene: str, n: int, ticks: int, log_every: int, controller: str = "fuzzy"
) -> dict[str, Any]:
    """One run in a fresh interpreter; wall time excludes import, scene building and warm-up."""
    cmd = [sys.executable, "-c", _CHILD, scene, str(n), str(ticks), str(log_every), controller]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    r = json.loads(out.strip().splitlines()[-1])
    r["ticks_per_s"] = r["ticks"] / r["wall"]
    r["robot_ticks_per_s"] = r["ticks"] * n / r["wall"]
    r["us_per_robot_tick"] = 1e6 * r["wall"] / (r["ticks"] * n)
    return r


def bench_scaling(quick: bool, controller: str = "fuzzy") -> list[dict[str, Any]]:
    """Both scenes at N = 10 .. 10,000 (outcomes-only log)."""
    ns = [10, 100] if quick else [10, 100, 1000, 10_000]
    rows = []
    for scene in ("circle", "random"):
        for n in ns:
            ticks = 300 if n <= 1000 else 100
            rows.append(measure(scene, n, ticks, 0, controller))
            print(f"  scaling {scene} N={n}: done", file=sys.stderr)
    return rows


def bench_log_levels(quick: bool) -> list[dict[str, Any]]:
    """Peak memory and wall time of each log level on one scene."""
    n, ticks = (100, 100) if quick else (10_000, 100)
    rows = []
    for every in (1, 10, 0):
        rows.append(measure("random", n, ticks, every))
        print(f"  log level every={every} N={n}: done", file=sys.stderr)
    return rows


if __name__ == "__main__":
    # python benchmarks/scaling.py [--quick] [--controller NAME] [--n N]
    quick = "--quick" in sys.argv
    args = sys.argv[1:]
    name = args[args.index("--controller") + 1] if "--controller" in args else "fuzzy"
    if "--n" in args:  # one size, both scenes, this controller (e.g. --n 10000)
        n_only = int(args[args.index("--n") + 1])
        for scene in ("circle", "random"):
            print(json.dumps(measure(scene, n_only, 300 if n_only <= 1000 else 100, 0, name)))
        sys.exit(0)
    for row in bench_scaling(quick, name) + bench_log_levels(quick):
        print(json.dumps(row))
