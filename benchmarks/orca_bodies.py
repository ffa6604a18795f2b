"""Seconds per tick of ``orca-oracle`` against the number of static bodies, old and new code.

The oracle used to build a new RVO2 simulator, and so RVO2's k-d tree of static obstacles
(a 12-gon per disk), on every tick; it now keeps the simulator while the static
obstacles stay the same (:class:`fuzzynav.controllers.orca.RvoWorld`).
``OrcaOracle(reuse_obstacles=False)`` is the old behaviour, so both run here side by
side, in one process, on the same worlds.

The world: one robot crossing a ``side`` x ``side`` box (side grows with B so the clutter
density stays that of the reported case, 209 disks in 120 x 120 units) among B static
disks of radius 1.5 on a jittered lattice. Only the controller's ``step`` is timed (the
sensors and the simulator are the same for both). Reported per B: the first tick (which
builds the obstacle tree in both), the median of the later ticks, and the ratio.

Usage::

    python benchmarks/orca_bodies.py [--bodies 10,50,100,200] [--ticks 20] [--append]

``--append`` adds a dated section to ``benchmarks/RESULTS.md`` (machine: ``lscpu``
model name and core count).
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import statistics
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np

from fuzzynav.config import Config
from fuzzynav.controllers.base import Decision, Observation
from fuzzynav.controllers.orca import OrcaOracle
from fuzzynav.scenario import ArenaSpec, RobotSpec, Scenario, StaticObstacleSpec
from fuzzynav.simulate import run

HERE = Path(__file__).resolve().parent


def world(bodies: int, ticks: int, seed: int = 0) -> Scenario:
    """One robot and ``bodies`` static disks (radius 1.5) on a jittered lattice."""
    side = 120.0 * math.sqrt(bodies / 209.0) + 40.0
    rng = np.random.default_rng(seed)
    m = math.ceil(math.sqrt(bodies))
    cell = (side - 40.0) / m
    idx = rng.permutation(m * m)[:bodies]
    pts = 20.0 + np.stack([(idx % m + 0.5) * cell, (idx // m + 0.5) * cell], axis=1)
    pts += rng.uniform(-0.15, 0.15, pts.shape) * cell
    obstacles = [
        StaticObstacleSpec(name=f"o{j}", radius=1.5, center=(float(x), float(y)))
        for j, (x, y) in enumerate(pts)
    ]
    robot = RobotSpec(name="R1", start=(5.0, side / 2), target=(side - 5.0, side / 2))
    return Scenario(
        name=f"orca-bodies-{bodies}",
        arena=ArenaSpec(width=side, height=side),
        time_limit=ticks * 0.1,
        robots=[robot],
        static_obstacles=obstacles,
    )


class Timed:
    """Wraps a controller and records the wall time of every ``step`` [s]."""

    def __init__(self, inner: OrcaOracle) -> None:
        self.inner = inner
        self.needs_truth = True
        self.times: list[float] = []

    def reset(self, n_robots: int) -> None:
        self.inner.reset(n_robots)

    def step(self, obs: Observation) -> Decision:
        t0 = time.perf_counter()
        out = self.inner.step(obs)
        self.times.append(time.perf_counter() - t0)
        return out


def measure(bodies: int, ticks: int, reuse: bool) -> dict[str, Any]:
    """First-tick and median later-tick cost of the oracle's step [s]."""
    cfg = Config()
    ctrl = Timed(OrcaOracle(cfg, reuse_obstacles=reuse))
    traj = run(world(bodies, ticks), cfg, controller=ctrl, log_every=0)  # type: ignore[arg-type]
    later = ctrl.times[1:] or ctrl.times
    return {
        "first": ctrl.times[0],
        "median": statistics.median(later),
        "ticks": len(ctrl.times),
        "builds": ctrl.inner.world.builds if reuse else len(ctrl.times),
        "pose": traj.pose,
    }


def machine() -> str:
    """``lscpu`` model name and CPU count, with the platform."""
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        fields = dict(
            (k.strip(), v.strip()) for k, _, v in (ln.partition(":") for ln in out.splitlines())
        )
        model = fields.get("Model name", "?")
        cpus = fields.get("CPU(s)", str(os.cpu_count()))
        cores = fields.get("Core(s) per socket", "?")
        threads = fields.get("Thread(s) per core", "?")
        return (
            f"{model}; {cpus} CPUs ({cores} cores per socket, {threads} threads per core); "
            f"{platform.platform()}"
        )
    except (OSError, subprocess.CalledProcessError):
        return f"{platform.processor() or '?'}; {os.cpu_count()} CPUs; {platform.platform()}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bodies", default="10,50,100,200")
    ap.add_argument("--ticks", type=int, default=20, help="ticks per run (default 20)")
    ap.add_argument("--append", action="store_true", help="append to benchmarks/RESULTS.md")
    args = ap.parse_args()
    counts = [int(b) for b in args.bodies.split(",")]
    measure(10, 3, True)  # warm-up: imports, numba's cached kernels
    lines = [
        "| static bodies | old: first tick [s] | old: later ticks [s] | new: first tick [s] "
        "| new: later ticks [s] | old / new (later ticks) | new builds | same poses |",
        "|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for b in counts:
        old = measure(b, args.ticks, False)
        new = measure(b, args.ticks, True)
        same = bool(np.array_equal(old["pose"], new["pose"]))
        lines.append(
            f"| {b} | {old['first']:.4f} | {old['median']:.4f} | {new['first']:.4f} "
            f"| {new['median']:.5f} | {old['median'] / new['median']:.0f}x | {new['builds']} "
            f"| {'yes' if same else 'NO'} |"
        )
        print(lines[-1] if len(lines) > 3 else "\n".join(lines), flush=True)
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    text = "\n".join(
        [
            f"## orca-oracle: seconds per tick against static bodies ({stamp})",
            "",
            f"Machine: {machine()}. `python benchmarks/orca_bodies.py --ticks {args.ticks}`: "
            "one robot among B static disks (radius 1.5) on a jittered lattice; the "
            "controller's `step` only; median over the ticks after the first. Old: a new "
            "RVO2 simulator (and obstacle tree) every tick; new: the simulator is kept while "
            "the static obstacles do not change.",
            "",
            *lines,
            "",
        ]
    )
    if args.append:
        with (HERE / "RESULTS.md").open("a", encoding="utf-8") as f:
            f.write("\n" + text)
    else:
        print()
        print(text)


if __name__ == "__main__":
    main()
