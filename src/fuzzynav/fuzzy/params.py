"""The membership functions of fuzzy systems as a point of an unconstrained space R^dim.

:class:`MembershipSpace` maps every finite real vector ``x`` to valid fuzzy systems (the
same validity :class:`~fuzzynav.fuzzy.system.FuzzySystem` and the YAML loader enforce),
so that an unconstrained optimiser such as CMA-ES can search the membership functions
of a navigator's controllers (issue 12, ``fuzzynav tune``). Pure computation: numpy
only, no file I/O; ``exp`` and ``log`` are :mod:`fuzzynav.fpmath`'s, so a vector decodes
to the same bits on every machine.

The parameterisation
--------------------
Each parameterised variable is handled on its own; the rule tables, names, units and
universes never change.

*Points.* The **points** of a non-periodic variable with universe ``[lo, hi]`` are the
distinct values among ``lo``, ``hi`` and every breakpoint (``a, b, c[, d]``) of every
term, sorted: ``lo = p_0 < p_1 < ... < p_K = hi``. Every breakpoint is one of these
points, and a decoded system puts it at the decoded position of *the same* point. The
``K`` **gaps** ``g_i = p_{i+1} - p_i`` are positive and sum to the width
``W = hi - lo``; ``lo`` and ``hi`` stay where they are.

*Periodic variables* (Phi of OA-FLC, universe ``[lo, hi)``, period ``W = hi - lo``):
every breakpoint ``v`` is written ``v = q_j + k W`` with ``q_j`` in ``[lo, hi)`` and ``k``
an integer (Phi's ``BK = (135, 180, 225)`` is ``q = 135, -180, -135`` with ``k = 0, 1,
1``). The points ``lo = q_0 < q_1 < ... < q_{K-1}`` are the distinct ``q``'s and ``lo``;
the ``K`` circular gaps (the last from ``q_{K-1}`` round to ``lo + W``) sum to the period.
A decoded breakpoint is ``q'_j + k W``: each term keeps its winding, so a term that
crosses the seam still does. The seam point ``lo`` (= ``hi``) is fixed: there is no
rotation, because a rotation could carry a trapezoid's core across the seam, which the
representation does not allow (the core must lie inside ``[lo, hi]``).

*Coordinates.* With the gaps numbered ``0 .. K-1`` and the variable's coordinates
``x_0 .. x_{K-2}`` (in ``MembershipSpace.names`` order, ``"role.VAR.gapI"``),

    ``g_i = W * (delta + (1 - K delta) * softmax(y)_i)``,  ``y = (x_0, ..., x_{K-2}, 0)``

so a variable with ``K`` gaps has ``K - 1`` coordinates (its last gap is the reference,
with logit 0; a variable with one gap has none). ``delta`` is the floor of a gap as a
fraction of ``W``: ``delta = min(1e-3, m / 2) / K`` where ``m`` is the smallest gap of
the given system as a fraction of ``W``, so every gap stays at least ``delta W`` whatever
``x`` is (even ``1e6``), and no two points ever meet. Inner points are
``lo + W * cumsum(g / W)`` (normalised to end exactly at ``W``).

*Scale.* Coordinate ``x_i`` is, up to the small floor, ``ln(g_i / g_{K-1})``: the log of
the ratio of gap ``i`` to the variable's last gap. A step of 1 multiplies that ratio by
``e``; a step of 0.3 (:attr:`MembershipSpace.sigma0`, CMA-ES's initial step) changes it
by about 35 % (e.g. ``x_0 + 0.3`` moves R's first point from 1 to 1.275 s). The scale is
the same for every coordinate of every variable, whatever its unit. Variables with
many gaps move more in total per step (each gap moves).

Invariants (what every decoded system keeps)
--------------------------------------------
- The weak order of all the breakpoints of a variable, ``lo`` and ``hi``: two
  breakpoints (of the same term or of two terms) that were equal stay equal, one that
  was smaller stays smaller. (Periodic: the circular order of the points, the seam and
  each breakpoint's winding.) Hence every term stays ordered (``a <= b <= c <= d``,
  ``a < d``), the terms keep their order along the universe (a rule table keeps its
  meaning), and partitions stay partitions (a foot on a neighbour's peak stays there).
- Every breakpoint stays inside the universe; ``lo`` and ``hi`` stay fixed, so shoulders
  (``a == b == lo``, ``c == d == hi``) stay shoulders at the ends, and no other term gets
  a vertical edge.
- Periodic: no vertical edge, the core inside ``[lo, hi]``, the support no wider than the
  period (the map ``v -> v'`` is an increasing map with ``(v + W)' = v' + W``).

``decode(x0())`` gives back every breakpoint to about ``1e-13 W`` (not bit for bit).

Examples
--------
>>> from fuzzynav.fuzzy import load_system
>>> space = MembershipSpace({"oa_flc": load_system("oa_flc")})
>>> space.dim, space.names[:3]
(16, ('oa_flc.R.gap0', 'oa_flc.R.gap1', 'oa_flc.R.gap2'))
>>> x = space.x0()
>>> x[0] += 1.0  # widen the first gap of R (0..1) relative to the others
>>> space.decode(x)["oa_flc"].variable("R").term("S").params[2] > 1.0
True
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzynav import fpmath as fm
from fuzzynav.fuzzy.system import FuzzySystem, Term, Variable

__all__ = ["MembershipSpace"]

FloatArray = NDArray[np.float64]

#: The largest floor of a gap, as a fraction of the variable's width (divided by K).
GAP_FLOOR = 1e-3

#: The smallest gap of a given system, as a fraction of the width, that is supported.
MIN_RELATIVE_GAP = 1e-9


@dataclass(frozen=True)
class _VarMap:
    """How one variable's breakpoints hang on its points."""

    role: str
    where: str  # "inputs" or "outputs"
    index: int  # position in system.inputs / outputs
    variable: Variable
    # per term, per breakpoint: (point index, winding)
    slots: tuple[tuple[tuple[int, int], ...], ...]
    n_gaps: int
    delta: float
    gaps0: tuple[float, ...]  # the given system's gaps / W

    @property
    def dim(self) -> int:
        return self.n_gaps - 1


