"""FLL and FCL export / import of fuzzy systems (fuzzynav.fuzzy.interop).

Oracles: fuzzynav's own definition (round trips must be structurally equal and give the
same bits), numpy's ``interp`` for the IEC 61131-7 point-list semantics (first / last
``y`` extended outwards), and a brute-force Mamdani evaluator with a numerically
integrated centroid for the hand-written files (written from the standards' examples,
not by the exporter).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzynav.cli import main
from fuzzynav.errors import InputError
from fuzzynav.fuzzy import FuzzySystem, Term, Variable, builtin_systems, evaluate, load_system
from fuzzynav.fuzzy.inference import memberships
from fuzzynav.fuzzy.interop import (
    from_fcl,
    from_fll,
    import_text,
    read_system,
    to_fcl,
    to_fll,
)

DATA = Path(__file__).parent / "data" / "interop"
WRITERS = {"fll": (to_fll, from_fll), "fcl": (to_fcl, from_fcl)}


def _grid(system: FuzzySystem, n: int = 41) -> np.ndarray:
    """A grid over each input's universe, one step beyond each bound (clamp / wrap)."""
    axes = []
    for v in system.inputs:
        lo, hi = v.universe
        pad = 0.1 * (hi - lo)
        axes.append(np.linspace(lo - pad, hi + pad, n))
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.column_stack([m.reshape(-1) for m in mesh])


# -- built-in controllers ------------------------------------------------------------------


@pytest.mark.parametrize("fmt", sorted(WRITERS))
@pytest.mark.parametrize("name", builtin_systems())
def test_builtin_round_trip_is_exact(name: str, fmt: str):
    write, read = WRITERS[fmt]
    original = load_system(name)
    back = read(write(original), source=f"{name}.{fmt}")
    assert back == original
    assert back is not original
    x = _grid(original)
    assert np.array_equal(evaluate(back, x), evaluate(original, x))
    assert np.array_equal(evaluate(back, x, engine="numpy"), evaluate(original, x))


def _fcl_points(text: str) -> dict[tuple[str, str], list[tuple[float, float]]]:
    """Each term's point list, read from FCL text with a regex (not with fuzzynav)."""
    out = {}
    block = None
    for line in text.splitlines():
        m = re.match(r"\s*(?:FUZZIFY|DEFUZZIFY)\s+(\w+)", line)
        if m:
            block = m.group(1)
        m = re.match(r"\s*TERM\s+(\w+)\s*:=\s*(.*);", line)
        if m:
            pts = re.findall(r"\(([^,]+),([^)]+)\)", m.group(2))
            out[(block, m.group(1))] = [(float(x), float(y)) for x, y in pts]
    return out


@pytest.mark.parametrize("name", builtin_systems())
def test_exported_terms_equal_fuzzynav_memberships(name: str):
    """The exported point lists, read with IEC semantics (np.interp extends the end
    points), equal fuzzynav's memberships on the whole universe -- including Phi's BK,
    which fuzzynav evaluates by wrapping and the export writes as its outline."""
    system = load_system(name)
    points = _fcl_points(to_fcl(system))
    fll = to_fll(system)
    for v in (*system.inputs, *system.outputs):
        lo, hi = v.universe
        x = np.linspace(lo, hi, 2001)[:-1] if v.periodic else np.linspace(lo, hi, 2001)
        mu = memberships(v, x)
        for k, t in enumerate(v.terms):
            pts = points[(v.name, t.name)]
            iec = np.interp(x, [p[0] for p in pts], [p[1] for p in pts])
            np.testing.assert_allclose(iec, mu[:, k], atol=1e-12, err_msg=f"{v.name}.{t.name}")
            if v.periodic and (t.vertices[0] < lo or t.vertices[3] > hi):
                # the FLL writes the same outline as a Discrete term (numbers compared as
                # numbers: a tuned system's breakpoints have many digits)
                m = re.search(rf"term: {t.name} Discrete ([-+0-9.e ]+)", fll)
                assert m is not None, f"{v.name}.{t.name} is not a Discrete term"
                flat = [float(a) for a in m.group(1).split()]
                assert flat == [float(c) for p in pts for c in p]


