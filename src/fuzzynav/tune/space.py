"""Search spaces of ``fuzzynav tune``: every real vector decodes to a runnable candidate.

A :class:`SearchSpace` maps a point ``x`` of R^dim (what CMA-ES proposes) to a
:class:`Candidate`: the configuration to run and the fuzzy systems of the navigator, by
role (the configuration field that names each system: ``oa_flc``/``to_flc`` for
``fuzzy``, ``plus_heading``/``plus_risk``/``plus_speed`` for ``fuzzy-plus``). Every
finite ``x`` decodes to a valid candidate, so the search needs no constraint handling.

Three spaces (``fuzzynav tune --space``):

``membership`` (:class:`MembershipSearch`, the default)
    The breakpoints of every term of every variable of the navigator's systems, through
    :class:`fuzzynav.fuzzy.params.MembershipSpace` (its docstring gives the exact
    parameterisation: breakpoints ordered and inside their universes, the periodic
    input Phi kept periodic). The configuration is the given one.
``gains`` (:class:`GainSpace`, ``fuzzy`` only)
    A few scalars of the paper navigator's configuration (:data:`GAINS`): the output
    gain, ``D_safe``, ``T_safe``, ``R_medium``. Coordinate ``z`` maps to its interval
    ``[lo, hi]`` by the algebraic sigmoid ``lo + (hi - lo) (1 + z / (1 + |z|)) / 2``
    (only additions, products, quotients and abs: the same bits on every machine);
    ``x0`` is the configuration's value (kept within 1 %..99 % of the interval). Near
    the start a step of 0.3 moves a value by about 7 % of its interval. The systems
    are the given ones.
``both`` (:class:`CombinedSpace`)
    The membership coordinates followed by the gain coordinates.

Pure computation: no file I/O (the untuned systems are passed in).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzynav.config import Config
from fuzzynav.fuzzy.system import FuzzySystem

__all__ = [
    "GAINS",
    "ROLES",
    "SPACES",
    "Candidate",
    "CombinedSpace",
    "GainSpace",
    "MembershipSearch",
    "SearchSpace",
    "make_space",
    "squash",
    "unsquash",
]

FloatArray = NDArray[np.float64]

#: The controllers ``fuzzynav tune`` can tune -> the roles of their fuzzy systems (the
#: fields of ``config.navigator`` that name them), in the order their factories take them.
ROLES: dict[str, tuple[str, ...]] = {
    "fuzzy": ("oa_flc", "to_flc"),
    "fuzzy-plus": ("plus_heading", "plus_risk", "plus_speed"),
}

#: The names of ``--space``.
SPACES = ("membership", "gains", "both")

#: The gain space of ``fuzzy``: (dotted field of :class:`~fuzzynav.config.Config`, lo, hi).
GAINS: tuple[tuple[str, float, float], ...] = (
    ("navigator.remedies.output_gain", 1.0, 2.0),  # multiplies the defuzzified commands
    ("navigator.D_safe", 5.0, 30.0),  # [units] distance threshold of danger
    ("navigator.T_safe", 1.0, 15.0),  # [s] time-to-collision threshold of danger
    ("navigator.R_medium", 0.2, 5.0),  # [s] "medium" danger coefficient (SPEC §4)
)


@dataclass(frozen=True)
class Candidate:
    """One point of a search space, ready to run.

    Attributes
    ----------
    controller : ``fuzzy`` or ``fuzzy-plus``
    config : the configuration to run with (its ``navigator`` fields naming the systems
        are left as they were: the systems below are passed in directly)
    systems : role -> fuzzy system (every role of :data:`ROLES` ``[controller]``)
    """

    controller: str
    config: Config
    systems: Mapping[str, FuzzySystem] = field(default_factory=dict)


@runtime_checkable
class SearchSpace(Protocol):
    """What the CMA-ES driver needs of a space.

    Attributes
    ----------
    controller : the controller whose candidates it makes
    names : one label per coordinate
    dim : ``len(names)``
    sigma0 : CMA-ES's initial step size, in the coordinates' units
    """

    controller: str
    names: tuple[str, ...]
    dim: int
    sigma0: float

    def x0(self) -> FloatArray:
        """(dim,) the starting point: the untuned controller."""
        ...

    def decode(self, x: ArrayLike) -> Candidate:
        """The candidate at ``x`` (dim,) finite; ValueError naming a non-finite coordinate."""
        ...


def _vector(x: ArrayLike, names: Sequence[str]) -> FloatArray:
    v = np.asarray(x, dtype=np.float64).ravel()
    if v.shape != (len(names),):
        raise ValueError(f"x must have {len(names)} coordinates, got shape {np.shape(x)}")
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"x[{i}] ({names[i]}) must be finite, got {v[i]}")
    return v


class MembershipSearch:
    """The ``membership`` space: :class:`fuzzynav.fuzzy.params.MembershipSpace` over the
    controller's systems, with the configuration fixed.

    Parameters
    ----------
    controller : ``fuzzy`` or ``fuzzy-plus``
    config : the configuration every candidate runs with
    systems : role -> the untuned system (every role of :data:`ROLES` ``[controller]``)
    """

    def __init__(self, controller: str, config: Config, systems: Mapping[str, FuzzySystem]) -> None:
        from fuzzynav.fuzzy.params import MembershipSpace

        self.controller = controller
        self.config = config
        self.space = MembershipSpace({r: systems[r] for r in ROLES[controller]})
        self.names: tuple[str, ...] = tuple(self.space.names)
        self.dim = len(self.names)
        self.sigma0 = float(getattr(self.space, "sigma0", 0.3))

    def x0(self) -> FloatArray:
        return np.asarray(self.space.x0(), dtype=np.float64).copy()

    def decode(self, x: ArrayLike) -> Candidate:
        v = _vector(x, self.names)
        return Candidate(self.controller, self.config, dict(self.space.decode(v)))


def squash(z: float, lo: float, hi: float) -> float:
    """``lo + (hi - lo) (1 + z / (1 + |z|)) / 2``: R onto ``[lo, hi]``, increasing.

    Examples
    --------
    >>> squash(0.0, 1.0, 3.0), squash(1.0, 0.0, 4.0), squash(-1e300, 5.0, 30.0)
    (2.0, 3.0, 5.0)
    """
    return lo + (hi - lo) * (0.5 + 0.5 * (z / (1.0 + abs(z))))


def unsquash(value: float, lo: float, hi: float) -> float:
    """The ``z`` with :func:`squash` ``(z) = value``, ``value`` clipped to 1 %..99 % of
    the interval first.

    Examples
    --------
    >>> unsquash(2.0, 1.0, 3.0), unsquash(3.0, 0.0, 4.0)
    (0.0, 1.0)
    """
    s = min(0.99, max(0.01, (value - lo) / (hi - lo)))
    u = 2.0 * s - 1.0
    return u / (1.0 - abs(u))


def _get(config: Config, dotted: str) -> Any:
    obj: Any = config
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return obj


def _with(config: Config, values: Mapping[str, float]) -> Config:
    """``config`` with the dotted fields set, validated as a whole."""
    data = config.model_dump()
    for dotted, value in values.items():
        *path, last = dotted.split(".")
        node = data
        for part in path:
            node = node[part]
        node[last] = float(value)
    return Config.model_validate(data)


class GainSpace:
    """The ``gains`` space of ``fuzzy``: the fields of :data:`GAINS`, each on its interval
    through :func:`squash`; the systems fixed.

    Parameters
    ----------
    controller : ``fuzzy`` (the paper navigator reads these fields)
    config : the starting configuration
    systems : role -> system, passed through unchanged
    gains : (dotted field, lo, hi) triples; default :data:`GAINS`
    """

    sigma0 = 0.3

    def __init__(
        self,
        controller: str,
        config: Config,
        systems: Mapping[str, FuzzySystem],
        gains: Sequence[tuple[str, float, float]] = GAINS,
    ) -> None:
        if controller != "fuzzy":
            raise ValueError(
                f"the gain space is of the paper navigator ('fuzzy'), not {controller!r}"
            )
        self.controller = controller
        self.config = config
        self.systems = dict(systems)
        self.gains = tuple((str(n), float(lo), float(hi)) for n, lo, hi in gains)
        self.names = tuple(n for n, _, _ in self.gains)
        self.dim = len(self.names)

    def x0(self) -> FloatArray:
        return np.array([unsquash(float(_get(self.config, n)), lo, hi) for n, lo, hi in self.gains])

    def values(self, x: ArrayLike) -> dict[str, float]:
        """Dotted field -> value at ``x``."""
        v = _vector(x, self.names)
        return {n: squash(float(z), lo, hi) for z, (n, lo, hi) in zip(v, self.gains, strict=True)}

    def decode(self, x: ArrayLike) -> Candidate:
        return Candidate(self.controller, _with(self.config, self.values(x)), self.systems)


class CombinedSpace:
    """The ``both`` space: the membership coordinates, then the gain coordinates."""

    def __init__(self, membership: MembershipSearch, gains: GainSpace) -> None:
        if membership.controller != gains.controller:
            raise ValueError("the two spaces are of different controllers")
        self.controller = membership.controller
        self.membership = membership
        self.gains = gains
        self.names = membership.names + gains.names
        self.dim = len(self.names)
        self.sigma0 = membership.sigma0

    def x0(self) -> FloatArray:
        return np.concatenate([self.membership.x0(), self.gains.x0()])

    def decode(self, x: ArrayLike) -> Candidate:
        v = _vector(x, self.names)
        k = self.membership.dim
        systems = self.membership.decode(v[:k]).systems
        config = self.gains.decode(v[k:]).config
        return Candidate(self.controller, config, systems)


def make_space(
    kind: str, controller: str, config: Config, systems: Mapping[str, FuzzySystem]
) -> SearchSpace:
    """The space ``kind`` (one of :data:`SPACES`) of ``controller``.

    Raises
    ------
    ValueError
        An unknown kind or controller, or ``gains``/``both`` for a controller other than
        ``fuzzy``.
    """
    if controller not in ROLES:
        raise ValueError(f"cannot tune {controller!r}; tunable: {', '.join(ROLES)}")
    if kind == "membership":
        return MembershipSearch(controller, config, systems)
    if kind == "gains":
        return GainSpace(controller, config, systems)
    if kind == "both":
        return CombinedSpace(
            MembershipSearch(controller, config, systems), GainSpace(controller, config, systems)
        )
    raise ValueError(f"unknown space {kind!r}; known: {', '.join(SPACES)}")
