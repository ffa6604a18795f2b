"""fuzzynav.fuzzy.params: every finite vector decodes to valid systems that keep their order.

Oracles: the validation of FuzzySystem.from_dict and of the YAML loader (dump, parse back),
checks of order / universe / periodicity written here from the definitions (not through
the module), the packaged systems themselves (x0 round trip, evaluate on a grid).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzynav.fuzzy import FuzzySystem, Variable, dump_system, evaluate, load_system, parse_system
from fuzzynav.fuzzy.params import MembershipSpace

PAPER = ("oa_flc", "to_flc")
PLUS = ("plus_heading", "plus_risk", "plus_speed")
ALL = (*PAPER, *PLUS)


def _space(roles: tuple[str, ...]) -> MembershipSpace:
    return MembershipSpace({r: load_system(r) for r in roles})


SPACES = {"paper": _space(PAPER), "plus": _space(PLUS)}

moderate = st.floats(-5.0, 5.0, allow_nan=False)
extreme = st.one_of(
    st.sampled_from([-1e6, 1e6, -1e3, 1e3, 0.0, -50.0, 50.0]),
    st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False),
    moderate,
)


def _vector(elements: st.SearchStrategy[float], dim: int) -> st.SearchStrategy[np.ndarray]:
    return st.lists(elements, min_size=dim, max_size=dim).map(np.array)


def _variables(system: FuzzySystem) -> tuple[Variable, ...]:
    return (*system.inputs, *system.outputs)


def _order(values: list[float], width: float) -> np.ndarray:
    diff = np.subtract.outer(values, values)
    return np.where(np.abs(diff) <= 1e-12 * width, 0.0, np.sign(diff))


def _check_valid(decoded: FuzzySystem, original: FuzzySystem) -> None:
    """The checks of the loader, the structure kept, and the order of the breakpoints."""
    # the loader's own validation, and a file round trip
    assert FuzzySystem.from_dict(decoded.to_dict()) == decoded
    assert parse_system(dump_system(decoded), "decoded.yaml") == decoded
    assert decoded.rules == original.rules
    assert decoded.input_names == original.input_names
    for new, old in zip(_variables(decoded), _variables(original), strict=True):
        assert (new.name, new.universe, new.periodic, new.unit, new.term_names) == (
            old.name,
            old.universe,
            old.periodic,
            old.unit,
            old.term_names,
        )
        lo, hi = new.universe
        width = hi - lo
        old_values = [v for t in old.terms for v in t.params]
        new_values = [v for t in new.terms for v in t.params]
        for t in new.terms:
            a, b, c, d = t.vertices
            assert a <= b <= c <= d and a < d
            if new.periodic:
                assert a < b and c < d  # no vertical edge
                assert lo <= b and c <= hi
                assert d - a <= width
            else:
                assert lo <= a and d <= hi
                assert a > lo or b == lo or a < b  # a vertical left edge only at lo
                assert a != b or a == lo
                assert c != d or d == hi
        if new.periodic:
            # circular order of the points and each breakpoint's winding are kept
            def circle(values: list[float], lo: float = lo, width: float = width) -> list:
                return [((v - lo) % width, math.floor((v - lo) / width)) for v in values]

            old_c, new_c = circle(old_values), circle(new_values)
            assert [k for _, k in old_c] == [k for _, k in new_c]
            for (p, _), (q, _) in zip(old_c, new_c, strict=True):
                assert (p < 1e-12 * width) == (q < 1e-12 * width)  # the seam stays
            old_p, new_p = [p for p, _ in old_c], [p for p, _ in new_c]
        else:
            old_p = [lo, hi, *old_values]
            new_p = [lo, hi, *new_values]
        # the weak order of every pair of breakpoints (with lo, hi) is the same; "equal"
        # up to the rounding of v + k * period (gaps are far wider: >= 1e-4 / K of it)
        assert np.array_equal(_order(old_p, width), _order(new_p, width))


@pytest.mark.parametrize("kind", list(SPACES))
@settings(max_examples=40)
@given(data=st.data())
def test_random_vectors_decode_to_valid_ordered_systems(kind, data):
    space = SPACES[kind]
    x = data.draw(_vector(moderate, space.dim))
    decoded = space.decode(x)
    assert list(decoded) == list(space.systems)
    for role, system in decoded.items():
        _check_valid(system, space.systems[role])


@pytest.mark.parametrize("kind", list(SPACES))
@settings(max_examples=40)
@given(data=st.data())
def test_extreme_vectors_decode_to_valid_ordered_systems(kind, data):
    space = SPACES[kind]
    x = data.draw(_vector(extreme, space.dim))
    for role, system in space.decode(x).items():
        _check_valid(system, space.systems[role])


@pytest.mark.parametrize("kind", list(SPACES))
def test_all_plus_or_minus_a_million_is_valid(kind):
    space = SPACES[kind]
    for sign in (-1.0, 1.0):
        x = sign * 1e6 * (-1.0) ** np.arange(space.dim)
        for role, system in space.decode(x).items():
            _check_valid(system, space.systems[role])
        for role, system in space.decode(np.full(space.dim, sign * 1e6)).items():
            _check_valid(system, space.systems[role])


def test_phi_stays_periodic_and_wraps():
    space = SPACES["paper"]
    rng = np.random.default_rng(3)
    for _ in range(20):
        phi = space.decode(rng.normal(0.0, 2.0, space.dim))["oa_flc"].variable("Phi")
        assert phi.periodic
        bk = phi.term("BK")
        assert bk.params[1] == 180.0 and bk.params[2] > 180.0  # still crosses the seam
        # and a value just past the seam is still in BK (membership by the wrapped input)
        from fuzzynav.fuzzy import memberships

        mu = memberships(phi, np.array([-180.0 + 1e-6, 180.0 - 1e-6]))
        assert np.all(mu[:, phi.index("BK")] > 0.99)


@pytest.mark.parametrize("name", ALL)
def test_x0_gives_back_every_breakpoint(name):
    system = load_system(name)
    space = MembershipSpace({name: system})
    back = space.decode(space.x0())[name]
    assert back is not system
    worst = 0.0
    for new, old in zip(_variables(back), _variables(system), strict=True):
        for t_new, t_old in zip(new.terms, old.terms, strict=True):
            worst = max(worst, *np.abs(np.subtract(t_new.params, t_old.params)))
    assert worst <= 1e-12
    assert back.rules == system.rules


@pytest.mark.parametrize("name", ALL)
def test_x0_evaluates_like_the_original(name):
    system = load_system(name)
    space = MembershipSpace({name: system})
    back = space.decode(space.x0())[name]
    axes = [np.linspace(v.universe[0], v.universe[1], 41) for v in system.inputs]
    grid = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    assert np.max(np.abs(evaluate(back, grid) - evaluate(system, grid))) <= 1e-9


@pytest.mark.parametrize("kind", list(SPACES))
def test_every_coordinate_moves_some_breakpoint(kind):
    space = SPACES[kind]
    x0 = space.x0()
    base = space.decode(x0)
    assert len(space.names) == space.dim == len(set(space.names)) == x0.shape[0]
    for i, label in enumerate(space.names):
        role, var_name, _ = label.split(".")
        x = x0.copy()
        x[i] += 0.3
        moved = space.decode(x)
        old = base[role].variable(var_name)
        new = moved[role].variable(var_name)
        change = max(
            float(np.max(np.abs(np.subtract(a.params, b.params))))
            for a, b in zip(old.terms, new.terms, strict=True)
        )
        assert change > 1e-3 * old.period, label
        for other in (r for r in space.systems if r != role):  # other systems untouched
            assert moved[other] == base[other]


def test_variables_restricts_the_space():
    oa = load_system("oa_flc")
    space = MembershipSpace({"oa_flc": oa, "to_flc": load_system("to_flc")}, variables={"oa_flc.R"})
    assert space.names == ("oa_flc.R.gap0", "oa_flc.R.gap1", "oa_flc.R.gap2")
    decoded = space.decode([1.0, -1.0, 0.5])
    assert decoded["oa_flc"].variable("R") != oa.variable("R")
    assert decoded["oa_flc"].variable("Phi") == oa.variable("Phi")
    assert decoded["to_flc"] == load_system("to_flc")
    with pytest.raises(
        ValueError, match=r"unknown variable 'oa_flc\.Rr'.*did you mean 'oa_flc\.R'"
    ):
        MembershipSpace({"oa_flc": oa}, variables=["oa_flc.Rr"])


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_coordinate_is_an_error_naming_it(bad):
    space = SPACES["paper"]
    x = space.x0()
    x[5] = bad
    with pytest.raises(ValueError, match=r"coordinate 5 \(oa_flc\.Phi\.gap2\)"):
        space.decode(x)


def test_wrong_shape_is_an_error():
    space = SPACES["plus"]
    with pytest.raises(ValueError, match="shape"):
        space.decode(np.zeros(space.dim + 1))