def test_periodic_bk_mapping_and_what_is_lost():
    oa = load_system("oa_flc")
    fll, fcl = to_fll(oa), to_fcl(oa)
    assert "term: BK Discrete -180 1 -135 0 135 0 180 1" in fll
    assert "TERM BK := (-180, 1) (-135, 0) (135, 0) (180, 1);" in fcl
    assert '"periodic": true' in fll and '"wrapped": {"BK": [135.0, 180.0, 225.0]}' in fll
    # without fuzzynav's metadata the W-shaped outline is not a fuzzynav term
    plain = re.sub(r"description: fuzzynav: .*", "description: stripped", fll)
    with pytest.raises(InputError, match=r"line \d+: variable 'Phi', term 'BK'"):
        from_fll(plain, source="plain.fll")
    # an edited outline no longer matches the metadata: refused, not silently replaced
    edited = fll.replace("Discrete -180 1 -135 0 135 0 180 1", "Discrete -180 1 -130 0 135 0 180 1")
    with pytest.raises(InputError, match="outline here differs"):
        from_fll(edited, source="edited.fll")


# -- random systems -------------------------------------------------------------------------

_NAME = st.from_regex(r"[A-Za-z][A-Za-z0-9_]{0,4}", fullmatch=True).filter(
    lambda s: s.lower()
    not in {"if", "is", "and", "or", "not", "any", "very", "with", "then", "rm", "lm", "nc",
            "coa", "cog", "cogs", "mom", "min", "max", "act", "accu", "rule", "real", "term",
            "range", "var", "prod", "bdif", "asum", "bsum", "nsum", "seldom", "method",
            "option", "default", "fuzzify", "somewhat", "extremely", "ruleblock"}
)  # fmt: skip


@st.composite
def _terms(draw, lo: float, hi: float, periodic: bool) -> list[Term]:
    n = draw(st.integers(1, 4))
    names = draw(st.lists(_NAME, min_size=n, max_size=n, unique=True))
    w = hi - lo
    terms = []
    for name in names:
        if periodic:
            peak = draw(st.floats(lo, hi))
            left = draw(st.floats(0.01 * w, 0.45 * w))
            right = draw(st.floats(0.01 * w, 0.45 * w))
            core = draw(st.sampled_from([0.0, 0.0, 0.05 * w]))
            b, c = peak, min(peak + core, hi)
            params = (b - left, b, c + right) if c == b else (b - left, b, c, c + right)
        else:
            cuts = sorted(draw(st.lists(st.floats(0, 1), min_size=4, max_size=4, unique=True)))
            a, b, c, d = (lo + w * u for u in cuts)
            kind = draw(st.sampled_from(["tri", "trap", "left", "right", "left3", "right3"]))
            params = {
                "tri": (a, b, d),
                "trap": (a, b, c, d),
                "left": (lo, lo, b, d),
                "right": (a, c, hi, hi),
                "left3": (lo, lo, d),
                "right3": (a, hi, hi),
            }[kind]
        try:
            t = Term(name, params)
            Variable("probe", (lo, hi), (t,), periodic=periodic)
        except ValueError:  # float rounding put a vertex just outside: use a plain triangle
            t = Term(name, (lo, 0.5 * (lo + hi), hi))
        terms.append(t)
    return terms


@st.composite
def _systems(draw) -> FuzzySystem:
    n_in = draw(st.integers(1, 3))
    n_out = draw(st.integers(1, 2))
    names = draw(st.lists(_NAME, min_size=n_in + n_out + 1, max_size=n_in + n_out + 1, unique=True))
    variables = []
    for i in range(n_in + n_out):
        periodic = i < n_in and draw(st.booleans())
        if periodic:
            lo, hi = draw(st.sampled_from([(-180.0, 180.0), (0.0, 360.0), (-np.pi, np.pi)]))
        else:
            lo = draw(st.floats(-1e3, 1e3))
            hi = lo + draw(st.floats(1e-3, 1e3))
        unit = draw(st.text(max_size=8))
        variables.append(
            Variable(names[i], (lo, hi), tuple(draw(_terms(lo, hi, periodic))), unit, periodic)
        )
    ins, outs = variables[:n_in], variables[n_in:]
    shape = tuple(len(v.terms) for v in ins)
    tables = []
    for o in outs:
        cells = draw(st.lists(st.sampled_from(o.term_names), min_size=int(np.prod(shape)),
                              max_size=int(np.prod(shape))))  # fmt: skip
        tables.append(np.array(cells, dtype=object).reshape(shape).tolist())
    description = draw(st.text(max_size=30))
    return FuzzySystem(names[-1], tuple(ins), tuple(outs), tuple(tables), description)


