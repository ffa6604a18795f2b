"""Per-robot outcomes and metrics of a run: pure functions of a Trajectory.

:func:`summarize` gives the outcomes of SPEC §10 (what ``fuzzynav run`` prints and
``metrics.json`` holds). :func:`robot_metrics` and :func:`run_metrics` give the
benchmark metrics of issue 4 (success, collisions by kind, timeout, SPL, extra time,
danger fraction, smoothness, decision time), whose names and SQLite types are
:data:`ROBOT_METRICS` and :data:`RUN_METRICS`; ``docs/metrics.md`` defines each one.

Rows and ticks: a log need not hold every tick (``simulate.run(..., log_every=k)``), so
every function here finds rows by their time ``traj.t`` (:func:`row_ticks`), never by
assuming that row ``j`` is tick ``j``. Outcomes, times, time limits and decision counts come
from the events and are exact at every log level; what is computed from logged rows
(path length, clearance, danger fraction, smoothness, OA fractions) is exact for a full
log and an approximation of a subsampled one (``docs/metrics.md`` says which way each
one errs). No plotting, no file I/O.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzynav import fpmath as fm
from fuzzynav.kinematics import body_velocity
from fuzzynav.record import OA, OA_SPECIAL

if TYPE_CHECKING:
    from fuzzynav.trajectory import Event, Trajectory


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


def row_ticks(traj: Trajectory) -> NDArray[np.int64]:
    """Tick index of each logged row, (T,) increasing: row ``j`` holds tick ``t[j] / dt``.

    ``0, 1, 2, ...`` for a full log; ``0, k, 2k, ..., last`` for ``log_every = k``;
    ``0, last`` for an outcomes-only log.
    """
    return np.rint(np.asarray(traj.t, dtype=float) / traj.dt).astype(np.int64)


def _tick_of(time: float, dt: float) -> int:
    """Tick index of an event time [s] (events happen on ticks: ``time = k dt``)."""
    return round(time / dt)


def _stop_ticks(traj: Trajectory, ticks: NDArray[np.int64]) -> list[int]:
    """Each robot's last tick + 1 of activity: its first arrival or collision tick, else
    the last tick of the run (a robot is active at ticks ``0 .. stop - 1``)."""
    last = int(ticks[-1])
    first = _first_events(traj)
    out = []
    for name in traj.robot_names:
        e = first.get(name)
        out.append(min(_tick_of(e.time, traj.dt), last) if e is not None else last)
    return out


def _tick_weights(ticks: NDArray[np.int64], stop: int) -> NDArray[np.int64]:
    """How many of the ticks ``0 .. stop - 1`` each row stands for, (T,).

    Row ``j`` stands for ticks ``ticks[j] .. ticks[j + 1] - 1`` (those it was logged at
    or after, before the next row), cut at ``stop``; rows at or after ``stop`` get 0.
    The weights sum to ``stop``.
    """
    nxt = np.minimum(np.append(ticks[1:], ticks[-1]), stop)
    return np.maximum(nxt - ticks, 0)


def path_lengths(traj: Trajectory) -> np.ndarray:
    """Length of each robot's true path [units], shape (N,).

    The sum of the straight chords between logged poses: exact for a full log (the
    robots' per-tick motion is short), a lower bound for a subsampled one.
    """
    steps = np.diff(traj.pose[:, :, :2], axis=0)
    return fm.np_hypot(steps[..., 0], steps[..., 1]).sum(axis=0)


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
    OA+special; in a subsampled log each row counts for the ticks up to the next row),
    ``special_fraction``, ``max_odometry_error`` [units].
    The run is ``success`` when every robot arrived with no collision.
    """
    arrivals = {e.robot: e for e in traj.events if e.kind == "arrived"}
    collisions: dict[str, Any] = {}
    for e in traj.events:
        if e.kind == "collision":
            collisions.setdefault(e.robot, e)
    lengths = path_lengths(traj)
    ticks = row_ticks(traj)
    stops = _stop_ticks(traj, ticks)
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
        # each row but the final state counts for the active ticks it stands for
        weight = _tick_weights(ticks, stops[i])[:-1]
        branch = traj.branch[:-1, i]
        n_active = int(weight[branch <= OA_SPECIAL].sum())
        n_oa = int(weight[np.isin(branch, (OA, OA_SPECIAL))].sum())
        n_special = int(weight[branch == OA_SPECIAL].sum())
        odo_err = fm.np_hypot(*(traj.pose[:, i, :2] - traj.odom[:, i, :2]).T)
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
                "oa_fraction": n_oa / n_active if n_active else 0.0,
                "special_fraction": n_special / n_active if n_active else 0.0,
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


# --------------------------------------------------------------------------- benchmark metrics
#
# docs/metrics.md spells out every definition below, with its units and edge cases.

#: Danger distance [units]: a robot is "in danger" while its clearance (surface distance to
#: the nearest other body) is below this. One fixed number for every planner and
#: configuration (not ``navigator.D_safe``, which is a parameter of the fuzzy method):
#: 5 units = 1.25 robot radii, 1.25 s of travel at v_max = 4 units/s.
DANGER_DISTANCE = 5.0  # [units]

#: The body kinds of :attr:`~fuzzynav.trajectory.Event.other_kind`, mapped to the three
#: collision classes of the benchmark: walls and polygons are static bodies, pedestrians
#: moving ones.
COLLISION_CLASSES: dict[str, str] = {
    "robot": "robot",
    "static": "static",
    "wall": "static",
    "polygon": "static",
    "moving": "moving",
    "pedestrian": "moving",
}

#: Metrics of one robot of one run: name -> SQLite column type, in column order.
ROBOT_METRICS: dict[str, str] = {
    "success": "INTEGER",
    "collision": "INTEGER",
    "collision_robot": "INTEGER",
    "collision_static": "INTEGER",
    "collision_moving": "INTEGER",
    "collision_with": "TEXT",
    "collision_time": "REAL",
    "timeout": "INTEGER",
    "time_limit": "REAL",
    "time_to_goal": "REAL",
    "straight_line": "REAL",
    "shortest_path": "REAL",
    "straight_time": "REAL",
    "extra_time": "REAL",
    "path_length": "REAL",
    "path_ratio": "REAL",
    "spl": "REAL",
    "min_clearance": "REAL",
    "danger_fraction": "REAL",
    "mean_abs_accel": "REAL",
    "mean_abs_angular_accel": "REAL",
    "decision_time_us": "REAL",
}

#: Metrics of a whole run: name -> SQLite column type, in column order.
RUN_METRICS: dict[str, str] = {
    "n_robots": "INTEGER",
    "success": "INTEGER",
    "success_rate": "REAL",
    "collision_rate": "REAL",
    "collision_robot_rate": "REAL",
    "collision_static_rate": "REAL",
    "collision_moving_rate": "REAL",
    "timeout_rate": "REAL",
    "mean_time_to_goal": "REAL",
    "mean_spl": "REAL",
    "min_clearance": "REAL",
    "danger_fraction": "REAL",
    "decision_time_us": "REAL",
    "sim_time": "REAL",
    "ticks": "INTEGER",
}

#: A metric value as stored in SQLite (None = NULL = undefined).
MetricValue = float | int | str | None


def _first_events(traj: Trajectory) -> dict[str, Event]:
    """Each robot's first arrival or collision: a robot stops at the first of them."""
    first: dict[str, Event] = {}
    for e in traj.events:
        if e.kind in ("arrived", "collision") and e.robot not in first:
            first[e.robot] = e
    return first


def decisions_made(traj: Trajectory) -> int:
    """Number of robot-decisions in a run: the sum over robots of their active ticks.

    A robot that arrived or collided at tick ``k`` (time ``k dt``) was active (its
    controller output was applied) at ticks ``0 .. k - 1``; any other robot at every tick
    but the last, which is the final state and has no decision. Counted from the events
    and the final time, so exact whatever the log level.
    """
    return sum(_stop_ticks(traj, row_ticks(traj)))


def decision_time_us(traj: Trajectory) -> float | None:
    """Controller wall time per robot-decision [microseconds]; None if not measured.

    ``traj.controller_seconds / decisions_made(traj) * 1e6``: the controller decides for
    all robots at once, so every robot of a run gets this same value. A measurement on
    this machine, not part of the deterministic log (a run loaded from disk has none).
    """
    n = decisions_made(traj)
    seconds = traj.controller_seconds
    if n == 0 or not math.isfinite(seconds):
        return None
    return float(seconds / n * 1e6)


def smoothness(
    wheels: np.ndarray, wheel_base: float, dt: float, ticks: ArrayLike | None = None
) -> tuple[float | None, float | None]:
    """Mean ``|dv/dt|`` and mean ``|d omega/dt|`` of the body velocity given by wheel speeds.

    Parameters
    ----------
    wheels : (K, 2) wheel speeds [v_L, v_R, units/s], row ``j`` applied over the tick
        ``ticks[j]``
    wheel_base : wheel separation L [units]
    dt : tick [s]
    ticks : (K,) increasing tick indices of the rows; default ``0, 1, ..., K - 1``
        (consecutive ticks, a full log)

    Returns
    -------
    mean_abs_accel : time-weighted mean over the K - 1 intervals between rows of
        ``|v_{j+1} - v_j| / ((ticks[j+1] - ticks[j]) dt)`` [units/s^2], v = (v_L + v_R) / 2,
        that is ``sum |v_{j+1} - v_j| / ((ticks[-1] - ticks[0]) dt)``; None when K < 2.
        For rows k ticks apart it is a lower bound of the per-tick value (changes that
        cancel within an interval are not seen).
    mean_abs_angular_accel : the same for omega = (v_R - v_L) / L [rad/s^2]

    Examples
    --------
    >>> smoothness(np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 1.0]]), 8.0, 0.1)
    (5.0, 0.0)
    >>> smoothness(np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 1.0]]), 8.0, 0.1, ticks=[0, 5, 8])
    (1.25, 0.0)
    """
    if wheels.shape[0] < 2:
        return None, None
    if ticks is None:
        steps = np.ones(wheels.shape[0] - 1, dtype=np.int64)
    else:
        steps = np.diff(np.asarray(ticks, dtype=np.int64))
        if steps.shape != (wheels.shape[0] - 1,) or np.any(steps <= 0):
            raise ValueError("ticks must be K increasing tick indices, one per row of wheels")
    v, omega = body_velocity(wheels, wheel_base)
    # the rate of each interval, weighted by its length (all weights 1 for a full log)
    accel = np.abs(np.diff(v)) / (steps * dt)
    angular = np.abs(np.diff(omega)) / (steps * dt)
    span = steps.sum()
    return float((accel * steps).sum() / span), float((angular * steps).sum() / span)


def robot_metrics(traj: Trajectory) -> list[dict[str, MetricValue]]:
    """Benchmark metrics of every robot of a run; ``docs/metrics.md`` defines each.

    Each robot is judged in its own window: up to its first arrival or collision, or,
    if neither happened by then, up to its deadline ``min(time_limit_for(straight_line,
    v_max), end of the run)``; events after the deadline do not count. Exactly one of
    ``success``, ``collision`` and ``timeout`` is 1. Lengths in units, times in seconds,
    positions in the world frame. Rows are found by their time, so a subsampled log
    (``log_every > 1``) gives the same outcomes and times, and approximations of the
    metrics computed from rows (``docs/metrics.md``).

    Parameters
    ----------
    traj : the run

    Returns
    -------
    list of dict
        One dict per robot, in scenario order: ``"robot"`` (its name) and the keys of
        :data:`ROBOT_METRICS`, as plain Python numbers; None where a metric is undefined
        (e.g. ``time_to_goal`` of a robot that did not succeed).
    """
    dt = traj.dt
    ticks = row_ticks(traj)
    last = int(ticks[-1])
    n_rows = ticks.size
    v_max = traj.config.robot.v_max
    tolerance = traj.config.navigator.goal_tolerance
    wheel_base = traj.config.robot.wheel_base
    first = _first_events(traj)
    per_decision = decision_time_us(traj)
    out: list[dict[str, MetricValue]] = []
    for i, spec in enumerate(traj.scenario.robots):
        straight = math.dist(spec.start, spec.target)
        shortest = max(straight - tolerance, 0.0)  # the shortest path that arrives
        limit = float(time_limit_for(straight, v_max))
        event = first.get(spec.name)
        if event is not None and event.time > limit + 1e-9:
            event = None  # it came after the robot's deadline: the robot timed out first
        # the robot's window is ticks 0 .. end (end: its stop, or its deadline)
        if event is not None:
            end = min(_tick_of(event.time, dt), last)
        else:
            end = min(math.floor(limit / dt + 1e-9), last)
        n_upto = int(np.searchsorted(ticks, end, side="right"))  # rows at ticks <= end
        n_before = int(np.searchsorted(ticks, end, side="left"))  # rows at ticks < end
        # a stopped robot does not move again, so the first row at or after its stop
        # holds its pose at the stop; a timed-out robot's path ends at its last row
        path_end = min(n_before, n_rows - 1) if event is not None else n_upto - 1
        arrived = event is not None and event.kind == "arrived"
        collided = event is not None and event.kind == "collision"
        # (`event is not None` again: mypy does not narrow `event` through `collided`)
        kind = (
            COLLISION_CLASSES.get(event.other_kind, "static")
            if collided and event is not None
            else ""
        )

        steps = np.diff(traj.pose[: path_end + 1, i, :2], axis=0)
        path = float(fm.np_hypot(steps[:, 0], steps[:, 1]).sum())
        min_clear = float(traj.clearance[:n_upto, i].min())
        # the active ticks 0 .. end - 1, each row standing for the ticks up to the next
        weight = _tick_weights(ticks, end)
        danger_ticks = int(weight[traj.clearance[:, i] < DANGER_DISTANCE].sum())
        accel, angular = smoothness(
            traj.wheels[:n_before, i], wheel_base, dt, ticks=ticks[:n_before]
        )
        time_to_goal = float(event.time) if arrived and event is not None else None
        straight_time = shortest / v_max
        if arrived:
            spl = shortest / max(path, shortest) if max(path, shortest) > 0 else 1.0
        else:
            spl = 0.0
        out.append(
            {
                "robot": spec.name,
                "success": int(arrived),
                "collision": int(collided),
                "collision_robot": int(kind == "robot"),
                "collision_static": int(kind == "static"),
                "collision_moving": int(kind == "moving"),
                "collision_with": event.other if collided and event is not None else None,
                "collision_time": float(event.time) if collided and event is not None else None,
                "timeout": int(event is None),
                "time_limit": limit,
                "time_to_goal": time_to_goal,
                "straight_line": straight,
                "shortest_path": shortest,
                "straight_time": straight_time,
                "extra_time": None if time_to_goal is None else time_to_goal - straight_time,
                "path_length": path,
                "path_ratio": path / shortest if arrived and shortest > 0 else None,
                "spl": spl,
                "min_clearance": min_clear if math.isfinite(min_clear) else None,
                "danger_fraction": danger_ticks / end if end > 0 else None,
                "mean_abs_accel": accel,
                "mean_abs_angular_accel": angular,
                "decision_time_us": per_decision,
            }
        )
    return out


def _mean(values: list[MetricValue]) -> float | None:
    """Mean of the defined (not None) values, or None if there are none."""
    xs = [float(v) for v in values if v is not None]
    return float(np.mean(xs)) if xs else None


def run_metrics(
    traj: Trajectory, robots: list[dict[str, MetricValue]] | None = None
) -> dict[str, MetricValue]:
    """Benchmark metrics of a whole run; ``docs/metrics.md`` defines each.

    Rates are fractions of the run's robots; means are over the robots where the value
    is defined.

    Parameters
    ----------
    traj : the run
    robots : its :func:`robot_metrics`, if already computed

    Returns
    -------
    dict
        The keys of :data:`RUN_METRICS`, as plain Python numbers (None = undefined).
    """
    rows = robot_metrics(traj) if robots is None else robots
    n = len(rows)

    def rate(key: str) -> float:
        return sum(int(r[key] or 0) for r in rows) / n

    clearances = [float(r["min_clearance"]) for r in rows if r["min_clearance"] is not None]
    return {
        "n_robots": n,
        "success": int(all(r["success"] == 1 for r in rows)),
        "success_rate": rate("success"),
        "collision_rate": rate("collision"),
        "collision_robot_rate": rate("collision_robot"),
        "collision_static_rate": rate("collision_static"),
        "collision_moving_rate": rate("collision_moving"),
        "timeout_rate": rate("timeout"),
        "mean_time_to_goal": _mean([r["time_to_goal"] for r in rows]),
        "mean_spl": _mean([r["spl"] for r in rows]),
        "min_clearance": min(clearances) if clearances else None,
        "danger_fraction": _mean([r["danger_fraction"] for r in rows]),
        "decision_time_us": decision_time_us(traj),
        "sim_time": float(traj.t[-1]),
        "ticks": int(row_ticks(traj)[-1]),
    }
