"""Cost of :meth:`fuzzynav.perception.Tracker.update` per robot per tick.

Replays the readings and odometry of real runs through one tracker of N robots (the
runs' robots tiled to N) and times each call; prints the median and the 90th percentile
of the time per call divided by N. Two scenes: ``encounters`` (the scripted encounters of
:mod:`fuzzynav.bench.tracking`: one body in view, few echoes) and ``families`` (the
paper's navigator in ``moving``, ``polygons`` and ``corridor`` scenarios, seed 1000:
walls, polygons and several bodies in view).

    python benchmarks/tracking.py            # N = 4 and N = 1000
    python benchmarks/tracking.py --n 4 16 256 --scene families
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from fuzzynav.bench.tracking import ConstantWheels, encounter
from fuzzynav.families import generate
from fuzzynav.perception import Tracker
from fuzzynav.simulate import run


def _logs(scene: str) -> tuple[np.ndarray, np.ndarray]:
    """Odometry (T, M, 3) and readings (T, M, 16) of a scene's runs, stacked over robots."""
    if scene == "encounters":
        trajs = [
            run(encounter(kind), controller=ConstantWheels((0.5, 0.5)))
            for kind in ("head-on", "crossing", "overtaking", "robot")
        ]
    else:
        trajs = [
            run(generate(family, seed=1000, n=4), controller="fuzzy")
            for family in ("moving", "polygons", "corridor")
        ]
    t = min(150, *(tr.t.size for tr in trajs))  # ticks kept of every run
    odom = np.concatenate([tr.odom[:t] for tr in trajs], axis=1)
    return odom, np.concatenate([tr.readings[:t] for tr in trajs], axis=1)


def measure(
    n: int, odom: np.ndarray, readings: np.ndarray, repeats: int = 3
) -> tuple[float, float, float]:
    """(median, p90 [us per robot per call], echoes per robot per tick) for N = n."""
    m = odom.shape[1]
    pick = np.arange(n) % m
    o = np.ascontiguousarray(odom[:, pick])
    rd = np.ascontiguousarray(readings[:, pick])
    radius = np.full(n, 4.0)
    times = []
    for _ in range(repeats):
        tr = Tracker(n)
        for k in range(o.shape[0]):
            c, h, r = o[k, :, :2], o[k, :, 2], rd[k]
            t0 = time.perf_counter()
            tr.update(c, h, radius, r, 30.0, 0.1)
            times.append(time.perf_counter() - t0)
    us = np.array(times) * 1e6 / n
    return float(np.median(us)), float(np.percentile(us, 90)), float((rd < 30).sum(-1).mean())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[4, 1000])
    ap.add_argument("--scene", nargs="+", default=["encounters", "families"])
    args = ap.parse_args()
    print("| scene | N | median [us / robot / tick] | p90 | echoes / robot / tick |")
    print("|---|---|---|---|---|")
    for scene in args.scene:
        odom, readings = _logs(scene)
        Tracker(1).update(
            odom[0, :1, :2], odom[0, :1, 2], np.full(1, 4.0), readings[0, :1], 30.0, 0.1
        )  # compiled (or loaded) before timing
        for n in args.n:
            med, p90, echoes = measure(n, odom, readings)
            print(f"| {scene} | {n} | {med:.2f} | {p90:.2f} | {echoes:.1f} |")


if __name__ == "__main__":
    main()