@pytest.mark.parametrize("fmt", sorted(WRITERS))
@given(system=_systems())
def test_random_systems_round_trip(fmt: str, system: FuzzySystem):
    write, read = WRITERS[fmt]
    back = read(write(system), source="random")
    assert back == system
    x = _grid(system, n=5)
    assert np.array_equal(evaluate(back, x, engine="numpy"), evaluate(system, x, engine="numpy"))


# -- hand-written files in the standard syntax ------------------------------------------------


def _brute_force(ins, outs, rules, x: np.ndarray, samples: int = 300_001) -> np.ndarray:
    """Mamdani min/min/max with a numerically integrated centroid, from point lists.

    ``ins``/``outs``: ``{var: (lo, hi, {term: [(x, y), ...]})}`` in order; ``rules``:
    ``[({var: term}, {var: term})]``; memberships are ``np.interp`` of the points (IEC:
    the end values extend outwards); inputs are clamped to their range.
    """
    result = np.zeros((len(x), len(outs)))
    for r, row in enumerate(x):
        mu = {}
        for (name, (lo, hi, terms)), value in zip(ins.items(), row, strict=True):
            v = min(max(value, lo), hi)
            mu[name] = {t: float(np.interp(v, *zip(*pts, strict=True))) for t, pts in terms.items()}
        for o, (name, (lo, hi, terms)) in enumerate(outs.items()):
            y = np.linspace(lo, hi, samples)
            agg = np.zeros_like(y)
            for cond, concl in rules:
                if name not in concl:
                    continue
                w = min(mu[v][t] for v, t in cond.items())
                agg = np.maximum(
                    agg, np.minimum(w, np.interp(y, *zip(*terms[concl[name]], strict=True)))
                )
            area = np.trapezoid(agg, y)
            result[r, o] = np.trapezoid(agg * y, y) / area if area > 0 else 0.0
    return result


def test_hand_written_fcl_tipper():
    system = read_system(DATA / "tipper.fcl")
    assert system.name == "tipper"
    service, food = system.inputs
    assert service.universe == (0.0, 10.0)
    assert [t.params for t in service.terms] == [(0, 0, 4), (1, 4, 6, 9), (6, 9, 10, 10)]
    assert food.universe == (0.0, 9.0)  # no RANGE: the span of its points
    assert [t.params for t in food.terms] == [(0, 0, 1, 3), (7, 9, 9)]
    assert system.table("tip").tolist() == [
        ["cheap", "average"], ["average", "average"], ["average", "generous"]
    ]  # fmt: skip
    ins = {
        "service": (0, 10, {"poor": [(0, 1), (4, 0)], "good": [(1, 0), (4, 1), (6, 1), (9, 0)],
                            "excellent": [(6, 0), (9, 1)]}),
        "food": (0, 9, {"rancid": [(0, 1), (1, 1), (3, 0)], "delicious": [(7, 0), (9, 1)]}),
    }  # fmt: skip
    outs = {"tip": (0, 30, {"cheap": [(0, 0), (5, 1), (10, 0)],
                            "average": [(10, 0), (15, 1), (20, 0)],
                            "generous": [(20, 0), (25, 1), (30, 0)]})}  # fmt: skip
    rules = [
        ({"service": "poor", "food": "rancid"}, {"tip": "cheap"}),
        ({"service": "poor", "food": "delicious"}, {"tip": "average"}),
        ({"service": "good"}, {"tip": "average"}),
        ({"service": "excellent", "food": "rancid"}, {"tip": "average"}),
        ({"service": "excellent", "food": "delicious"}, {"tip": "generous"}),
    ]
    x = np.array([[1.0, 0.5], [2.5, 2.0], [5.0, 8.0], [8.0, 8.5], [9.5, 1.5], [3.0, 8.0],
                  [12.0, 9.0], [7.0, 2.5]])  # fmt: skip
    np.testing.assert_allclose(evaluate(system, x), _brute_force(ins, outs, rules, x), atol=1e-6)


