"""The compiled engines give the same bits as the numpy reference.

``fuzzynav.fuzzy.fast`` (the fuzzy inference) and the compiled step of
``PaperNavigator`` must reproduce the numpy implementations bit for bit -- the run logs
are checked against stored SHA-256 digests -- so every comparison here is on the bytes
(``tobytes``), which also tells ``0.0`` from ``-0.0``. The numpy code is the oracle;
the inputs are dense grids through every vertex and universe edge, hypothesis-drawn
values (out of the universe, infinite, huge, signed zeros, periodic wraps), random valid
systems, and whole runs of the paper's scenarios driven through both navigators.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from test_fuzzy_strategies import GRID, systems, variables

from fuzzynav.config import Config
from fuzzynav.controllers import paper
from fuzzynav.controllers.base import Decision, Observation
from fuzzynav.controllers.paper import PaperNavigator
from fuzzynav.fuzzy import FuzzySystem, Term, Variable, compile_system, evaluate, fast, load_system
from fuzzynav.geometry import wrap_deg
from fuzzynav.io import load_config, load_scenario
from fuzzynav.scenario import Scenario
from fuzzynav.sensors import N_SENSORS
from fuzzynav.simulate import run

OA = load_system("oa_flc")
TO = load_system("to_flc")
PAPER = {"oa_flc": OA, "to_flc": TO}


def bits(a: np.ndarray) -> tuple[str, tuple[int, ...], bytes]:
    """Everything that makes two arrays bit-identical: dtype, shape, bytes."""
    a = np.ascontiguousarray(a)
    return (a.dtype.str, a.shape, a.tobytes())


def assert_same_bits(x: np.ndarray, system: FuzzySystem) -> None:
    ref = evaluate(system, x, engine="numpy")
    out = evaluate(system, x)
    if bits(out) != bits(ref):
        bad = np.nonzero((out.view(np.int64) != ref.view(np.int64)).any(axis=1))[0]
        raise AssertionError(
            f"{len(bad)} rows differ, e.g. x={x[bad[:3]].tolist()} numba={out[bad[:3]].tolist()} "
            f"numpy={ref[bad[:3]].tolist()}"
        )


# -- numpy's scalar semantics ----------------------------------------------------------------

specials = st.sampled_from([0.0, -0.0, 1.0, -1.0, np.inf, -np.inf, 5e-324, -5e-324, 360.0])
reals = st.one_of(specials, st.floats(allow_nan=False))


@given(reals, reals)
def test_min_max_follow_numpy_including_signed_zeros(a: float, b: float) -> None:
    assert bits(np.float64(fast.np_minimum(a, b))) == bits(np.minimum(a, b))
    assert bits(np.float64(fast.np_maximum(a, b))) == bits(np.maximum(a, b))


@given(st.one_of(reals, st.just(np.nan)), st.one_of(specials, st.floats(-1e6, 1e6)))
def test_remainder_follows_numpy(a: float, b: float) -> None:
    if b == 0:
        return
    with np.errstate(invalid="ignore"):  # inf % b is NaN
        expected = np.mod(np.float64(a), b)
    assert bits(np.float64(fast.np_remainder(a, b))) == bits(expected)


#: Just below -180 (and -540), ``mod(x + 180, 360)`` rounds up to 360: the second branch.
seams = [np.nextafter(-180.0, -np.inf), -180.0 - 1e-14, -540.0 - 1e-13, 180.0, -180.0, 540.0]


@given(
    st.one_of(
        reals,
        st.just(np.nan),
        st.sampled_from(seams),
        st.floats(-1e-300, 1e-300),
        st.floats(-540, 540),
    )
)
def test_wrap_deg_kernel_is_geometry_wrap_deg(x: float) -> None:
    with np.errstate(invalid="ignore"):  # wrap_deg(inf) is NaN
        expected = wrap_deg(np.array([x]))[0]
    assert bits(np.float64(paper._wrap_deg(x))) == bits(expected)


@given(st.floats(-180, 180), st.booleans())
def test_classify_kernel_is_classify_situation(phi: float, full: bool) -> None:
    assert paper._classify(phi, full) == paper.classify_situation(np.array([phi]), full)[0]


def test_classify_kernel_at_every_sector_bound() -> None:
    bounds = np.array([180.0, 157.5, 146.25, 135.0, 123.75, 112.5, 67.5, 56.25, 45.0, 33.75, 0])
    bounds = np.concatenate([bounds, -bounds])
    phis = np.concatenate([bounds, np.nextafter(bounds, np.inf), np.nextafter(bounds, -np.inf)])
    for full in (False, True):
        ours = [paper._classify(phi, full) for phi in phis]
        assert ours == paper.classify_situation(phis, full).tolist()


@given(
    st.sampled_from([paper.AHEAD, paper.RIGHT, paper.LEFT, paper.ASTERN]),
    arrays(np.float64, N_SENSORS, elements=st.floats(0, 30)),
)
def test_special_phi_kernel_is_special_phi(situation: int, s: np.ndarray) -> None:
    ref = paper.special_phi(np.array([situation], dtype=np.int8), s[None, :])[0]
    assert bits(np.float64(paper._special_phi(situation, s))) == bits(ref)


# -- the paper's controllers -----------------------------------------------------------------


def edges_and_vertices(var: Variable, extra: float) -> np.ndarray:
    """Every vertex and bound of a variable, their nearest neighbours, and beyond."""
    lo, hi = var.universe
    pts = {lo, hi, lo - extra, hi + extra, -0.0, 0.0}
    for t in var.terms:
        pts.update(t.vertices)
    pts = np.array(sorted(pts))
    return np.concatenate([pts, np.nextafter(pts, -np.inf), np.nextafter(pts, np.inf)])


@pytest.mark.parametrize("name", ["oa_flc", "to_flc"])
def test_paper_controllers_on_a_dense_grid(name: str) -> None:
    system = PAPER[name]
    v0, v1 = system.inputs
    # 1/8 of a vertex spacing across and beyond each universe, plus every vertex +- 1 ULP
    g0 = np.concatenate(
        [np.arange(v0.universe[0] - 1, v0.universe[1] + 1, v0.period / 96), [np.inf, -np.inf]]
    )
    g0 = np.concatenate([g0, edges_and_vertices(v0, 1.0)])
    g1 = np.arange(-540.0, 540.0, 2.8125)  # 1/16 of 45 deg, across three periods
    g1 = np.concatenate([g1, edges_and_vertices(v1, 360.0), [1e300, -1e300, 7e15 + 0.5]])
    x = np.stack(np.meshgrid(g0, g1, indexing="ij"), axis=-1).reshape(-1, 2)
    assert len(x) > 50_000
    assert_same_bits(x, system)


def paper_rows(name: str) -> st.SearchStrategy[list[tuple[float, float]]]:
    first = st.one_of(st.floats(allow_nan=False), st.floats(-1, 40), specials)
    angle = st.one_of(
        st.floats(allow_nan=False, allow_infinity=False),
        st.floats(-200, 200),
        st.integers(-16, 16).map(lambda k: 22.5 * k),
        specials.filter(np.isfinite),
    )
    return st.lists(st.tuples(first, angle), min_size=1, max_size=40)


@settings(max_examples=300)
@given(st.sampled_from(["oa_flc", "to_flc"]), st.data())
def test_paper_controllers_on_random_inputs(name: str, data: st.DataObject) -> None:
    assert_same_bits(np.array(data.draw(paper_rows(name))), PAPER[name])


@pytest.mark.parametrize("name", ["oa_flc", "to_flc"])
def test_single_rows_equal_the_batch(name: str) -> None:
    """One decision per call (the navigator's case) gives the batch's bits."""
    rng = np.random.default_rng(7)
    x = np.stack([rng.uniform(-1, 40, 200), rng.uniform(-400, 400, 200)], axis=1)
    batch = evaluate(PAPER[name], x)
    rows = np.vstack([evaluate(PAPER[name], x[i : i + 1]) for i in range(len(x))])
    assert bits(rows) == bits(batch)


def test_any_layout_and_dtype_of_the_inputs() -> None:
    rng = np.random.default_rng(3)
    x = np.stack([rng.uniform(-1, 7, 300), rng.uniform(-200, 200, 300)], axis=1)
    ref = evaluate(OA, x, engine="numpy")
    assert bits(evaluate(OA, np.asfortranarray(x))) == bits(ref)
    wide = np.zeros((300, 4))
    wide[:, ::2] = x
    assert bits(evaluate(OA, wide[:, ::2])) == bits(ref)  # strided columns
    assert bits(evaluate(OA, x[::-1])) == bits(ref[::-1])
    assert bits(evaluate(OA, x.tolist())) == bits(ref)
    ints = np.array([[0, 0], [3, -90], [9, 720]])
    assert bits(evaluate(OA, ints)) == bits(evaluate(OA, ints, engine="numpy"))
    assert bits(evaluate(OA, x.astype(np.float32))) == bits(
        evaluate(OA, x.astype(np.float32), engine="numpy")
    )


# -- random systems --------------------------------------------------------------------------


@st.composite
def periodic_variables(draw: st.DrawFn, name: str = "angle") -> Variable:
    """A random periodic variable: terms without vertical edges, some across the seam."""
    lo = draw(st.sampled_from([-180.0, 0.0, -np.pi, -2.5]))
    step = draw(st.sampled_from([9.0, 0.1, np.pi / 20, 0.3]))
    period = GRID * step
    terms = []
    for k in range(draw(st.integers(1, 5))):
        b, c = sorted(draw(st.lists(st.integers(0, GRID), min_size=2, max_size=2)))
        rise = draw(st.integers(1, GRID // 2))
        fall = draw(st.integers(1, GRID // 2))
        a, d = b - rise, c + fall
        if d - a > GRID - 1:  # support narrower than one period (with rounding)
            d = a + GRID - 1
            c = min(c, d - 1)
            b = min(b, c)
            a = min(a, b - 1)
        terms.append(Term(f"P{k}", tuple(lo + i * step for i in (a, b, c, d))))
    return Variable(name, (lo, lo + period), tuple(terms), unit="rad", periodic=True)


@st.composite
def systems_with_periodic_inputs(draw: st.DrawFn) -> FuzzySystem:
    base = draw(systems(max_inputs=2))
    angle = draw(periodic_variables())
    inputs = (*base.inputs, angle)
    tables = []
    for o in range(len(base.outputs)):
        table = base.table(o)  # add one axis for the new input: random consequents
        names = base.outputs[o].term_names
        picks = draw(
            st.lists(
                st.sampled_from(names),
                min_size=table.size * len(angle.terms),
                max_size=table.size * len(angle.terms),
            )
        )
        tables.append(np.array(picks, dtype=object).reshape(*table.shape, -1).tolist())
    return FuzzySystem("random+angle", inputs, base.outputs, tuple(tables))


def inputs_for(system: FuzzySystem, data: st.DataObject) -> np.ndarray:
    n = data.draw(st.integers(1, 60))
    cols = []
    for v in system.inputs:
        lo, hi = v.universe
        on_grid = st.integers(-4, GRID + 4).map(lambda i, lo=lo, hi=hi: lo + i * (hi - lo) / GRID)
        elements = st.one_of(
            on_grid,
            st.floats(lo - v.period, hi + v.period),
            st.floats(allow_nan=False, allow_infinity=not v.periodic),
            st.sampled_from([0.0, -0.0]),
        )
        cols.append(data.draw(arrays(np.float64, n, elements=elements)))
    return np.stack(cols, axis=1)


@settings(max_examples=300)
@given(systems(), st.data())
def test_random_systems(system: FuzzySystem, data: st.DataObject) -> None:
    assert_same_bits(inputs_for(system, data), system)


@settings(max_examples=150)
@given(systems_with_periodic_inputs(), st.data())
def test_random_systems_with_a_periodic_input(system: FuzzySystem, data: st.DataObject) -> None:
    assert_same_bits(inputs_for(system, data), system)


@settings(max_examples=100)
@given(variables(name="x", max_terms=3), variables(name="y"), st.data())
def test_rules_that_never_fire_give_zero_on_both_engines(
    x_var: Variable, y_var: Variable, data: st.DataObject
) -> None:
    """Gaps in the input cover: the "no rule fired -> 0" convention, same bits."""
    table = tuple(data.draw(st.sampled_from(y_var.term_names)) for _ in x_var.terms)
    system = FuzzySystem("gaps", (x_var,), (y_var,), (table,))
    x = np.linspace(x_var.universe[0] - 1, x_var.universe[1] + 1, 301)[:, None]
    assert_same_bits(x, system)


# -- bad input -------------------------------------------------------------------------------


def message(system: FuzzySystem, x: object, engine: str) -> str:
    with pytest.raises(ValueError) as info:
        evaluate(system, x, engine=engine)  # type: ignore[arg-type]
    return str(info.value)


@pytest.mark.parametrize(
    "x",
    [
        [[np.nan, 0.0]],
        [[1.0, 2.0], [2.0, np.nan], [np.nan, 1.0]],
        [[1.0, np.inf]],
        [[1.0, 0.0], [np.inf, -np.inf]],
        [[np.nan, np.inf]],
        [1.0, 2.0],
        np.zeros((3, 3)),
        np.zeros((2, 2, 2)),
        5.0,
    ],
)
def test_bad_inputs_raise_the_same_error(x: object) -> None:
    assert message(OA, x, "numba") == message(OA, x, "numpy")


def test_empty_batches_and_unknown_engines() -> None:
    for system in (OA, TO):
        assert bits(evaluate(system, np.zeros((0, 2)))) == bits(
            evaluate(system, np.zeros((0, 2)), engine="numpy")
        )
    with pytest.raises(ValueError, match="engine"):
        evaluate(OA, [[1.0, 2.0]], engine="cuda")  # type: ignore[arg-type]


def test_packed_tables_are_read_only_and_cached() -> None:
    c = compile_system(OA)
    assert c.fast is compile_system(OA).fast
    assert not c.fast.real.flags.writeable and not c.fast.index.flags.writeable
    n_terms = sum(len(v.terms) for v in OA.inputs)  # 4 + 8
    n_rules = int(np.prod(OA.shape))  # 4 x 8
    sizes = c.fast.index[: len(fast.SIZES)].tolist()
    assert sizes[:4] == [len(OA.inputs), n_terms + 1, n_rules + 1, len(OA.outputs)]  # phantoms


# -- the navigator ---------------------------------------------------------------------------

FIELDS = ("command", "branch", "R", "Phi", "phi", "Psi", "D", "special")
#: The navigator's state of the stop's escape, compared after every tick as well.
STOP_STATE = ("_stop_state", "_stop_ticks", "_stop_side", "_stop_from")


class Twin:
    """A controller that runs the numpy and the numba navigator on the same observations.

    It returns the numpy decision (so the run is the reference run) and records every
    tick whose decisions differ in any bit.
    """

    def __init__(self, config: Config) -> None:
        oa = load_system(config.navigator.oa_flc)
        to = load_system(config.navigator.to_flc)
        self.ref = PaperNavigator(config, oa, to, engine="numpy")
        self.fast = PaperNavigator(config, oa, to, engine="numba")
        self.ticks = 0
        self.diffs: list[tuple[int, str]] = []
        self.seen = np.zeros(5, dtype=bool)  # branches seen (trajectory.BRANCHES)
        self.special = np.zeros(5, dtype=bool)
        self.stop_states = np.zeros(3, dtype=bool)  # escape states seen (paper.STOP_*)

    def reset(self, n_robots: int) -> None:
        self.ref.reset(n_robots)
        self.fast.reset(n_robots)

    def step(self, obs: Observation) -> Decision:
        a = self.ref.step(obs)
        b = self.fast.step(obs)
        for field in FIELDS:
            if bits(getattr(a, field)) != bits(getattr(b, field)):
                self.diffs.append((self.ticks, field))
        for field in STOP_STATE:
            if bits(getattr(self.ref, field)) != bits(getattr(self.fast, field)):
                self.diffs.append((self.ticks, field))
        self.stop_states[self.ref._stop_state] = True
        self.seen[a.branch] = True
        self.special[a.special] = True
        self.ticks += 1
        return a


def remedies(config: Config, **changes: object) -> Config:
    nav = config.navigator
    rem = nav.remedies.model_copy(update=changes)
    return config.model_copy(update={"navigator": nav.model_copy(update={"remedies": rem})})


RUNS = [
    ("paper-no-obstacles", "default", 0, {}),
    ("paper-static", "default", 0, {}),
    ("paper-dynamic", "default", 0, {}),
    ("paper-dynamic", "noisy", 3, {}),
    ("paper-dynamic", "paper-literal", 0, {}),
    ("paper-static", "paper-literal", 0, {}),
    ("paper-dynamic", "default", 0, {"oa_hold": 0.5, "closing_window": 0.3}),
    ("paper-static", "default", 1, {"full_sectors": True, "stop_distance": 2.0}),
    # the stop's escape, with short and odd settings so that it fires in these runs
    ("paper-static", "default", 0, {"stop_distance": 3.0, "stop_patience": 0.2}),
    (
        "paper-dynamic",
        "default",
        0,
        {"stop_distance": 4.0, "stop_patience": 0.1, "stop_go": 0.0, "stop_turn_max": 0.5},
    ),
]


@pytest.mark.parametrize(("scenario", "config", "seed", "changes"), RUNS)
def test_navigator_engines_agree_over_the_paper_runs(scenario, config, seed, changes) -> None:
    cfg = remedies(load_config(config), **changes) if changes else load_config(config)
    twin = Twin(cfg)
    run(load_scenario(scenario), cfg, seed=seed, controller=twin)
    assert twin.ticks > 100
    assert twin.diffs == []
    # both controllers were in charge, and the special situations came up
    assert twin.seen[[paper.TO, paper.OA, paper.OA_SPECIAL]].all()
    assert twin.special[[paper.NONE, paper.AHEAD, paper.RIGHT, paper.LEFT]].all()
    if "stop_patience" in changes:  # the escape fired: turned, and drove the GO leg if any
        assert twin.stop_states[paper.STOP_TURN]
        assert twin.stop_states[paper.STOP_GO] == (cfg.navigator.remedies.stop_go > 0)


@st.composite
def observation_sequences(draw: st.DrawFn) -> tuple[int, list[Observation]]:
    n = draw(st.integers(1, 5))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    odom = np.column_stack([rng.uniform(-50, 50, (n, 2)), rng.uniform(-10, 10, n)])
    target = rng.uniform(-50, 50, (n, 2))
    if draw(st.booleans()):
        target[0] = odom[0, :2]  # at the target: D = 0, Psi from arctan2(0, 0)
    readings = rng.choice([rng.uniform(0, 30), 30.0, 0.0], size=(n, N_SENSORS))
    seq = []
    for _ in range(draw(st.integers(1, 6))):
        step = draw(st.sampled_from([0.0, 0.3, 1.0, 5.0]))
        readings = np.clip(readings - rng.uniform(-step, 2 * step, readings.shape), 0, 30)
        readings[rng.random(readings.shape) < 0.2] = 30.0  # no echo
        odom = odom + rng.normal(0, 0.3, odom.shape)
        active = rng.random(n) < 0.8
        seq.append(
            Observation(
                readings=readings.copy(),
                odom=odom.copy(),
                target=target,
                radius=rng.uniform(0.5, 2.0, n),
                active=active,
            )
        )
    return n, seq


@settings(max_examples=150)
@given(observation_sequences(), st.sampled_from(list(range(len(RUNS)))))
def test_navigator_engines_agree_on_random_observations(case, which) -> None:
    n, seq = case
    _, config, _, changes = RUNS[which]
    cfg = remedies(load_config(config), **changes) if changes else load_config(config)
    twin = Twin(cfg)
    twin.reset(n)
    for obs in seq:
        twin.step(obs)
    assert twin.diffs == []
    assert bits(twin.ref._hold_left) == bits(twin.fast._hold_left)


def test_navigator_bad_observations() -> None:
    cfg = load_config("default")
    nav = {e: PaperNavigator(cfg, OA, TO, engine=e) for e in ("numpy", "numba")}
    obs = Observation(
        readings=np.full((2, N_SENSORS), 30.0),
        odom=np.array([[0.0, 0.0, np.nan], [1.0, 1.0, 0.0]]),
        target=np.zeros((2, 2)),
        radius=np.ones(2),
        active=np.ones(2, dtype=bool),
    )
    messages = []
    for e in ("numpy", "numba"):
        nav[e].reset(2)
        with pytest.raises(ValueError) as info:
            nav[e].step(obs)
        messages.append(str(info.value))
    assert messages[0] == messages[1] and "NaN" in messages[0]
    nav["numba"].reset(3)
    with pytest.raises(ValueError, match="3 robots"):
        nav["numba"].step(obs)
    with pytest.raises(ValueError, match="engine"):
        PaperNavigator(cfg, OA, TO, engine="cuda")  # type: ignore[arg-type]


# -- the stop's escape ------------------------------------------------------------------------


def post_ahead(bearing: float, gap: float = 0.45, radius: float = 1.0) -> Scenario:
    """One robot at the origin facing its target 30 units east, and one post of
    ``radius`` [units] whose surface is ``gap`` [units] from the robot's, at
    ``bearing`` [deg, + left]: the old ``stop_distance`` remedy holds it there for good
    (static body, so R = inf and TO-FLC drives ahead; the stop cuts that to 0)."""
    a = np.radians(bearing)
    d = 4.0 + gap + radius
    centre = (float(d * np.cos(a)), float(d * np.sin(a)))
    return Scenario(
        name="post-ahead",
        robots=[{"name": "R1", "start": (0, 0), "target": (30, 0)}],
        static_obstacles=[{"name": "P", "center": centre, "radius": radius}],
        time_limit=60,
    )


@pytest.mark.parametrize("bearing", [0.0, 20.0, -30.0, 45.0])
def test_a_robot_held_by_the_stop_turns_away_and_arrives(bearing: float) -> None:
    """Fails before the escape: the robot then never moves (see the next test)."""
    cfg = load_config("default")
    twin = Twin(cfg)
    traj = run(post_ahead(bearing), cfg, controller=twin)
    assert twin.diffs == []  # both engines, every tick, the escape's state included
    assert twin.stop_states.all()  # FREE -> TURN -> GO -> FREE
    m = traj.metrics()["robots"][0]
    assert m["outcome"] == "arrived" and m["time_to_goal"] < 30
    assert traj.clearance.min() > 0.4  # it turned away instead of driving into the post


@pytest.mark.parametrize("bearing", [0.0, 45.0])
def test_without_the_escape_the_stop_holds_the_robot_for_good(bearing: float) -> None:
    """stop_patience = 0 is the remedy as it was: the deadlock the escape removes."""
    cfg = remedies(load_config("default"), stop_patience=0.0)
    twin = Twin(cfg)
    traj = run(post_ahead(bearing), cfg, controller=twin)
    assert twin.diffs == []
    assert not twin.stop_states[[paper.STOP_TURN, paper.STOP_GO]].any()
    assert traj.metrics()["robots"][0]["outcome"] == "timed_out"
    assert np.ptp(traj.pose[:, 0, :2], axis=0).max() < 1e-6  # never moved
    assert (traj.branch[:, 0] == paper.TO).all() and (traj.command[:, 0].sum(axis=1) == 0).all()


def _observe(readings: np.ndarray, x: float = 0.0) -> Observation:
    """One robot at (x, 0) heading east, its target 40 units ahead (TO-FLC: straight on)."""
    return Observation(
        readings=readings[None, :],
        odom=np.array([[x, 0.0, 0.0]]),
        target=np.array([[40.0, 0.0]]),
        radius=np.array([4.0]),
        active=np.array([True]),
    )


@pytest.mark.parametrize("engine", ["numpy", "numba"])
@pytest.mark.parametrize(("sensor", "side"), [(3, -1.0), (4, 1.0), (0, -1.0)])
def test_the_escape_state_machine_step_by_step(engine: str, sensor: int, side: float) -> None:
    """FREE (cut) for stop_patience, TURN away from the body, GO for stop_go units by
    odometry, FREE; a body ahead during GO starts a new TURN."""
    cfg = load_config("default")
    rem = cfg.navigator.remedies
    nav = PaperNavigator(cfg, OA, TO, engine=engine)  # type: ignore[arg-type]
    nav.reset(1)
    clear = np.full(N_SENSORS, 30.0)
    blocked = clear.copy()
    blocked[sensor] = 0.3  # s3 at +45 deg (left), s4 at -45 deg (right), s0 ahead
    u = rem.stop_speed
    held = round(rem.stop_patience / cfg.dt)
    for _ in range(held - 1):  # the stop holds: no forward motion, no turn (Psi = 0)
        c = nav.step(_observe(blocked)).command[0]
        assert c.sum() == 0 and nav._stop_state[0] == paper.STOP_FREE
    c = nav.step(_observe(blocked)).command[0]  # held for stop_patience: TURN
    assert nav._stop_state[0] == paper.STOP_TURN
    assert c.tolist() == [-side * u, side * u]  # side +1 = counter-clockwise (left)
    c = nav.step(_observe(blocked)).command[0]  # still blocked: still turning
    assert c.tolist() == [-side * u, side * u]
    c = nav.step(_observe(clear)).command[0]  # front clear: GO straight on
    assert nav._stop_state[0] == paper.STOP_GO and c.tolist() == [u, u]
    c = nav.step(_observe(clear, x=rem.stop_go * 0.99)).command[0]
    assert nav._stop_state[0] == paper.STOP_GO and c.tolist() == [u, u]
    c = nav.step(_observe(blocked, x=rem.stop_go * 0.99)).command[0]  # a body: TURN again
    assert nav._stop_state[0] == paper.STOP_TURN and c.tolist() == [-side * u, side * u]
    c = nav.step(_observe(clear, x=1.0)).command[0]  # GO from x = 1 ...
    assert nav._stop_state[0] == paper.STOP_GO
    c = nav.step(_observe(clear, x=1.0 + rem.stop_go)).command[0]  # ... for stop_go: FREE
    assert nav._stop_state[0] == paper.STOP_FREE
    free = PaperNavigator(cfg, OA, TO, engine=engine)  # type: ignore[arg-type]
    free.reset(1)
    assert c.tolist() == free.step(_observe(clear, x=1.0 + rem.stop_go)).command[0].tolist()
    assert c.sum() > 0  # the controllers drive again


@settings(max_examples=100)
@given(observation_sequences(), st.sampled_from(list(range(len(RUNS)))))
def test_the_stop_never_drives_forward_into_a_body_ahead(case, which) -> None:
    """Whatever the escape's state, a body within stop_distance in the front half means
    no forward motion in the command (to rounding: the cut subtracts the mean)."""
    n, seq = case
    _, config, _, changes = RUNS[which]
    cfg = remedies(load_config(config), **changes) if changes else load_config(config)
    stop = cfg.navigator.remedies.stop_distance
    nav = PaperNavigator(cfg, OA, TO, engine="numba")
    nav.reset(n)
    front = np.abs(paper.SENSOR_BEARINGS_DEG) <= paper._FRONT
    for obs in seq:
        command = nav.step(obs).command
        near = obs.readings[:, front].min(axis=1) < stop
        assert (command[near].mean(axis=1) <= 1e-15).all()  # the cut's rounding error


class OldStop:
    """The navigator without the stop, then the stop as it was before the escape (its
    five lines of numpy, copied): the oracle of ``stop_patience = 0``."""

    def __init__(self, config: Config, engine: str) -> None:
        self.stop = config.navigator.remedies.stop_distance
        bare = remedies(config, stop_distance=0.0)
        self.nav = PaperNavigator(bare, OA, TO, engine=engine)  # type: ignore[arg-type]
        self.cuts = 0

    def reset(self, n_robots: int) -> None:
        self.nav.reset(n_robots)

    def step(self, obs: Observation) -> Decision:
        d = self.nav.step(obs)
        front = np.abs(paper.SENSOR_BEARINGS_DEG) <= paper._FRONT
        near = obs.readings[:, front].min(axis=1) < self.stop
        forward = d.command.mean(axis=1)
        cut = near & (forward > 0)
        command = np.where(cut[:, None], d.command - forward[:, None], d.command)
        self.cuts += int(cut.sum())
        return Decision(**{**d.__dict__, "command": np.where(obs.active[:, None], command, 0.0)})


@pytest.mark.parametrize("engine", ["numpy", "numba"])
@pytest.mark.parametrize("scenario", ["paper-no-obstacles", "post-ahead"])
def test_stop_patience_0_is_the_old_remedy(engine: str, scenario: str) -> None:
    cfg = remedies(load_config("default"), stop_patience=0.0)
    world = post_ahead(20.0) if scenario == "post-ahead" else load_scenario(scenario)
    old = OldStop(cfg, engine)
    ref = run(world, cfg, controller=old)
    new = run(world, cfg, controller=PaperNavigator(cfg, OA, TO, engine=engine))  # type: ignore[arg-type]
    assert old.cuts > 0  # the stop did cut
    for field in ("pose", "command", "branch", "R", "Phi"):
        assert bits(getattr(ref, field)) == bits(getattr(new, field)), field
