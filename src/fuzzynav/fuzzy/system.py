"""A fuzzy system as immutable data: membership terms, linguistic variables, rule tables.

This module only *describes* a Mamdani fuzzy system; :mod:`fuzzynav.fuzzy.inference`
evaluates one, :mod:`fuzzynav.fuzzy.yaml_io` reads and writes one. Nothing here does file
I/O or numerics beyond validation.

- :class:`Term` -- a triangular ``(a, b, c)`` or trapezoidal ``(a, b, c, d)`` membership
  function. ``a == b`` (or ``c == d``) makes a vertical edge: a *shoulder*, allowed only
  at the bound of the variable's universe (a triangle ``(0.5, 1, 1)`` on ``[-1, 1]`` is a
  right shoulder at 1).
- :class:`Variable` -- a name, a universe ``(lo, hi)``, terms in order, a unit and a
  ``periodic`` flag (an angle: universe ``[lo, hi)``, terms may cross the seam and wrap).
- :class:`FuzzySystem` -- input variables, output variables and, per output, a *rule
  table*: nested tuples over the Cartesian product of the input terms (for two inputs:
  rows = terms of input 0, columns = terms of input 1) whose entries are output term
  names. Cell ``table[i][j]`` is the rule
  ``IF input0 is term_i AND input1 is term_j THEN output is table[i][j]``.

Every object validates itself on construction and raises :class:`ValueError` with a
message naming the system, variable, term or cell at fault. All objects are frozen and
hashable; change one with :func:`dataclasses.replace`, :meth:`FuzzySystem.with_rule` or
:meth:`FuzzySystem.with_term`, which return validated copies.

The dictionary form (:meth:`FuzzySystem.to_dict` / :meth:`FuzzySystem.from_dict`) is the
YAML file format of ``docs/controllers.md``; the two round-trip exactly.
"""

from __future__ import annotations

import difflib
import math
import numbers
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from itertools import pairwise, product
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["FuzzySystem", "Term", "Variable"]

#: Nested tuples of output term names, one nesting level per input variable.
RuleTable = tuple[Any, ...]

_KINDS = {3: "triangle", 4: "trapezoid"}


# -- terms ----------------------------------------------------------------------------------


#: The narrowest edge (``b - a``, ``d - c``) a term may have, as a fraction of its
#: variable's universe, unless it is vertical (width 0): a narrower edge's slope would
#: overflow the exact inference's arithmetic (a term ``(0, 5e-324, 1)``).
MIN_EDGE = 1e-12


@dataclass(frozen=True)
class Term:
    """One membership function: a triangle ``(a, b, c)`` or a trapezoid ``(a, b, c, d)``.

    The membership is 0 outside ``[a, d]``, rises linearly on ``[a, b]``, is 1 on the
    core ``[b, c]`` and falls linearly on ``[c, d]`` (a triangle has ``b == c``).

    Parameters
    ----------
    name
        The linguistic label, e.g. ``"PB"``.
    params
        ``(a, b, c)`` or ``(a, b, c, d)``, non-decreasing, ``a < d``, in the unit of the
        variable that owns the term.

    Examples
    --------
    >>> Term("PB", (0.5, 1, 1)).kind
    'triangle'
    >>> Term.trapezoid("VB", 2, 3, 6, 6).vertices
    (2.0, 3.0, 6.0, 6.0)
    """

    name: str
    params: tuple[float, ...]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"a term name must be a non-empty string, got {self.name!r}")
        where = f"term {self.name!r}"
        if isinstance(self.params, (str, bytes)) or not isinstance(
            self.params, (Sequence, np.ndarray)
        ):
            raise ValueError(f"{where}: params must be a sequence of 3 or 4 numbers")
        if len(self.params) not in _KINDS:
            raise ValueError(
                f"{where}: expected 3 numbers (a, b, c) for a triangle or 4 (a, b, c, d) "
                f"for a trapezoid, got {len(self.params)}"
            )
        values: list[float] = []
        for p in self.params:
            if isinstance(p, bool) or not isinstance(p, numbers.Real):
                raise ValueError(f"{where}: params must be numbers, got {p!r}")
            v = float(p)
            if not math.isfinite(v):
                raise ValueError(f"{where}: params must be finite, got {v}")
            values.append(v)
        if any(x > y for x, y in pairwise(values)):
            raise ValueError(f"{where}: params must be non-decreasing, got {tuple(values)}")
        if values[0] == values[-1]:
            raise ValueError(f"{where}: degenerate (zero-width) term {tuple(values)}")
        object.__setattr__(self, "params", tuple(values))

    @classmethod
    def triangle(cls, name: str, a: float, b: float, c: float) -> Term:
        """A triangle with feet ``a``, ``c`` and peak ``b``."""
        return cls(name, (a, b, c))

    @classmethod
    def trapezoid(cls, name: str, a: float, b: float, c: float, d: float) -> Term:
        """A trapezoid with feet ``a``, ``d`` and core ``[b, c]``."""
        return cls(name, (a, b, c, d))

    @property
    def kind(self) -> str:
        """``"triangle"`` or ``"trapezoid"``."""
        return _KINDS[len(self.params)]

    @property
    def vertices(self) -> tuple[float, float, float, float]:
        """``(a, b, c, d)``; a triangle gives ``(a, b, b, c)``."""
        p = self.params
        return (p[0], p[1], p[1], p[2]) if len(p) == 3 else (p[0], p[1], p[2], p[3])

    @property
    def core(self) -> tuple[float, float]:
        """``(b, c)``: where the membership is 1."""
        v = self.vertices
        return (v[1], v[2])

    @property
    def support(self) -> tuple[float, float]:
        """``(a, d)``: outside it the membership is 0."""
        v = self.vertices
        return (v[0], v[3])

    @property
    def peak(self) -> float:
        """The centre of the core, ``(b + c) / 2`` (the peak of a triangle)."""
        b, c = self.core
        return 0.5 * (b + c)


