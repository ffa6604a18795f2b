"""Scenario families: seeded generators of random scenarios, registered by name.

A *family* is a function that draws one layout (robots, obstacles, walls) from
seeded random streams and a few keyword parameters. :func:`generate` calls it
and returns a validated :class:`~fuzzynav.scenario.Scenario`, a plain scenario
that :func:`fuzzynav.io.dump_scenario` writes as an ordinary YAML file (moving
obstacles that "walk at random" get their whole closed path drawn at generation
time, so a run needs nothing but the file).

Every family:

- takes keyword parameters with defaults (:func:`family_parameters`); lengths
  are in *units* [world frame], moving-obstacle speeds are multiples of the
  robots' ``v_max`` (as in :class:`~fuzzynav.scenario.MovingObstacleSpec`), angles
  in degrees;
- places bodies by rejection sampling with a bounded number of attempts, and
  raises :class:`FamilyError` (a ``ValueError``) naming the parameter to change
  when a layout cannot be placed (too dense);
- keeps every robot's start and target disk at least :data:`SPARE` units clear of
  every obstacle, of the other robots' starts (resp. targets) and of every moving
  obstacle's whole path, so no robot starts in contact or is run over at rest;
- keeps obstacle surfaces at least ``2 r + SPARE`` apart (``r``: the robot radius),
  and every start and target outside the "filled" outline of each polygon inflated
  by the robot radius, so every target can be reached from its start (the free
  space around the obstacles is connected);
- rounds coordinates to 0.001 units and speeds to 0.001 v_max, so the YAML reads well
  (all checks are made on the rounded values);
- sets the scenario's ``time_limit`` to the largest per-robot limit of
  :func:`fuzzynav.metrics.time_limit_for` (straight-line distance at the default
  ``Config().robot.v_max``), and its ``seed`` to the generation seed.

Randomness: ``numpy.random.SeedSequence(seed)`` spawns one stream for the robots
and one for the obstacles, so changing an obstacle parameter does not move the
robots.

Scenario names are ``FAMILY-nN-sSEED`` (``N`` robots), for example ``circle-n8-s3``;
when a parameter other than ``n`` differs from its default, a 6-hex digest of those
parameters is inserted (``random-n4-1c9e2a-s0``), and the description lists them all.

Examples
--------
>>> s = generate("circle", seed=3, n=8)
>>> s.name, len(s.robots)
('circle-n8-s3', 8)
>>> family_parameters("circle")["radius"]
40.0
>>> generate("circle", seed=0, n=0)
Traceback (most recent call last):
...
fuzzynav.families.FamilyError: family 'circle': parameter 'n': must be at least 1, got 0
"""

from __future__ import annotations

import hashlib
import inspect
import itertools
import json
import math
import types
import typing
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import ValidationError

from fuzzynav import fpmath as fm
from fuzzynav.config import Config
from fuzzynav.errors import did_you_mean
from fuzzynav.geometry import point_segment_distance
from fuzzynav.metrics import time_limit_for
from fuzzynav.scenario import PolygonObstacleSpec, RobotSpec, Scenario

__all__ = [
    "DENSITY_MAX",
    "SPARE",
    "FamilyError",
    "Layout",
    "Streams",
    "family_description",
    "family_names",
    "family_parameters",
    "generate",
    "register_family",
]

#: Spare distance [units] kept between surfaces beyond touching: between a robot's
#: start or target disk and any obstacle or moving-obstacle path, between the starts
#: (and the targets) of two robots, and beyond the robot diameter between obstacles.
SPARE = 2.0

#: Rejection-sampling attempts per body before a family gives up.
ATTEMPTS = 2000

_ROBOT_RADIUS: float = RobotSpec.model_fields["radius"].default
_DECIMALS = 3

XY = tuple[float, float]
FloatArray = NDArray[np.float64]


class FamilyError(ValueError):
    """A family cannot generate a scenario: unknown family, bad parameter, or a layout
    too dense to place.

    Attributes
    ----------
    family : the family name asked for
    param : the parameter at fault ("" for an unknown family)
    reason : what is wrong, in words, on one line
    """

    def __init__(self, family: str, param: str, reason: str) -> None:
        self.family = family
        self.param = param
        self.reason = reason
        where = f"family '{family}'" + (f": parameter '{param}'" if param else "")
        super().__init__(f"{where}: {reason}")


@dataclass(frozen=True)
class Streams:
    """The random streams a family draws from: one for robots, one for obstacles."""

    robots: np.random.Generator
    obstacles: np.random.Generator

    @classmethod
    def from_seed(cls, seed: int) -> Streams:
        """Spawn both streams from ``numpy.random.SeedSequence(seed)``."""
        robots, obstacles = np.random.SeedSequence(seed).spawn(2)
        return cls(np.random.default_rng(robots), np.random.default_rng(obstacles))


@dataclass
class Layout:
    """What a family draws; :func:`generate` names the bodies and builds the scenario.

    Attributes
    ----------
    robots : ``(start, target)`` per robot [units, world frame]
    robot_radius : [units]
    arena : ``(width, height)`` [units]
    static : ``(centre, radius)`` per static disk
    moving : ``(radius, vertices, speeds)`` per moving obstacle (speeds x v_max)
    polygons : vertex lists of the polygon obstacles
    walls : ``(name, a, b)`` per wall
    pedestrians : one dict of :class:`~fuzzynav.scenario.PedestrianSpec` fields (but
        ``name``) per pedestrian
    moving_polygons : fields of each moving polygon but its name (``vertices``, ``path``,
        ``speeds``, ``heading``, ``angular_speed``: :class:`~fuzzynav.scenario.MovingPolygonSpec`)
    """

    robots: list[tuple[XY, XY]]
    robot_radius: float
    arena: tuple[float, float] = (100.0, 100.0)
    static: list[tuple[XY, float]] = field(default_factory=list)
    moving: list[tuple[float, list[XY], list[float]]] = field(default_factory=list)
    polygons: list[list[XY]] = field(default_factory=list)
    walls: list[tuple[str, XY, XY]] = field(default_factory=list)
    pedestrians: list[dict[str, Any]] = field(default_factory=list)
    moving_polygons: list[dict[str, Any]] = field(default_factory=list)


FamilyFunction = Callable[..., Layout]


@dataclass(frozen=True)
class _Family:
    name: str
    function: FamilyFunction
    defaults: dict[str, Any]
    kinds: dict[str, tuple[type, ...]]  # accepted types of every parameter


_FAMILIES: dict[str, _Family] = {}


# -- registry --------------------------------------------------------------------------