def test_hand_written_fll_obstacle_avoidance():
    system = read_system(DATA / "obstacle_avoidance.fll")
    assert system.name == "ObstacleAvoidance"
    assert system.description == "obstacle avoidance for self-driving cars"
    (obstacle,), (steer,) = system.inputs, system.outputs
    assert [t.params for t in obstacle.terms] == [(0, 0, 1), (0, 1, 1)]  # Ramp 1 0, Ramp 0 1
    assert [t.params for t in steer.terms] == [(0, 0, 1), (0, 1, 1)]
    assert system.table("mSteer").tolist() == ["right", "left"]
    ramps = {"left": [(0, 1), (1, 0)], "right": [(0, 0), (1, 1)]}
    x = np.linspace(0, 1, 11)[:, None]
    expected = _brute_force(
        {"obstacle": (0, 1, ramps)},
        {"mSteer": (0, 1, ramps)},
        [({"obstacle": "left"}, {"mSteer": "right"}), ({"obstacle": "right"}, {"mSteer": "left"})],
        x,
    )
    np.testing.assert_allclose(evaluate(system, x), expected, atol=1e-6)


# -- malformed and hostile input -------------------------------------------------------------

_OA_FLL = to_fll(load_system("oa_flc"))
_OA_FCL = to_fcl(load_system("oa_flc"))
_ORIGINAL_OA_FLL = (DATA / "obstacle_avoidance.fll").read_text()


def _line_of(text: str, needle: str) -> int:
    """The first line that starts (after indentation) with ``needle``, or contains it."""
    lines = text.split("\n")
    starts = [i for i, line in enumerate(lines, 1) if line.strip().startswith(needle.strip())]
    return starts[0] if starts else next(i for i, line in enumerate(lines, 1) if needle in line)


@pytest.mark.parametrize(
    ("fmt", "base", "old", "new", "reason"),
    [
        ("fll", _ORIGINAL_OA_FLL, "implication: Minimum", "implication: AlgebraicProduct",
         "implication 'AlgebraicProduct': fuzzynav's implication is Minimum"),
        ("fll", _OA_FLL, "term: S Triangle 0 0 1", "term: S Gaussian 0 1",
         "term type 'Gaussian' has no fuzzynav equivalent"),
        ("fll", _OA_FLL, "defuzzifier: Centroid 1000", "defuzzifier: Bisector 1000",
         "centroid only"),
        ("fll", _OA_FLL, "range: 0 6", "range: 0 six", "expected a number, got 'six'"),
        ("fll", _OA_FLL, "term: M Triangle 0 1 2", "term: M Triangle 0 1 2 0.5",
         "height 0.5"),
        ("fll", _OA_FLL, "if R is S and Phi is RB then", "if R is S or Phi is RB then",
         "`or` has no fuzzynav equivalent"),
        ("fll", _OA_FLL, "if R is S and Phi is RB then", "if R is very S and Phi is RB then",
         "hedge 'very'"),
        ("fll", _OA_FLL, "rule: if R is S and Phi is RB then v_L is PB and v_R is PB\n",
         "rule: if R is S and Phi is RB then v_L is PB and v_R is PB\n"
         "  rule: if R is S and Phi is RB then v_L is NB\n", "conflicts with the rule on line"),
        ("fll", _OA_FLL, "lock-previous: false", "lock-previous: true", "stateless"),
        ("fll", _OA_FLL, "term: VB Trapezoid 2 3 6 6", "term: VB Trapezoid 2 3 6 7",
         "lies outside the universe"),
        ("fll", _OA_FLL, "lock-range: true", "lock-rnge: true", "did you mean 'lock-range'"),
        ("fcl", _OA_FCL, "TERM S := (0, 1) (1, 0);", "TERM S := 0.5;", "a singleton"),
        ("fcl", _OA_FCL, "TERM M := (0, 0) (1, 1) (2, 0);", "TERM M := (0, 0) (1, 0.5) (2, 0);",
         "every y must be 0 or 1"),
        ("fcl", _OA_FCL, "METHOD : COG;", "METHOD : COGS;", "METHOD COGS"),
        ("fcl", _OA_FCL, "AND : MIN;", "AND : PROD;", "AND : PROD"),
        ("fcl", _OA_FCL, "IF R IS S AND Phi IS RB THEN", "IF R IS S OR Phi IS RB THEN",
         "OR has no fuzzynav equivalent"),
        ("fcl", _OA_FCL, "THEN v_L IS PB, v_R IS PB;\n", "THEN v_L IS PB, v_R IS PB WITH 0.5;\n",
         "WITH 0.5"),
        ("fcl", _OA_FCL, "    R : REAL;", "    R : INT;", "type 'INT'"),
        ("fcl", _OA_FCL, "RANGE := (0 .. 6);", "RANGE := (0 .. 6;", "expected ')'"),
        ("fcl", _OA_FCL, "DEFAULT := 0;", "DEFAULT := NC;", "stateless"),
        ("fcl", _OA_FCL, "END_FUNCTION_BLOCK", "END_FUNCTION_BLOCK\nFUNCTION_BLOCK b",
         "a second FUNCTION_BLOCK"),
    ],
)  # fmt: skip
def test_malformed_input_gives_one_clear_error(fmt, base, old, new, reason):
    assert old in base
    text = base.replace(old, new, 1)
    line = _line_of(text, [part for part in new.split("\n") if part][-1])
    with pytest.raises(InputError) as info:
        import_text(text, fmt, source=f"bad.{fmt}")
    err = info.value
    assert err.file == f"bad.{fmt}"
    assert err.field == f"line {line}", str(err)
    assert reason in err.reason, str(err)
    assert "\n" not in str(err)


