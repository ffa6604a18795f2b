"""Batched Mamdani inference against independent oracles (scikit-fuzzy, shapely, geometry)."""

from __future__ import annotations

import subprocess
import sys
from itertools import product
from typing import Any

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from shapely.geometry import Polygon
from test_fuzzy_strategies import systems, variables

from fuzzynav.fuzzy import (
    FuzzySystem,
    Term,
    Variable,
    centroid,
    compile_system,
    evaluate,
    firing_strengths,
    load_system,
    memberships,
    output_activations,
)

OA = load_system("oa_flc")
TO = load_system("to_flc")
PAPER = {"oa_flc": OA, "to_flc": TO}


def wrap(x: np.ndarray, period: float) -> np.ndarray:
    """x wrapped to [-period/2, period/2)."""
    return (np.asarray(x) + period / 2) % period - period / 2


# -- independent membership geometry --------------------------------------------------------


def term_value(term: Term, x: float) -> float:
    """Membership of a trapezoid/triangle at x, straight from its vertices."""
    a, b, c, d = term.vertices
    if b <= x <= c:
        return 1.0
    if a < x < b:
        return (x - a) / (b - a)
    if c < x < d:
        return (d - x) / (d - c)
    return 0.0


def triangle_centroid(term: Term) -> float:
    """Centroid of the region under a triangle (shoulders included): (a + b + c) / 3."""
    assert term.kind == "triangle"
    a, b, c = term.params
    return (a + b + c) / 3


@settings(max_examples=200)
@given(variables(), st.lists(st.floats(-100, 100), min_size=1, max_size=20))
def test_memberships_match_vertex_geometry(var: Variable, xs: list[float]) -> None:
    mu = memberships(var, xs)
    lo, hi = var.universe
    for i, x in enumerate(xs):
        xc = min(max(x, lo), hi)
        for k, t in enumerate(var.terms):
            assert mu[i, k] == pytest.approx(term_value(t, xc), abs=1e-12)


def test_phi_terms_wrap_around() -> None:
    phi = OA.variable("Phi")
    k = phi.index("BK")
    mu = memberships(phi, [180.0, -180.0, 170.0, -170.0, 135.0, -135.0, 540.0, -900.0])
    assert mu[:, k].tolist() == pytest.approx([1, 1, 1 - 10 / 45, 1 - 10 / 45, 0, 0, 1, 1])
    assert mu[0].sum() == 1.0  # only BK at the seam
    assert mu[4, phi.index("LB")] == 1.0 and mu[5, phi.index("RB")] == 1.0


@settings(max_examples=200)
@given(st.floats(-1e6, 1e6), st.integers(-1000, 1000))
def test_phi_memberships_are_periodic(x: float, k: int) -> None:
    phi = OA.variable("Phi")
    a, b = memberships(phi, [x, x + 360.0 * k])
    np.testing.assert_allclose(a, b, atol=1e-6)  # 1e6 deg: rounding of x itself
    # and each term equals the triangle evaluated at the wrapped distance to its peak
    for j, t in enumerate(phi.terms):
        assert a[j] == pytest.approx(max(0.0, 1 - abs(wrap(x - t.peak, 360.0)) / 45), abs=1e-9)


# -- against scikit-fuzzy -------------------------------------------------------------------

# Grid steps on which every vertex lies. skfuzzy interpolates an input's membership
# linearly between grid points, which is exact for these piecewise-linear terms; the
# output universe is sampled finely (4001 points) for skfuzzy's sampled centroid.
SK_STEP = {"R": 1.0, "Phi": 5.0, "D": 1.0, "Psi": 10.0, "v_L": 0.0005, "v_R": 0.0005}
# fuzzy-plus's three controllers (plus_heading, plus_risk, plus_speed)
SK_STEP |= {"free": 1.0, "deviation": 5.0, "t_cpa": 0.5, "miss": 0.5}
SK_STEP |= {"risk": 0.00025, "preference": 0.00025, "speed": 0.0003}
PLUS = {name: load_system(name) for name in ("plus_heading", "plus_risk", "plus_speed")}


def sk_membership(u: np.ndarray, term: Term, var: Variable) -> np.ndarray:
    import skfuzzy as fuzz

    x = term.peak + wrap(u - term.peak, var.period) if var.periodic else u
    if term.kind == "triangle":
        return fuzz.trimf(x, list(term.params))
    return fuzz.trapmf(x, list(term.params))