def register_family(name: str) -> Callable[[FamilyFunction], FamilyFunction]:
    """Decorator registering a family under ``name`` (refuses duplicates).

    The function is called as ``function(streams, **params)`` with a
    :class:`Streams` and returns a :class:`Layout`. Every other parameter must be
    keyword-only, with a default, annotated ``int``, ``float``, ``bool`` or
    ``str`` (optionally ``| None``); values given to :func:`generate` are checked
    against these types. The docstring's first line describes the family.
    """

    def deco(function: FamilyFunction) -> FamilyFunction:
        if name in _FAMILIES:
            raise ValueError(f"scenario family {name!r} is already registered")
        hints = typing.get_type_hints(function)
        params = list(inspect.signature(function).parameters.values())
        if not params or params[0].kind is not inspect.Parameter.POSITIONAL_OR_KEYWORD:
            raise TypeError(f"family {name!r}: the first parameter must take the Streams")
        defaults: dict[str, Any] = {}
        kinds: dict[str, tuple[type, ...]] = {}
        for p in params[1:]:
            if p.kind is not inspect.Parameter.KEYWORD_ONLY or p.default is inspect.Parameter.empty:
                raise TypeError(f"family {name!r}: parameter {p.name!r} must be keyword-only "
                                "with a default")  # fmt: skip
            defaults[p.name] = p.default
            kinds[p.name] = _accepted_types(hints.get(p.name))
        _FAMILIES[name] = _Family(name, function, defaults, kinds)
        return function

    return deco


def _accepted_types(annotation: Any) -> tuple[type, ...]:
    args = (
        typing.get_args(annotation)
        if isinstance(annotation, types.UnionType) or typing.get_origin(annotation) is typing.Union
        else (annotation,)
    )
    out = tuple(type(None) if a is None else a for a in args)
    if not all(a in (int, float, bool, str, type(None)) for a in out):
        raise TypeError(f"unsupported family parameter type {annotation!r}")
    return out


def family_names() -> list[str]:
    """Names of all registered families, sorted.

    Examples
    --------
    >>> family_names()  # doctest: +NORMALIZE_WHITESPACE
    ['circle', 'corridor', 'crossing', 'crowd', 'moving', 'moving-polygons', 'polygons',
     'random', 'random-walk']
    """
    return sorted(_FAMILIES)


def _family(name: str) -> _Family:
    try:
        return _FAMILIES[name]
    except KeyError:
        guess = did_you_mean(name, _FAMILIES)
        hint = f"did you mean '{guess}'? " if guess else ""
        raise FamilyError(
            name, "", f"unknown scenario family; {hint}(families: {', '.join(family_names())})"
        ) from None


def family_parameters(name: str) -> dict[str, Any]:
    """The parameters of family ``name`` and their defaults, in signature order.

    Raises
    ------
    FamilyError
        For an unknown family.
    """
    return dict(_family(name).defaults)


def family_description(name: str) -> str:
    """First line of the family's docstring (what it generates)."""
    doc = inspect.getdoc(_family(name).function) or ""
    return doc.strip().splitlines()[0] if doc.strip() else ""


def _checked(fam: _Family, params: dict[str, Any]) -> dict[str, Any]:
    """``params`` with types checked and ints widened to floats where floats are expected."""
    out = dict(fam.defaults)
    for key, value in params.items():
        if key not in fam.defaults:
            guess = did_you_mean(key, fam.defaults)
            hint = f"did you mean '{guess}'? " if guess else ""
            raise FamilyError(
                fam.name, key, f"unknown parameter; {hint}(parameters: {', '.join(fam.defaults)})"
            )
        kinds = fam.kinds[key]
        if value is None and type(None) in kinds:
            out[key] = None
        elif isinstance(value, bool):
            if bool not in kinds:
                raise FamilyError(fam.name, key, f"expected {_kind_words(kinds)}, got {value}")
            out[key] = value
        elif isinstance(value, int) and int in kinds:
            out[key] = value
        elif isinstance(value, int | float) and float in kinds:
            if not math.isfinite(value):
                raise FamilyError(fam.name, key, f"must be finite, got {value}")
            out[key] = float(value)
        elif isinstance(value, str) and str in kinds:
            out[key] = value
        else:
            raise FamilyError(fam.name, key, f"expected {_kind_words(kinds)}, got {value!r}")
    return out


def _kind_words(kinds: tuple[type, ...]) -> str:
    words = {int: "a whole number", float: "a number", bool: "true or false", str: "a string"}
    out = [words[k] for k in kinds if k in words]
    if type(None) in kinds:
        out.append("null")
    return " or ".join(out)


# -- generate --------------------------------------------------------------------------


def generate(name: str, seed: int, **params: Any) -> Scenario:
    """Generate one scenario of family ``name``.

    Parameters
    ----------
    name : a registered family (see :func:`family_names`)
    seed : whole number >= 0; the same family, seed and parameters give an identical
        scenario (and YAML file)
    **params : the family's parameters (see :func:`family_parameters`); missing ones
        take their defaults

    Returns
    -------
    Scenario
        Validated; ``dump_scenario`` / ``load_scenario`` give it back equal.

    Raises
    ------
    FamilyError
        (a ``ValueError``) for an unknown family, an unknown parameter, a value of the
        wrong type or out of range, or a layout too dense to place; the message names
        the parameter.
    """
    fam = _family(name)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise FamilyError(name, "seed", f"must be a whole number >= 0, got {seed!r}")
    seed = int(seed)
    values = _checked(fam, params)
    layout = fam.function(Streams.from_seed(seed), **values)
    return _scenario(fam, seed, values, layout)


def _scenario(fam: _Family, seed: int, values: dict[str, Any], layout: Layout) -> Scenario:
    v_max = Config().robot.v_max
    distances = [math.dist(s, t) for s, t in layout.robots]
    time_limit = float(np.max(time_limit_for(np.array(distances), v_max)))
    changed = {k: v for k, v in values.items() if v != fam.defaults[k] and k != "n"}
    n = len(layout.robots)
    tag = ""
    if changed:
        text = json.dumps(changed, sort_keys=True)
        tag = "-" + hashlib.sha256(text.encode()).hexdigest()[:6]
    listed = ", ".join(f"{k}={_show(v)}" for k, v in values.items())
    width, height = layout.arena
    data = {
        "name": f"{fam.name}-n{n}{tag}-s{seed}",
        "description": f"{fam.name} family (fuzzynav.families), seed {seed}: {listed}",
        "arena": {"width": width, "height": height, "walls": False},
        "time_limit": time_limit,
        "seed": seed,
        "robots": [
            {"name": f"R{i + 1}", "start": s, "target": t, "radius": layout.robot_radius}
            for i, (s, t) in enumerate(layout.robots)
        ],
        "static_obstacles": [
            {"name": f"O{i + 1}", "center": c, "radius": r}
            for i, (c, r) in enumerate(layout.static)
        ],
        "moving_obstacles": [
            {"name": f"M{i + 1}", "radius": r, "vertices": v, "speeds": sp}
            for i, (r, v, sp) in enumerate(layout.moving)
        ],
        "polygon_obstacles": [
            {"name": f"P{i + 1}", "vertices": v} for i, v in enumerate(layout.polygons)
        ],
        "walls": [{"name": w, "a": a, "b": b} for w, a, b in layout.walls],
    }
    if layout.pedestrians:
        data["pedestrians"] = [
            {"name": f"H{i + 1}", **ped} for i, ped in enumerate(layout.pedestrians)
        ]
    if layout.moving_polygons:
        data["moving_polygons"] = [
            {"name": f"Q{i + 1}", **mp} for i, mp in enumerate(layout.moving_polygons)
        ]
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:  # e.g. parameters that put a coordinate beyond 1e6
        from fuzzynav.errors import from_validation_error

        why = from_validation_error(exc, Scenario)
        raise FamilyError(fam.name, "", f"the generated scenario is invalid: {why}") from None


