"""Continuous collision checking: the robots over each tick's swept motion.

The tick's checks (:mod:`fuzzynav.sim.events`) look at the world at the ticks only: a
small fast body can cross a robot between two ticks and never be seen overlapping it.
With ``config.collisions.continuous`` the simulator also asks, for every robot not yet
collided, whether its disk touches another body at any time of the tick ``(t0, t1]``.

Motion within a tick
--------------------
- a robot's body centre moves at constant velocity along the chord from its pose at
  ``t0`` to its pose at ``t1``. The true path is an arc turning by the tick's heading
  change ``dtheta``; the chord is off it by at most ``|chord| tan(|dtheta| / 4) / 2``
  (the sagitta): with the default limits (``v_max`` = 4 units/s, wheel base 8, dt 0.1 s:
  a chord of at most 0.4 units, ``|dtheta| <= 0.1`` rad) at most 0.005 units;
- moving disks and moving polygons are where their motion puts them at every time
  (:meth:`~fuzzynav.motion.PolylineMotion.positions`,
  :meth:`~fuzzynav.polygon_motion.PolygonMotion.edges`): exact;
- static disks, walls and static polygons do not move.

The method: conservative advancement
------------------------------------
Robot ``i``'s gap ``g(t)`` (its surface distance to the nearest other body, negative
inside a moving polygon) changes no faster than ``L = v_i + V``, where ``v_i`` is the
robot's chord speed and ``V`` bounds every other body's speed (the fastest robot, moving
disk, or point of a moving polygon: path speed plus angular speed times the farthest
corner). So no contact can happen before ``t + g(t) / L``: starting at ``t0`` the check
jumps ahead by that much, evaluating the exact gap each time, until the gap is negative
(a collision at that time, with the body that is nearest then) or the tick is over. A
robot whose gap at ``t0`` exceeds ``L dt`` is skipped at once; only the bodies whose gap
at ``t0`` is below ``L dt`` are examined. Each jump is at least ``dt / MIN_STEPS``, so a
graze shallower than ``L dt / (2 MIN_STEPS)`` [units] may be missed (1 / 2000 of the
tick's relative travel); every crossing (a body passing through a robot, or a robot
through a body) is found.

The heading of a ``heading: path`` polygon jumps at each waypoint; the check stops at
those times and looks at both headings, but not at the headings in between (the
instant turn is not swept).

A collision found here is recorded at the tick ``t1`` (as every event is), against the
body touched first.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fuzzynav.geometry import point_segment_distance
from fuzzynav.world import Layout

__all__ = ["MIN_STEPS", "obstacle_speed_bound", "swept_contacts"]

FloatArray = NDArray[np.float64]

#: The smallest jump of the conservative advancement is ``dt / MIN_STEPS``.
MIN_STEPS = 1000


def _max_disk_speed(layout: Layout) -> float:
    """An upper bound on every moving disk's speed [units/s] (its fastest segment)."""
    o = layout.motion
    if o.starts.shape[0] == 0:
        return 0.0
    d = o.ends - o.starts
    lengths = np.sqrt(d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        speeds = np.where(np.isfinite(o.durations), lengths / o.durations, 0.0)
    return float(speeds.max(initial=0.0))


def obstacle_speed_bound(layout: Layout) -> float:
    """An upper bound on the speed of every point of every moving disk and moving polygon
    of ``layout`` [units/s] (fixed for a run: compute it once)."""
    out = _max_disk_speed(layout)
    if layout.polygons is not None:
        out = max(out, float(layout.polygons.speed_bounds().max(initial=0.0)))
    return out


def _jumps(layout: Layout, t0: float, t1: float) -> list[float]:
    """Times in ``(t0, t1)`` at which a ``heading: path`` polygon reaches a waypoint."""
    poly = layout.polygons
    if poly is None or not poly.follows.any():
        return []
    o = poly.origins
    out: list[float] = []
    for p in np.flatnonzero(poly.follows):
        n = int(np.isfinite(o.durations[p]).sum())
        period = float(o.period[p])
        phase = t0 % period
        for k in range(n):
            t = t0 + (float(o.t_start[p, k]) - phase) % period
            while t < t1:
                if t > t0:
                    out.append(t)
                t += period
    return sorted(out)


class _Gaps:
    """Robot ``i``'s gaps to the bodies at any time of the tick (body order: disks, then
    walls, then the moving polygons' edges; inside a moving polygon counts as its first
    edge at gap ``-(distance to the boundary) - r``)."""

    def __init__(
        self, layout: Layout, t0: float, t1: float, c0: FloatArray, c1: FloatArray
    ) -> None:
        self.layout, self.t0, self.t1, self.c0, self.c1 = layout, t0, t1, c0, c1
        self.n = layout.n_robots
        self.radii = np.concatenate([layout.robot_radius, layout.static_radii, layout.moving_radii])

    def robots(self, t: float) -> FloatArray:
        s = (t - self.t0) / (self.t1 - self.t0)
        return self.c0 + s * (self.c1 - self.c0)

    def __call__(self, i: int, t: float) -> FloatArray:
        lay = self.layout
        robots = self.robots(t)
        disks = np.concatenate([robots, lay.static_centers, lay.motion.positions(t)])
        p = robots[i]
        ri = lay.robot_radius[i]
        d = disks - p
        gap = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) - self.radii - ri
        gap[i] = np.inf
        wa, wb = lay.walls_a, lay.walls_b
        if lay.polygons is not None:
            a, b = lay.polygons.edges(t)
            wa, wb = np.concatenate([wa, a]), np.concatenate([wb, b])
        if wa.shape[0]:
            walls = point_segment_distance(p[None, :], wa, wb)[0] - ri
            if lay.polygons is not None:
                poly = lay.polygons
                inside = poly.contains(p[None, :], t)[0]
                first = lay.walls_a.shape[0] + poly.offsets[:-1]
                for q in np.flatnonzero(inside):
                    own = slice(first[q], first[q] + poly.offsets[q + 1] - poly.offsets[q])
                    walls[first[q]] = -walls[own].min() - 2.0 * ri
            gap = np.concatenate([gap, walls])
        return gap