# -- variables ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Variable:
    """A linguistic variable: universe, terms in order, unit, periodicity.

    Parameters
    ----------
    name
        Name of the variable, e.g. ``"Phi"``.
    universe
        ``(lo, hi)``, ``lo < hi``, in ``unit``. A periodic variable's universe is the
        half-open ``[lo, hi)`` of period ``hi - lo``.
    terms
        The terms in display / table order; names unique.
    unit
        Unit string for docs and plots, e.g. ``"deg"``.
    periodic
        True for an angle: an input value is wrapped into ``[lo, hi)`` (not clamped) and a
        term's membership at ``x`` is evaluated at the representative of ``x`` nearest to
        the term's peak, so a term may cross the seam (Phi's ``BK = (135, 180, 225)`` is
        one triangle peaking at 180 = -180). A periodic term must have no vertical edge,
        its core inside ``[lo, hi]`` and its support no wider than the period.

    Notes
    -----
    For a non-periodic variable every term must lie inside the universe, and a vertical
    edge (``a == b`` or ``c == d``) is allowed only at the universe's bound: that is what
    makes a term a shoulder, and what keeps the aggregate of an output variable
    continuous inside its universe (needed by the exact centroid).
    """

    name: str
    universe: tuple[float, float]
    terms: tuple[Term, ...]
    unit: str = ""
    periodic: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"a variable name must be a non-empty string, got {self.name!r}")
        where = f"variable {self.name!r}"
        if not isinstance(self.unit, str):
            raise ValueError(f"{where}: unit must be a string, got {self.unit!r}")
        if not isinstance(self.periodic, (bool, np.bool_)):
            raise ValueError(f"{where}: periodic must be true or false, got {self.periodic!r}")
        object.__setattr__(self, "periodic", bool(self.periodic))
        universe = _float_pair(self.universe, f"{where}: universe")
        lo, hi = universe
        if not lo < hi:
            raise ValueError(f"{where}: universe must have lo < hi, got {universe}")
        object.__setattr__(self, "universe", universe)

        if isinstance(self.terms, Mapping) or not isinstance(self.terms, Sequence):
            raise ValueError(f"{where}: terms must be a sequence of Term")
        terms = tuple(self.terms)
        if not terms:
            raise ValueError(f"{where}: needs at least one term")
        seen: set[str] = set()
        for t in terms:
            if not isinstance(t, Term):
                raise ValueError(f"{where}: terms must be Term objects, got {t!r}")
            if t.name in seen:
                raise ValueError(f"{where}: duplicate term name {t.name!r}")
            seen.add(t.name)
            self._check_term(t, where)
        object.__setattr__(self, "terms", terms)

    def _check_term(self, t: Term, where: str) -> None:
        lo, hi = self.universe
        a, b, c, d = t.vertices
        at = f"{where}, term {t.name!r} {t.params}"
        for edge, width in (("left", b - a), ("right", d - c)):
            if 0 < width < MIN_EDGE * (hi - lo):
                raise ValueError(
                    f"{at}: the {edge} edge is {width:.3g} wide, narrower than {MIN_EDGE:g} of "
                    "the universe's width but not vertical; make it vertical (equal "
                    "breakpoints) or wider (its slope would overflow the inference's arithmetic)"
                )
        if self.periodic:
            if a == b or c == d:
                raise ValueError(
                    f"{at}: a periodic variable's terms cannot have a vertical edge "
                    "(a == b or c == d); let the term wrap across the seam instead"
                )
            if b < lo or c > hi:
                raise ValueError(f"{at}: the core [b, c] must lie inside the universe {lo, hi}")
            if d - a > hi - lo:
                raise ValueError(f"{at}: the support is wider than the period {hi - lo}")
            return
        if a < lo or d > hi:
            raise ValueError(f"{at}: lies outside the universe [{lo}, {hi}]")
        if a == b and a != lo:
            raise ValueError(
                f"{at}: vertical left edge (a == b) at {a}; a vertical edge is allowed only "
                f"at the universe bound {lo} (a left shoulder)"
            )
        if c == d and d != hi:
            raise ValueError(
                f"{at}: vertical right edge (c == d) at {d}; a vertical edge is allowed only "
                f"at the universe bound {hi} (a right shoulder)"
            )

    @property
    def term_names(self) -> tuple[str, ...]:
        """Names of the terms, in order."""
        return tuple(t.name for t in self.terms)

    @property
    def period(self) -> float:
        """``hi - lo``: the width of the universe (the period of a periodic variable)."""
        return self.universe[1] - self.universe[0]

    def index(self, term_name: str) -> int:
        """Position of the term called ``term_name``; ValueError (with a suggestion) if none."""
        names = self.term_names
        if term_name not in names:
            raise ValueError(
                f"variable {self.name!r} has no term {term_name!r}"
                f"{_suggest(term_name, names)}; its terms are {', '.join(names)}"
            )
        return names.index(term_name)

    def term(self, term_name: str) -> Term:
        """The term called ``term_name``."""
        return self.terms[self.index(term_name)]

    def with_term(self, term: Term) -> Variable:
        """A copy with the same-named term replaced by ``term`` (or ``term`` appended)."""
        names = self.term_names
        if term.name in names:
            i = names.index(term.name)
            terms = (*self.terms[:i], term, *self.terms[i + 1 :])
        else:
            terms = (*self.terms, term)
        return replace(self, terms=terms)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (YAML-ready): name, unit, universe, [periodic,] terms."""
        out: dict[str, Any] = {
            "name": self.name,
            "unit": self.unit,
            "universe": [_plain(v) for v in self.universe],
        }
        if self.periodic:
            out["periodic"] = True
        out["terms"] = {t.name: [_plain(v) for v in t.params] for t in self.terms}
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], where: str = "variable") -> Variable:
        """Inverse of :meth:`to_dict`; ``terms`` maps name -> [a, b, c] or [a, b, c, d]."""
        allowed = {"name", "unit", "universe", "periodic", "terms"}
        name = data.get("name")
        if name is not None:
            where = f"{where} {name!r}"
        _check_keys(data, allowed, {"name", "universe", "terms"}, where)
        raw_terms = data["terms"]
        if not isinstance(raw_terms, Mapping):
            raise ValueError(f"{where}: terms must be a mapping of term name to [a, b, c(, d)]")
        terms = []
        for tname, params in raw_terms.items():
            if not isinstance(tname, str):
                raise ValueError(f"{where}: term name {tname!r} is not a string{_yaml_hint(tname)}")
            if isinstance(params, (str, bytes)) or not isinstance(params, Sequence):
                raise ValueError(f"{where}, term {tname!r}: expected a list of 3 or 4 numbers")
            terms.append(Term(tname, tuple(params)))
        return cls(
            name=data["name"],
            universe=data["universe"],
            terms=tuple(terms),
            unit=data.get("unit", ""),
            periodic=data.get("periodic", False),
        )


# -- systems --------------------------------------------------------------------------------


@dataclass(frozen=True)
class FuzzySystem:
    """A Mamdani fuzzy system: inputs, outputs and one complete rule table per output.

    Parameters
    ----------
    name
        Name of the system, e.g. ``"oa_flc"``.
    inputs
        Input variables, in the order of the columns of the input batch given to
        :func:`fuzzynav.fuzzy.evaluate`, and of the axes of the rule tables.
    outputs
        Output variables (not periodic), in the order of the output columns.
    rules
        One table per output: nested tuples (or lists, or a numpy array) of output term
        names with shape ``(len(inputs[0].terms), len(inputs[1].terms), ...)``; entry
        ``[i][j]`` is the consequent of ``IF inputs[0] is term i AND inputs[1] is term j``.
    description
        Free text (the YAML file's ``description``).

    Examples
    --------
    >>> x = Variable("x", (0, 1), (Term("lo", (0, 0, 1)), Term("hi", (0, 1, 1))))
    >>> y = Variable("y", (-1, 1), (Term("N", (-1, -1, 0)), Term("P", (0, 1, 1))))
    >>> s = FuzzySystem("demo", (x,), (y,), (("P", "N"),))
    >>> s.table("y").tolist()
    ['P', 'N']
    """

    name: str
    inputs: tuple[Variable, ...]
    outputs: tuple[Variable, ...]
    rules: tuple[RuleTable, ...]
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"a system name must be a non-empty string, got {self.name!r}")
        where = f"system {self.name!r}"
        if not isinstance(self.description, str):
            raise ValueError(f"{where}: description must be a string")
        for field in ("inputs", "outputs"):
            value = getattr(self, field)
            if isinstance(value, Variable) or not isinstance(value, Sequence):
                raise ValueError(f"{where}: {field} must be a sequence of Variable")
            value = tuple(value)
            if not value:
                raise ValueError(f"{where}: needs at least one {field[:-1]} variable")
            for v in value:
                if not isinstance(v, Variable):
                    raise ValueError(f"{where}: {field} must be Variable objects, got {v!r}")
            object.__setattr__(self, field, value)
        names = [v.name for v in (*self.inputs, *self.outputs)]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"{where}: duplicate variable name(s) {', '.join(dup)}")
        for v in self.outputs:
            if v.periodic:
                raise ValueError(f"{where}: output {v.name!r} cannot be periodic")

        if isinstance(self.rules, (str, bytes, Mapping)) or not isinstance(
            self.rules, (Sequence, np.ndarray)
        ):
            raise ValueError(f"{where}: rules must be a sequence with one table per output")
        if len(self.rules) != len(self.outputs):
            raise ValueError(
                f"{where}: {len(self.rules)} rule table(s) for {len(self.outputs)} output(s)"
            )
        tables = tuple(
            _nested_tuple(table, self.inputs, 0, out, f"{where}, rule table of {out.name!r}", ())
            for table, out in zip(self.rules, self.outputs, strict=True)
        )
        object.__setattr__(self, "rules", tables)

    # -- read access ---------------------------------------------------------------------

    @property
    def input_names(self) -> tuple[str, ...]:
        """Names of the inputs, in order."""
        return tuple(v.name for v in self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        """Names of the outputs, in order."""
        return tuple(v.name for v in self.outputs)

    @property
    def shape(self) -> tuple[int, ...]:
        """Shape of every rule table: the number of terms of each input."""
        return tuple(len(v.terms) for v in self.inputs)

    @property
    def n_rules(self) -> int:
        """Number of rules (table cells) per output: the product of :attr:`shape`."""
        return math.prod(self.shape)

    def output_index(self, output: str | int) -> int:
        """Position of an output given by name or index."""
        return _var_index(self.outputs, output, f"system {self.name!r}", "output")

    def input_index(self, variable: str | int) -> int:
        """Position of an input given by name or index."""
        return _var_index(self.inputs, variable, f"system {self.name!r}", "input")

    def variable(self, name: str) -> Variable:
        """The input or output variable called ``name``."""
        for v in (*self.inputs, *self.outputs):
            if v.name == name:
                return v
        names = [v.name for v in (*self.inputs, *self.outputs)]
        raise ValueError(f"system {self.name!r} has no variable {name!r}{_suggest(name, names)}")

    def table(self, output: str | int) -> NDArray[np.str_]:
        """The rule table of one output as a string array of shape :attr:`shape`."""
        return np.array(self.rules[self.output_index(output)], dtype=str)

    def antecedents(self) -> Iterator[tuple[str, ...]]:
        """Input term names of each rule, in rule order (C order over the tables)."""
        return product(*(v.term_names for v in self.inputs))

    # -- modified copies -------------------------------------------------------------------

    def with_rule(
        self, output: str | int, antecedent: Mapping[str, str] | Sequence[str], consequent: str
    ) -> FuzzySystem:
        """A copy with one cell of one output's rule table changed.

        Parameters
        ----------
        output
            Output name or index, e.g. ``"v_L"``.
        antecedent
            The input terms of the rule: ``{"R": "S", "Phi": "F"}`` or ``("S", "F")``
            (in input order).
        consequent
            The new output term name.

        Examples
        --------
        >>> from fuzzynav.fuzzy import load_system
        >>> oa = load_system("oa_flc").with_rule("v_L", {"R": "S", "Phi": "F"}, "NS")
        >>> str(oa.table("v_L")[0, 3])
        'NS'
        """
        o = self.output_index(output)
        if isinstance(antecedent, Mapping):
            missing = [n for n in self.input_names if n not in antecedent]
            extra = [n for n in antecedent if n not in self.input_names]
            if missing or extra:
                raise ValueError(
                    f"system {self.name!r}: antecedent must name each input once "
                    f"({', '.join(self.input_names)}); missing {missing}, unknown {extra}"
                )
            terms = [antecedent[n] for n in self.input_names]
        else:
            terms = list(antecedent)
            if len(terms) != len(self.inputs):
                raise ValueError(
                    f"system {self.name!r}: antecedent needs {len(self.inputs)} terms, "
                    f"got {len(terms)}"
                )
        idx = tuple(v.index(t) for v, t in zip(self.inputs, terms, strict=True))
        table = np.array(self.rules[o], dtype=object)
        table[idx] = consequent
        rules = (*self.rules[:o], table.tolist(), *self.rules[o + 1 :])
        return replace(self, rules=rules)

    def with_term(self, variable: str, term: Term) -> FuzzySystem:
        """A copy in which the named variable's same-named term is replaced by ``term``.

        Only replacing a term is allowed here (adding one would change the table shape).

        Examples
        --------
        >>> from fuzzynav.fuzzy import load_system
        >>> oa = load_system("oa_flc").with_term("R", Term("M", (0, 1.5, 3)))
        >>> oa.variable("R").term("M").params
        (0.0, 1.5, 3.0)
        """
        var = self.variable(variable)
        var.index(term.name)  # must exist
        new = var.with_term(term)
        inputs = tuple(new if v.name == variable else v for v in self.inputs)
        outputs = tuple(new if v.name == variable else v for v in self.outputs)
        return replace(self, inputs=inputs, outputs=outputs)

    # -- plain data ------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form, the YAML file format (see ``docs/controllers.md``).

        Two-input tables are written like the paper's tables: ``rows`` and ``columns``
        name the inputs, ``header`` lists the column terms and ``table`` maps each row
        term to its row of consequents. One input: ``table`` maps each term to its
        consequent. Three or more inputs: ``inputs`` and nested lists ``cells``.
        """
        rules: dict[str, Any] = {}
        for var, table in zip(self.outputs, self.rules, strict=True):
            rules[var.name] = _table_to_dict(self.inputs, table)
        out: dict[str, Any] = {"name": self.name}
        if self.description:
            out["description"] = self.description
        out["inputs"] = [v.to_dict() for v in self.inputs]
        out["outputs"] = [v.to_dict() for v in self.outputs]
        out["rules"] = rules
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> FuzzySystem:
        """Build (and validate) a system from its plain-data form (:meth:`to_dict`).

        A two-input table may also be given transposed (``rows`` naming input 1), and
        its rows and ``header`` in any order: cells are matched by term name.
        """
        if not isinstance(data, Mapping):
            raise ValueError("a fuzzy system must be a mapping (name, inputs, outputs, rules)")
        allowed = {"name", "description", "inputs", "outputs", "rules"}
        _check_keys(data, allowed, {"name", "inputs", "outputs", "rules"}, "fuzzy system")
        name = data["name"]
        where = f"system {name!r}"
        variables: dict[str, tuple[Variable, ...]] = {}
        for field in ("inputs", "outputs"):
            raw = data[field]
            if isinstance(raw, (str, bytes, Mapping)) or not isinstance(raw, Sequence):
                raise ValueError(f"{where}: {field} must be a list of variables")
            variables[field] = tuple(
                Variable.from_dict(_mapping(v, f"{where}, {field}[{i}]"), f"{where}, {field}[{i}]")
                for i, v in enumerate(raw)
            )
        inputs, outputs = variables["inputs"], variables["outputs"]
        raw_rules = _mapping(data["rules"], f"{where}: rules")
        out_names = [v.name for v in outputs]
        for key in raw_rules:
            if key not in out_names:
                raise ValueError(
                    f"{where}: rules for unknown output {key!r}{_suggest(str(key), out_names)}"
                )
        tables = []
        for out in outputs:
            if out.name not in raw_rules:
                raise ValueError(f"{where}: no rule table for output {out.name!r}")
            tables.append(
                _table_from_dict(
                    raw_rules[out.name], inputs, f"{where}, rule table of {out.name!r}"
                )
            )
        return cls(
            name=name,
            inputs=inputs,
            outputs=outputs,
            rules=tuple(tables),
            description=data.get("description", ""),
        )


# -- helpers --------------------------------------------------------------------------------


def _float_pair(value: Any, where: str) -> tuple[float, float]:
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise ValueError(f"{where} must be [lo, hi], got {value!r}")
    if len(value) != 2:
        raise ValueError(f"{where} must be [lo, hi], got {len(value)} numbers")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
            raise ValueError(f"{where} must be two finite numbers, got {v!r}")
        out.append(float(v))
    return (out[0], out[1])


def _plain(v: float) -> int | float:
    """Integral floats as int, for readable YAML (``0`` rather than ``0.0``)."""
    return int(v) if float(v).is_integer() else float(v)


def _suggest(word: str, choices: Sequence[str]) -> str:
    best = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.5)
    return f" (did you mean {best[0]!r}?)" if best else ""


