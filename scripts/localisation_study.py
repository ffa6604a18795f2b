"""Odometry against the pose filter on the paper's three scenarios, with a position fix.

Each run uses the configuration ``noisy-fix`` (sensor noise 0.5 units, encoder noise
2 % per wheel, a position fix every 1 s with std 0.5 units per axis) and the paper's
controller, which drives on odometry and ignores the fix: the runs are exactly those of
``noisy``. Beside it, a :class:`fuzzynav.localisation.PoseFilter` is fed what the
controller observes (odometry and fix), and its estimate is compared with the true pose
of the axle centre P_W. Usage::

    python scripts/localisation_study.py [--seeds 0:20] [--config noisy-fix]

For every robot it takes the position error [units] of the odometry and of the filter
at the robot's end (the first tick after it arrived or collided, where it then stays,
or the last tick the controller saw, 0.1 s before the time limit), and
the RMS error over the ticks it was active; it prints, per scenario, the median, mean
and maximum over robots and seeds, and how many robots end within the goal tolerance
(1 unit) by each estimate.
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

SCENARIOS = ("paper-static", "paper-dynamic", "paper-no-obstacles")


class FilterBeside:
    """The paper's controller, with a PoseFilter fed the same observations."""

    def __init__(self, config: Any) -> None:
        from fuzzynav.controllers.base import make_controller

        self.config = config
        self.inner = make_controller("fuzzy", config)

    def reset(self, n_robots: int) -> None:
        from fuzzynav.localisation import PoseFilter

        self.inner.reset(n_robots)
        self.filter = PoseFilter.from_config(n_robots, self.config)
        self.est: list[np.ndarray] = []
        self.active: list[np.ndarray] = []

    def step(self, obs: Any) -> Any:
        if not self.est:
            self.filter.reset(obs.odom)
        self.est.append(self.filter.update(obs.odom, obs.fix))
        self.active.append(obs.active.copy())
        return self.inner.step(obs)


def one_run(scenario: str, config: Any, seed: int) -> dict[str, np.ndarray]:
    """Per-robot errors of one run [units]: end and RMS, of odometry and filter."""
    from fuzzynav.io import load_scenario
    from fuzzynav.simulate import run

    ctrl = FilterBeside(config)
    traj = run(load_scenario(scenario), config, seed=seed, controller=ctrl)
    est, active = np.array(ctrl.est), np.array(ctrl.active)  # (T, N, 3), (T, N)
    t = len(est)
    truth = traj.pose[:t, :, :2]  # row k of the log is tick k
    err_odom = np.hypot(*(truth - traj.odom[:t, :, :2]).transpose(2, 0, 1))
    err_filter = np.hypot(*(truth - est[..., :2]).transpose(2, 0, 1))
    # the robot's end: the first tick it is inactive (it stays there), else the last tick
    end = np.minimum(t - np.argmax(active[::-1], axis=0), t - 1)
    robots = np.arange(est.shape[1])
    n_active = np.maximum(active.sum(axis=0), 1)
    return {
        "odom_end": err_odom[end, robots],
        "filter_end": err_filter[end, robots],
        "odom_rms": np.sqrt((err_odom**2 * active).sum(axis=0) / n_active),
        "filter_rms": np.sqrt((err_filter**2 * active).sum(axis=0) / n_active),
    }


def main(argv: list[str] | None = None) -> None:
    from fuzzynav.io import load_config

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", default="0:20", help="START:STOP (default: %(default)s)")
    parser.add_argument("--config", default="noisy-fix", help="(default: %(default)s)")
    args = parser.parse_args(argv)
    start, stop = (int(s) for s in args.seeds.split(":"))
    config = load_config(args.config)
    tol = config.navigator.goal_tolerance
    print(
        f"config {args.config}, seeds {start}..{stop - 1}; position error of P_W [units] at "
        "each robot's end (arrival, collision or the run's last tick) and RMS while active"
    )
    print(
        "| scenario | robots | odometry at end: median / mean / max | filter at end: "
        f"median / mean / max | within {tol:g} unit at end: odometry / filter "
        "| RMS while active: odometry / filter (mean) |"
    )
    print("|---|---|---|---|---|---|")
    for scenario in SCENARIOS:
        runs = [one_run(scenario, config, seed) for seed in range(start, stop)]
        r = {k: np.concatenate([x[k] for x in runs]) for k in runs[0]}
        o, f = r["odom_end"], r["filter_end"]
        print(
            f"| {scenario} | {o.size} | {np.median(o):.2f} / {o.mean():.2f} / {o.max():.2f} "
            f"| {np.median(f):.3f} / {f.mean():.3f} / {f.max():.3f} "
            f"| {int((o <= tol).sum())} / {int((f <= tol).sum())} "
            f"| {r['odom_rms'].mean():.2f} / {r['filter_rms'].mean():.3f} |"
        )


if __name__ == "__main__":
    main()
