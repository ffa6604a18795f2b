"""The mutable state of a world, and the pure checks made on it each tick.

Bodies are disks (robots, static and moving obstacles, pedestrians) and wall segments.
In every body array the order is: robots, static obstacles, moving obstacles, then the
pedestrians present at that tick (in scenario order; :mod:`fuzzynav.crowd`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from fuzzynav.crowd import CrowdModel, CrowdState
from fuzzynav.geometry import point_segment_distance
from fuzzynav.motion import PolylineMotion
from fuzzynav.polygon_motion import PolygonMotion
from fuzzynav.scenario import Scenario
from fuzzynav.spatial import nearest_surfaces

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Layout:
    """The fixed part of a world, built once from a scenario.

    Attributes
    ----------
    robot_radius : (N,) [units]
    target : (N, 2) [units, world frame]
    static_centers : (S, 2); static_radii : (S,)
    moving_radii : (M,)
    walls_a, walls_b : (W, 2) wall end points
    body_names, body_kinds : names and kinds ("robot", "static", "moving") of the
        N + S + M disks, in body order
    wall_names, wall_kinds : (W,) name and kind of every wall segment, in the order
        of ``Scenario.all_walls()``: kind "wall" for walls and arena sides, "polygon"
        for the edges of polygon obstacles (named after their polygon)
    crowd : the pedestrians' model (default: none, P = 0); their bodies, of kind
        "pedestrian", follow the N + S + M disks when present
    polygons : the moving polygons' motion (none: ``None``); their edges are not in
        ``walls_a``/``walls_b`` but added tick by tick (:meth:`at`)
    """

    robot_radius: FloatArray
    target: FloatArray
    static_centers: FloatArray
    static_radii: FloatArray
    moving_radii: FloatArray
    walls_a: FloatArray
    walls_b: FloatArray
    body_names: tuple[str, ...]
    body_kinds: tuple[str, ...]
    wall_names: tuple[str, ...]
    wall_kinds: tuple[str, ...]
    motion: PolylineMotion
    crowd: CrowdModel = field(default_factory=CrowdModel.none)
    polygons: PolygonMotion | None = None

    @classmethod
    def from_scenario(cls, scenario: Scenario, v_max: float) -> Layout:
        robots = scenario.robots
        walls = scenario.all_walls()
        stat = scenario.static_obstacles
        mov = scenario.moving_obstacles
        return cls(
            robot_radius=np.array([r.radius for r in robots], dtype=float),
            target=np.array([r.target for r in robots], dtype=float).reshape(-1, 2),
            static_centers=np.array([o.center for o in stat], dtype=float).reshape(-1, 2),
            static_radii=np.array([o.radius for o in stat], dtype=float),
            moving_radii=np.array([o.radius for o in mov], dtype=float),
            walls_a=np.array([w.a for w in walls], dtype=float).reshape(-1, 2),
            walls_b=np.array([w.b for w in walls], dtype=float).reshape(-1, 2),
            body_names=tuple(
                [r.name for r in robots] + [o.name for o in stat] + [o.name for o in mov]
            ),
            body_kinds=tuple(
                ["robot"] * len(robots) + ["static"] * len(stat) + ["moving"] * len(mov)
            ),
            wall_names=tuple(w.name or f"wall{i}" for i, w in enumerate(walls)),
            wall_kinds=tuple(scenario.wall_kinds()),
            motion=PolylineMotion.from_specs(mov, v_max),
            crowd=CrowdModel.from_scenario(scenario),
            polygons=(
                PolygonMotion.from_specs(scenario.moving_polygons, v_max)
                if scenario.moving_polygons
                else None
            ),
        )

    @property
    def n_robots(self) -> int:
        return self.robot_radius.shape[0]

    def at(self, time: float) -> Layout:
        """This layout with the moving polygons' edges at ``time`` [s] appended to the
        walls (kind ``"moving-polygon"``, named after their polygon), so that sensing and
        the clearances treat them as the static polygons' edges; ``self`` when there are
        no moving polygons."""
        poly = self.polygons
        if poly is None:
            return self
        a, b = poly.edges(time)
        names = tuple(poly.names[p] for p in poly.owner())
        return replace(
            self,
            walls_a=np.concatenate([self.walls_a, a]),
            walls_b=np.concatenate([self.walls_b, b]),
            wall_names=self.wall_names + names,
            wall_kinds=self.wall_kinds + ("moving-polygon",) * len(names),
        )


@dataclass
class WorldState:
    """Everything that changes during a run.

    Attributes
    ----------
    time : [s]
    pose : (N, 3) true pose of P_W [x, y units; theta rad, world frame]
    odom : (N, 3) dead-reckoning estimate of ``pose``
    wheels : (N, 2) wheel speeds applied over the last period [units/s]
    moving : (M, 2) moving-obstacle centres [units, world frame]
    arrived, collided : (N,) bool; a robot that is either has stopped for good
    crowd : the pedestrians (None without pedestrians)
    """

    time: float
    pose: FloatArray
    odom: FloatArray
    wheels: FloatArray
    moving: FloatArray
    arrived: NDArray[np.bool_]
    collided: NDArray[np.bool_]
    crowd: CrowdState | None = None

    @property
    def active(self) -> NDArray[np.bool_]:
        return ~(self.arrived | self.collided)


def clearances(
    centers: FloatArray,
    layout: Layout,
    disk_centers: FloatArray,
    disk_radii: FloatArray,
    engine: str = "fast",
) -> tuple[FloatArray, NDArray[np.intp]]:
    """Surface-to-surface distance from each robot to its nearest other body.

    Parameters
    ----------
    centers : (N, 2) robot body centres [units, world frame]
    disk_centers, disk_radii : all disks, in body order (robot i is disk i)
    engine : ``"fast"`` (grid search, :func:`fuzzynav.spatial.nearest_surfaces`, O(N·k))
        or ``"numpy"`` (all pairs, O(N·B)); bit-identical results

    Returns
    -------
    clearance : (N,) [units]; negative when overlapping
    nearest : (N,) index of the nearest body (disks 0..B-1, then walls B..)
    """
    if engine == "fast":
        return nearest_surfaces(
            np.ascontiguousarray(centers, dtype=np.float64),
            np.ascontiguousarray(layout.robot_radius),
            np.ascontiguousarray(disk_centers, dtype=np.float64),
            np.ascontiguousarray(disk_radii, dtype=np.float64),
            np.ascontiguousarray(layout.walls_a),
            np.ascontiguousarray(layout.walls_b),
        )
    if engine != "numpy":
        raise ValueError(f"engine must be 'fast' or 'numpy', got {engine!r}")
    n = centers.shape[0]
    d = np.linalg.norm(centers[:, None, :] - disk_centers[None, :, :], axis=2)
    gap = d - disk_radii[None, :] - layout.robot_radius[:, None]
    gap[np.arange(n), np.arange(n)] = np.inf  # a robot is not its own obstacle
    if layout.walls_a.shape[0]:
        wall_gap = point_segment_distance(centers, layout.walls_a, layout.walls_b)
        gap = np.concatenate([gap, wall_gap - layout.robot_radius[:, None]], axis=1)
    nearest = np.argmin(gap, axis=1)
    return gap[np.arange(n), nearest], nearest
