"""The controller interface shared by the paper's navigator and any baseline.

A controller sees only what a robot of the paper knows (SPEC §3): its 16
readings, its odometry pose and its target. It never sees the true pose or any
other body's position.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from fuzzynav.config import Config

if TYPE_CHECKING:
    from fuzzynav.fuzzy.system import FuzzySystem

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Truth:
    """Privileged ground truth, given only to controllers marked ``needs_truth = True``.

    No robot of the paper knows this; a controller that uses it is an *oracle* and must
    say so in its name and docstring (e.g. ``orca-oracle``).

    Attributes
    ----------
    centers : (N, 2) true robot body centres [units, world frame]
    velocities : (N, 2) true body-centre velocities over the last tick [units/s, world frame]
    obstacle_centers : (B, 2) static then moving obstacle centres [units, world frame]
    obstacle_radii : (B,) [units]
    obstacle_velocities : (B, 2) [units/s, world frame]; zero for static obstacles
    walls_a, walls_b : (W, 2) wall (and polygon edge) end points [units, world frame]
    """

    centers: FloatArray
    velocities: FloatArray
    obstacle_centers: FloatArray
    obstacle_radii: FloatArray
    obstacle_velocities: FloatArray
    walls_a: FloatArray
    walls_b: FloatArray


@dataclass(frozen=True)
class Observation:
    """What every robot knows at one tick (arrays over N robots).

    Attributes
    ----------
    readings : (N, 16) proximity readings [units, from the robot's surface]; range = no echo
    odom : (N, 3) odometry pose of P_W [x, y units; theta rad, odometry = world frame at start]
    target : (N, 2) target position [units, world frame]
    radius : (N,) body radii [units]
    active : (N,) bool; False for robots that arrived or collided (their command is ignored)
    truth : privileged ground truth, only for controllers with ``needs_truth = True``
    fix : (N, 2) position fix of P_W [units, world frame], or None when the configuration
        has no fix (``sensors.position_fix.enabled`` false). Rows are NaN on ticks without
        a fix (inactive robots get fixes too); a fix is the true P_W plus Gaussian noise of std
        ``sensors.position_fix.noise`` per axis, every ``sensors.position_fix.period``
        seconds from tick 0 (:class:`fuzzynav.config.PositionFixParams`)
    """

    readings: FloatArray
    odom: FloatArray
    target: FloatArray
    radius: FloatArray
    active: NDArray[np.bool_]
    truth: Truth | None = None
    fix: FloatArray | None = None


@dataclass(frozen=True)
class Decision:
    """A controller's output for one tick.

    Attributes
    ----------
    command : (N, 2) wheel commands [v_L, v_R] as fractions of v_max in [-1, 1]
    branch : (N,) int8 codes into :data:`fuzzynav.record.BRANCHES`
    R, Phi, phi, Psi, D : (N,) diagnostics (see :class:`fuzzynav.trajectory.Trajectory`)
    special : (N,) int8 codes into :data:`fuzzynav.record.SPECIAL_SITUATIONS`
    extra : optional per-tick diagnostics, ``name -> (N, ...)`` array (leading dimension
        one per robot, the rest of the shape and the dtype the same at every tick). The
        simulator logs them on the logged rows into :attr:`Trajectory.extras
        <fuzzynav.trajectory.Trajectory.extras>`; a tick may leave out a name (its row is
        then NaN, or zero for integer and bool arrays). The replay and the animation
        draw two names when present (see ``docs/controllers.md``):
        ``"subgoal"`` (N, 2) [x, y units, odometry frame; NaN = none] and ``"tracks"``
        (N, K, 5) [x, y units, vx, vy units/s, radius units; odometry frame; NaN rows =
        empty slots].
    snapshot : optional occasional diagnostics, ``name -> (N, ...)`` array, given on
        some ticks only (larger arrays, e.g. an occupancy map); every snapshot is kept
        with its tick's time in :attr:`Trajectory.snapshots
        <fuzzynav.trajectory.Trajectory.snapshots>`. The animation draws a map given
        as ``"map"`` (N, H, W) uint8 [0 free .. 255 occupied; row = y, column = x],
        ``"map_origin"`` (N, 2) [units, odometry frame: the outer corner of cell
        (0, 0), the one with the smallest x and y] and ``"map_cell"`` (N,) [cell side,
        units].

    The arrays of ``extra`` and ``snapshot`` are copied when logged, so a controller
    may reuse its buffers.
    """

    command: FloatArray
    branch: NDArray[np.int8]
    R: FloatArray
    Phi: FloatArray
    phi: FloatArray
    Psi: FloatArray
    D: FloatArray
    special: NDArray[np.int8]
    extra: Mapping[str, NDArray[Any]] | None = None
    snapshot: Mapping[str, NDArray[Any]] | None = None


class Controller(Protocol):
    """A per-run controller for all robots at once.

    ``reset`` is called once before the first tick; ``step`` once per tick. The
    controller may keep per-robot memory between ticks (previous readings, ...).
    """

    def reset(self, n_robots: int) -> None: ...

    def step(self, obs: Observation) -> Decision: ...


ControllerFactory = Callable[[Config], Controller]
_CONTROLLERS: dict[str, ControllerFactory] = {}
#: Controllers whose module is imported only when one is built: name -> (module, the
#: optional dependency it needs). Listed by :func:`controller_names` all the same.
_LAZY: dict[str, tuple[str, str]] = {}
#: Controllers registered ``batchable=True`` (:func:`is_batchable`).
_BATCHABLE: set[str] = set()


def register_controller(
    name: str, *, batchable: bool = False
) -> Callable[[ControllerFactory], ControllerFactory]:
    """Class/function decorator registering a controller factory under ``name``.

    ``batchable``: the controller's decision for each robot depends only on that robot's
    rows of the observations (and on its own memory of them), never on another robot's,
    and it needs no ground truth; then one instance may step the robots of many
    independent worlds at once (:func:`fuzzynav.sim.batch.run_batch`) and every world
    gets the decisions it would get alone, bit for bit (tests/test_batch.py).
    """

    def deco(factory: ControllerFactory) -> ControllerFactory:
        if name in _CONTROLLERS:
            raise ValueError(f"controller {name!r} is already registered")
        _CONTROLLERS[name] = factory
        if batchable:
            _BATCHABLE.add(name)
        return factory

    return deco


def is_batchable(name: str) -> bool:
    """Whether controller ``name`` was registered ``batchable=True`` (see
    :func:`register_controller`); False for unknown names and lazily registered ones."""
    return name in _BATCHABLE


def batchable_names() -> list[str]:
    """Names of the batchable controllers, sorted."""
    return sorted(_BATCHABLE)


def register_lazy_controller(name: str, module: str, needs: str) -> None:
    """Register controller ``name``, defined (with :func:`register_controller`) in
    ``module``, which is imported only when the controller is first built.

    ``needs`` is the optional dependency ``module`` imports (a key of
    :data:`fuzzynav.extras.EXTRAS`); without it, building the controller raises
    :class:`~fuzzynav.extras.MissingExtraError`, which names the extra to install.
    """
    if name in _CONTROLLERS or name in _LAZY:
        raise ValueError(f"controller {name!r} is already registered")
    _LAZY[name] = (module, needs)


def make_controller(name: str, config: Config) -> Controller:
    """Build the registered controller ``name`` for ``config``.

    Raises
    ------
    ValueError
        ``name`` is not registered.
    fuzzynav.extras.MissingExtraError
        The controller needs an optional dependency that is not installed.
    """
    if name not in _CONTROLLERS and name in _LAZY:
        from fuzzynav.extras import require

        module, needs = _LAZY[name]
        require(needs, f"controller {name!r}")
        importlib.import_module(module)  # registers it
    try:
        factory = _CONTROLLERS[name]
    except KeyError:
        raise ValueError(f"unknown controller {name!r}; known: {controller_names()}") from None
    return factory(config)


def controller_names() -> list[str]:
    """Names of all registered controllers (those whose module is not imported yet too)."""
    return sorted({*_CONTROLLERS, *_LAZY})


def configured_system(config: Config, field: str) -> FuzzySystem:
    """The fuzzy system that ``config.navigator.<field>`` names (a built-in or a YAML file).

    Parameters
    ----------
    config
        The run's configuration.
    field
        One of :data:`fuzzynav.config.SYSTEM_FIELDS`: ``"oa_flc"``, ``"to_flc"``
        (the paper's navigator), ``"plus_heading"``, ``"plus_risk"``, ``"plus_speed"``
        (fuzzy-plus).

    Raises
    ------
    fuzzynav.errors.InputError
        A missing, unreadable or invalid file, or an unknown built-in name: one line
        naming the file, the field (``navigator.<field>``) and the reason.
    """
    from fuzzynav.errors import InputError
    from fuzzynav.fuzzy.yaml_io import load_system

    source = getattr(config.navigator, field)
    try:
        return load_system(source)
    except OSError as exc:
        raise InputError(source, f"navigator.{field}", exc.strerror or str(exc)) from None
    except ValueError as exc:
        reason = str(exc).removeprefix(f"{source}: ")
        raise InputError(source, f"navigator.{field}", reason) from None