def _show(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


# -- checks and sampling helpers ----------------------------------------------------------


def _q(x: float) -> float:
    """Round to the precision written to YAML."""
    return round(float(x), _DECIMALS)


def _qp(p: Sequence[float] | FloatArray) -> XY:
    return (_q(p[0]), _q(p[1]))


class _Check:
    """Range checks on one family's parameters, raising :class:`FamilyError`."""

    def __init__(self, family: str) -> None:
        self.family = family

    def fail(self, param: str, reason: str) -> FamilyError:
        return FamilyError(self.family, param, reason)

    def at_least(self, param: str, value: float, low: float) -> None:
        if value < low:
            raise self.fail(param, f"must be at least {_show(low)}, got {_show(value)}")

    def positive(self, param: str, value: float) -> None:
        if value <= 0:
            raise self.fail(param, f"must be greater than 0, got {_show(value)}")

    def between(self, param: str, value: float, low: float, high: float) -> None:
        if not low <= value <= high:
            raise self.fail(
                param, f"must be between {_show(low)} and {_show(high)}, got {_show(value)}"
            )

    def ordered(self, low_param: str, low: float, high_param: str, high: float) -> None:
        if low > high:
            raise self.fail(
                low_param, f"must not exceed {high_param} ({_show(high)}), got {_show(low)}"
            )


def _far_from_points(p: XY, points: list[XY], distance: float) -> bool:
    return all(math.dist(p, q) >= distance for q in points)


def _robot_pairs(
    rng: np.random.Generator,
    check: _Check,
    n: int,
    r: float,
    sample: Callable[[np.random.Generator], tuple[XY, XY]],
    *,
    accept: Callable[[XY, XY], bool] | None = None,
    param: str = "n",
) -> list[tuple[XY, XY]]:
    """``n`` rounded ``(start, target)`` pairs, starts pairwise ``>= 2 r + SPARE`` apart,
    and targets too; ``sample`` draws one pair, ``accept`` may refuse it."""
    pairs: list[tuple[XY, XY]] = []
    sep = 2 * r + SPARE
    for i in range(n):
        for _ in range(ATTEMPTS):
            s, t = sample(rng)
            s, t = _qp(s), _qp(t)
            if accept is not None and not accept(s, t):
                continue
            if _far_from_points(s, [p[0] for p in pairs], sep) and _far_from_points(
                t, [p[1] for p in pairs], sep
            ):
                pairs.append((s, t))
                break
        else:
            raise check.fail(
                param,
                f"could place only {i} of {n} robots in {ATTEMPTS} attempts (too crowded); "
                f"use fewer robots or more room",
            )
    return pairs


def _box_pairs(
    rng: np.random.Generator, check: _Check, n: int, r: float, size: float, min_distance: float
) -> list[tuple[XY, XY]]:
    """Random start/target pairs in the box ``[r + SPARE, size - r - SPARE]^2``, each
    target at least ``min_distance`` from its start."""
    lo, hi = r + SPARE, size - r - SPARE
    if hi <= lo:
        raise check.fail("size", f"too small for robots of radius {_show(r)}, got {_show(size)}")
    if min_distance > (hi - lo) * math.sqrt(2):
        raise check.fail(
            "min_distance",
            f"no two points of the box are {_show(min_distance)} apart (the diagonal is "
            f"{_show((hi - lo) * math.sqrt(2))})",
        )

    def sample(g: np.random.Generator) -> tuple[XY, XY]:
        s, t = g.uniform(lo, hi, size=(2, 2))
        return (s[0], s[1]), (t[0], t[1])

    return _robot_pairs(
        rng, check, n, r, sample, accept=lambda s, t: math.dist(s, t) >= min_distance
    )


def _endpoints(pairs: list[tuple[XY, XY]]) -> list[XY]:
    return [p for pair in pairs for p in pair]


def _path_clear(vertices: list[XY], closed: bool, points: list[XY], distance: float) -> bool:
    """True when every segment of the path is at least ``distance`` from every point."""
    if not points:
        return True
    v = np.asarray(vertices, dtype=float)
    a, b = v, np.roll(v, -1, axis=0)
    if not closed:
        a, b = v[:-1], v[1:]
    return bool(point_segment_distance(np.asarray(points), a, b).min() >= distance)


def _speeds(rng: np.random.Generator, count: int, low: float, high: float) -> list[float]:
    return [max(_q(x), 0.001) for x in rng.uniform(low, high, size=count)]


def _check_common(
    check: _Check, *, n: int | None = None, robot_radius: float, size: float | None = None
) -> None:
    if n is not None:
        check.at_least("n", n, 1)
    check.positive("robot_radius", robot_radius)
    if size is not None:
        check.positive("size", size)


def _check_moving(
    check: _Check,
    m: int,
    radius_min: float,
    radius_max: float,
    speed_min: float,
    speed_max: float,
) -> None:
    check.at_least("m", m, 0)
    check.positive("radius_min", radius_min)
    check.ordered("radius_min", radius_min, "radius_max", radius_max)
    check.positive("speed_min", speed_min)
    check.ordered("speed_min", speed_min, "speed_max", speed_max)


# -- the families ------------------------------------------------------------------------


@register_family("circle")
def circle(
    streams: Streams,
    *,
    n: int = 8,
    radius: float = 40.0,
    jitter: float = 1.0,
    robot_radius: float = _ROBOT_RADIUS,
) -> Layout:
    """Antipodal swap: n robots evenly spaced on a circle, each driving to the opposite point.

    Parameters: ``n`` robots; ``radius`` of the circle [units], centred in a square
    arena of side ``max(100, 2 (radius + 2 robot_radius))``; each start is moved by
    a seeded offset of at most ``jitter`` units, and its target is the exact
    antipode of the moved start (through the centre).
    """
    check = _Check("circle")
    _check_common(check, n=n, robot_radius=robot_radius)
    check.positive("radius", radius)
    check.at_least("jitter", jitter, 0.0)
    r = robot_radius
    need = 2 * r + SPARE
    chord = 2 * radius * fm.sin(math.pi / n) if n > 1 else math.inf
    if chord - 2 * jitter < need:
        raise check.fail(
            "n",
            f"{n} robots of radius {_show(r)} do not fit on a circle of radius "
            f"{_show(radius)} with jitter {_show(jitter)} (neighbours {chord:.3g} apart, "
            f"need {need:.3g} + 2 jitter); use fewer robots or a larger radius",
        )
    side = max(100.0, 2 * (radius + 2 * r))
    c = side / 2
    rng = streams.robots
    pairs = []
    for i in range(n):
        angle = 2 * math.pi * i / n
        rho = jitter * math.sqrt(rng.uniform())
        phi = rng.uniform(0, 2 * math.pi)
        s = _qp((c + radius * fm.cos(angle) + rho * fm.cos(phi),
                 c + radius * fm.sin(angle) + rho * fm.sin(phi)))  # fmt: skip
        pairs.append((s, _qp((2 * c - s[0], 2 * c - s[1]))))
    return Layout(robots=pairs, robot_radius=r, arena=(side, side))


@register_family("random")
def random_disks(
    streams: Streams,
    *,
    n: int = 4,
    density: float = 0.08,
    k: int | None = None,
    radius_min: float = 3.0,
    radius_max: float = 8.0,
    size: float = 100.0,
    min_distance: float = 50.0,
    robot_radius: float = _ROBOT_RADIUS,
) -> Layout:
    """Random start/target pairs in a square box with static disks at a given density.

    Parameters: ``n`` robots with starts and targets in the ``size`` x ``size`` box,
    each target at least ``min_distance`` from its start; static disks of radius
    uniform in [``radius_min``, ``radius_max``], as many as cover a fraction
    ``density`` (at most :data:`DENSITY_MAX`) of the box on average (``round(density
    size^2 / (pi E[R^2]))``), or exactly ``k`` when ``k`` is given (then ``density`` is
    not used). A count that cannot fit (more than a hexagonal packing of the disks'
    spacing allows) is refused before anything is drawn; below that the placement falls
    back on a grid and restarts (``_place_disks``) before it gives up.
    """
    check = _Check("random")
    _check_common(check, n=n, robot_radius=robot_radius, size=size)
    check.between("density", density, 0.0, DENSITY_MAX)
    check.positive("radius_min", radius_min)
    check.ordered("radius_min", radius_min, "radius_max", radius_max)
    check.at_least("min_distance", min_distance, 0.0)
    if k is not None:
        check.at_least("k", k, 0)
        count, param = k, "k"
    else:
        # x * x, not x**2: Python's float power calls libm's pow (CPU-dependent bits)
        r_lo, r_hi = radius_min, radius_max
        mean_area = math.pi * (r_lo * r_lo + r_lo * r_hi + r_hi * r_hi) / 3
        count, param = round(density * size * size / mean_area), "density"
    r = robot_radius
    # no more centres fit, 2 radius_min + 2 r + SPARE apart, than a hexagonal packing of
    # their half-spacing disks in the box grown by that spacing
    sep = 2 * radius_min + 2 * r + SPARE
    most = math.floor(2 * (size + sep) * (size + sep) / (math.sqrt(3) * sep * sep))
    if count > most:
        raise check.fail(
            param, f"{count} static disks asked, at most {most} fit in the box (too dense)"
        )
    pairs = _box_pairs(streams.robots, check, n, r, size, min_distance)
    disks = _place_disks(
        streams.obstacles, check, count, param, (radius_min, radius_max), size, pairs, r
    )
    return Layout(robots=pairs, robot_radius=r, arena=(size, size), static=disks)


#: Spacing [units] of the grid of candidate centres ``_place_disks`` falls back on.
_FALLBACK_GRID = 0.5

#: Times ``_place_disks`` starts the whole placement again before it gives up.
RESTARTS = 10

#: Densest ``random`` layout accepted: the benchmark's densest; with the default radii,
#: box and robots every seed places (tests/test_families.py checks 250 seeds).
DENSITY_MAX = 0.2


def _place_disks(
    rng: np.random.Generator,
    check: _Check,
    count: int,
    param: str,
    radii: tuple[float, float],
    size: float,
    pairs: list[tuple[XY, XY]],
    r: float,
) -> list[tuple[XY, float]]:
    """``count`` static disks ``(centre, radius)`` clear of the robots' ends and of each other.

    Each disk is drawn by rejection sampling (``ATTEMPTS`` tries: radius uniform in
    ``radii``, centre uniform in the box). When that fails, a deterministic fallback
    takes the point of a ``_FALLBACK_GRID``-unit grid where the drawn radius (or else
    ``radii[0]``) fits most tightly, for
    that disk and every later one (the box is nearly full: rejection would fail). When
    even that finds no room (the disks placed so far jam the box), the placement starts
    again from nothing, with the next draws of ``rng``, up to ``RESTARTS`` times. The
    result is a function of the seed. A layout that works by rejection sampling alone
    is the one the generator always gave; the fallback only changes layouts that used
    to fail.
    """
    ends = _endpoints(pairs)
    grid = np.round(np.arange(0.0, size + 1e-9, _FALLBACK_GRID), _DECIMALS)
    gx, gy = (a.ravel() for a in np.meshgrid(grid, grid, indexing="ij"))
    best = 0
    for _ in range(RESTARTS + 1):
        disks: list[tuple[XY, float]] = []
        jammed = False  # once rejection sampling has failed, use the grid only
        for _ in range(count):
            disk = None if jammed else _draw_disk(rng, radii, size, ends, disks, r)
            if disk is None:
                jammed = True
                disk = _grid_disk(rng, radii, gx, gy, ends, disks, r)
            if disk is None:
                break
            disks.append(disk)
        if len(disks) == count:
            return disks
        best = max(best, len(disks))
    raise check.fail(
        param,
        f"could place only {best} of {count} static disks in {RESTARTS + 1} tries (too dense)",
    )


def _disk_fits(
    c: XY, radius: float, ends: list[XY], disks: list[tuple[XY, float]], r: float
) -> bool:
    """The promise of ``random``: clear of every robot end and of every placed disk."""
    return _far_from_points(c, ends, radius + r + SPARE) and all(
        math.dist(c, c2) >= radius + r2 + 2 * r + SPARE for c2, r2 in disks
    )


def _draw_disk(
    rng: np.random.Generator,
    radii: tuple[float, float],
    size: float,
    ends: list[XY],
    disks: list[tuple[XY, float]],
    r: float,
) -> tuple[XY, float] | None:
    """One disk by rejection sampling, or None after ``ATTEMPTS`` tries."""
    for _ in range(ATTEMPTS):
        radius = round(float(rng.uniform(*radii)), 2)
        c = _qp(rng.uniform(0.0, size, size=2))
        if _disk_fits(c, radius, ends, disks, r):
            return c, radius
    return None


def _grid_disk(
    rng: np.random.Generator,
    radii: tuple[float, float],
    gx: FloatArray,
    gy: FloatArray,
    ends: list[XY],
    disks: list[tuple[XY, float]],
    r: float,
) -> tuple[XY, float] | None:
    """One disk on the grid point that fits most tightly (least slack to its nearest
    constraint, so it wastes the least room), or None when no grid point fits."""
    drawn = round(float(rng.uniform(*radii)), 2)
    for radius in dict.fromkeys((drawn, radii[0])):
        slack = np.full(gx.shape, np.inf)
        for (x, y), need in [(e, radius + r + SPARE) for e in ends] + [
            (c2, radius + r2 + 2 * r + SPARE) for c2, r2 in disks
        ]:
            slack = np.minimum(slack, fm.np_hypot(gx - x, gy - y) - need)
        slack = np.where(slack >= 1e-9, slack, np.inf)
        k = int(np.argmin(slack))
        if np.isfinite(slack[k]):
            c = (float(gx[k]), float(gy[k]))
            if _disk_fits(c, radius, ends, disks, r):
                return c, radius
    return None


def _random_polylines(
    rng: np.random.Generator,
    check: _Check,
    m: int,
    draw: Callable[[np.random.Generator, float], list[XY] | None],
    radii: tuple[float, float],
    speeds: tuple[float, float],
    keep_clear: list[XY],
    r: float,
) -> list[tuple[float, list[XY], list[float]]]:
    """``m`` moving obstacles whose closed paths stay ``radius + r + SPARE`` from the
    ``keep_clear`` points; ``draw(rng, clearance)`` proposes a path (or None)."""
    out: list[tuple[float, list[XY], list[float]]] = []
    for i in range(m):
        for _ in range(ATTEMPTS):
            radius = round(float(rng.uniform(*radii)), 2)
            clearance = radius + r + SPARE
            verts = draw(rng, clearance)
            if verts is None or not _path_clear(verts, True, keep_clear, clearance):
                continue
            n_segments = 2 if len(verts) == 2 else len(verts)
            out.append((radius, verts, _speeds(rng, n_segments, *speeds)))
            break
        else:
            raise check.fail(
                "m",
                f"could place only {i} of {m} moving obstacles in {ATTEMPTS} attempts with "
                "paths clear of every start and target (too crowded)",
            )
    return out


_MIN_SEGMENT = 10.0  # shortest segment of a generated moving-obstacle path [units]


@register_family("moving")
def moving(
    streams: Streams,
    *,
    n: int = 4,
    m: int = 4,
    vertices_max: int = 3,
    radius_min: float = 2.5,
    radius_max: float = 4.0,
    speed_min: float = 0.3,
    speed_max: float = 0.9,
    size: float = 100.0,
    min_distance: float = 50.0,
    robot_radius: float = _ROBOT_RADIUS,
) -> Layout:
    """Random start/target pairs and moving obstacles on random closed polylines.

    Parameters: ``n`` robots as in ``random``; ``m`` moving obstacles, each with 2 to
    ``vertices_max`` vertices uniform in the box (2: back and forth), segments at
    least 10 units long, radius uniform in [``radius_min``, ``radius_max``] and a
    speed per segment uniform in [``speed_min``, ``speed_max``] x v_max. No path comes
    within reach of a start or a target.
    """
    check = _Check("moving")
    _check_common(check, n=n, robot_radius=robot_radius, size=size)
    _check_moving(check, m, radius_min, radius_max, speed_min, speed_max)
    check.at_least("vertices_max", vertices_max, 2)
    check.at_least("min_distance", min_distance, 0.0)
    r = robot_radius
    pairs = _box_pairs(streams.robots, check, n, r, size, min_distance)

    def draw(g: np.random.Generator, clearance: float) -> list[XY] | None:
        k = int(g.integers(2, vertices_max + 1))
        verts = [_qp(p) for p in g.uniform(0.0, size, size=(k, 2))]
        ring = verts + ([verts[0]] if k > 2 else [])
        if any(math.dist(a, b) < _MIN_SEGMENT for a, b in itertools.pairwise(ring)):
            return None
        return verts

    mov = _random_polylines(
        streams.obstacles, check, m, draw, (radius_min, radius_max),
        (speed_min, speed_max), _endpoints(pairs), r,
    )  # fmt: skip
    return Layout(robots=pairs, robot_radius=r, arena=(size, size), moving=mov)


@register_family("random-walk")
def random_walk(
    streams: Streams,
    *,
    n: int = 4,
    m: int = 3,
    waypoints: int = 8,
    step_min: float = 10.0,
    step_max: float = 30.0,
    turn: float = 60.0,
    radius_min: float = 2.5,
    radius_max: float = 4.0,
    speed_min: float = 0.2,
    speed_max: float = 0.8,
    size: float = 100.0,
    min_distance: float = 50.0,
    robot_radius: float = _ROBOT_RADIUS,
) -> Layout:
    """Random start/target pairs and obstacles moving along seeded random-walk waypoints.

    Each of the ``m`` obstacles follows ``waypoints`` waypoints drawn as a random
    walk inside the box: steps of length uniform in [``step_min``, ``step_max``],
    the heading turning by a normal angle of std ``turn`` degrees at each waypoint;
    the last waypoint joins the first (a closed polyline, generated once, so the
    scenario is a plain file). A speed per segment, uniform in [``speed_min``,
    ``speed_max``] x v_max, so the obstacle also changes speed at random. No path
    comes within reach of a start or a target.
    """
    check = _Check("random-walk")
    _check_common(check, n=n, robot_radius=robot_radius, size=size)
    _check_moving(check, m, radius_min, radius_max, speed_min, speed_max)
    check.at_least("waypoints", waypoints, 3)
    check.positive("step_min", step_min)
    check.ordered("step_min", step_min, "step_max", step_max)
    check.at_least("turn", turn, 0.0)
    check.at_least("min_distance", min_distance, 0.0)
    r = robot_radius
    pairs = _box_pairs(streams.robots, check, n, r, size, min_distance)
    keep_clear = _endpoints(pairs)

    def draw(g: np.random.Generator, clearance: float) -> list[XY] | None:
        verts = [_qp(g.uniform(0.0, size, size=2))]
        heading = g.uniform(-math.pi, math.pi)
        points = np.asarray(keep_clear, dtype=float).reshape(-1, 2)
        for _ in range(waypoints - 1):
            # 50 candidate steps at once; the first that stays in the box and clear of
            # every start and target is taken (none: redraw the whole walk)
            h = heading + math.radians(turn) * fm.standard_normal(g, 50)
            length = g.uniform(step_min, step_max, size=50)
            here = np.array(verts[-1])
            ends = np.round(here + length[:, None] * np.stack([fm.np_cos(h), fm.np_sin(h)], 1), 3)
            ok = np.all((ends >= 0.0) & (ends <= size), axis=1)
            if len(points):
                starts = np.broadcast_to(here, ends.shape)
                ok &= point_segment_distance(points, starts, ends).min(axis=0) >= clearance
            if not ok.any():
                return None
            k = int(np.argmax(ok))
            verts.append(_qp(ends[k]))
            heading = float(h[k])
        if math.dist(verts[-1], verts[0]) < 1.0:  # the closing segment would vanish
            return None
        return verts

    mov = _random_polylines(
        streams.obstacles, check, m, draw, (radius_min, radius_max),
        (speed_min, speed_max), keep_clear, r,
    )  # fmt: skip
    return Layout(robots=pairs, robot_radius=r, arena=(size, size), moving=mov)


@register_family("polygons")
def polygons(
    streams: Streams,
    *,
    n: int = 4,
    k: int = 5,
    vertices_min: int = 5,
    vertices_max: int = 9,
    extent_min: float = 6.0,
    extent_max: float = 14.0,
    concave_fraction: float = 0.5,
    size: float = 100.0,
    min_distance: float = 50.0,
    robot_radius: float = _ROBOT_RADIUS,
) -> Layout:
    """Random start/target pairs and irregular polygon obstacles, some non-convex.

    Each of the ``k`` polygons is star-shaped around a random centre in the box:
    ``vertices_min`` to ``vertices_max`` vertices at random angles, at distances up
    to an outer radius uniform in [``extent_min``, ``extent_max``]. A fraction
    ``concave_fraction`` of them (rounded) are non-convex, with vertices pulled in to
    35-100 % of the outer radius and at least 10 % of their convex hull's area missing;
    the others are the convex hull of vertices at 80-100 %. Polygons keep
    ``2 robot_radius + SPARE`` apart, and no start or target lies within
    ``robot_radius + SPARE`` of one or in a pocket a robot cannot enter.
    """
    from shapely.geometry import Point as ShapelyPoint
    from shapely.geometry import Polygon

    check = _Check("polygons")
    _check_common(check, n=n, robot_radius=robot_radius, size=size)
    check.at_least("k", k, 0)
    check.at_least("vertices_min", vertices_min, 3)
    check.ordered("vertices_min", vertices_min, "vertices_max", vertices_max)
    check.positive("extent_min", extent_min)
    check.ordered("extent_min", extent_min, "extent_max", extent_max)
    check.between("concave_fraction", concave_fraction, 0.0, 1.0)
    check.at_least("min_distance", min_distance, 0.0)
    r = robot_radius
    pairs = _box_pairs(streams.robots, check, n, r, size, min_distance)
    ends = [ShapelyPoint(p) for p in _endpoints(pairs)]
    n_concave = round(concave_fraction * k)
    rng = streams.obstacles

    placed: list[list[XY]] = []
    halos: list[Any] = []  # each polygon inflated by r + SPARE / 2, holes filled
    for i in range(k):
        concave = i < n_concave
        for _ in range(ATTEMPTS):
            verts = _star_polygon(rng, vertices_min, vertices_max, extent_min, extent_max,
                                  size, concave)  # fmt: skip
            if verts is None:
                continue
            poly = Polygon(verts)
            if any(poly.distance(p) < r + SPARE for p in ends):
                continue
            outline = Polygon(poly.buffer(r + SPARE).exterior)
            if any(outline.contains(p) for p in ends):  # a start/target in a closed pocket
                continue
            halo = Polygon(poly.buffer(r + SPARE / 2).exterior)
            if any(halo.intersects(h) for h in halos):
                continue
            placed.append(verts)
            halos.append(halo)
            break
        else:
            raise check.fail(
                "k", f"could place only {i} of {k} polygons in {ATTEMPTS} attempts (too dense)"
            )
    return Layout(robots=pairs, robot_radius=r, arena=(size, size), polygons=placed)


def _star_polygon(
    rng: np.random.Generator,
    vertices_min: int,
    vertices_max: int,
    extent_min: float,
    extent_max: float,
    size: float,
    concave: bool,
) -> list[XY] | None:
    """Vertices of a random polygon star-shaped about a random centre, or None when the
    draw fails (not simple after rounding, or convex when a non-convex one was asked)."""
    from shapely.geometry import MultiPoint, Polygon

    count = int(rng.integers(vertices_min, vertices_max + 1))
    gaps = rng.uniform(0.5, 1.5, size=count)
    angles = rng.uniform(0, 2 * math.pi) + 2 * math.pi * np.cumsum(gaps) / gaps.sum()
    outer = rng.uniform(extent_min, extent_max)
    scale = rng.uniform(0.35, 1.0, size=count) if concave else rng.uniform(0.8, 1.0, size=count)
    c = rng.uniform(0.0, size, size=2)
    pts = [
        _qp((c[0] + outer * s * fm.cos(a), c[1] + outer * s * fm.sin(a)))
        for a, s in zip(angles, scale, strict=True)
    ]
    if not concave:
        hull = MultiPoint(pts).convex_hull
        if hull.geom_type != "Polygon":
            return None
        pts = [(float(x), float(y)) for x, y in list(hull.exterior.coords)[:-1]]
    try:
        spec = PolygonObstacleSpec(name="P", vertices=pts)
    except ValidationError:
        return None
    poly = Polygon(spec.vertices)
    if concave and poly.convex_hull.area - poly.area < 0.1 * poly.convex_hull.area:
        return None
    return [(float(x), float(y)) for x, y in spec.vertices]


def _shape(kind: str, a: float, b: float) -> list[XY]:
    """Corners of a shape of the ``moving-polygons`` family in its body frame, for a
    length ``a`` and a width ``b`` [units], the body origin at the middle: a box, a cart
    (a box with a pointed nose towards +x) or an L."""
    h, w = a / 2, b / 2
    if kind == "box":
        pts = [(-h, -w), (h, -w), (h, w), (-h, w)]
    elif kind == "cart":
        pts = [(-h, -w), (0.6 * h, -w), (h, 0.0), (0.6 * h, w), (-h, w)]
    else:  # "L": the long arm along the bottom, the short one up the -x end, both t thick
        t = max(w * 0.8, 0.5)
        pts = [(-h, -w), (h, -w), (h, -w + t), (-h + t, -w + t), (-h + t, w), (-h, w)]
    return [_qp(p) for p in pts]


_SHAPES = ("box", "cart", "L")


@register_family("moving-polygons")
def moving_polygons(
    streams: Streams,
    *,
    n: int = 4,
    k: int = 3,
    length_min: float = 6.0,
    length_max: float = 14.0,
    width_min: float = 3.0,
    width_max: float = 6.0,
    speed_min: float = 0.2,
    speed_max: float = 0.6,
    spin_max: float = 60.0,
    follow_fraction: float = 0.34,
    path_min: float = 30.0,
    size: float = 100.0,
    min_distance: float = 50.0,
    robot_radius: float = _ROBOT_RADIUS,
) -> Layout:
    """Random start/target pairs and rigid polygons (boxes, carts, L-shapes) sweeping
    through the area on back-and-forth paths, turning as they go.

    Each of the ``k`` moving polygons is one of the three shapes (uniformly), of length
    uniform in [``length_min``, ``length_max``] and width in [``width_min``,
    ``width_max``]; it travels back and forth between two points of the box at least
    ``path_min`` apart, at a speed uniform in [``speed_min``, ``speed_max``] x v_max
    per leg. A fraction ``follow_fraction`` of them (rounded) keep their heading along
    the path (``heading: path``, turning about at each end); the others spin at a rate
    uniform in [-``spin_max``, ``spin_max``] deg/s from a random heading. No start or
    target lies within ``robot_radius + SPARE`` of the area a polygon sweeps (its path
    widened by its farthest corner). Meant to be run with continuous collision checking
    (the built-in configuration ``continuous``).
    """
    check = _Check("moving-polygons")
    _check_common(check, n=n, robot_radius=robot_radius, size=size)
    check.at_least("k", k, 0)
    check.positive("length_min", length_min)
    check.ordered("length_min", length_min, "length_max", length_max)
    check.positive("width_min", width_min)
    check.ordered("width_min", width_min, "width_max", width_max)
    check.positive("speed_min", speed_min)
    check.ordered("speed_min", speed_min, "speed_max", speed_max)
    check.at_least("spin_max", spin_max, 0.0)
    check.between("follow_fraction", follow_fraction, 0.0, 1.0)
    check.positive("path_min", path_min)
    check.at_least("min_distance", min_distance, 0.0)
    if path_min > size * math.sqrt(2):
        raise check.fail(
            "path_min", f"no two points of the box are {_show(path_min)} apart, got {size}"
        )
    r = robot_radius
    pairs = _box_pairs(streams.robots, check, n, r, size, min_distance)
    keep_clear = _endpoints(pairs)
    n_follow = round(follow_fraction * k)
    rng = streams.obstacles
    out: list[dict[str, Any]] = []
    for i in range(k):
        for _ in range(ATTEMPTS):
            kind = _SHAPES[int(rng.integers(len(_SHAPES)))]
            a = _q(rng.uniform(length_min, length_max))
            b = _q(min(rng.uniform(width_min, width_max), a))
            verts = _shape(kind, a, b)
            reach = max(fm.hypot(x, y) for x, y in verts)
            path = [_qp(p) for p in rng.uniform(0.0, size, size=(2, 2))]
            if math.dist(path[0], path[1]) < path_min:
                continue
            if not _path_clear(path, False, keep_clear, reach + r + SPARE):
                continue
            spec: dict[str, Any] = {
                "vertices": verts,
                "path": path,
                "speeds": _speeds(rng, 2, speed_min, speed_max),
            }
            if i < n_follow:
                spec["heading"] = "path"
            else:
                spec["heading"] = _q(rng.uniform(-180.0, 180.0))
                spec["angular_speed"] = _q(rng.uniform(-spin_max, spin_max))
            out.append(spec)
            break
        else:
            raise check.fail(
                "k",
                f"could place only {i} of {k} moving polygons in {ATTEMPTS} attempts with "
                "swept areas clear of every start and target (too crowded)",
            )
    return Layout(robots=pairs, robot_radius=r, arena=(size, size), moving_polygons=out)


@register_family("corridor")
def corridor(
    streams: Streams,
    *,
    n: int = 4,
    length: float = 100.0,
    width: float = 30.0,
    zone: float = 25.0,
    robot_radius: float = _ROBOT_RADIUS,
) -> Layout:
    """A corridor between two walls with robots entering from both ends (oncoming).

    The corridor runs along x from 0 to ``length`` between walls at y = 0 and
    y = ``width``. ``ceil(n / 2)`` robots start in the west end zone (x up to
    ``zone``) and drive to random targets in the east end zone; the other
    ``floor(n / 2)`` do the opposite. Positions inside the zones are random.
    """
    check = _Check("corridor")
    _check_common(check, n=n, robot_radius=robot_radius)
    r = robot_radius
    check.positive("length", length)
    if width < 2 * (r + SPARE):
        raise check.fail(
            "width", f"must be at least {_show(2 * (r + SPARE))} for robots of radius "
            f"{_show(r)}, got {_show(width)}",
        )  # fmt: skip
    lo = r + SPARE
    high = (length - 2 * r - SPARE) / 2  # the two end zones keep the groups apart
    if not lo <= zone <= high:
        raise check.fail(
            "zone", f"must be between {_show(lo)} and {_show(high)} for a corridor of length "
            f"{_show(length)}, got {_show(zone)}",
        )  # fmt: skip
    n_east = (n + 1) // 2

    def sample(g: np.random.Generator) -> tuple[XY, XY]:
        xs = g.uniform(lo, zone, size=2)
        ys = g.uniform(lo, width - lo, size=2)
        return (xs[0], ys[0]), (length - xs[1], ys[1])

    east = _robot_pairs(streams.robots, check, n_east, r, sample)
    west_pairs = _robot_pairs(streams.robots, check, n - n_east, r, sample)
    west = [(_qp((length - s[0], s[1])), _qp((length - t[0], t[1]))) for s, t in west_pairs]
    walls = [("south", (0.0, 0.0), (_q(length), 0.0)),
             ("north", (0.0, _q(width)), (_q(length), _q(width)))]  # fmt: skip
    return Layout(robots=east + west, robot_radius=r, arena=(length, width), walls=walls)


@register_family("crossing")
def crossing(
    random_streams: Streams,
    *,
    streams: int = 2,
    per_stream: int = 4,
    spacing: float = 12.0,
    lane_offset: float = 6.0,
    jitter: float = 2.0,
    size: float = 100.0,
    robot_radius: float = _ROBOT_RADIUS,
) -> Layout:
    """Dense crossing flows: two or four perpendicular streams of robots in columns.

    ``streams`` is 2 (eastbound and northbound) or 4 (also westbound and
    southbound). Each stream is a column of ``per_stream`` robots, ``spacing``
    units apart along its direction, the first on the edge of the ``size`` x
    ``size`` arena and the others behind it (outside the arena); each drives
    across to the far side, the first the farthest, so all travel the same
    distance. Every stream keeps ``lane_offset`` units to the right of the arena's
    centre line, and each robot is moved sideways by a seeded offset of at most
    ``jitter`` units.
    """
    check = _Check("crossing")
    _check_common(check, robot_radius=robot_radius, size=size)
    if streams not in (2, 4):
        raise check.fail("streams", f"must be 2 or 4, got {streams}")
    check.at_least("per_stream", per_stream, 1)
    r = robot_radius
    need = 2 * r + SPARE
    if spacing < need:
        raise check.fail(
            "spacing", f"must be at least {_show(need)} for robots of radius {_show(r)}, "
            f"got {_show(spacing)}",
        )  # fmt: skip
    check.at_least("jitter", jitter, 0.0)
    c = size / 2
    directions = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][:streams]
    rng = random_streams.robots

    def sample_all(g: np.random.Generator) -> list[tuple[XY, XY]]:
        out = []
        for ux, uy in directions:
            vx, vy = -uy, ux  # the stream's left
            for j in range(per_stream):
                lateral = -lane_offset + g.uniform(-jitter, jitter)
                back = c + j * spacing
                ahead = c + (per_stream - 1 - j) * spacing
                s = (c - back * ux + lateral * vx, c - back * uy + lateral * vy)
                t = (c + ahead * ux + lateral * vx, c + ahead * uy + lateral * vy)
                out.append((_qp(s), _qp(t)))
        return out

    for _ in range(ATTEMPTS):
        pairs = sample_all(rng)
        starts, targets = [p[0] for p in pairs], [p[1] for p in pairs]
        if all(_far_from_points(g[i], g[:i], need) for g in (starts, targets)
               for i in range(len(g))):  # fmt: skip
            return Layout(robots=pairs, robot_radius=r, arena=(size, size))
    raise check.fail(
        "lane_offset", f"the streams' starts or targets overlap in {ATTEMPTS} attempts; "
        "use a larger lane_offset or less jitter",
    )  # fmt: skip


