"""Cost per decision of fuzzy-plus beside the paper's navigator, measured side by side.

    python benchmarks/plus_cost.py [--repeat 3]

For each scene (the three paper scenarios and three family scenarios on development
seeds) and each controller, the run is repeated and the median of
``controller_seconds / (ticks x robots)`` is printed [us per robot per decision], with the
ratio fuzzy-plus / fuzzy. Both controllers run in the same process, interleaved, so the
ratio holds on a shared machine even where the absolute figures do not. The first run of
each controller (numba's cache load) is not counted.
"""

from __future__ import annotations

import argparse
import statistics

from fuzzynav.families import generate
from fuzzynav.io import load_scenario
from fuzzynav.simulate import run

SCENES = {
    "paper-static": lambda: load_scenario("paper-static"),
    "paper-dynamic": lambda: load_scenario("paper-dynamic"),
    "paper-no-obstacles": lambda: load_scenario("paper-no-obstacles"),
    "circle n=8 (seed 1000)": lambda: generate("circle", 1000, n=8),
    "random d=0.12 (seed 1000)": lambda: generate("random", 1000, n=4, density=0.12),
    "moving m=4 (seed 1000)": lambda: generate("moving", 1000, n=4, m=4),
}
CONTROLLERS = ("fuzzy", "fuzzy-plus")


def per_decision_us(scenario, controller: str) -> float:
    traj = run(scenario, controller=controller)
    ticks = round(traj.t[-1] / traj.config.dt)
    return 1e6 * traj.controller_seconds / (ticks * len(traj.robot_names))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    warm = SCENES["paper-static"]()
    for c in CONTROLLERS:
        run(warm, controller=c)
    print("| scene | fuzzy [us] | fuzzy-plus [us] | ratio |")
    print("|---|---:|---:|---:|")
    for name, make in SCENES.items():
        scenario = make()
        times: dict[str, list[float]] = {c: [] for c in CONTROLLERS}
        for _ in range(a.repeat):
            for c in CONTROLLERS:
                times[c].append(per_decision_us(scenario, c))
        f, p = (statistics.median(times[c]) for c in CONTROLLERS)
        print(f"| {name} | {f:.1f} | {p:.1f} | {p / f:.1f} |")


if __name__ == "__main__":
    main()