def sk_simulation(system: FuzzySystem) -> Any:
    from skfuzzy import control as ctrl

    def universe(var: Variable) -> np.ndarray:
        lo, hi = var.universe
        n = round((hi - lo) / SK_STEP[var.name]) + 1
        return np.linspace(lo, hi, n)

    ants = []
    for var in system.inputs:
        a = ctrl.Antecedent(universe(var), var.name)
        for t in var.terms:
            a[t.name] = sk_membership(a.universe, t, var)
        ants.append(a)
    cons = []
    for var in system.outputs:
        c = ctrl.Consequent(universe(var), var.name, defuzzify_method="centroid")
        for t in var.terms:
            c[t.name] = sk_membership(c.universe, t, var)
        cons.append(c)
    rules = []
    for idx in product(*(range(len(v.terms)) for v in system.inputs)):
        antecedent = ants[0][system.inputs[0].terms[idx[0]].name]
        for a, v, i in zip(ants[1:], system.inputs[1:], idx[1:], strict=True):
            antecedent = antecedent & a[v.terms[i].name]
        consequents = [c[system.rules[o][idx[0]][idx[1]]] for o, c in enumerate(cons)]
        rules.append(ctrl.Rule(antecedent, consequents))
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)


def oracle_inputs(system: FuzzySystem, n_grid: int, n_random: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    (lo0, hi0), (lo1, hi1) = (v.universe for v in system.inputs)
    g0 = np.linspace(lo0, hi0, n_grid)
    g1 = np.linspace(lo1, hi1, 2 * n_grid + 1)
    if system.inputs[1].periodic:
        g1 = g1[:-1]
    grid = np.array(list(product(g0, g1)))
    rand = np.column_stack([rng.uniform(lo0, hi0, n_random), rng.uniform(lo1, hi1, n_random)])
    return np.vstack([grid, rand])


@pytest.mark.filterwarnings("ignore:Passing more than 2 positional arguments:DeprecationWarning")
@pytest.mark.parametrize("name", ["oa_flc", "to_flc", *PLUS])
def test_against_scikit_fuzzy(name: str) -> None:
    system = (PAPER | PLUS)[name]
    sim = sk_simulation(system)
    x = oracle_inputs(system, n_grid=13, n_random=400, seed=1)
    for i, var in enumerate(system.inputs):
        sim.input[var.name] = x[:, i]  # skfuzzy's vectorised path: one row per input
    sim.compute()
    theirs = np.column_stack([sim.output[v.name] for v in system.outputs])
    ours = evaluate(system, x)
    assert theirs.shape == ours.shape
    # measured agreement ~2e-7 (skfuzzy samples the output universe); brief: 1e-3
    np.testing.assert_allclose(ours, theirs, atol=1e-5, rtol=0)
    # the comparison covers very different outputs (fuzzy-plus's are in [0, 1])
    assert np.ptp(ours[:, 0]) > (1.0 if name in PAPER else 0.6)


# -- the exact centroid against shapely -----------------------------------------------------


def clipped_polygon(term: Term, level: float) -> Polygon:
    a, b, c, d = term.vertices
    pts = [(a, 0.0), (a + level * (b - a), level), (d - level * (d - c), level), (d, 0.0)]
    dedup = [p for i, p in enumerate(pts) if i == 0 or p != pts[i - 1]]
    return Polygon(dedup)


def union_centroid(var: Variable, levels: np.ndarray) -> float:
    """Centroid of the union of the clipped terms' regions (= the region under the aggregate)."""
    polys = [clipped_polygon(t, lv) for t, lv in zip(var.terms, levels, strict=True) if lv > 0]
    return shapely.unary_union(polys).centroid.x


def outline_centroid(var: Variable, levels: np.ndarray) -> float:
    """Centroid of the polygon under the aggregate's outline, built by brute force.

    The outline's vertices are among the endpoints and pairwise intersections of *all*
    segments of *all* clipped terms (no pruning); the aggregate is evaluated there from
    the vertex geometry (:func:`term_value`). GEOS only computes the area and centroid
    of that one simple polygon (no overlay, so no robustness trouble).
    """
    segments = []
    for t, lv in zip(var.terms, levels, strict=True):
        if lv > 0:
            p = list(clipped_polygon(t, lv).exterior.coords)[:-1]
            segments += [(p[i], p[i + 1]) for i in range(len(p) - 1)]
    xs = {x for seg in segments for x, _ in seg}
    for i, ((x1, y1), (x2, y2)) in enumerate(segments):
        for (x3, y3), (x4, y4) in segments[i + 1 :]:
            den = (x1 - x2) * (y3 - y4) - (y1 - y2) * (x3 - x4)
            if den == 0:
                continue
            u = ((x1 - x3) * (y3 - y4) - (y1 - y3) * (x3 - x4)) / den
            if 0 <= u <= 1:
                xs.add(x1 + u * (x2 - x1))
    xs_sorted = sorted(xs)

    def aggregate(x: float) -> float:
        return max(min(lv, term_value(t, x)) for t, lv in zip(var.terms, levels, strict=True))

    pts = [(xs_sorted[0], 0.0), *((x, aggregate(x)) for x in xs_sorted), (xs_sorted[-1], 0.0)]
    return Polygon(pts).centroid.x


level_values = st.one_of(st.just(0.0), st.just(1.0), st.floats(1e-3, 1.0))


@settings(max_examples=300)
@given(st.lists(level_values, min_size=5, max_size=5).filter(lambda v: max(v) > 0))
def test_centroid_exact_paper_outputs(levels: list[float]) -> None:
    var = OA.outputs[0]
    ours = centroid(var, np.array([levels]))[0]
    assert ours == pytest.approx(union_centroid(var, np.array(levels)), abs=1e-9)
    assert ours == pytest.approx(outline_centroid(var, np.array(levels)), abs=1e-9)


@st.composite
def variable_and_levels(draw: st.DrawFn) -> tuple[Variable, np.ndarray]:
    var = draw(variables("y", max_terms=6))
    levels = draw(st.lists(level_values, min_size=len(var.terms), max_size=len(var.terms)))
    return var, np.array(levels)


@settings(max_examples=400)
@given(variable_and_levels())
def test_centroid_exact_random_terms(case: tuple[Variable, np.ndarray]) -> None:
    var, levels = case
    ours = centroid(var, levels[None, :])[0]
    if levels.max() == 0:
        assert ours == 0.0
        return
    scale = var.period
    assert ours == pytest.approx(outline_centroid(var, levels), abs=1e-9 * scale)


def test_centroid_of_single_terms() -> None:
    var = OA.outputs[0]
    for k, t in enumerate(var.terms):
        levels = np.zeros((1, 5))
        levels[0, k] = 1.0
        assert centroid(var, levels)[0] == pytest.approx(triangle_centroid(t), abs=1e-12)
    assert triangle_centroid(var.term("PB")) == pytest.approx(0.8333, abs=1e-4)


def test_centroid_batch_and_zero() -> None:
    var = OA.outputs[0]
    levels = np.array([[0, 0, 0, 0, 0], [0, 0, 0, 0, 0.3], [0.5, 0, 0, 0, 0.5]], dtype=float)
    out = centroid(var, levels)
    assert out[0] == 0.0
    assert out[1] > 0.5
    assert out[2] == pytest.approx(0.0, abs=1e-15)  # symmetric
    with pytest.raises(ValueError, match=r"in \[0, 1\]"):
        centroid(var, [[1.5, 0, 0, 0, 0]])
    with pytest.raises(ValueError, match="shape"):
        centroid(var, [[1.0, 0, 0]])


# -- the rule tables fire as written -------------------------------------------------------


@pytest.mark.parametrize("name", ["oa_flc", "to_flc", *PLUS])
def test_every_cell_fires_its_rule(name: str) -> None:
    system = (PAPER | PLUS)[name]
    rows, cols = system.inputs
    pairs = [(r, c) for r in rows.terms for c in cols.terms]
    x = np.array([(r.peak, c.peak) for r, c in pairs])
    w = firing_strengths(system, x)
    assert w.shape == (len(pairs), len(pairs))
    y = evaluate(system, x)
    for n, (r, c) in enumerate(pairs):
        i, j = rows.index(r.name), cols.index(c.name)
        rule = i * len(cols.terms) + j
        assert w[n, rule] == 1.0, (r.name, c.name)
        others = np.delete(w[n], rule)
        assert (others < 1.0).all(), (r.name, c.name)
        for o, out in enumerate(system.outputs):
            consequent = out.term(system.rules[o][i][j])
            expected = triangle_centroid(consequent)
            assert y[n, o] == pytest.approx(expected, abs=1e-12), (r.name, c.name, out.name)


def test_paper_semantics_spot_checks() -> None:
    # imminent danger right ahead: v_L NB, v_R NS -> backs off turning left (SPEC §5)
    np.testing.assert_allclose(evaluate(OA, [[0.0, 0.0]]), [[-5 / 6, -0.5]], atol=1e-12)
    # no danger (+inf clamps to VB): cruise straight; BK from behind at any R: PS/PB
    np.testing.assert_allclose(evaluate(OA, [[np.inf, 0.0]]), [[0.5, 5 / 6]], atol=1e-12)
    # far from the target and facing it: full speed ahead
    np.testing.assert_allclose(evaluate(TO, [[1e9, 0.0]]), [[5 / 6, 5 / 6]], atol=1e-12)


# -- coverage, ranges, batches, bad input ----------------------------------------------------

any_r = st.one_of(st.floats(allow_nan=False), st.floats(-1, 7))
any_angle = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.floats(-200, 200),
    st.sampled_from([-180.0, 180.0, -540.0, 1e300]),
)
any_d = st.one_of(st.floats(allow_nan=False), st.floats(-1, 35))
any_psi = st.one_of(st.floats(allow_nan=False), st.floats(-200, 200))