def swept_contacts(
    layout: Layout,
    t0: float,
    t1: float,
    centers0: FloatArray,
    centers1: FloatArray,
    gap0: FloatArray,
    check: NDArray[np.bool_],
    obstacle_speed: float | None = None,
) -> list[tuple[int, float, int]]:
    """The robots whose disk touches another body during the tick ``(t0, t1]``.

    Parameters
    ----------
    layout : the world's layout (static walls; moving disks and polygons by time)
    t0, t1 : the tick's start and end [s]
    centers0, centers1 : (N, 2) robot body centres at ``t0`` and ``t1`` [units, world
        frame] (robots that do not move: the same)
    gap0 : (N,) each robot's clearance at ``t0`` [units]
    check : (N,) bool, the robots to check (those not collided at ``t0``)
    obstacle_speed : :func:`obstacle_speed_bound` of ``layout`` [units/s] (default:
        computed here)

    Returns
    -------
    list of ``(robot, time [s], body)`` in robot order: the first time in ``(t0, t1]`` at
    which the robot's gap is negative, and the nearest body then (disks ``0..B-1`` in
    body order, then the tick's walls as :meth:`fuzzynav.world.Layout.at` lists them).
    """
    dt = t1 - t0
    n = layout.n_robots
    if n == 0 or not check.any():
        return []
    step = centers1 - centers0
    v = np.sqrt(step[:, 0] * step[:, 0] + step[:, 1] * step[:, 1]) / dt
    if obstacle_speed is None:
        obstacle_speed = obstacle_speed_bound(layout)
    # (N,) Lipschitz bound of each robot's gap [units/s]
    bound = v + max(float(v.max(initial=0.0)), obstacle_speed)
    todo = np.flatnonzero(check & (gap0 <= bound * dt))
    if todo.size == 0:
        return []
    gaps = _Gaps(layout, t0, t1, centers0, centers1)
    stops = [t for tw in _jumps(layout, t0, t1) for t in (np.nextafter(tw, t0), tw)] + [t1]
    min_step = dt / MIN_STEPS
    out: list[tuple[int, float, int]] = []
    for i in todo:
        lim = float(bound[i])
        g = gaps(int(i), t0)
        near = g <= lim * dt  # the only bodies that can be reached
        g[~near] = np.inf
        t = t0
        hit = None
        for stop in stops:
            while hit is None:
                if t > t0:
                    t = min(t, stop)
                    g = gaps(int(i), t)
                    g[~near] = np.inf
                j = int(np.argmin(g))
                if g[j] < 0.0 and t > t0:
                    hit = (int(i), t, j)
                    break
                if t >= stop:
                    break
                t = t + max(float(g[j]) / lim if lim > 0 else np.inf, min_step)
            if hit is not None:
                break
        if hit is not None:
            out.append(hit)
    return out
