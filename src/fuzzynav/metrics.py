"""Per-robot outcomes and metrics of a run (SPEC §10): pure functions of a Trajectory."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from fuzzynav.trajectory import OA, OA_SPECIAL

if TYPE_CHECKING:
    from fuzzynav.trajectory import Trajectory


#: A robot times out if it has not arrived within ``TIMEOUT_FACTOR`` times its
#: straight-line time at full speed, and never before ``TIMEOUT_FLOOR`` seconds.
TIMEOUT_FACTOR = 3.0
TIMEOUT_FLOOR = 30.0  # [s]


def time_limit_for(straight_line: np.ndarray | float, v_max: float) -> np.ndarray:
    """Per-robot time limit [s] for straight-line distances [units] at top speed ``v_max``.

    ``max(TIMEOUT_FLOOR, TIMEOUT_FACTOR * straight_line / v_max)``; scenario generators set
    a scenario's ``time_limit`` to the largest of its robots' limits.
    """
    d = np.asarray(straight_line, dtype=float)
    return np.maximum(TIMEOUT_FLOOR, TIMEOUT_FACTOR * d / v_max)


def path_lengths(traj: Trajectory) -> np.ndarray:
    """Length of each robot's true path [units], shape (N,)."""
    steps = np.diff(traj.pose[:, :, :2], axis=0)
    return np.hypot(steps[..., 0], steps[..., 1]).sum(axis=0)


def _finite_or_none(x: float) -> float | None:
    """JSON has no infinity: a robot alone in an empty world has no clearance (None)."""
    return float(x) if np.isfinite(x) else None


def summarize(traj: Trajectory) -> dict[str, Any]:
    """Outcome and metrics of every robot, and of the run.

    Per robot: ``outcome`` (``arrived`` / ``collided`` / ``timed_out``),
    ``time_to_goal`` [s] (None unless arrived), ``collision`` (time and body hit,
    or None), ``path_length`` [units], ``straight_line`` [units], ``path_ratio``
    (path length / straight-line distance), ``min_clearance`` [units] (true
    surface distance to any other body over the run; negative = overlap),
    ``oa_fraction`` (fraction of the robot's active ticks spent in OA or
    OA+special), ``special_fraction``, ``max_odometry_error`` [units].
    The run is ``success`` when every robot arrived with no collision.
    """
    arrivals = {e.robot: e for e in traj.events if e.kind == "arrived"}
    collisions: dict[str, Any] = {}
    for e in traj.events:
        if e.kind == "collision":
            collisions.setdefault(e.robot, e)
    lengths = path_lengths(traj)
    robots = []
    for i, spec in enumerate(traj.scenario.robots):
        name = spec.name
        straight = math.dist(spec.start, spec.target)
        col = collisions.get(name)
        arr = arrivals.get(name)
        if col is not None:
            outcome = "collided"
        elif arr is not None:
            outcome = "arrived"
        else:
            outcome = "timed_out"
        active_rows = traj.branch[:-1, i] <= OA_SPECIAL if traj.t.size > 1 else np.zeros(0, bool)
        n_active = int(active_rows.sum())
        in_oa = np.isin(traj.branch[:-1, i], (OA, OA_SPECIAL))
        in_special = traj.branch[:-1, i] == OA_SPECIAL
        odo_err = np.hypot(*(traj.pose[:, i, :2] - traj.odom[:, i, :2]).T)
        robots.append(
            {
                "name": name,
                "outcome": outcome,
                "time_to_goal": arr.time if (arr is not None and col is None) else None,
                "collision": None
                if col is None
                else {"time": col.time, "with": col.other, "kind": col.other_kind},
                "path_length": float(lengths[i]),
                "straight_line": straight,
                "path_ratio": float(lengths[i] / straight) if straight > 0 else None,
                "min_clearance": _finite_or_none(traj.clearance[:, i].min()),
                "oa_fraction": float(in_oa.sum() / n_active) if n_active else 0.0,
                "special_fraction": float(in_special.sum() / n_active) if n_active else 0.0,
                "max_odometry_error": float(odo_err.max()),
            }
        )
    return {
        "scenario": traj.scenario.name,
        "config": traj.config.name,
        "seed": traj.seed,
        "duration": float(traj.t[-1]),
        "success": all(r["outcome"] == "arrived" for r in robots),
        "robots": robots,
    }