@settings(max_examples=400)
@given(st.lists(st.tuples(any_r, any_angle), min_size=1, max_size=30))
def test_oa_every_input_fires_a_rule(rows: list[tuple[float, float]]) -> None:
    x = np.array(rows)
    w = firing_strengths(OA, x)
    assert (w.max(axis=1) > 0).all()
    for levels in output_activations(OA, x):
        assert (levels.max(axis=1) > 0).all()
    y = evaluate(OA, x)
    assert np.isfinite(y).all() and (np.abs(y) <= 1).all()


@settings(max_examples=400)
@given(st.lists(st.tuples(any_d, any_psi), min_size=1, max_size=30))
def test_to_every_input_fires_a_rule(rows: list[tuple[float, float]]) -> None:
    x = np.array(rows)
    w = firing_strengths(TO, x)
    assert (w.max(axis=1) > 0).all()
    for levels in output_activations(TO, x):
        assert (levels.max(axis=1) > 0).all()
    y = evaluate(TO, x)
    assert np.isfinite(y).all() and (np.abs(y) <= 1).all()


def test_inputs_are_clamped_and_wrapped() -> None:
    y = evaluate(OA, [[np.inf, 30.0], [6.0, 30.0], [99.0, 30.0 + 720.0], [-np.inf, -10.0]])
    np.testing.assert_array_equal(y[0], y[1])
    np.testing.assert_allclose(y[2], y[1], atol=1e-12)
    np.testing.assert_array_equal(y[3], evaluate(OA, [[0.0, -10.0]])[0])
    z = evaluate(TO, [[-np.inf, np.inf], [0.0, 180.0], [np.inf, -np.inf], [30.0, -180.0]])
    np.testing.assert_array_equal(z[0], z[1])
    np.testing.assert_array_equal(z[2], z[3])