def _var_map(role: str, where: str, index: int, var: Variable) -> _VarMap:
    lo, hi = var.universe
    width = hi - lo
    if var.periodic:
        values: list[float] = [lo]
        slots_raw = []
        for t in var.terms:
            row = []
            for v in t.params:
                k = math.floor((v - lo) / width)
                q = v - k * width
                if q >= hi:  # rounding of the floor
                    q, k = q - width, k + 1
                elif q < lo:
                    q, k = q + width, k - 1
                row.append((q, k))
                values.append(q)
            slots_raw.append(row)
        points = sorted(set(values))
        edges = [*points, lo + width]
    else:
        values = [lo, hi, *(v for t in var.terms for v in t.params)]
        points = sorted(set(values))
        slots_raw = [[(v, 0) for v in t.params] for t in var.terms]
        edges = points
    pos = {p: i for i, p in enumerate(points)}
    slots = tuple(tuple((pos[q], k) for q, k in row) for row in slots_raw)
    gaps = np.diff(np.array(edges, dtype=np.float64)) / width
    n = len(gaps)
    smallest = float(gaps.min())
    name = f"{role}.{var.name}"
    if smallest < MIN_RELATIVE_GAP:
        raise ValueError(
            f"{name}: two breakpoints are only {smallest * width:.3g} apart (less than "
            f"{MIN_RELATIVE_GAP:g} of the universe's width); merge them or move them apart"
        )
    delta = min(GAP_FLOOR, smallest / 2.0) / n
    return _VarMap(role, where, index, var, slots, n, delta, tuple(float(g) for g in gaps))


