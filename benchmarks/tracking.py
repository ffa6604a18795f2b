"""Cost of :meth:`fuzzynav.perception.Tracker.update` per robot per tick.

Replays the readings and odometry of real runs (the scripted encounters of
:mod:`fuzzynav.bench.tracking`, the robots tiled to N) through one tracker of N robots
and times each call; prints the median and the 90th percentile of the time per call
divided by N.

    python benchmarks/tracking.py            # N = 4 and N = 1000
    python benchmarks/tracking.py --n 4 16 256
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from fuzzynav.bench.tracking import ConstantWheels, encounter
from fuzzynav.perception import Tracker
from fuzzynav.simulate import run


def _logs() -> tuple[np.ndarray, np.ndarray]:
    """Odometry (T, M, 3) and readings (T, M, 16) of the encounters, stacked over robots."""
    odom, readings = [], []
    for kind in ("head-on", "crossing", "overtaking", "robot"):
        traj = run(encounter(kind), controller=ConstantWheels((0.5, 0.5)))
        t = 150  # ticks kept of every run (the shortest runs 150+)
        odom.append(traj.odom[:t])
        readings.append(traj.readings[:t])
    return np.concatenate(odom, axis=1), np.concatenate(readings, axis=1)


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
    args = ap.parse_args()
    odom, readings = _logs()
    Tracker(1).update(odom[0, :1, :2], odom[0, :1, 2], np.full(1, 4.0), readings[0, :1], 30.0, 0.1)
    print("| N | median [us / robot / tick] | p90 | echoes / robot / tick |")
    print("|---|---|---|---|")
    for n in args.n:
        med, p90, echoes = measure(n, odom, readings)
        print(f"| {n} | {med:.2f} | {p90:.2f} | {echoes:.1f} |")


if __name__ == "__main__":
    main()