@settings(max_examples=100)
@given(systems(), st.data())
def test_batch_equals_row_by_row(system: FuzzySystem, data: st.DataObject) -> None:
    n_in = len(system.inputs)
    x = data.draw(
        arrays(np.float64, (data.draw(st.integers(1, 20)), n_in), elements=st.floats(-20, 30))
    )
    batch = evaluate(system, x)
    assert batch.shape == (x.shape[0], len(system.outputs))
    rows = np.vstack([evaluate(system, x[i : i + 1]) for i in range(x.shape[0])])
    np.testing.assert_array_equal(batch, rows)  # bit for bit: no batch-size dependence
    for o, (out, acts) in enumerate(
        zip(system.outputs, output_activations(system, x), strict=True)
    ):
        lo, hi = out.universe
        fired = acts.max(axis=1) > 0
        inside = (batch[:, o] >= lo - 1e-9) & (batch[:, o] <= hi + 1e-9)
        assert inside[fired].all()
        assert (batch[~fired, o] == 0).all()


@settings(max_examples=100)
@given(systems(), st.data())
def test_pipeline_is_consistent(system: FuzzySystem, data: st.DataObject) -> None:
    """firing = min of memberships; activations = max by consequent; output = centroid."""
    n_in = len(system.inputs)
    x = data.draw(arrays(np.float64, (5, n_in), elements=st.floats(-20, 30)))
    mus = [memberships(v, x[:, i]) for i, v in enumerate(system.inputs)]
    w = firing_strengths(system, x)
    for r, idx in enumerate(product(*(range(len(v.terms)) for v in system.inputs))):
        expected = np.min([mus[i][:, k] for i, k in enumerate(idx)], axis=0)
        np.testing.assert_array_equal(w[:, r], expected)
    acts = output_activations(system, x)
    y = evaluate(system, x)
    for o, out in enumerate(system.outputs):
        cons = system.table(o).ravel()
        for k, t in enumerate(out.terms):
            fired = w[:, cons == t.name]
            expected = fired.max(axis=1) if fired.size else np.zeros(len(x))
            np.testing.assert_array_equal(acts[o][:, k], expected)
        np.testing.assert_allclose(y[:, o], centroid(out, acts[o]), rtol=0, atol=1e-12)


