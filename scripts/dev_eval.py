"""Evaluate fuzzy-plus variants on a suite's tasks, for development (not for reporting).

Runs the tasks of a suite (default ``dev``: seeds 1000-1009, which ``standard`` does not
use) for one planner, or for ``fuzzy-plus`` with overridden :class:`PlusParams`, on a
process pool, and prints run success and per-robot outcomes by family.

    python scripts/dev_eval.py --planner fuzzy-plus --workers 2
    python scripts/dev_eval.py --params '{"manners": false}' --families corridor,circle

The numbers here steer development; ``fuzzynav bench --suite standard`` reports.
"""

from __future__ import annotations

import argparse
import json
import time
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor


def _one(args: tuple[str, str, int, str, str, str]) -> tuple[str, str, int, list[str], float]:
    family, params, seed, planner, plus_params, config_name = args
    from fuzzynav.families import generate
    from fuzzynav.io import load_config
    from fuzzynav.metrics import summarize
    from fuzzynav.simulate import run

    cfg = load_config(config_name)
    controller: object = planner
    if plus_params:
        from fuzzynav.controllers.plus import PlusNavigator, PlusParams

        controller = PlusNavigator.builtin(cfg, PlusParams(**json.loads(plus_params)))
    scenario = generate(family, seed, **json.loads(params))
    t0 = time.perf_counter()
    traj = run(scenario, cfg, seed=seed, controller=controller)  # type: ignore[arg-type]
    outcomes = [
        r["outcome"] + (f":{r['collision']['kind']}" if r["collision"] else "")
        for r in summarize(traj)["robots"]
    ]
    return family, params, seed, outcomes, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="dev")
    ap.add_argument("--planner", default="fuzzy-plus")
    ap.add_argument("--params", default="", help="JSON of PlusParams overrides")
    ap.add_argument("--config", default="default")
    ap.add_argument("--families", default="", help="comma-separated subset")
    ap.add_argument("--seeds", type=int, default=0, help="use only the first N seeds")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--show-failures", action="store_true")
    a = ap.parse_args()

    from fuzzynav.bench.suite import expand, load_suite

    suite = load_suite(a.suite)
    wanted = set(a.families.split(",")) if a.families else None
    jobs = []
    for task in expand(suite, planners=[suite.spec.planners[0]]):
        if wanted and task.family not in wanted:
            continue
        jobs.append((task.family, task.params, task.seed, a.planner, a.params, a.config))
    if a.seeds:
        seeds = sorted({j[2] for j in jobs})[: a.seeds]
        jobs = [j for j in jobs if j[2] in seeds]
    t0 = time.perf_counter()
    by_family: dict[str, list[list[str]]] = defaultdict(list)
    failures = []
    with ProcessPoolExecutor(a.workers) as pool:
        for family, params, seed, outcomes, _ in pool.map(_one, jobs, chunksize=1):
            by_family[family].append(outcomes)
            if any(not o.startswith("arrived") for o in outcomes):
                failures.append((family, params, seed, outcomes))
    runs_all = robots_all = ok_all = rob_ok_all = 0
    print(f"{'family':12} {'runs':>5} {'success':>8} {'robot ok':>9} {'coll':>6} {'timeout':>8}")
    for family, runs in by_family.items():
        flat = [o for r in runs for o in r]
        ok = sum(all(o.startswith("arrived") for o in r) for r in runs)
        coll = sum(o.startswith("collided") for o in flat)
        tout = sum(o.startswith("timed_out") for o in flat)
        rob_ok = sum(o.startswith("arrived") for o in flat)
        print(
            f"{family:12} {len(runs):5d} {ok / len(runs):8.2f} {rob_ok / len(flat):9.2f} "
            f"{coll / len(flat):6.2f} {tout / len(flat):8.2f}"
        )
        runs_all += len(runs)
        ok_all += ok
        robots_all += len(flat)
        rob_ok_all += rob_ok
    print(f"{'all':12} {runs_all:5d} {ok_all / runs_all:8.2f} {rob_ok_all / robots_all:9.2f}")
    print(f"({time.perf_counter() - t0:.0f} s)")
    if a.show_failures:
        for f in failures:
            print(*f)


if __name__ == "__main__":
    main()
