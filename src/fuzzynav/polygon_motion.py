"""Motion of moving polygons: rigid polygons travelling closed polylines and rotating.

A :class:`PolygonMotion` is built once from the scenario's
:class:`~fuzzynav.scenario.MovingPolygonSpec` list and is then a pure function of time,
like :class:`~fuzzynav.motion.PolylineMotion` (which moves each polygon's body origin):
``poses(t) -> (P, 3)`` [x, y units, theta rad, world frame] and ``edges(t)``, the
polygons' edges at time ``t`` as segments, which the simulator senses and collides with
exactly as it does the static polygons' edges. Moving polygons ignore everything.

Sines, cosines and arc tangents come from :mod:`fuzzynav.fpmath` (portable); the
heading is reduced to ``[0, 360)`` degrees before it is turned into radians.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fuzzynav import fpmath as fm
from fuzzynav.motion import PolylineMotion
from fuzzynav.scenario import MovingPolygonSpec

__all__ = ["PolygonMotion"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


@dataclass(frozen=True)
class PolygonMotion:
    """Moving polygons: body origins on closed polylines, headings by rate or by path.

    Attributes
    ----------
    origins : the body origins' motion (one "obstacle" per polygon)
    body : (E, 2) every polygon's corners in its body frame, polygon after polygon
        [units]; polygon ``p`` owns rows ``offsets[p]:offsets[p + 1]``
    offsets : (P + 1,) int
    heading0 : (P,) heading at t = 0 [deg] (unused where ``follows``)
    rate : (P,) angular speed [deg/s] (0 where ``follows``)
    follows : (P,) bool, the heading follows the direction of travel
    segment_heading : (P, K) direction of each path segment [rad] (0 for padding)
    names : (P,) polygon names
    """

    origins: PolylineMotion
    body: FloatArray
    offsets: IntArray
    heading0: FloatArray
    rate: FloatArray
    follows: NDArray[np.bool_]
    segment_heading: FloatArray
    names: tuple[str, ...]

    @classmethod
    def from_specs(cls, specs: Sequence[MovingPolygonSpec], v_max: float) -> PolygonMotion:
        """Build from specs; ``speeds`` are multiples of ``v_max`` [units/s]."""
        origins = PolylineMotion.from_specs([s.as_moving_obstacle() for s in specs], v_max)
        sizes = [len(s.vertices) for s in specs]
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.intp)
        body = np.array([v for s in specs for v in s.vertices], dtype=float).reshape(-1, 2)
        d = origins.ends - origins.starts
        seg_heading = fm.np_arctan2(d[..., 1], d[..., 0]) if specs else np.zeros((0, 1))
        follows = np.array([s.follows_path for s in specs], dtype=bool)
        heading0 = np.array([0.0 if s.follows_path else float(s.heading) for s in specs])
        rate = np.array([s.angular_speed or 0.0 for s in specs], dtype=float)
        return cls(
            origins=origins,
            body=body,
            offsets=offsets,
            heading0=heading0.reshape(-1),
            rate=rate.reshape(-1),
            follows=follows,
            segment_heading=np.asarray(seg_heading, dtype=float),
            names=tuple(s.name for s in specs),
        )

    @property
    def n_polygons(self) -> int:
        return len(self.names)

    @property
    def n_edges(self) -> int:
        return self.body.shape[0]

    def owner(self) -> IntArray:
        """(E,) the polygon of every edge (edge ``k`` joins corner ``k`` to the next)."""
        return np.repeat(np.arange(self.n_polygons), np.diff(self.offsets))

    def _segments(self, t: float) -> IntArray:
        """(P,) the path segment each body origin travels at time ``t`` [s] (the same
        choice as :meth:`fuzzynav.motion.PolylineMotion.positions`)."""
        o = self.origins
        tau = np.mod(t, o.period)[:, None]
        local = tau - o.t_start
        active = (local >= 0) & (local < o.durations)
        return np.argmax(active, axis=1)

    def poses(self, t: float) -> FloatArray:
        """Body poses at time ``t`` [s] → (P, 3) [x, y units; theta rad in [-pi, pi),
        world frame]."""
        p = self.n_polygons
        if p == 0:
            return np.zeros((0, 3))
        xy = self.origins.positions(t)
        deg = np.mod(self.heading0 + self.rate * t, 360.0)
        theta = np.radians(deg)
        if self.follows.any():
            seg = self._segments(t)
            along = self.segment_heading[np.arange(p), seg]
            theta = np.where(self.follows, along, theta)
        theta = np.where(theta >= np.pi, theta - 2.0 * np.pi, theta)
        return np.concatenate([xy, theta[:, None]], axis=1)

    def vertices(self, t: float) -> FloatArray:
        """(E, 2) every polygon's corners at time ``t`` [units, world frame], in the order
        of :attr:`body`."""
        pose = self.poses(t)
        if self.n_edges == 0:
            return np.zeros((0, 2))
        own = self.owner()
        th = pose[own, 2]
        s = fm.np_sin(th)
        c = fm.np_cos(th)
        x, y = self.body[:, 0], self.body[:, 1]
        return np.stack([pose[own, 0] + (c * x - s * y), pose[own, 1] + (s * x + c * y)], axis=1)

    def edges(self, t: float) -> tuple[FloatArray, FloatArray]:
        """The edges at time ``t`` [s] as segments ``a (E, 2)``, ``b (E, 2)`` [units,
        world frame]: edge ``k`` joins corner ``k`` to the next corner of its polygon."""
        a = self.vertices(t)
        nxt = np.arange(self.n_edges) + 1
        ends = self.offsets[1:] - 1
        nxt[ends] = self.offsets[:-1]
        return a, a[nxt]

    def polygons(self, t: float) -> list[FloatArray]:
        """Each polygon's corners at time ``t`` as a (K_p, 2) array [units, world frame]."""
        v = self.vertices(t)
        return [v[self.offsets[p] : self.offsets[p + 1]] for p in range(self.n_polygons)]

    def velocities(self, t: float) -> FloatArray:
        """Body velocities at time ``t`` [s] → (P, 3) [vx, vy units/s of the body origin;
        omega rad/s, CCW positive; world frame]. At a waypoint, the velocity of the
        segment that starts there; a ``heading: path`` polygon has omega 0 (its heading
        jumps at the waypoints)."""
        p = self.n_polygons
        if p == 0:
            return np.zeros((0, 3))
        o = self.origins
        seg = self._segments(t)
        rows = np.arange(p)
        v = (o.ends[rows, seg] - o.starts[rows, seg]) / o.durations[rows, seg][:, None]
        omega = np.where(self.follows, 0.0, np.radians(self.rate))
        return np.concatenate([v, omega[:, None]], axis=1)

    def corner_velocities(self, t: float) -> FloatArray:
        """(E, 2) velocity of every corner at time ``t`` [units/s, world frame]: the
        origin's velocity plus ``omega x (corner - origin)``, in the order of :attr:`body`."""
        if self.n_edges == 0:
            return np.zeros((0, 2))
        own = self.owner()
        vel = self.velocities(t)[own]
        rel = self.vertices(t) - self.poses(t)[own, :2]
        w = vel[:, 2]
        return np.stack([vel[:, 0] - w * rel[:, 1], vel[:, 1] + w * rel[:, 0]], axis=1)

    def speed_bounds(self) -> FloatArray:
        """(P,) an upper bound on the speed of any point of each polygon [units/s]:
        the fastest path segment plus ``|angular_speed|`` times the farthest corner's
        distance from the body origin (the heading jumps of ``heading: path`` at the
        waypoints are not bounded by it; see :mod:`fuzzynav.sim.sweep`)."""
        o = self.origins
        if self.n_polygons == 0:
            return np.zeros(0)
        lengths = fm.np_hypot(*(o.ends - o.starts).transpose(2, 0, 1))
        with np.errstate(invalid="ignore", divide="ignore"):
            speeds = np.where(np.isfinite(o.durations), lengths / o.durations, 0.0)
        reach = np.array(
            [
                fm.np_hypot(*self.body[self.offsets[p] : self.offsets[p + 1]].T).max()
                for p in range(self.n_polygons)
            ]
        )
        return speeds.max(axis=1) + np.radians(np.abs(self.rate)) * reach

    def contains(self, points: FloatArray, time: float) -> NDArray[np.bool_]:
        """(N, P): whether each point ``(N, 2)`` [units, world frame] is inside each
        polygon at ``time`` [s] (even-odd rule; a point on an edge may go either way)."""
        return inside_rings(points, self.edges(time), self.offsets)


def inside_rings(
    points: FloatArray, edges: tuple[FloatArray, FloatArray], offsets: IntArray
) -> NDArray[np.bool_]:
    """(N, P): whether each point ``(N, 2)`` is inside each closed ring, by the even-odd
    rule. ``edges`` are ``a (E, 2)``, ``b (E, 2)``; ring ``p`` owns edges
    ``offsets[p]:offsets[p + 1]``."""
    a, b = edges
    n, p = points.shape[0], offsets.shape[0] - 1
    if n == 0 or p == 0:
        return np.zeros((n, p), dtype=bool)
    px, py = points[:, 0:1], points[:, 1:2]
    ax, ay, bx, by = a[:, 0], a[:, 1], b[:, 0], b[:, 1]
    straddles = (ay > py) != (by > py)  # (N, E)
    with np.errstate(invalid="ignore", divide="ignore"):
        x_cross = ax + (py - ay) * (bx - ax) / (by - ay)
    crossings = (straddles & (px < x_cross)).astype(np.int64)
    counts = np.add.reduceat(crossings, offsets[:-1], axis=1)
    return (counts % 2) == 1
