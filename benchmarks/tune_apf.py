"""Tune the APF baseline on training seeds only (never the ``standard`` suite's seeds).

The ``standard`` suite (``src/fuzzynav/data/suites/standard.yaml``) uses seeds 0-29; the
benchmark is meant to be read on scenarios nobody tuned on. This script draws its tasks
from the same seven families and parameter grids but with seeds from 1000 up
(``--seeds``, default 1000-1004), runs APF with each candidate parameter set, and
prints one markdown row per candidate: run success (every robot arrived, no
collision), and per-robot fractions arrived / collided / timed out over all tasks.

The search is a coordinate search around the defaults: each round varies one parameter
over its listed values with the others at the best so far, keeps the best value (run
success, then fewer collisions), and moves on. It is small on purpose: APF has few
parameters, and the point is that the baseline is not left at an arbitrary setting.

Usage::

    python benchmarks/tune_apf.py [--seeds 1000-1004] [--workers 2] [--quick]

``--quick`` uses two seeds and one parameter value per family (a check that it runs).
Nothing is written; the figures go to standard output (docs/benchmark.md quotes them).
"""

from __future__ import annotations

import argparse
import itertools
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, replace
from typing import Any

from fuzzynav.config import Config
from fuzzynav.controllers.baselines import ApfParams, ApfPlanner
from fuzzynav.families import generate
from fuzzynav.simulate import run

#: The standard suite's families and grids (bench/suite.py order does not matter here).
GRIDS: list[tuple[str, dict[str, list[Any]]]] = [
    ("circle", {"n": [4, 8, 12]}),
    ("random", {"n": [4], "density": [0.04, 0.12, 0.2]}),
    ("moving", {"n": [4], "m": [2, 6]}),
    ("random-walk", {"n": [4], "m": [2, 4]}),
    ("polygons", {"n": [4], "k": [3, 6]}),
    ("corridor", {"n": [2, 4, 6]}),
    ("crossing", {"streams": [2, 4], "per_stream": [3]}),
]

#: The values tried for each parameter, in the order the coordinate search visits them.
SEARCH: dict[str, list[float]] = {
    "vortex": [0.0, 0.5, 1.0, 2.0, 4.0],
    "vortex_flip_deg": [10.0, 45.0, 90.0],
    "repulsion_gain": [75.0, 150.0, 300.0, 600.0],
    "influence": [12.0, 18.0, 24.0],
    "turn_gain": [1.0, 2.0, 4.0],
}

#: ``--refine``: one step beyond the first search's edges, around the (new) defaults.
REFINE: dict[str, list[float]] = {
    "repulsion_gain": [37.5],
    "vortex": [0.25, 1.0],
}

#: Seeds the standard suite uses; the script refuses them.
STANDARD_SEEDS = range(30)


def tasks(seeds: list[int], quick: bool) -> list[tuple[str, dict[str, Any], int]]:
    """Every (family, params, seed) of the training set."""
    out = []
    for family, grid in GRIDS:
        keys = list(grid)
        combos = list(itertools.product(*(grid[k] for k in keys)))
        if quick:
            combos = combos[-1:]
        for values in combos:
            for seed in seeds:
                out.append((family, dict(zip(keys, values, strict=True)), seed))
    return out


def _one(job: tuple[str, dict[str, Any], int, dict[str, float]]) -> tuple[int, int, int, int]:
    """(run success, arrived, collided, timed out) of one APF run."""
    family, params, seed, apf = job
    cfg = Config()
    scenario = generate(family, seed, **params)
    traj = run(scenario, cfg, controller=ApfPlanner(cfg, ApfParams(**apf)), log_every=0)
    m = traj.metrics()
    outcomes = [r["outcome"] for r in m["robots"]]
    return (
        int(bool(m["success"])),
        outcomes.count("arrived"),
        outcomes.count("collided"),
        outcomes.count("timed_out"),
    )


def evaluate(
    apf: ApfParams, jobs: list[tuple[str, dict[str, Any], int]], pool: ProcessPoolExecutor
) -> tuple[float, float, float, float]:
    """Run success and per-robot arrived / collided / timed-out fractions over ``jobs``."""
    values = {k: v for k, v in asdict(apf).items()}
    results = list(pool.map(_one, [(f, p, s, values) for f, p, s in jobs]))
    runs = len(results)
    robots = sum(r[1] + r[2] + r[3] for r in results)
    return (
        sum(r[0] for r in results) / runs,
        sum(r[1] for r in results) / robots,
        sum(r[2] for r in results) / robots,
        sum(r[3] for r in results) / robots,
    )


def _seeds(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    seeds = list(range(int(lo), int(hi or lo) + 1))
    if any(s in STANDARD_SEEDS for s in seeds):
        raise SystemExit("tune_apf.py: --seeds: the standard suite's seeds 0-29 are not for tuning")
    return seeds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1000-1004", help="training seeds LO-HI (inclusive)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--refine", action="store_true", help="the defaults and the REFINE values only")
    args = ap.parse_args()
    seeds = _seeds(args.seeds)[: 2 if args.quick else None]
    jobs = tasks(seeds, args.quick)
    print(f"{len(jobs)} training tasks, seeds {seeds[0]}-{seeds[-1]}\n")
    print("| candidate | run success | arrived | collided | timed out | wall [s] |")
    print("|---|---:|---:|---:|---:|---:|")
    best = ApfParams()
    with ProcessPoolExecutor(args.workers) as pool:

        def show(label: str, p: ApfParams) -> tuple[float, float]:
            t0 = time.perf_counter()
            succ, arr, col, out = evaluate(p, jobs, pool)
            wall = time.perf_counter() - t0
            print(f"| {label} | {succ:.3f} | {arr:.3f} | {col:.3f} | {out:.3f} | {wall:.0f} |")
            return succ, -col

        score = {asdict(best).__repr__(): show("defaults", best)}
        for name, values in (REFINE if args.refine else SEARCH).items():
            values = sorted({*values, getattr(best, name)})
            for v in values:
                cand = replace(best, **{name: v})
                key = asdict(cand).__repr__()
                if key not in score:
                    score[key] = show(f"{name} = {v:g}", cand)
            best = max(
                (replace(best, **{name: v}) for v in values),
                key=lambda c: score[asdict(c).__repr__()],
            )
            print(f"| **best {name} = {getattr(best, name):g}** | | | | | |")
    print(f"\nbest: {best}")


if __name__ == "__main__":
    main()
