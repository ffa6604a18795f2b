"""Frozen scenario specifications: robots, obstacles, walls, time limit.

A scenario is validated once, when it is built (from YAML by :mod:`fuzzynav.io`,
or in Python); after that nothing reads raw dicts. All positions are in the
world frame (x right, y up) in *units*; headings are in degrees,
counter-clockwise from +x.
"""

from __future__ import annotations

import math
from typing import Annotated

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    model_validator,
)


def _finite_point(p: tuple[float, float]) -> tuple[float, float]:
    return p


Point = Annotated[tuple[float, float], AfterValidator(_finite_point)]


class _Frozen(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class RobotSpec(_Frozen):
    """One robot: a disk of ``radius`` starting at ``start`` and driving to ``target``."""

    name: str
    start: Point = Field(description="initial centre [units, world frame]")
    target: Point = Field(description="goal position [units, world frame]")
    heading: float | None = Field(
        None,
        description="initial heading [deg, CCW from +x]; default: towards the target "
        '(the paper: "the robot will move ahead with the direction towards the target")',
    )
    radius: float = Field(4.0, gt=0, description="body radius r [units]")

    @property
    def initial_heading_rad(self) -> float:
        """Initial heading [rad, world frame]."""
        if self.heading is not None:
            return math.radians(self.heading)
        return math.atan2(self.target[1] - self.start[1], self.target[0] - self.start[0])


class StaticObstacleSpec(_Frozen):
    """A static disk obstacle."""

    name: str
    center: Point = Field(description="centre [units, world frame]")
    radius: float = Field(gt=0, description="radius [units]")


class MovingObstacleSpec(_Frozen):
    """A disk that follows a closed polyline forever (SPEC §8).

    Two vertices: back and forth (two segments, A->B then B->A). Three or more:
    around the polygon and back to the first vertex (as many segments as vertices).
    ``speeds`` are multiples of the robots' ``v_max``, one per segment, or a single
    value for all segments. The obstacle starts at the first vertex.
    """

    name: str
    radius: float = Field(gt=0, description="radius [units]")
    vertices: list[Point] = Field(min_length=2, description="polyline vertices [units]")
    speeds: list[Annotated[float, Field(gt=0)]] = Field(
        min_length=1, description="speed per segment [multiples of v_max]"
    )

    @property
    def n_segments(self) -> int:
        return 2 if len(self.vertices) == 2 else len(self.vertices)

    @model_validator(mode="after")
    def _check_speeds(self) -> MovingObstacleSpec:
        if len(self.speeds) not in (1, self.n_segments):
            raise ValueError(
                f"speeds: needs 1 value or one per segment ({self.n_segments}), "
                f"got {len(self.speeds)}"
            )
        for a, b in zip(self.vertices, self.vertices[1:], strict=False):
            if a == b:
                raise ValueError("vertices: two consecutive vertices are equal")
        return self

    def segment_speeds(self) -> list[float]:
        """Speed of every segment [multiples of v_max]."""
        if len(self.speeds) == 1:
            return self.speeds * self.n_segments
        return list(self.speeds)


class WallSpec(_Frozen):
    """A wall: a line segment from ``a`` to ``b`` (zero thickness)."""

    name: str = ""
    a: Point
    b: Point


class ArenaSpec(_Frozen):
    """The plane the robots move in. ``walls: true`` adds its four sides as walls."""

    width: float = Field(100.0, gt=0)
    height: float = Field(100.0, gt=0)
    walls: bool = False


class Scenario(_Frozen):
    """A complete, validated scenario.

    Examples
    --------
    >>> s = Scenario(name="one", robots=[{"name": "R1", "start": (0, 0), "target": (50, 0)}])
    >>> s.robots[0].initial_heading_rad
    0.0
    """

    name: str
    description: str = ""
    reconstructed: bool = Field(
        False,
        description="true when (part of) the layout is a reconstruction, not given by the paper",
    )
    arena: ArenaSpec = ArenaSpec()
    time_limit: float = Field(150.0, gt=0, description="simulated time limit [s]")
    seed: int = Field(0, ge=0, description="default seed of the run's random streams")
    robots: list[RobotSpec] = Field(min_length=1)
    static_obstacles: list[StaticObstacleSpec] = []
    moving_obstacles: list[MovingObstacleSpec] = []
    walls: list[WallSpec] = []

    def all_walls(self) -> list[WallSpec]:
        """The scenario's walls plus the arena's sides when ``arena.walls`` is true."""
        out = list(self.walls)
        if self.arena.walls:
            w, h = self.arena.width, self.arena.height
            corners = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
            for i, name in enumerate(["south", "east", "north", "west"]):
                out.append(WallSpec(name=f"arena-{name}", a=corners[i], b=corners[(i + 1) % 4]))
        return out
