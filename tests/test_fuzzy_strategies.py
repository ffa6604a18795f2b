"""Hypothesis strategies for random fuzzy definitions, shared by the ``test_fuzzy_*`` files.

(Imported by the other test files as ``test_fuzzy_strategies``; the tests here only check
that the strategies produce what the others rely on.)
"""

from __future__ import annotations

from itertools import product

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzynav.fuzzy import FuzzySystem, Term, Variable

GRID = 40  # vertices sit on a grid of GRID steps across the universe


@st.composite
def variables(draw: st.DrawFn, name: str = "x", max_terms: int = 5) -> Variable:
    """A random non-periodic variable: triangles and trapezoids on a grid, shoulders at bounds."""
    lo = draw(st.integers(-20, 20)) / 4
    step = draw(st.sampled_from([0.025, 0.05, 0.1, 0.25, 0.5, 1.0]))
    n = draw(st.integers(1, max_terms))
    terms = []
    for k in range(n):
        idx = sorted(draw(st.lists(st.integers(0, GRID), min_size=4, max_size=4)))
        triangle = draw(st.booleans())
        if triangle:
            idx[2] = idx[1]
        if idx[0] == idx[1] and idx[0] > 0:  # a vertical edge only at the bound
            idx[0] -= 1
        if idx[2] == idx[3] and idx[3] < GRID:
            idx[3] += 1
        a, b, c, d = (lo + i * step for i in idx)
        terms.append(Term(f"T{k}", (a, b, d) if triangle else (a, b, c, d)))
    return Variable(name, (lo, lo + GRID * step), tuple(terms), unit="u")


@st.composite
def systems(draw: st.DrawFn, max_inputs: int = 3) -> FuzzySystem:
    """A random complete fuzzy system with 1..max_inputs inputs and 1..2 outputs."""
    n_in = draw(st.integers(1, max_inputs))
    n_out = draw(st.integers(1, 2))
    inputs = tuple(draw(variables(f"in{i}", max_terms=4)) for i in range(n_in))
    outputs = tuple(draw(variables(f"out{o}")) for o in range(n_out))
    shape = tuple(len(v.terms) for v in inputs)
    tables = []
    for out in outputs:
        cells = [draw(st.sampled_from(out.term_names)) for _ in product(*map(range, shape))]
        tables.append(np.array(cells, dtype=object).reshape(shape).tolist())
    return FuzzySystem("random", inputs, outputs, tuple(tables), description="random system")


@settings(max_examples=50)
@given(variables())
def test_variables_are_valid_and_on_grid(var: Variable) -> None:
    lo, hi = var.universe
    for t in var.terms:
        a, b, c, d = t.vertices
        assert lo <= a < d <= hi
        assert a < b or a == lo
        assert c < d or d == hi


@settings(max_examples=30)
@given(systems())
def test_systems_have_complete_tables(system: FuzzySystem) -> None:
    for o, out in enumerate(system.outputs):
        table = system.table(o)
        assert table.shape == system.shape
        assert set(table.ravel()) <= set(out.term_names)
