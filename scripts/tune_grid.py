"""Run a grid of parameter settings over the tuning scenarios (noise off).

This is how the default configuration was chosen and how its fragility was measured
(docs/deviations.md §4). Each setting is a set of overrides of the defaults, named
by leaf field (``D_safe``, ``output_gain``, ``accel_max``, ...). Usage::

    python scripts/tune_grid.py '{"output_gain": [1.15, 1.2, 1.25], "D_safe": [9, 10, 11]}'

It prints one line per setting: a 0/1 string over the tuning scenarios (in the order
of ``TUNING`` below), then the setting, best first; and per scenario the number of
settings that succeed.
"""

from __future__ import annotations

import itertools
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from fuzzynav.config import Config

#: The tuning scenarios: the three paper experiments and small encounters.
TUNING: dict[str, dict[str, Any] | str] = {
    "cross-12": {"robots": [["R1", (0, 40), (80, 40)], ["R2", (40, -12), (40, 80)]]},
    "cross-6": {"robots": [["R1", (0, 40), (80, 40)], ["R2", (40, -6), (40, 80)]]},
    "cross+6": {"robots": [["R1", (0, 40), (80, 40)], ["R2", (40, 6), (40, 80)]]},
    "cross+12": {"robots": [["R1", (0, 40), (80, 40)], ["R2", (40, 12), (40, 80)]]},
    "paper-no-obstacles": "paper-no-obstacles",
    "paper-static": "paper-static",
    "paper-dynamic": "paper-dynamic",
    "head-on": {"robots": [["R1", (0, 0), (80, 0)], ["R2", (80, 0), (0, 0)]]},
    "four-way": {
        "robots": [
            ["R1", (0, 40), (80, 40)],
            ["R2", (40, 0), (40, 80)],
            ["R3", (80, 40), (0, 40)],
            ["R4", (40, 80), (40, 0)],
        ]
    },
    "moving-cross": {
        "robots": [["R1", (0, 0), (80, 0)]],
        "moving": [("M1", 4, [(40, -30), (40, 30)], [0.5])],
    },
}


def _scenario(name: str, spec: dict[str, Any] | str) -> Any:
    from fuzzynav.io import load_scenario
    from fuzzynav.scenario import Scenario

    if isinstance(spec, str):
        return load_scenario(spec)
    robots = [{"name": n, "start": s, "target": t} for n, s, t in spec["robots"]]
    moving = [
        {"name": n, "radius": r, "vertices": v, "speeds": sp}
        for n, r, v, sp in spec.get("moving", [])
    ]
    return Scenario(name=name, robots=robots, moving_obstacles=moving, time_limit=150)


def config_with(overrides: dict[str, Any]) -> Config:
    """Config() with leaf fields replaced, wherever they live in the nested model."""
    data = Config().model_dump()

    def put(d: dict[str, Any], key: str, value: Any) -> bool:
        if key in d and not isinstance(d[key], dict):
            d[key] = value
            return True
        return any(put(v, key, value) for v in d.values() if isinstance(v, dict))

    for key, value in overrides.items():
        if not put(data, key, value):
            raise SystemExit(f"unknown parameter {key!r}")
    return Config.model_validate(data)


def _one(task: tuple[str, str]) -> tuple[str, str, bool]:
    from fuzzynav.simulate import run

    setting, name = task
    traj = run(_scenario(name, TUNING[name]), config_with(json.loads(setting)))
    return setting, name, bool(traj.metrics()["success"])


def main() -> None:
    grid = json.loads(sys.argv[1]) if len(sys.argv) > 1 else {}
    settings = [
        json.dumps(dict(zip(grid, v, strict=True))) for v in itertools.product(*grid.values())
    ]
    tasks = [(s, name) for s in settings for name in TUNING]
    results: dict[str, dict[str, bool]] = {}
    with ProcessPoolExecutor(2) as ex:
        for setting, name, ok in ex.map(_one, tasks, chunksize=2):
            results.setdefault(setting, {})[name] = ok
    rows = sorted(
        (
            (sum(r.values()), "".join("1" if r[n] else "0" for n in TUNING), s)
            for s, r in results.items()
        ),
        reverse=True,
    )
    print("scenarios: " + " ".join(TUNING))
    for _, bits, setting in rows:
        print(bits, setting)
    print()
    for name in TUNING:
        print(f"{name}: {sum(r[name] for r in results.values())} of {len(results)} settings")


if __name__ == "__main__":
    main()