@register_family("crowd")
def crowd(
    streams: Streams,
    *,
    n: int = 4,
    k: int = 16,
    blind: float = 0.25,
    size: float = 100.0,
    zone: float = 15.0,
    speed_min: float = 2.0,
    speed_max: float = 3.0,
    pedestrian_radius: float = _ROBOT_RADIUS,
    respawn: bool = True,
    robot_radius: float = _ROBOT_RADIUS,
) -> Layout:
    """Robots crossing a space west to east while pedestrians cross it north and south.

    In a ``size`` x ``size`` arena without walls, the ``n`` robots start in the west
    zone (``-zone <= x <= zone``, across the arena's edge) and drive to targets in the
    east zone (the same band about ``x = size``), at random heights between the
    pedestrian zones. ``k`` pedestrians (social force, :mod:`fuzzynav.crowd`) walk
    across the other way: ``ceil(k / 2)`` from the south zone (``-zone <= y <= zone``)
    to the north zone, the others from north to south, at random x between the robot
    zones (``robot_radius + pedestrian_radius + SPARE`` clear of them), each at a seeded
    preferred speed in ``[speed_min, speed_max]`` [units/s]; ``round(blind * k)`` of
    them, drawn at random, are blind to the robots. With ``respawn`` each is replaced
    at its start after reaching its goal, so the flows go on for the whole run.
    """
    check = _Check("crowd")
    _check_common(check, n=n, robot_radius=robot_radius, size=size)
    check.at_least("k", k, 0)
    check.between("blind", blind, 0.0, 1.0)
    check.positive("speed_min", speed_min)
    check.ordered("speed_min", speed_min, "speed_max", speed_max)
    check.at_least("pedestrian_radius", pedestrian_radius, 0.5)
    r, q = robot_radius, pedestrian_radius
    margin = r + q + SPARE
    high = size / 2 - margin - 1.0  # leaves a band at least 2 units wide
    if not max(r, q) + SPARE <= zone <= high:
        raise check.fail(
            "zone", f"must be between {_show(max(r, q) + SPARE)} and {_show(high)} for an arena "
            f"of size {_show(size)}, got {_show(zone)}",
        )  # fmt: skip
    # robots between the pedestrian zones, pedestrians between the robot zones: the
    # starts and ends of the two kinds keep r + q + SPARE apart
    band_lo, band_hi = zone + margin, size - zone - margin

    def sample(g: np.random.Generator) -> tuple[XY, XY]:
        xs = g.uniform(-zone, zone, size=2)
        ys = g.uniform(band_lo, band_hi, size=2)
        return (xs[0], ys[0]), (size - xs[1], ys[1])

    robots = _robot_pairs(streams.robots, check, n, r, sample)
    rng = streams.obstacles
    n_north = (k + 1) // 2
    sep = 2 * q + SPARE
    starts: list[XY] = []
    goals: list[XY] = []
    for i in range(k):
        for _ in range(ATTEMPTS):
            x0, x1 = rng.uniform(band_lo, band_hi, size=2)
            y0, y1 = rng.uniform(-zone, zone, size=2)
            s_, g_ = _qp((x0, y0)), _qp((x1, size - y1))
            if i >= n_north:  # southbound: mirrored
                s_, g_ = _qp((x0, size - y0)), _qp((x1, y1))
            if _far_from_points(s_, starts, sep) and _far_from_points(g_, goals, sep):
                starts.append(s_)
                goals.append(g_)
                break
        else:
            raise check.fail(
                "k", f"could place only {i} of {k} pedestrians in {ATTEMPTS} attempts (too "
                "crowded); use fewer pedestrians, a larger zone or a larger size",
            )  # fmt: skip
    speeds = [_q(v) for v in rng.uniform(speed_min, speed_max, size=k)]
    blind_set = set(rng.permutation(k)[: round(blind * k)].tolist()) if k else set()
    pedestrians = [
        {
            "start": starts[i],
            "goal": goals[i],
            "radius": q,
            "preferred_speed": speeds[i],
            "sees_robots": i not in blind_set,
            "respawn": respawn,
        }
        for i in range(k)
    ]
    return Layout(robots=robots, robot_radius=r, arena=(size, size), pedestrians=pedestrians)