def test_no_rule_fires_gives_zero() -> None:
    """A definition with a gap in its input cover: the output there is 0 by convention."""
    x = Variable("x", (0, 10), (Term("low", (0, 1, 2)),))
    y = Variable("y", (-1, 1), (Term("P", (0.5, 1, 1)),))
    s = FuzzySystem("gappy", (x,), (y,), (("P",),))
    out = evaluate(s, [[1.0], [5.0]])
    assert out[0, 0] == pytest.approx(2.5 / 3)
    assert out[1, 0] == 0.0
    assert firing_strengths(s, [[5.0]]).max() == 0.0


@pytest.mark.parametrize("system", [OA, TO], ids=["oa_flc", "to_flc"])
def test_nan_and_bad_shapes_raise(system: FuzzySystem) -> None:
    for bad in ([[np.nan, 0.0]], [[1.0, np.nan]]):
        with pytest.raises(ValueError, match="NaN"):
            evaluate(system, bad)
    with pytest.raises(ValueError, match="NaN"):
        firing_strengths(system, [[np.nan, 0.0]])
    with pytest.raises(ValueError, match="shape"):
        evaluate(system, [1.0, 2.0])
    with pytest.raises(ValueError, match="shape"):
        evaluate(system, np.zeros((3, 3)))
    assert evaluate(system, np.zeros((0, 2))).shape == (0, 2)
    with pytest.raises(ValueError, match="NaN"):
        memberships(system.inputs[0], [np.nan])


def test_periodic_input_must_be_finite() -> None:
    with pytest.raises(ValueError, match="periodic"):
        evaluate(OA, [[1.0, np.inf]])


def test_compiled_form_is_cached_per_object() -> None:
    assert compile_system(OA) is compile_system(OA)
    copy = FuzzySystem.from_dict(OA.to_dict())
    assert compile_system(copy) is not compile_system(OA)
    np.testing.assert_array_equal(compile_system(OA)([[1.0, 2.0]]), evaluate(OA, [[1.0, 2.0]]))


def test_compiled_forms_do_not_keep_definitions_alive() -> None:
    import gc
    import weakref

    copy = FuzzySystem.from_dict(OA.to_dict())
    evaluate(copy, [[1.0, 2.0]])
    memberships(copy.inputs[0], [1.0])
    centroid(copy.outputs[0], [[0, 0, 0, 0, 1.0]])
    refs = [weakref.ref(copy), weakref.ref(copy.inputs[0]), weakref.ref(copy.outputs[0])]
    del copy
    gc.collect()
    assert all(r() is None for r in refs)


def test_inference_does_not_import_matplotlib() -> None:
    code = (
        "import sys\n"
        "from fuzzynav.fuzzy import evaluate, load_system\n"
        "evaluate(load_system('oa_flc'), [[1.0, 2.0]])\n"
        "assert 'matplotlib' not in sys.modules, 'matplotlib imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