@pytest.mark.parametrize("fmt", sorted(WRITERS))
def test_incomplete_rule_table_names_the_missing_cell(fmt):
    text = _OA_FLL if fmt == "fll" else _OA_FCL
    rule = next(line for line in text.split("\n") if "Phi is F " in line or "Phi IS F " in line)
    with pytest.raises(InputError, match=r"no rule concludes 'v_L' for `R is S and Phi is F`"):
        import_text(text.replace(rule + "\n", ""), fmt, source="x")


@pytest.mark.parametrize(
    ("fmt", "text", "reason"),
    [
        ("fll", "x" * 1_000_001, "longer than 1000000 characters"),
        ("fcl", "(*" * 600_000, "longer than 1000000 characters"),
        ("fll", "Engine: e\n  description: " + "a" * 30_000, "line longer than"),
        ("fcl", "FUNCTION_BLOCK f (* never closed\n" + "x\n" * 1000, "is not closed"),
        ("fll", "Engine: e\n  description: fuzzynav: " + "[" * 5_000 + "]" * 5_000,
         "unreadable fuzzynav metadata"),
        ("fll", "Engine: e\nInputVariable: x\n  range: 0 1\n"
         + "".join(f"  term: t{i} Triangle 0 0.5 1\n" for i in range(300)), "more than 256 terms"),
        ("fll", "Engine: e\n" + "".join(
            f"InputVariable: x{i}\n  range: 0 1\n"
            + "".join(f"  term: t{k} Triangle 0 0.5 1\n" for k in range(20)) for i in range(5))
         + "OutputVariable: y\n  range: 0 1\n  defuzzifier: Centroid\n  term: a Triangle 0 0.5 1\n"
         "RuleBlock: r\n  rule: if x0 is t0 then y is a\n", "cells (limit 100000)"),
    ],
)  # fmt: skip
def test_hostile_input_is_refused_quickly(fmt, text, reason):
    with pytest.raises(InputError, match=re.escape(reason)) as info:
        import_text(text, fmt, source="hostile")
    assert str(info.value).startswith("hostile: ")


def test_export_refuses_names_the_formats_cannot_carry():
    oa = load_system("oa_flc")
    bad = oa.with_term("R", Term("M", (0, 1, 2)))
    bad = FuzzySystem("oa flc", bad.inputs, bad.outputs, bad.rules)
    with pytest.raises(InputError, match="'oa flc' cannot be written in FLL"):
        to_fll(bad)
    x = Variable("if", (0, 1), (Term("lo", (0, 0, 1)),))
    y = Variable("y", (0, 1), (Term("RANGE", (0, 0, 1)),))
    s = FuzzySystem("s", (x,), (y,), (("RANGE",),))
    with pytest.raises(InputError, match="'if' is a reserved word of FLL"):
        to_fll(s)
    s2 = FuzzySystem("s", (Variable("x", (0, 1), x.terms),), (y,), (("RANGE",),))
    with pytest.raises(InputError, match="'RANGE' is a reserved word of FCL"):
        to_fcl(s2)
    assert from_fll(to_fll(s2)) == s2  # RANGE is fine in FLL


