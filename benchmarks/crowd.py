"""CPU time per tick with 100 social-force pedestrians and 10 robots (the paper's navigator),
and its split: the pedestrian model, the controller, the rest of the simulator.

The world: ``fuzzynav.families.generate("crowd", seed, n=10, k=100, size=300, zone=20)``
(10 robots crossing west to east, 100 pedestrians north and south, a quarter blind,
respawning), run with ``fuzzynav.sim.Simulator`` and the ``fuzzy`` controller. The
same robots without pedestrians (``k=0``) are run too, for what 100 more sensed bodies
cost the rest of the tick. Times are ``time.process_time`` (CPU time of this process)
around each part of every tick, after ``--warmup`` ticks that compile the kernels:

- pedestrians: ``Simulator._step_crowd`` (``CrowdModel.step``: ``substeps`` social-force
  steps, goals, respawns);
- controller: ``controller.step(observation)``;
- simulator, the rest: ``Simulator.step`` less the pedestrians (kinematics, collision
  check, sensing of all bodies, the log).

Usage::

    python benchmarks/crowd.py [--ticks 300] [--warmup 20] [--seed 0] [--append]

``--append`` adds a dated section to ``benchmarks/RESULTS.md`` (machine: ``lscpu``
model name and core count).
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np

from fuzzynav.config import Config
from fuzzynav.controllers.base import make_controller
from fuzzynav.crowd import CrowdState
from fuzzynav.families import generate
from fuzzynav.scenario import Scenario
from fuzzynav.sim import Simulator

HERE = Path(__file__).resolve().parent


class TimedSimulator(Simulator):
    """A Simulator that adds up the CPU time of its pedestrians' steps."""

    crowd_seconds: float = 0.0

    def _step_crowd(self, crowd: CrowdState) -> None:
        t0 = time.process_time()
        super()._step_crowd(crowd)
        self.crowd_seconds += time.process_time() - t0


def measure(scenario: Scenario, ticks: int, warmup: int) -> dict[str, Any]:
    """Per-tick CPU times [s] of ``ticks`` ticks after ``warmup`` untimed ones."""
    cfg = Config()
    sim = TimedSimulator(scenario.model_copy(update={"time_limit": (ticks + warmup + 5) * 0.1}))
    ctrl = make_controller("fuzzy", cfg)
    obs = sim.reset()
    ctrl.reset(sim.n_robots)
    for _ in range(warmup):
        obs = sim.step(ctrl.step(obs))
    controller, stepping, crowd, total = [], [], [], []
    for _ in range(ticks):
        if sim.done:
            break
        t0 = time.process_time()
        decision = ctrl.step(obs)
        t1 = time.process_time()
        before = sim.crowd_seconds
        obs = sim.step(decision)
        t2 = time.process_time()
        controller.append(t1 - t0)
        stepping.append(t2 - t1)
        crowd.append(sim.crowd_seconds - before)
        total.append(t2 - t0)
    present = 0 if sim.state.crowd is None else int(sim.state.crowd.present.sum())
    return {
        "ticks": len(total),
        "pedestrians": len(scenario.pedestrians),
        "present_at_end": present,
        "robots_active_at_end": int(sim.active.sum()),
        "total": float(np.mean(total)),
        "total_median": statistics.median(total),
        "controller": float(np.mean(controller)),
        "crowd": float(np.mean(crowd)),
        "rest": float(np.mean(stepping) - np.mean(crowd)),
    }


def machine() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
        model = next(
            (ln.split(":", 1)[1].strip() for ln in out.splitlines() if ln.startswith("Model name")),
            platform.processor(),
        )
    except OSError:
        model = platform.processor()
    return f"{model}, {os.cpu_count()} CPUs, Python {platform.python_version()}"


def table(rows: list[tuple[str, dict[str, Any]]]) -> str:
    head = (
        "| world | ticks | total [ms/tick] (median) | pedestrians [ms] | controller [ms] "
        "| simulator, the rest [ms] |\n|---|---|---|---|---|---|\n"
    )
    body = ""
    for name, r in rows:
        body += (
            f"| {name} | {r['ticks']} | {1e3 * r['total']:.2f} ({1e3 * r['total_median']:.2f}) "
            f"| {1e3 * r['crowd']:.2f} | {1e3 * r['controller']:.2f} | {1e3 * r['rest']:.2f} |\n"
        )
    return head + body


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ticks", type=int, default=300)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--append", action="store_true", help="add the table to RESULTS.md")
    args = ap.parse_args()
    params = {"n": 10, "size": 300.0, "zone": 20.0}
    with_crowd = generate("crowd", args.seed, k=100, **params)
    without = generate("crowd", args.seed, k=0, **params)
    assert with_crowd.robots == without.robots
    rows = [
        ("10 robots, 100 pedestrians", measure(with_crowd, args.ticks, args.warmup)),
        ("the same 10 robots, no pedestrians", measure(without, args.ticks, args.warmup)),
    ]
    text = table(rows)
    print(text)
    for name, r in rows:
        print(
            f"{name}: {r['present_at_end']} pedestrians present and "
            f"{r['robots_active_at_end']} robots active at the end"
        )
    if args.append:
        when = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
        section = (
            f"\n\n## Reactive pedestrians: CPU time per tick (benchmarks/crowd.py), {when}\n\n"
            f"Machine: {machine()}. `python benchmarks/crowd.py --ticks {args.ticks} "
            f"--warmup {args.warmup} --seed {args.seed}`: `crowd` family, "
            f"`n=10, k=100, size=300, zone=20`, the `fuzzy` controller, default config "
            "(10 social-force substeps per tick); `time.process_time` per part, mean over "
            "the ticks.\n\n" + text
        )
        with open(HERE / "RESULTS.md", "a", encoding="utf-8") as fh:
            fh.write(section)


if __name__ == "__main__":
    main()
