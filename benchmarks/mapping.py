"""Microseconds per robot of the occupancy map's ``update``, ``path_free`` and ``plan``.

Readings are those of real runs: the paper's navigator (``fuzzy``) on a ``random`` family
scenario, without obstacles (``k=0``, the open field) and at density 0.16 (cluttered), logged
every tick. They are replayed into an :class:`fuzzynav.mapping.OccupancyMap` of all the
run's robots, tick after tick (the body centre from the logged odometry):

- ``update``: one call per tick for all robots, timed; per robot = time / N;
- ``path_free``: the straight line from every robot to its target, every tick;
- ``plan``: every ``--plan-every`` ticks, one call for all robots toward their targets,
  timed; per robot = time / N. The maps then hold what the robots had seen so far.

Reported: median and 95th percentile over the calls, and for ``plan`` the median and
largest number of cells expanded per robot. The kernels are compiled (or loaded from
numba's cache) before timing.

Usage::

    python benchmarks/mapping.py [--robots 8] [--seeds 1000,1001] [--plan-every 10]
        [--cells 128] [--cell-size 1.0] [--max-expansions 8192]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from fuzzynav.config import Config
from fuzzynav.families import generate
from fuzzynav.kinematics import body_center
from fuzzynav.mapping import MapParams, OccupancyMap
from fuzzynav.simulate import run


def _percentile(xs: list[float], q: float) -> float:
    return float(np.percentile(np.array(xs), q)) if xs else float("nan")


def measure(density: float, seed: int, n: int, plan_every: int, params: MapParams) -> dict:
    """Replay one run's readings into a map; the timings [us per robot]."""
    kw = {"k": 0} if density == 0 else {"density": density}
    scenario = generate("random", seed=seed, n=n, **kw)
    cfg = Config()
    traj = run(scenario, cfg, controller="fuzzy")
    radius = np.array([r.radius for r in scenario.robots])
    target = np.array([r.target for r in scenario.robots])
    rho = cfg.sensors.range
    m = OccupancyMap(n, params, cfg.sensors.beam_half_angle)
    centre0 = body_center(traj.odom[0], cfg.robot.axle_offset)
    # compile (or load) the kernels outside the timing
    m.reset(centre0, radius)
    m.update(centre0, traj.odom[0, :, 2], radius, traj.readings[0], rho)
    m.path_free(np.arange(n), centre0, target)
    m.plan(np.arange(n), centre0, target)
    m.reset(centre0, radius)
    upd, free, plan, expanded = [], [], [], []
    for t in range(traj.readings.shape[0]):
        odom = np.ascontiguousarray(traj.odom[t])
        centre = body_center(odom, cfg.robot.axle_offset)
        heading = np.ascontiguousarray(odom[:, 2])
        readings = np.ascontiguousarray(traj.readings[t])
        t0 = time.perf_counter()
        m.update(centre, heading, radius, readings, rho)
        t1 = time.perf_counter()
        m.path_free(np.arange(n), centre, target)
        t2 = time.perf_counter()
        upd.append((t1 - t0) / n * 1e6)
        free.append((t2 - t1) / n * 1e6)
        if t % plan_every == 0:
            t3 = time.perf_counter()
            res = m.plan(np.arange(n), centre, target)
            t4 = time.perf_counter()
            plan.append((t4 - t3) / n * 1e6)
            expanded += res.expansions.tolist()
    occupied = int((m.logodds >= params.occ_threshold).sum())
    return {
        "scenario": scenario.name,
        "ticks": len(upd),
        "update": (statistics.median(upd), _percentile(upd, 95)),
        "path_free": (statistics.median(free), _percentile(free, 95)),
        "plan": (statistics.median(plan), _percentile(plan, 95)),
        "expansions": (statistics.median(expanded), max(expanded)),
        "occupied": occupied / n,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=8)
    ap.add_argument("--seeds", default="1000,1001")
    ap.add_argument("--plan-every", type=int, default=10)
    ap.add_argument("--cells", type=int, default=MapParams().cells)
    ap.add_argument("--cell-size", type=float, default=MapParams().cell_size)
    ap.add_argument("--max-expansions", type=int, default=MapParams().max_expansions)
    args = ap.parse_args()
    params = MapParams(
        cells=args.cells,
        cell_size=args.cell_size,
        max_expansions=args.max_expansions,
        scroll_margin=min(MapParams().scroll_margin, (args.cells - 1) // 2),
    )
    print(
        f"MapParams: {params.cells} x {params.cells} cells of {params.cell_size} units, "
        f"max_expansions {params.max_expansions}; N = {args.robots} robots"
    )
    print(
        "| scenario | ticks | update us/robot (median, p95) | path_free | plan "
        "| expansions/robot (median, max) | occupied cells/robot at the end |"
    )
    print("|---|---|---|---|---|---|---|")
    for density in (0.0, 0.16):
        for seed in (int(s) for s in args.seeds.split(",")):
            r = measure(density, seed, args.robots, args.plan_every, params)
            print(
                f"| {r['scenario']} (density {density}) | {r['ticks']} "
                f"| {r['update'][0]:.2f}, {r['update'][1]:.2f} "
                f"| {r['path_free'][0]:.2f}, {r['path_free'][1]:.2f} "
                f"| {r['plan'][0]:.1f}, {r['plan'][1]:.1f} "
                f"| {r['expansions'][0]:.0f}, {r['expansions'][1]} | {r['occupied']:.0f} |"
            )


if __name__ == "__main__":
    main()