def _yaml_hint(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return "; YAML reads unquoted yes/no/on/off/true/false/null as non-strings: quote it"
    return ""


def _check_keys(data: Mapping[str, Any], allowed: set[str], required: set[str], where: str) -> None:
    for key in data:
        if key not in allowed:
            raise ValueError(
                f"{where}: unknown key {key!r}{_suggest(str(key), sorted(allowed))}; "
                f"valid keys are {', '.join(sorted(allowed))}"
            )
    for key in sorted(required):
        if key not in data:
            raise ValueError(f"{where}: missing key {key!r}")


def _mapping(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise ValueError(f"{where} must be a mapping, got {type(value).__name__}")
    return value


def _var_index(variables: Sequence[Variable], key: str | int, where: str, kind: str) -> int:
    names = [v.name for v in variables]
    if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
        if not 0 <= key < len(variables):
            raise ValueError(f"{where}: {kind} index {key} out of range 0..{len(variables) - 1}")
        return int(key)
    if key not in names:
        raise ValueError(f"{where}: no {kind} {key!r}{_suggest(str(key), names)}")
    return names.index(key)


def _nested_tuple(
    table: Any,
    inputs: Sequence[Variable],
    depth: int,
    output: Variable,
    where: str,
    path: tuple[str, ...],
) -> Any:
    """Validate one rule table (shape and cells) and convert it to nested tuples."""
    at = where + (" at " + "/".join(path) if path else "")
    if depth == len(inputs):
        if isinstance(table, np.str_):
            table = str(table)
        if not isinstance(table, str):
            raise ValueError(
                f"{at}: a cell must be an output term name, got {table!r}{_yaml_hint(table)}"
            )
        if table not in output.term_names:
            raise ValueError(
                f"{at}: unknown term {table!r} of output {output.name!r}"
                f"{_suggest(table, output.term_names)}; its terms are "
                f"{', '.join(output.term_names)}"
            )
        return table
    var = inputs[depth]
    if isinstance(table, (str, bytes, Mapping)) or not isinstance(table, (Sequence, np.ndarray)):
        raise ValueError(
            f"{at}: expected a sequence over the {len(var.terms)} terms of {var.name!r}, "
            f"got {table!r}"
        )
    if len(table) != len(var.terms):
        axis = "rows" if depth == 0 else ("columns" if depth == 1 else f"axis {depth}")
        raise ValueError(
            f"{at}: wrong table shape: {len(table)} {axis}, expected {len(var.terms)} "
            f"(the terms of {var.name!r}: {', '.join(var.term_names)})"
        )
    return tuple(
        _nested_tuple(sub, inputs, depth + 1, output, where, (*path, f"{var.name}={tname}"))
        for sub, tname in zip(table, var.term_names, strict=True)
    )


def _table_to_dict(inputs: Sequence[Variable], table: RuleTable) -> dict[str, Any]:
    if len(inputs) == 1:
        return {
            "rows": inputs[0].name,
            "table": dict(zip(inputs[0].term_names, table, strict=True)),
        }
    if len(inputs) == 2:
        return {
            "rows": inputs[0].name,
            "columns": inputs[1].name,
            "header": list(inputs[1].term_names),
            "table": {t: list(row) for t, row in zip(inputs[0].term_names, table, strict=True)},
        }
    return {"inputs": [v.name for v in inputs], "cells": _lists(table)}


def _lists(x: Any) -> Any:
    return [_lists(v) for v in x] if isinstance(x, tuple) else x


def _table_from_dict(raw: Any, inputs: Sequence[Variable], where: str) -> Any:
    raw = _mapping(raw, where)
    names = [v.name for v in inputs]
    if len(inputs) >= 3:
        _check_keys(raw, {"inputs", "cells"}, {"inputs", "cells"}, where)
        if list(raw["inputs"]) != names:
            raise ValueError(f"{where}: inputs must be {names} (the system's input order)")
        return raw["cells"]
    if len(inputs) == 1:
        _check_keys(raw, {"rows", "table"}, {"rows", "table"}, where)
        if raw["rows"] != names[0]:
            raise ValueError(f"{where}: rows must name the input {names[0]!r}, got {raw['rows']!r}")
        rows = _mapping(raw["table"], f"{where}: table")
        _check_labels(list(rows), inputs[0], f"{where}: table rows")
        return [rows[t] for t in inputs[0].term_names]

    _check_keys(raw, {"rows", "columns", "header", "table"}, {"rows", "columns", "table"}, where)
    row_name, col_name = raw["rows"], raw["columns"]
    if {row_name, col_name} != set(names) or row_name == col_name:
        raise ValueError(
            f"{where}: rows and columns must name the two inputs {names[0]!r} and "
            f"{names[1]!r}, got rows={row_name!r}, columns={col_name!r}"
        )
    row_var = inputs[names.index(row_name)]
    col_var = inputs[names.index(col_name)]
    header = list(raw.get("header", col_var.term_names))
    _check_labels(header, col_var, f"{where}: header")
    rows = _mapping(raw["table"], f"{where}: table")
    _check_labels(list(rows), row_var, f"{where}: table rows")
    cells: dict[tuple[str, str], Any] = {}
    for rterm, row in rows.items():
        if isinstance(row, (str, bytes, Mapping)) or not isinstance(row, Sequence):
            raise ValueError(f"{where}: row {rterm!r} must be a list of output terms")
        if len(row) != len(header):
            raise ValueError(
                f"{where}: wrong table shape: row {rterm!r} has {len(row)} cells, expected "
                f"{len(header)} (header: {', '.join(map(str, header))})"
            )
        for cterm, cell in zip(header, row, strict=True):
            cells[(rterm, cterm)] = cell
    if row_var is inputs[0]:
        return [[cells[(r, c)] for c in col_var.term_names] for r in row_var.term_names]
    return [[cells[(r, c)] for r in row_var.term_names] for c in col_var.term_names]


def _check_labels(labels: list[Any], var: Variable, where: str) -> None:
    for label in labels:
        if not isinstance(label, str):
            raise ValueError(f"{where}: {label!r} is not a term name{_yaml_hint(label)}")
        if label not in var.term_names:
            raise ValueError(
                f"{where}: {var.name!r} has no term {label!r}"
                f"{_suggest(label, var.term_names)}; its terms are {', '.join(var.term_names)}"
            )
    if sorted(labels) != sorted(var.term_names):
        raise ValueError(
            f"{where}: must list each term of {var.name!r} exactly once "
            f"({', '.join(var.term_names)}), got {', '.join(labels)}"
        )