class MembershipSpace:
    """The membership functions of some fuzzy systems as a vector of real coordinates.

    Parameters
    ----------
    systems
        Role -> system: the config fields that name the systems, e.g. ``{"oa_flc": ...,
        "to_flc": ...}`` for the paper's navigator (``fuzzy``), or ``"plus_heading"``,
        ``"plus_risk"``, ``"plus_speed"`` for ``fuzzy-plus``.
    variables
        Optionally only these variables, as ``"role.VAR"`` (e.g. ``"oa_flc.Phi"``);
        default: every input and output variable of every system. The others keep their
        terms exactly.

    Attributes
    ----------
    names : tuple of str
        One label per coordinate, ``"role.VAR.gapI"``: the (log) width of gap ``I``
        between the variable's sorted points ``I`` and ``I + 1`` (module docstring).
    dim : int
        The number of coordinates.
    sigma0 : float
        A suggested initial step of CMA-ES in these coordinates (0.3: about 35 % change
        of a gap).

    Raises
    ------
    ValueError
        An unknown role or variable in ``variables``, or two distinct breakpoints of a
        variable closer than ``1e-9`` of its universe's width.

    Notes
    -----
    The module docstring gives the parameterisation and what it keeps invariant.
    """

    sigma0: float = 0.3

    def __init__(
        self,
        systems: Mapping[str, FuzzySystem],
        *,
        variables: Collection[str] | None = None,
    ) -> None:
        self.systems: dict[str, FuzzySystem] = dict(systems)
        for role, system in self.systems.items():
            if not isinstance(system, FuzzySystem):
                raise ValueError(f"{role}: expected a FuzzySystem, got {type(system).__name__}")
        every = [
            f"{role}.{v.name}" for role, s in self.systems.items() for v in (*s.inputs, *s.outputs)
        ]
        if variables is None:
            chosen = set(every)
        else:
            if isinstance(variables, str):
                raise ValueError("variables must be a collection of 'role.VAR' names, not one")
            chosen = set(variables)
            for name in sorted(chosen):
                if name not in every:
                    best = difflib.get_close_matches(name, every, n=1, cutoff=0.5)
                    hint = f" (did you mean {best[0]!r}?)" if best else ""
                    raise ValueError(
                        f"unknown variable {name!r}{hint}; give 'role.VAR', one of "
                        f"{', '.join(every)}"
                    )
        maps: list[_VarMap] = []
        for role, s in self.systems.items():
            for where, group in (("inputs", s.inputs), ("outputs", s.outputs)):
                for i, v in enumerate(group):
                    if f"{role}.{v.name}" in chosen:
                        maps.append(_var_map(role, where, i, v))
        self._maps = tuple(maps)
        self.names: tuple[str, ...] = tuple(
            f"{m.role}.{m.variable.name}.gap{i}" for m in self._maps for i in range(m.dim)
        )
        self.dim: int = len(self.names)

    def __repr__(self) -> str:
        return f"MembershipSpace(roles={list(self.systems)}, dim={self.dim})"

    def x0(self) -> FloatArray:
        """The point of the given systems, shape ``(dim,)``.

        ``decode(x0())`` gives back their breakpoints (to about ``1e-13`` of each
        universe's width).
        """
        parts = []
        for m in self._maps:
            g = np.array(m.gaps0)
            s = (g - m.delta) / (1.0 - m.n_gaps * m.delta)  # the softmax weights
            y = fm.np_log(s)
            parts.append(y[:-1] - y[-1])
        return np.concatenate(parts) if parts else np.zeros(0)

    def decode(self, x: ArrayLike) -> dict[str, FuzzySystem]:
        """The systems at the point ``x``, one per role (new objects, same rule tables).

        Parameters
        ----------
        x : (dim,)
            Coordinates, any finite reals.

        Returns
        -------
        dict
            Role -> a new, validated :class:`~fuzzynav.fuzzy.system.FuzzySystem` (every
            role given to the constructor, in order); variables left out of the space
            keep their terms exactly.

        Raises
        ------
        ValueError
            ``x`` of the wrong shape, or a coordinate that is NaN or infinite (naming it).
        """
        arr = np.asarray(x, dtype=np.float64)
        if arr.shape != (self.dim,):
            raise ValueError(f"x must have shape ({self.dim},), got {arr.shape}")
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            i = int(bad[0])
            raise ValueError(
                f"coordinate {i} ({self.names[i]}) is {arr[i]}; every coordinate must be finite"
            )
        new_vars: dict[tuple[str, str, int], Variable] = {}
        start = 0
        for m in self._maps:
            y = np.zeros(m.n_gaps)
            y[:-1] = arr[start : start + m.dim]
            start += m.dim
            new_vars[(m.role, m.where, m.index)] = _decode_variable(m, y)
        out: dict[str, FuzzySystem] = {}
        for role, s in self.systems.items():
            inputs = tuple(new_vars.get((role, "inputs", i), v) for i, v in enumerate(s.inputs))
            outputs = tuple(new_vars.get((role, "outputs", i), v) for i, v in enumerate(s.outputs))
            out[role] = replace(s, inputs=inputs, outputs=outputs)
        return out


def _decode_variable(m: _VarMap, y: FloatArray) -> Variable:
    """The variable of ``m`` with gaps from the logits ``y`` (``(K,)``, last 0)."""
    var = m.variable
    lo, hi = var.universe
    width = hi - lo
    e = fm.np_exp(y - y.max())
    weights = e / e.sum()
    frac = m.delta + (1.0 - m.n_gaps * m.delta) * weights
    cum = np.cumsum(frac)
    cum = cum / cum[-1]  # exactly 1 at the end
    # points: lo, then the inner points; a non-periodic variable's last point is hi exactly
    inner = lo + width * cum[:-1]
    points = [lo, *(float(p) for p in inner)]
    if not var.periodic:
        points.append(hi)
    terms = []
    for t, row in zip(var.terms, m.slots, strict=True):
        params = tuple(points[j] + k * width if k else points[j] for j, k in row)
        terms.append(Term(t.name, params))
    return replace(var, terms=tuple(terms))
