"""Measure the paper's three scenarios with and without each remedy (docs/results.md).

For every configuration in the study this runs the three paper scenarios once with
noise off (the deterministic outcome) and over seeds 0..S-1 with sensor noise
(sigma = 0.5 units) and encoder noise (2 % per wheel) on, and prints a Markdown
table. Usage::

    python scripts/remedy_study.py [--seeds 20] [--workers 2] [--only NAME ...]

It takes a few minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

SCENARIOS = ("paper-no-obstacles", "paper-static", "paper-dynamic")
NOISE = {"sensors": {"noise": 0.5}, "robot": {"encoder_noise": 0.02}}


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out.get(k, {}), v) if isinstance(v, dict) else v
    return out


#: Values tried for the remedies that are off by default.
TRIAL = {"oa_hold": 0.5, "closing_window": 0.5, "full_sectors": True}
#: Noise modes: the issue's figure (both) and its two parts.
NOISE_MODES = {
    "both": NOISE,
    "sensor only": {"sensors": {"noise": 0.5}},
    "encoder only": {"robot": {"encoder_noise": 0.02}},
}


def study_configs() -> dict[str, dict[str, Any]]:
    """Configuration overrides of the study, by name, as nested dicts over Config()."""
    from fuzzynav.config import Config, Remedies
    from fuzzynav.io import dump_config, load_config, parse_yaml

    default = parse_yaml(dump_config(Config()))
    literal = parse_yaml(dump_config(load_config("paper-literal")))
    on = default["navigator"]["remedies"]
    off = parse_yaml(dump_config(load_config("paper-literal")))["navigator"]["remedies"]
    configs: dict[str, dict[str, Any]] = {
        "default": default,
        "paper-literal": literal,
        "literal + a_max 8": _merge(literal, {"robot": {"accel_max": 8.0}}),
    }
    for name in Remedies.model_fields:
        if on[name] != off[name]:
            configs[f"default − {name}"] = _merge(
                default, {"navigator": {"remedies": {name: off[name]}}}
            )
            configs[f"literal + {name}"] = _merge(
                literal, {"navigator": {"remedies": {name: on[name]}}}
            )
        elif name in TRIAL:
            configs[f"default + {name} {TRIAL[name]}"] = _merge(
                default, {"navigator": {"remedies": {name: TRIAL[name]}}}
            )
    # the stop's escape (stop_patience ... stop_speed are its parameters, not remedies)
    configs["default, stop not released"] = _merge(
        default, {"navigator": {"remedies": {"stop_patience": 0.0}}}
    )
    configs["default, D_safe 10"] = _merge(default, {"navigator": {"D_safe": 10.0}})
    configs["default, a_max inf"] = _merge(default, {"robot": {"accel_max": float("inf")}})
    return configs


def _one(task: tuple[str, dict[str, Any], str, Any]) -> tuple[str, str, Any, Any]:
    label, cfg_dict, scenario, key = task
    mode, seed = key if key is not None else ("both", None)
    from fuzzynav.io import config_from_dict, load_scenario
    from fuzzynav.simulate import run

    cfg = dict(cfg_dict)
    if seed is not None:
        cfg = _merge(cfg, NOISE_MODES[mode])
    cfg["name"] = label
    traj = run(load_scenario(scenario), config_from_dict(cfg), seed=seed)
    m = traj.metrics()
    outcome = "".join(r["outcome"][0] for r in m["robots"])
    hits = sorted({r["collision"]["with"] for r in m["robots"] if r["collision"]})
    return label, scenario, key, (m["success"], outcome, hits)


def crossing_grid(config_name: str) -> tuple[int, int]:
    """A robot's path crossed at right angles by an obstacle: how many timings are won.

    The robot drives (0, 0) -> (80, 0); a disk of radius 4 sweeps x = 40 back and forth
    at 0.3, 0.5, 0.7 or 0.9 v_max, timed to be at y = 0 when the robot, driving blind,
    would be at x = 40, or 4 units (in the obstacle's travel) earlier or later.
    Returns (avoided, total).
    """
    import numpy as np

    from fuzzynav.io import load_config
    from fuzzynav.scenario import Scenario
    from fuzzynav.simulate import run

    cfg = load_config(config_name)
    me = {"name": "R1", "start": (0, 0), "target": (80, 0)}
    free = run(Scenario(name="free", robots=[me]), cfg)
    t40 = float(free.t[np.argmax(free.pose[:, 0, 0] >= 40.0)])
    won = total = 0
    for speed in (0.3, 0.5, 0.7, 0.9):
        for offset in (-4.0, 0.0, 4.0):
            y0 = speed * cfg.robot.v_max * t40 + offset
            mov = {"name": "M1", "radius": 4, "vertices": [(40, -y0), (40, y0)], "speeds": [speed]}
            s = Scenario(name="cross", robots=[me], moving_obstacles=[mov], time_limit=60)
            won += run(s, cfg).metrics()["success"]
            total += 1
    return won, total


def main() -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", nargs="*", help="configuration labels to run")
    args = ap.parse_args()
    configs = study_configs()
    if args.only:
        configs = {k: v for k, v in configs.items() if k in args.only}
    tasks = [
        (label, cfg, scn, key)
        for label, cfg in configs.items()
        for scn in SCENARIOS
        for key in [None, *(("both", s) for s in range(args.seeds))]
    ]
    tasks += [
        ("default", configs["default"], scn, (mode, s))
        for scn in SCENARIOS
        for mode in ("sensor only", "encoder only")
        for s in range(args.seeds)
    ]
    start = time.perf_counter()
    results: dict[tuple[str, str], dict[Any, Any]] = {}
    with ProcessPoolExecutor(args.workers) as ex:
        for label, scn, seed, res in ex.map(_one, tasks, chunksize=4):
            results.setdefault((label, scn), {})[seed] = res
    wall = time.perf_counter() - start

    short = {
        "paper-no-obstacles": "no obstacles",
        "paper-static": "static",
        "paper-dynamic": "dynamic",
    }
    head = " | ".join(f"{short[s]}: noise off | {short[s]}: noisy seeds ok" for s in SCENARIOS)
    print(f"| configuration | {head} |")
    print("|---" * (1 + 2 * len(SCENARIOS)) + "|")
    for label in configs:
        cells = []
        for scn in SCENARIOS:
            r = results[(label, scn)]
            ok, outcome, hits = r[None]
            clean = (
                "**success**"
                if ok
                else f"fail ({outcome}" + (f"; hit {', '.join(hits)})" if hits else ")")
            )
            n_ok = sum(r[("both", s)][0] for s in range(args.seeds))
            cells += [clean, f"{n_ok}/{args.seeds}"]
        print(f"| {label} | " + " | ".join(cells) + " |")
    print("\nDefault configuration, successes over seeds by noise source:\n")
    print("| noise | " + " | ".join(short[s] for s in SCENARIOS) + " |")
    print("|---" * (1 + len(SCENARIOS)) + "|")
    for mode in NOISE_MODES:
        cells = [
            f"{sum(results[('default', scn)][(mode, s)][0] for s in range(args.seeds))}"
            f"/{args.seeds}"
            for scn in SCENARIOS
        ]
        print(f"| {mode} | " + " | ".join(cells) + " |")
    print("\nA moving obstacle crossing the robot's path at right angles (12 timings):\n")
    for name in ("default", "paper-literal"):
        won, total = crossing_grid(name)
        print(f"- {name}: avoided in {won} of {total}")
    print(
        f"\n{len(tasks)} runs in {wall:.0f} s with {args.workers} workers "
        "(outcome letters per robot R1 R2 R3: a = arrived, c = collided, t = timed out)"
    )


if __name__ == "__main__":
    main()
