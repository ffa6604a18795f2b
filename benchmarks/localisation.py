"""Cost of one tick of the pose filter (``fuzzynav.localisation.PoseFilter.update``).

Usage::

    python benchmarks/localisation.py [--repeats 2000]

For N = 1, 3, 10, 100, 1000 robots, times ``update(odom, fix)`` on a tick with a fix
for every robot and on one without (NaN rows), after a warm-up (compiled and cached),
and prints the median per call and per robot [us]. Prints only; nothing is written.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main(argv: list[str] | None = None) -> None:
    from fuzzynav.localisation import PoseFilter

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=2000)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    print("| N | with a fix: us per call / per robot | without: us per call / per robot |")
    print("|---|---|---|")
    for n in (1, 3, 10, 100, 1000):
        f = PoseFilter(n, encoder_noise=0.02, fix_noise=0.5, wheel_base=8.0)
        odom = np.column_stack([rng.uniform(0, 100, (n, 2)), rng.uniform(-3, 3, n)])
        f.reset(odom)
        fix = odom[:, :2] + rng.normal(0, 0.5, (n, 2))
        none = np.full((n, 2), np.nan)
        step = np.array([0.3, 0.1, 0.02])
        cells = []
        for z in (fix, none):
            times = []
            for _ in range(args.repeats):
                odom = odom + step
                t0 = time.perf_counter()
                f.update(odom, z)
                times.append(time.perf_counter() - t0)
            med = float(np.median(times)) * 1e6
            cells.append(f"{med:.1f} / {med / n:.2f}")
        print(f"| {n} | {cells[0]} | {cells[1]} |")


if __name__ == "__main__":
    main()