# -- command line ------------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", sorted(WRITERS))
def test_cli_export_then_import_gives_the_same_system(fmt, tmp_path: Path, capsys):
    out = tmp_path / f"oa.{fmt}"
    assert main(["controllers", "export", "oa_flc", "-o", str(out)]) == 0
    assert out.read_text() == WRITERS[fmt][0](load_system("oa_flc"))
    yaml_path = tmp_path / "oa.yaml"
    assert main(["controllers", "import", str(out), "-o", str(yaml_path)]) == 0
    assert load_system(yaml_path) == load_system("oa_flc")
    capsys.readouterr()
    assert main(["controllers", "export", "to_flc", "--format", fmt]) == 0
    assert capsys.readouterr().out == WRITERS[fmt][0](load_system("to_flc"))


def test_cli_imported_yaml_drives_the_navigator(tmp_path: Path):
    from fuzzynav.controllers import make_controller
    from fuzzynav.io import load_config

    fcl = tmp_path / "to.fcl"
    assert main(["controllers", "export", "to_flc", "-o", str(fcl)]) == 0
    yaml_path = tmp_path / "to.yaml"
    assert main(["controllers", "import", str(fcl), "-o", str(yaml_path)]) == 0
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(f"navigator:\n  to_flc: {yaml_path}\n")
    config = load_config(cfg)
    assert config.navigator.to_flc == str(yaml_path)
    make_controller("fuzzy", config)  # loads and validates the imported YAML


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["controllers", "export", "fuzzy", "--format", "fll"], "fuzzy: NAME: is a navigator"),
        (["controllers", "export", "oa_flc"], "--format: give --format fll or fcl"),
        (["controllers", "export", "oa_flc", "to_flc", "--format", "fcl"], "exactly one NAME"),
        (["controllers", "export", "no_such", "--format", "fcl"], "unknown built-in fuzzy system"),
        (["controllers", "import", "missing.fll"], "missing.fll: no such file"),
        (["controllers", "import", "x.txt"], "x.txt: unknown exchange format"),
    ],
)
def test_cli_bad_input_exits_2_with_one_line(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("fuzzynav: error: "), err
    assert message in err


def test_cli_import_of_a_malformed_file_exits_2_without_traceback(tmp_path: Path):
    import subprocess
    import sys

    bad = tmp_path / "bad.fcl"
    bad.write_text(_OA_FCL.replace("AND : MIN;", "AND : PROD;"))
    proc = subprocess.run(
        [sys.executable, "-m", "fuzzynav.cli", "controllers", "import", str(bad)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    line = _line_of(bad.read_text(), "AND : PROD;")
    assert proc.stderr == (
        f"fuzzynav: error: {bad}: line {line}: AND : PROD: fuzzynav's AND is MIN\n"
    )
    assert proc.stdout == ""


def test_docstring_examples_run():
    import doctest

    from fuzzynav.fuzzy.interop import fcl, fll

    for module in (fll, fcl):
        result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert result.attempted > 0 and result.failed == 0, module.__name__


@pytest.mark.parametrize("fmt", sorted(WRITERS))
@given(data=st.data())
def test_mutated_files_parse_or_give_one_input_error(fmt: str, data):
    """Any damage to a valid file is read or refused with one InputError, never another
    exception (a parser bug would surface as IndexError, KeyError, AssertionError...)."""
    text = _OA_FLL if fmt == "fll" else _OA_FCL
    for _ in range(data.draw(st.integers(1, 3))):
        i = data.draw(st.integers(0, len(text)))
        j = data.draw(st.integers(i, min(len(text), i + 40)))
        junk = data.draw(
            st.text(alphabet=st.sampled_from(" \n:;,()*.#-0123456789ISANDVRPB_"), max_size=6)
        )
        text = text[:i] + junk + text[j:]
    try:
        system = import_text(text, fmt, source="mutated")
    except InputError as err:
        assert str(err).startswith("mutated: ") and "\n" not in str(err)
    else:
        assert isinstance(system, FuzzySystem)
