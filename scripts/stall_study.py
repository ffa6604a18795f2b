"""Count the runs that end in a permanent stall in cluttered fields of thin posts.

Each field is ``fuzzynav.families.generate("random", seed, n=1, k=POSTS,
radius_min=R_MIN, radius_max=R_MAX)``: one robot, its start and target at least 50
units apart in a 100 x 100 box, and ``POSTS`` static posts of radius
R_MIN..R_MAX units. The seeds (default 1000..1049) are not in the ``standard``
suite (seeds 0..29). Usage::

    python scripts/stall_study.py [--seeds 1000:1050] [--config default]
        [--set stop_patience=0 ...] [--posts 30] [--workers 2] [-v]

``--set FIELD=VALUE`` overrides a leaf field of the configuration (as in
``scripts/tune_grid.py``). It prints the outcome of every failed run (``-v``: of
every run) and a summary: arrived, collided (by kind of body hit), timed out while
stalled, timed out otherwise.

A robot is *stalled* at the end of a run when it timed out and, over the final
``STALL_SECONDS`` of the run, it was in TO mode on every tick, its commanded forward
speed (the mean of the two wheel commands) was 0 or less, a body was within
``stop_distance`` in the front half (|bearing| <= 67.5 deg), and its true position
moved less than ``STALL_MOVE`` units: the ``stop_distance`` remedy held it and
nothing released it.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

#: A stall must last at least this long at the end of the run [s] ...
STALL_SECONDS = 10.0
#: ... with the robot's true position moving less than this [units].
STALL_MOVE = 0.05


def config_with(config: Any, overrides: dict[str, Any]) -> Any:
    """``config`` with leaf fields replaced, wherever they live in the nested model."""
    from fuzzynav.config import Config

    data = config.model_dump()

    def put(d: dict[str, Any], key: str, value: Any) -> bool:
        if key in d and not isinstance(d[key], dict):
            d[key] = value
            return True
        return any(put(v, key, value) for v in d.values() if isinstance(v, dict))

    for key, value in overrides.items():
        if not put(data, key, value):
            raise SystemExit(f"unknown parameter {key!r}")
    return Config.model_validate(data)


def field(seed: int, posts: int, r_min: float, r_max: float, time_factor: float = 1.0) -> Any:
    """One field of thin posts with one robot (a validated Scenario), its time limit
    multiplied by ``time_factor``."""
    from fuzzynav.families import generate

    s = generate("random", seed=seed, n=1, k=posts, radius_min=r_min, radius_max=r_max)
    return s.model_copy(update={"time_limit": s.time_limit * time_factor})


def classify(traj: Any) -> dict[str, Any]:
    """Outcome of the run's only robot, with the stall test of the module docstring."""
    from fuzzynav.controllers.paper import _FRONT
    from fuzzynav.sensors import SENSOR_BEARINGS_DEG
    from fuzzynav.trajectory import TO

    # outcomes from the events: with --time-factor > 1 metrics() would call a late
    # arrival a time-out (it judges against metrics.time_limit_for)
    for e in traj.events:
        if e.kind == "collision":
            return {"outcome": "collided", "hit": e.other_kind, "time": e.time}
        if e.kind == "arrived":
            return {"outcome": "arrived", "time": e.time}
    out: dict[str, Any] = {}
    rows = round(STALL_SECONDS / traj.dt)
    tail = slice(-rows, None)
    front = traj.readings[tail, 0][:, np.abs(SENSOR_BEARINGS_DEG) <= _FRONT].min(axis=1)
    forward = traj.command[tail, 0].mean(axis=1)
    xy = traj.pose[tail, 0, :2]
    moved = float(np.hypot(*(xy - xy[0]).T).max())
    stop = traj.config.navigator.remedies.stop_distance
    stalled = (
        bool((traj.branch[tail, 0] == TO).all())
        and bool((forward <= 0).all())
        and bool((front < stop).all())
        and moved < STALL_MOVE
    )
    out["outcome"] = "stalled" if stalled else "timed_out"
    out["front"] = float(front[-1])
    if stalled:  # when the hold began: the last tick the robot was still moving
        step = np.hypot(*np.diff(traj.pose[:, 0, :2], axis=0).T)
        moving = np.flatnonzero(step > 1e-6)
        out["since"] = float(traj.t[moving[-1] + 1]) if moving.size else 0.0
    return out


def _one(task: tuple[Any, ...]) -> tuple[int, dict[str, Any]]:
    from fuzzynav.io import load_config
    from fuzzynav.simulate import run

    seed, config, overrides, posts, r_min, r_max, time_factor = task
    cfg = load_config(config)
    if overrides:
        cfg = config_with(cfg, overrides)
    traj = run(field(seed, posts, r_min, r_max, time_factor), cfg, seed=seed)
    return seed, classify(traj)


def _value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1000:1050", help="START:STOP (stop excluded)")
    ap.add_argument("--config", default="default")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    ap.add_argument("--posts", type=int, default=30, help="posts per field")
    ap.add_argument("--radius-min", type=float, default=0.5, help="[units]")
    ap.add_argument("--radius-max", type=float, default=1.5, help="[units]")
    ap.add_argument(
        "--time-factor",
        type=float,
        default=3.0,
        help="multiply each field's time limit (metrics.time_limit_for) by this, so "
        "that a robot held for good is told apart from one that is merely slow",
    )
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args()
    start, stop = (int(x) for x in args.seeds.split(":"))
    overrides = dict((k, _value(v)) for k, v in (s.split("=", 1) for s in args.set))
    tasks = [
        (
            seed,
            args.config,
            overrides,
            args.posts,
            args.radius_min,
            args.radius_max,
            args.time_factor,
        )
        for seed in range(start, stop)
    ]
    with ProcessPoolExecutor(args.workers) as ex:
        results = dict(ex.map(_one, tasks))
    counts: Counter[str] = Counter()
    for seed in sorted(results):
        r = results[seed]
        key = r["outcome"] + (f" ({r['hit']})" if "hit" in r else "")
        counts[key] += 1
        if args.verbose or r["outcome"] != "arrived":
            print(seed, json.dumps(r))
    n = len(results)
    failed = n - counts["arrived"]
    print(f"config {args.config} {json.dumps(overrides)}; {n} fields of {args.posts} posts "
          f"r {args.radius_min}..{args.radius_max}, seeds {start}..{stop - 1}, "
          f"time limit x {args.time_factor}")  # fmt: skip
    print(f"failed {failed} of {n}: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))


if __name__ == "__main__":
    main()
