"""Frozen scenario specifications: robots, obstacles, walls, time limit.

A scenario is validated once, when it is built (from YAML by :mod:`fuzzynav.io`,
or in Python); after that nothing reads raw dicts. All positions are in the
world frame (x right, y up) in *units*; headings are in degrees,
counter-clockwise from +x.

Pedestrians (:class:`PedestrianSpec`) are disks with their own goals, moved by the
social-force model of :mod:`fuzzynav.crowd` with the parameters of
:class:`SocialForceSpec` (``Scenario.social_force``).

Polygon obstacles are static simple polygons (convex or not). The simulator
senses and collides with them through their edges: :meth:`Scenario.all_walls`
lists every edge as a :class:`WallSpec` named after its polygon, so the exact
cone–segment sensing and the wall clearances apply to them unchanged.

Moving polygons (:class:`MovingPolygonSpec`) are rigid simple polygons, given in their
body frame, whose body origin travels a closed polyline (as a moving obstacle does) and
which turn at a constant rate or along the path; :mod:`fuzzynav.polygon_motion` moves
them and the simulator adds their edges tick by tick.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PlainValidator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from fuzzynav.errors import FieldError
from fuzzynav.geometry import point_segment_distance as _segment_distances

__all__ = [
    "MAGNITUDE_MAX",
    "RADIUS_MIN",
    "TIME_LIMIT_MAX",
    "ArenaSpec",
    "Count",
    "MovingObstacleSpec",
    "MovingPolygonSpec",
    "Number",
    "PedestrianSpec",
    "Point",
    "PolygonObstacleSpec",
    "RobotSpec",
    "Scenario",
    "SocialForceSpec",
    "StaticObstacleSpec",
    "WallSpec",
    "point_segment_distance",
]


#: The largest magnitude of any number in a scenario: coordinates [units], lengths and
#: radii [units], headings [deg], speeds [x v_max]. Far beyond any real layout (the paper's
#: arena is 100 units; a 10,000-robot circle is 40,000 across), and small enough that
#: squared distances and positions stay exact to ~1e-10 units (1e308 overflowed).
MAGNITUDE_MAX = 1e6

#: The smallest radius of a robot or an obstacle [units]: distances are divided by
#: radii (the TO-FLC's distance input is in robot radii), which must stay finite.
RADIUS_MIN = 1e-3

#: The longest ``time_limit`` [s]: 10^6 ticks at the default dt of 0.1 s (the run's log
#: is allocated for the whole time limit).
TIME_LIMIT_MAX = 1e5


def _not_bool_float(value: Any) -> Any:
    # pydantic's lax mode reads true/false as 1.0/0.0; in YAML that is always a mistake.
    if isinstance(value, bool):
        raise PydanticCustomError("float_type", "Input should be a valid number")
    return value


def _within_range(value: float) -> float:
    if abs(value) > MAGNITUDE_MAX:  # NaN and infinity are refused before (allow_inf_nan)
        raise PydanticCustomError(
            "out_of_range",
            "must be between -{limit} and {limit} (the valid range of scenario numbers, "
            "docs/scenarios.md), got {value}",
            {"limit": "1e6", "value": f"{value:.6g}"},
        )
    return value


def _not_bool_int(value: Any) -> Any:
    if isinstance(value, bool):
        raise PydanticCustomError("int_type", "Input should be a valid integer")
    return value


Number = Annotated[float, BeforeValidator(_not_bool_float), AfterValidator(_within_range)]
"""A finite real number within ``±MAGNITUDE_MAX`` (``true``/``false`` are refused; NaN and
infinity by the models)."""

Radius = Annotated[Number, Field(ge=RADIUS_MIN)]
"""A radius [units], at least ``RADIUS_MIN``."""

Point = tuple[Number, Number]
"""A point ``(x, y)`` [units, world frame]; YAML writes it as ``[x, y]``."""


def _heading_value(value: Any) -> float | str:
    if value == "path":
        return "path"
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise PydanticCustomError(
            "heading", "expected a number [deg] or 'path', got {value}", {"value": repr(value)}
        )
    if not math.isfinite(value):
        raise PydanticCustomError("finite_number", "Input should be a finite number")
    return _within_range(float(value))


Heading = Annotated[float | Literal["path"], PlainValidator(_heading_value)]
"""A heading [deg, CCW from +x] within ``±MAGNITUDE_MAX``, or ``"path"``."""

Count = Annotated[int, BeforeValidator(_not_bool_int)]
"""A whole number (``true``/``false`` are refused)."""

Name = Annotated[str, Field(min_length=1)]


class _Frozen(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class RobotSpec(_Frozen):
    """One robot: a disk of ``radius`` starting at ``start`` and driving to ``target``."""

    name: Name
    start: Point = Field(description="initial centre [units, world frame]")
    target: Point = Field(description="goal position [units, world frame]")
    heading: Number | None = Field(
        None,
        description="initial heading [deg, CCW from +x]; default: towards the target "
        '(the paper: "the robot will move ahead with the direction towards the target")',
    )
    radius: Radius = Field(4.0, description="body radius r [units]")

    @property
    def initial_heading_rad(self) -> float:
        """Initial heading [rad, world frame]."""
        if self.heading is not None:
            return math.radians(self.heading)
        from fuzzynav.fpmath import atan2  # portable (libm's atan2 depends on the CPU)

        return atan2(self.target[1] - self.start[1], self.target[0] - self.start[0])


class StaticObstacleSpec(_Frozen):
    """A static disk obstacle."""

    name: Name
    center: Point = Field(description="centre [units, world frame]")
    radius: Radius = Field(description="radius [units]")


def _check_path(
    points: Sequence[Point], speeds: Sequence[float], n_segments: int, field: str, segment: str
) -> None:
    """A moving body's path ``points`` (field ``field``) and its ``speeds``: one speed or
    one per segment, and no segment of zero length (the closing one of a loop included)."""
    noun = "vertices" if field == "vertices" else "waypoints"
    if len(speeds) not in (1, n_segments):
        raise FieldError(
            "speeds",
            f"needs 1 value or one per {segment} ({n_segments} for {len(points)} {noun}), "
            f"got {len(speeds)}",
        )
    n = len(points)
    closing = [(n - 1, 0)] if n > 2 else []
    for i, j in [(k, k + 1) for k in range(n - 1)] + closing:
        if points[i] == points[j]:
            raise FieldError(
                f"{field}[{j}]",
                f"equals {field}[{i}] {list(points[i])}: a segment of zero length",
            )


class MovingObstacleSpec(_Frozen):
    """A disk that follows a closed polyline forever (SPEC §8).

    Two vertices: back and forth (two segments, A->B then B->A). Three or more:
    around the polygon and back to the first vertex (as many segments as vertices).
    ``speeds`` are multiples of the robots' ``v_max``, one per segment, or a single
    value for all segments. The obstacle starts at the first vertex.
    """

    name: Name
    radius: Radius = Field(description="radius [units]")
    vertices: list[Point] = Field(min_length=2, description="polyline vertices [units]")
    speeds: list[Annotated[Number, Field(gt=0)]] = Field(
        min_length=1, description="speed per segment [multiples of v_max]"
    )

    @property
    def n_segments(self) -> int:
        """Number of segments of the closed path (2 for two vertices, else one per vertex)."""
        return 2 if len(self.vertices) == 2 else len(self.vertices)

    @model_validator(mode="after")
    def _check_speeds(self) -> MovingObstacleSpec:
        _check_path(self.vertices, self.speeds, self.n_segments, "vertices", "segment")
        return self

    def segment_speeds(self) -> list[float]:
        """Speed of every segment [multiples of v_max]."""
        if len(self.speeds) == 1:
            return self.speeds * self.n_segments
        return list(self.speeds)


def _one_or_more_points(value: Any) -> Any:
    # ``goal: [x, y]`` is one goal; ``goal: [[x, y], ...]`` a list of them
    if isinstance(value, list | tuple) and len(value) == 2:
        if all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
            return [value]
    return value


class PedestrianSpec(_Frozen):
    """A reactive pedestrian: a disk walking from ``start`` to its goal(s), moved by
    the social-force model (:mod:`fuzzynav.crowd`, ``docs/scenarios.md``).

    ``goal`` is one point ``[x, y]`` or a list of points visited in order; a goal is
    reached when the pedestrian's centre is within its ``radius`` of it. After the last
    goal, a pedestrian with ``respawn: true`` is replaced by a new one at ``start``
    (at rest, heading for the first goal again) as soon as no robot and no other
    pedestrian lies within twice its radius of ``start``; without respawn it leaves
    the world (it is no longer sensed, collided with or logged: NaN positions).

    Examples
    --------
    >>> p = PedestrianSpec(name="P1", start=(0, 0), goal=(50, 0), preferred_speed=2)
    >>> p.goal, p.max_speed_or_default
    ([(50.0, 0.0)], 2.6)
    """

    name: Name
    start: Point = Field(description="initial centre [units, world frame]")
    goal: Annotated[list[Point], BeforeValidator(_one_or_more_points)] = Field(
        min_length=1, description="goal [x, y], or a list of goals visited in order [units]"
    )
    radius: Radius = Field(4.0, description="body radius [units]")
    preferred_speed: Annotated[Number, Field(gt=0)] = Field(
        2.0, description="desired walking speed v0 [units/s]"
    )
    max_speed: Annotated[Number, Field(gt=0)] | None = Field(
        None,
        description="speed limit [units/s]; default 1.3 x preferred_speed (Helbing & Molnar 1995)",
    )
    sees_robots: bool = Field(
        True, description="false: blind to the robots (still avoids pedestrians and obstacles)"
    )
    respawn: bool = Field(False, description="true: replaced at start after the last goal")

    @property
    def max_speed_or_default(self) -> float:
        """The speed limit [units/s]: ``max_speed``, or 1.3 x ``preferred_speed``."""
        if self.max_speed is not None:
            return self.max_speed
        return 1.3 * self.preferred_speed

    @model_validator(mode="after")
    def _check_legs(self) -> PedestrianSpec:
        if self.max_speed is not None and self.max_speed < self.preferred_speed:
            raise FieldError(
                "max_speed",
                f"{_num(self.max_speed)} is below preferred_speed {_num(self.preferred_speed)}",
            )
        points = [self.start, *self.goal]
        for k in range(len(self.goal)):
            if math.dist(points[k], points[k + 1]) <= self.radius:
                where = "start" if k == 0 else f"goal[{k - 1}]"
                raise FieldError(
                    f"goal[{k}]" if len(self.goal) > 1 else "goal",
                    f"within the radius {_num(self.radius)} of {where} {list(points[k])}: "
                    "reached as soon as it is set",
                )
        return self


class SocialForceSpec(_Frozen):
    """Parameters of the social-force model of the pedestrians (:mod:`fuzzynav.crowd`).

    The values are those of Helbing, Farkas & Vicsek (2000), "Simulating dynamical
    features of escape panic", Nature 407:487-490 (the circular specification, with its
    body and sliding-friction forces), in SI units; the model converts lengths with
    ``metres_per_unit``. ``tau`` is also Helbing & Molnar's (1995) relaxation time.
    ``anisotropy`` is the weight lambda of interactions from behind,
    ``w = lambda + (1 - lambda)(1 + cos phi)/2`` (Helbing et al. 2005); 1 (the
    default) is the 2000 paper's isotropic model.
    """

    metres_per_unit: Annotated[Number, Field(gt=0)] = Field(
        0.075,
        description="length of a unit [m]: a pedestrian of radius 0.3 m (the 2000 paper's "
        "0.25-0.35 m) is 4 units, the size of a default robot",
    )
    mass: Annotated[Number, Field(gt=0)] = Field(80.0, description="m [kg]")
    tau: Annotated[Number, Field(gt=0)] = Field(0.5, description="relaxation time [s]")
    A: Annotated[Number, Field(ge=0)] = Field(2000.0, description="agent repulsion [N]")
    B: Annotated[Number, Field(gt=0)] = Field(0.08, description="agent repulsion range [m]")
    A_wall: Annotated[Number, Field(ge=0)] = Field(
        2000.0, description="wall and obstacle repulsion [N]"
    )
    B_wall: Annotated[Number, Field(gt=0)] = Field(
        0.08, description="wall and obstacle repulsion range [m]"
    )
    k: Annotated[Number, Field(ge=0)] = Field(1.2e5, description="body force [kg/s^2]")
    kappa: Annotated[Number, Field(ge=0)] = Field(2.4e5, description="sliding friction [kg/(m s)]")
    anisotropy: Annotated[Number, Field(ge=0, le=1)] = Field(
        1.0, description="lambda: weight of interactions from behind (1: isotropic)"
    )
    substeps: Annotated[Count, Field(ge=1, le=1000)] = Field(
        10, description="integration steps per tick (10: 0.01 s at the default dt)"
    )
    cutoff: Annotated[Number, Field(gt=0)] = Field(
        20.0,
        description="interactions whose exponential factor is below exp(-cutoff) are "
        "skipped (surface gaps beyond cutoff x B)",
    )


class WallSpec(_Frozen):
    """A wall: a line segment from ``a`` to ``b`` (zero thickness)."""

    name: str = ""
    a: Point = Field(description="one end [units, world frame]")
    b: Point = Field(description="the other end [units, world frame]")

    @model_validator(mode="after")
    def _check_length(self) -> WallSpec:
        if self.a == self.b:
            raise FieldError("b", f"equals a {list(self.a)}: a wall of zero length")
        return self


class PolygonObstacleSpec(_Frozen):
    """A static obstacle shaped as a simple polygon (convex or not), filled.

    ``vertices`` are its corners in order (clockwise or counter-clockwise), without
    repeating the first one at the end: the last vertex joins the first. The
    polygon must be simple: no two edges cross or touch except consecutive edges
    at their shared vertex, and its area is not zero.

    Examples
    --------
    >>> p = PolygonObstacleSpec(name="P1", vertices=[(0, 0), (10, 0), (10, 10)])
    >>> [(e.a, e.b) for e in p.edges()][2]
    ((10.0, 10.0), (0.0, 0.0))
    """

    name: Name
    vertices: list[Point] = Field(
        description="corners in order, the last joined to the first [units, world frame]"
    )

    @model_validator(mode="after")
    def _check_simple(self) -> PolygonObstacleSpec:
        v = self.vertices
        n = len(v)
        if n < 3:
            raise FieldError("vertices", f"a polygon needs at least 3 vertices, got {n}")
        for i in range(n):
            j = (i + 1) % n
            if v[i] == v[j]:
                if j == 0:
                    raise FieldError(
                        f"vertices[{i}]",
                        f"equals vertices[0] {list(v[0])}: do not repeat the first vertex "
                        "at the end (the polygon closes itself)",
                    )
                raise FieldError(
                    f"vertices[{j}]",
                    f"equals vertices[{i}] {list(v[i])}: an edge of zero length",
                )
        problem = _simplicity_problem(v)
        if problem is not None:
            raise FieldError("vertices", problem)
        return self

    def edges(self) -> list[WallSpec]:
        """The ``n`` edges, ``vertices[k]`` to ``vertices[k + 1]`` (the last to the first),
        as walls named after the polygon."""
        v = self.vertices
        return [WallSpec(name=self.name, a=v[k], b=v[(k + 1) % len(v)]) for k in range(len(v))]


class MovingPolygonSpec(_Frozen):
    """A rigid polygon obstacle that travels a closed polyline and rotates.

    ``vertices`` are the polygon's corners in its **body frame** [units]: a simple polygon
    (checked as :class:`PolygonObstacleSpec` checks its vertices). The body frame's origin
    travels ``path`` exactly as a moving obstacle's centre travels its ``vertices``
    (:class:`MovingObstacleSpec`: two waypoints back and forth, three or more around the
    loop; ``speeds`` per segment in multiples of ``v_max``; at ``path[0]`` at t = 0). The
    body frame is turned by the heading theta(t) [deg, CCW from +x]:

    - ``heading: <number>`` (default 0) and ``angular_speed: <number>`` [deg/s, CCW
      positive; default 0]: theta(t) = heading + angular_speed * t;
    - ``heading: path``: theta(t) is the direction of the segment being travelled (body
      +x forward). At a waypoint, the end of a back-and-forth path included, the heading
      jumps to the next segment's direction (for a two-waypoint path: a half turn at each
      end). ``angular_speed`` must then be left out.

    A world vertex at time t is ``origin(t) + R(theta(t)) vertices[k]``.

    Examples
    --------
    >>> p = MovingPolygonSpec(name="cart", vertices=[(-2, -1), (2, -1), (2, 1), (-2, 1)],
    ...                       path=[(10, 10), (30, 10)], speeds=[0.5], angular_speed=90)
    >>> p.follows_path, p.heading
    (False, 0.0)
    """

    name: Name
    vertices: list[Point] = Field(
        description="corners in order, the last joined to the first [units, body frame]"
    )
    path: list[Point] = Field(
        min_length=2, description="waypoints of the body origin [units, world frame]"
    )
    speeds: list[Annotated[Number, Field(gt=0)]] = Field(
        min_length=1, description="speed per path segment [multiples of v_max]"
    )
    heading: Heading = Field(
        0.0, description="heading at t = 0 [deg, CCW from +x], or 'path': along the travel"
    )
    angular_speed: Number | None = Field(
        None, description="rotation rate [deg/s, CCW positive]; default 0"
    )

    @property
    def follows_path(self) -> bool:
        """True when the heading follows the direction of travel (``heading: path``)."""
        return self.heading == "path"

    @property
    def n_segments(self) -> int:
        """Segments of the closed path (2 for two waypoints, else one per waypoint)."""
        return 2 if len(self.path) == 2 else len(self.path)

    def segment_speeds(self) -> list[float]:
        """Speed of every path segment [multiples of v_max]."""
        if len(self.speeds) == 1:
            return self.speeds * self.n_segments
        return list(self.speeds)

    def as_moving_obstacle(self) -> MovingObstacleSpec:
        """The body origin's motion as a :class:`MovingObstacleSpec` (radius ``RADIUS_MIN``):
        :class:`fuzzynav.motion.PolylineMotion` moves it."""
        return MovingObstacleSpec(
            name=self.name, radius=RADIUS_MIN, vertices=self.path, speeds=self.speeds
        )

    def world_vertices(self, origin: tuple[float, float], theta: float) -> list[Point]:
        """The corners placed at ``origin`` [units, world frame] turned by ``theta`` [rad]
        (portable sine and cosine, :mod:`fuzzynav.fpmath`)."""
        from fuzzynav.fpmath import sincos

        s, c = sincos(theta)
        return [(origin[0] + c * x - s * y, origin[1] + s * x + c * y) for x, y in self.vertices]

    def initial_heading_rad(self) -> float:
        """theta(0) [rad, world frame]."""
        if self.follows_path:
            from fuzzynav.fpmath import atan2

            (x0, y0), (x1, y1) = self.path[0], self.path[1]
            return atan2(y1 - y0, x1 - x0)
        return math.radians(float(self.heading))  # type: ignore[arg-type]

    @model_validator(mode="after")
    def _check(self) -> MovingPolygonSpec:
        v = self.vertices
        n = len(v)
        if n < 3:
            raise FieldError("vertices", f"a polygon needs at least 3 vertices, got {n}")
        for i in range(n):
            j = (i + 1) % n
            if v[i] == v[j]:
                raise FieldError(
                    f"vertices[{j}]",
                    f"equals vertices[{i}] {list(v[i])}: an edge of zero length"
                    + (" (do not repeat the first vertex at the end)" if j == 0 else ""),
                )
        problem = _simplicity_problem(v)
        if problem is not None:
            raise FieldError("vertices", problem)
        _check_path(self.path, self.speeds, self.n_segments, "path", "path segment")
        if self.follows_path and self.angular_speed is not None:
            raise FieldError(
                "angular_speed",
                "must be left out with 'heading: path' (the heading follows the path)",
            )
        return self


def _simplicity_problem(vertices: list[Point]) -> str | None:
    """Why the closed ring ``vertices`` is not a simple polygon of non-zero area, or None.

    shapely (GEOS) decides validity; the message names the first pair of edges that
    cross, touch or overlap.
    """
    from shapely.geometry import LineString, Polygon
    from shapely.validation import explain_validity

    poly = Polygon(vertices)
    if poly.is_valid and poly.area > 0:
        return None
    n = len(vertices)
    edges = [LineString([vertices[k], vertices[(k + 1) % n]]) for k in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            meet = edges[i].intersection(edges[j])
            adjacent = j == i + 1 or (i == 0 and j == n - 1)
            if meet.is_empty or (adjacent and meet.geom_type == "Point"):
                continue
            where = meet.representative_point()
            verb = "overlap" if meet.length > 0 else "cross"
            return (
                f"not a simple polygon: edge {i} (vertices[{i}] to vertices[{(i + 1) % n}]) "
                f"and edge {j} (vertices[{j}] to vertices[{(j + 1) % n}]) {verb} at "
                f"[{_num(where.x)}, {_num(where.y)}]"
            )
    if poly.area == 0:
        return "the polygon has zero area (its vertices lie on one line)"
    return f"not a simple polygon ({explain_validity(poly)})"  # pragma: no cover - GEOS-only


class ArenaSpec(_Frozen):
    """The plane the robots move in. ``walls: true`` adds its four sides as walls."""

    width: Number = Field(100.0, gt=0, description="extent along x, from x = 0 [units]")
    height: Number = Field(100.0, gt=0, description="extent along y, from y = 0 [units]")
    walls: bool = Field(False, description="true: the four sides are walls")


class Scenario(_Frozen):
    """A complete, validated scenario.

    Besides each field's own checks, the layout is checked as a whole: names are
    unique; no robot starts overlapping a static obstacle, a polygon obstacle, a
    wall, the starting position of a moving obstacle, a moving polygon at t = 0 or
    another robot; no target
    is unreachable because the robot's disk at the target would overlap a static
    obstacle, a polygon obstacle or a wall. A robot's disk overlaps a polygon when
    its centre is inside the polygon or closer than its radius to an edge. Robots
    may start or end outside the arena (the paper's robots start on its corners).

    Examples
    --------
    >>> s = Scenario(name="one", robots=[{"name": "R1", "start": (0, 0), "target": (50, 0)}])
    >>> s.robots[0].initial_heading_rad
    0.0
    """

    name: Name
    description: str = ""
    reconstructed: bool = Field(
        False,
        description="true when (part of) the layout is a reconstruction, not given by the paper",
    )
    arena: ArenaSpec = ArenaSpec()
    time_limit: Number = Field(
        150.0, gt=0, le=TIME_LIMIT_MAX, description="simulated time limit [s]"
    )
    seed: Count = Field(
        0, ge=0, le=2**63 - 1, description="default seed of the run's random streams"
    )
    robots: list[RobotSpec] = Field(min_length=1)
    static_obstacles: list[StaticObstacleSpec] = []
    moving_obstacles: list[MovingObstacleSpec] = []
    walls: list[WallSpec] = []
    polygon_obstacles: list[PolygonObstacleSpec] = []
    pedestrians: list[PedestrianSpec] = []
    social_force: SocialForceSpec = SocialForceSpec()
    moving_polygons: list[MovingPolygonSpec] = []

    def all_walls(self) -> list[WallSpec]:
        """Every segment the simulator senses and collides with, in this order: the
        scenario's walls, the arena's four sides when ``arena.walls`` is true
        (``arena-south``, ``arena-east``, ``arena-north``, ``arena-west``), then the
        edges of every polygon obstacle, polygon by polygon, each edge named after
        its polygon (see :meth:`PolygonObstacleSpec.edges`).

        :meth:`wall_kinds` says which entry is which.
        """
        out = list(self.walls) + self._arena_walls()
        for poly in self.polygon_obstacles:
            out += poly.edges()
        return out

    def wall_kinds(self) -> list[str]:
        """The kind of every entry of :meth:`all_walls`, in the same order: ``"wall"``
        for walls and arena sides, ``"polygon"`` for polygon edges."""
        n_plain = len(self.walls) + len(self._arena_walls())
        n_edges = sum(len(p.vertices) for p in self.polygon_obstacles)
        return ["wall"] * n_plain + ["polygon"] * n_edges

    def _arena_walls(self) -> list[WallSpec]:
        if not self.arena.walls:
            return []
        w, h = self.arena.width, self.arena.height
        corners = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
        return [
            WallSpec(name=f"arena-{name}", a=corners[i], b=corners[(i + 1) % 4])
            for i, name in enumerate(["south", "east", "north", "west"])
        ]

    # -- layout validation -------------------------------------------------------------

    def _named_bodies(self) -> Iterator[tuple[str, str]]:
        """``(field path, name)`` of every named body, in document order."""
        groups = (
            "robots",
            "static_obstacles",
            "moving_obstacles",
            "walls",
            "polygon_obstacles",
            "pedestrians",
            "moving_polygons",
        )
        for group in groups:
            for i, body in enumerate(getattr(self, group)):
                if body.name:
                    yield f"{group}[{i}].name", body.name

    def _wall_paths(self) -> list[tuple[str, WallSpec]]:
        out = [(f"walls[{i}]", w) for i, w in enumerate(self.walls)]
        out += [("arena.walls", w) for w in self._arena_walls()]
        return out

    @model_validator(mode="after")
    def _check_layout(self) -> Scenario:
        seen: dict[str, str] = {}
        for path, name in self._named_bodies():
            if name in seen:
                raise FieldError(path, f"duplicate name '{name}' (also {seen[name]})")
            seen[name] = path

        walls = self._wall_paths()
        polys = self.polygon_obstacles
        starts = [_polygon_gaps([r.start for r in self.robots], p) for p in polys]
        movers = [
            _ring_gaps(
                [r.start for r in self.robots],
                mp.world_vertices(mp.path[0], mp.initial_heading_rad()),
            )
            for mp in self.moving_polygons
        ]
        targets = [_polygon_gaps([r.target for r in self.robots], p) for p in polys]
        for i, robot in enumerate(self.robots):
            r = robot.radius
            where = f"robots[{i}].start"
            for obs in self.static_obstacles:
                d = math.dist(robot.start, obs.center)
                if d < r + obs.radius:
                    raise FieldError(
                        where,
                        f"robot '{robot.name}' starts overlapping static obstacle "
                        f"'{obs.name}' (centres {_num(d)} apart, radii sum to "
                        f"{_num(r + obs.radius)})",
                    )
            for mob in self.moving_obstacles:
                d = math.dist(robot.start, mob.vertices[0])
                if d < r + mob.radius:
                    raise FieldError(
                        where,
                        f"robot '{robot.name}' starts overlapping moving obstacle "
                        f"'{mob.name}' at its first vertex (centres {_num(d)} apart, radii "
                        f"sum to {_num(r + mob.radius)})",
                    )
            for wall_path, wall in walls:
                d = _wall_distance(robot.start, wall)
                if d < r:
                    raise FieldError(
                        where,
                        f"robot '{robot.name}' starts overlapping wall "
                        f"{_wall_label(wall, wall_path)} (distance {_num(d)} < radius {_num(r)})",
                    )
            for poly, gaps in zip(polys, starts, strict=True):
                inside, d = gaps[i]
                if inside:
                    raise FieldError(
                        where,
                        f"robot '{robot.name}' starts inside polygon obstacle '{poly.name}'",
                    )
                if d < r:
                    raise FieldError(
                        where,
                        f"robot '{robot.name}' starts overlapping polygon obstacle "
                        f"'{poly.name}' (distance {_num(d)} to its boundary < radius {_num(r)})",
                    )
            for mp, gaps in zip(self.moving_polygons, movers, strict=True):
                inside, d = gaps[i]
                if inside or d < r:
                    raise FieldError(
                        where,
                        f"robot '{robot.name}' starts overlapping moving polygon '{mp.name}' "
                        "at t = 0 ("
                        + (
                            "its centre is inside the polygon"
                            if inside
                            else f"distance {_num(d)} to its boundary < radius {_num(r)}"
                        )
                        + ")",
                    )
            for j, other in enumerate(self.robots[:i]):
                d = math.dist(robot.start, other.start)
                if d < r + other.radius:
                    raise FieldError(
                        where,
                        f"robot '{robot.name}' starts overlapping robot '{other.name}' "
                        f"(robots[{j}]; centres {_num(d)} apart, radii sum to "
                        f"{_num(r + other.radius)})",
                    )

            where = f"robots[{i}].target"
            for obs in self.static_obstacles:
                d = math.dist(robot.target, obs.center)
                if d < r + obs.radius:
                    raise FieldError(
                        where,
                        f"unreachable: robot '{robot.name}' at its target would overlap "
                        f"static obstacle '{obs.name}' (centres {_num(d)} apart, radii sum "
                        f"to {_num(r + obs.radius)})",
                    )
            for wall_path, wall in walls:
                d = _wall_distance(robot.target, wall)
                if d < r:
                    raise FieldError(
                        where,
                        f"unreachable: robot '{robot.name}' at its target would overlap wall "
                        f"{_wall_label(wall, wall_path)} (distance {_num(d)} < radius {_num(r)})",
                    )
            for poly, gaps in zip(polys, targets, strict=True):
                inside, d = gaps[i]
                if inside:
                    raise FieldError(
                        where,
                        f"unreachable: the target of robot '{robot.name}' lies inside polygon "
                        f"obstacle '{poly.name}'",
                    )
                if d < r:
                    raise FieldError(
                        where,
                        f"unreachable: robot '{robot.name}' at its target would overlap polygon "
                        f"obstacle '{poly.name}' (distance {_num(d)} to its boundary < radius "
                        f"{_num(r)})",
                    )
        self._check_pedestrians(walls)
        return self

    def _check_pedestrians(self, walls: list[tuple[str, WallSpec]]) -> None:
        """No pedestrian starts overlapping a body (robot, obstacle, wall, polygon, a moving
        polygon at t = 0, an earlier pedestrian); no goal is unreachable (the disk at the
        goal overlapping a static obstacle, a wall or a polygon)."""
        polys = self.polygon_obstacles
        peds = self.pedestrians
        for i, ped in enumerate(peds):
            r = ped.radius
            checks = [("start", ped.start, True)]
            checks += [
                (f"goal[{g}]" if len(ped.goal) > 1 else "goal", p, False)
                for g, p in enumerate(ped.goal)
            ]
            for field, p, is_start in checks:
                where = f"pedestrians[{i}].{field}"
                what = (
                    f"pedestrian '{ped.name}' starts overlapping"
                    if is_start
                    else f"unreachable: pedestrian '{ped.name}' at {field} would overlap"
                )
                for obs in self.static_obstacles:
                    d = math.dist(p, obs.center)
                    if d < r + obs.radius:
                        raise FieldError(
                            where,
                            f"{what} static obstacle '{obs.name}' (centres {_num(d)} apart, "
                            f"radii sum to {_num(r + obs.radius)})",
                        )
                for wall_path, wall in walls:
                    d = _wall_distance(p, wall)
                    if d < r:
                        raise FieldError(
                            where,
                            f"{what} wall {_wall_label(wall, wall_path)} (distance "
                            f"{_num(d)} < radius {_num(r)})",
                        )
                for poly in polys:
                    inside, d = _polygon_gaps([p], poly)[0]
                    if inside or d < r:
                        raise FieldError(
                            where,
                            f"{what} polygon obstacle '{poly.name}' "
                            + (
                                "(inside it)"
                                if inside
                                else f"(distance {_num(d)} < radius {_num(r)})"
                            ),
                        )
                if not is_start:
                    continue
                for mp in self.moving_polygons:
                    ring = mp.world_vertices(mp.path[0], mp.initial_heading_rad())
                    inside, d = _ring_gaps([p], ring)[0]
                    if inside or d < r:
                        raise FieldError(
                            where,
                            f"{what} moving polygon '{mp.name}' at t = 0 "
                            + (
                                "(inside it)"
                                if inside
                                else f"(distance {_num(d)} < radius {_num(r)})"
                            ),
                        )
                for mob in self.moving_obstacles:
                    d = math.dist(p, mob.vertices[0])
                    if d < r + mob.radius:
                        raise FieldError(
                            where,
                            f"{what} moving obstacle '{mob.name}' at its first vertex "
                            f"(centres {_num(d)} apart, radii sum to {_num(r + mob.radius)})",
                        )
                for j, robot in enumerate(self.robots):
                    d = math.dist(p, robot.start)
                    if d < r + robot.radius:
                        raise FieldError(
                            where,
                            f"{what} robot '{robot.name}' (robots[{j}]; centres {_num(d)} "
                            f"apart, radii sum to {_num(r + robot.radius)})",
                        )
                for j, other in enumerate(peds[:i]):
                    d = math.dist(p, other.start)
                    if d < r + other.radius:
                        raise FieldError(
                            where,
                            f"{what} pedestrian '{other.name}' (pedestrians[{j}]; centres "
                            f"{_num(d)} apart, radii sum to {_num(r + other.radius)})",
                        )


def point_segment_distance(
    p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]
) -> float:
    """Distance from point ``p`` to the segment ``a``–``b`` [units]: the scalar form of
    :func:`fuzzynav.geometry.point_segment_distance`.

    Examples
    --------
    >>> point_segment_distance((0, 1), (-1, 0), (1, 0))
    1.0
    >>> point_segment_distance((3, 4), (0, 0), (0, 0))
    5.0
    """
    return float(_segment_distances([p], [a], [b])[0, 0])


def _wall_distance(p: tuple[float, float], wall: WallSpec) -> float:
    return point_segment_distance(p, wall.a, wall.b)


def _polygon_gaps(
    points: list[tuple[float, float]], poly: PolygonObstacleSpec
) -> list[tuple[bool, float]]:
    """``(inside, distance)`` for every point: whether it is strictly inside ``poly``, and
    its distance to the polygon's boundary [units] (the same point-segment distance the
    simulator's collision check uses on the edges)."""
    return _ring_gaps(points, poly.vertices)


def _ring_gaps(points: list[tuple[float, float]], v: list[Point]) -> list[tuple[bool, float]]:
    """:func:`_polygon_gaps` for the simple polygon of corners ``v`` [units, world frame]."""
    import shapely

    b = [v[(k + 1) % len(v)] for k in range(len(v))]
    d = _segment_distances(points, v, b).min(axis=1)
    xy = list(zip(*points, strict=True))
    inside = shapely.contains_xy(shapely.Polygon(v), xy[0], xy[1]) & (d > 0)
    return [(bool(i), float(x)) for i, x in zip(inside, d, strict=True)]


def _num(x: float) -> str:
    return f"{x:.3g}"


def _wall_label(wall: WallSpec, path: str) -> str:
    return f"'{wall.name}'" if wall.name else path
