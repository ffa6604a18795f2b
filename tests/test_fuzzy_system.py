"""The fuzzy definitions: the paper's controllers as data, validation, dict / YAML round trips."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from test_fuzzy_strategies import systems

from fuzzynav.fuzzy import (
    FuzzySystem,
    Term,
    Variable,
    builtin_systems,
    dump_system,
    load_system,
    parse_system,
    save_system,
)

# -- SPEC.md §5, copied verbatim ------------------------------------------------------------

SPEC_TABLE_1_VL = """
| v_L | RB | R | RF | F | LF | L | LB | BK |
|---|---|---|---|---|---|---|---|---|
| S  | PB | PB | NB | NB | NS | PB | PB | PS |
| M  | PB | PB | NB | NB | PB | PB | PS | PS |
| B  | PB | PB | NS | Z  | PB | PB | PS | PS |
| VB | PB | PB | PS | PS | PB | PB | PS | PS |
"""

SPEC_TABLE_1_VR = """
| v_R | RB | R | RF | F | LF | L | LB | BK |
|---|---|---|---|---|---|---|---|---|
| S  | PB | PB | NS | NS | NB | PB | PB | PB |
| M  | PS | PB | PB | Z  | NB | PB | PB | PB |
| B  | PS | PB | PB | PB | NS | PB | PB | PB |
| VB | PS | PB | PB | PB | PS | PB | PB | PB |
"""

SPEC_TABLE_2_VL = """
| v_L | NB | NM | NS | Z | PS | PM | PB |
|---|---|---|---|---|---|---|---|
| VS | NB | NB | NS | PS | PS | PB | PB |
| S  | NB | NS | Z  | PB | PB | PB | PB |
| M  | NB | NS | Z  | PB | PB | PB | PB |
| B  | NB | NB | NS | PB | PB | PB | PB |
| VB | NB | NB | NB | PB | PB | PB | PB |
"""

SPEC_TABLE_2_VR = """
| v_R | NB | NM | NS | Z | PS | PM | PB |
|---|---|---|---|---|---|---|---|
| VS | PB | PB | PS | PS | NS | NB | NB |
| S  | PB | PB | PB | PB | Z  | NS | NB |
| M  | PB | PB | PB | PB | Z  | NS | NB |
| B  | PB | PB | PB | PB | NS | NB | NB |
| VB | PB | PB | PB | PB | NB | NB | NB |
"""

# The membership functions of the brief / SPEC §5 (kind, params).
WHEEL_TERMS = {
    "NB": (-1, -1, -0.5),
    "NS": (-1, -0.5, 0),
    "Z": (-0.5, 0, 0.5),
    "PS": (0, 0.5, 1),
    "PB": (0.5, 1, 1),
}
EXPECTED_VARIABLES = {
    "oa_flc": {
        "inputs": [
            (
                "R",
                (0, 6),
                False,
                {"S": (0, 0, 1), "M": (0, 1, 2), "B": (1, 2, 3), "VB": (2, 3, 6, 6)},
            ),
            (
                "Phi",
                (-180, 180),
                True,
                {
                    name: (centre - 45, centre, centre + 45)
                    for name, centre in zip(
                        ["RB", "R", "RF", "F", "LF", "L", "LB", "BK"],
                        [-135, -90, -45, 0, 45, 90, 135, 180],
                        strict=True,
                    )
                },
            ),
        ],
    },
    "to_flc": {
        "inputs": [
            (
                "D",
                (0, 30),
                False,
                {
                    "VS": (0, 0, 2),
                    "S": (0, 2, 5),
                    "M": (2, 5, 10),
                    "B": (5, 10, 20),
                    "VB": (10, 20, 30, 30),
                },
            ),
            (
                "Psi",
                (-180, 180),
                False,
                {
                    "NB": (-180, -180, -60),
                    "NM": (-180, -60, -20),
                    "NS": (-60, -20, 0),
                    "Z": (-10, 0, 10),
                    "PS": (0, 20, 60),
                    "PM": (20, 60, 180),
                    "PB": (60, 180, 180),
                },
            ),
        ],
    },
}


def parse_markdown_table(text: str) -> tuple[str, list[str], dict[str, list[str]]]:
    """(output name, column header, {row term: cells}) of a SPEC markdown table."""
    lines = [ln.strip() for ln in text.strip().splitlines()]
    cells = [[c.strip() for c in ln.strip("|").split("|")] for ln in lines if "---" not in ln]
    output, *header = cells[0]
    return output, header, {row[0]: row[1:] for row in cells[1:]}


SPEC_TABLES = {
    "oa_flc": (("R", "Phi"), [SPEC_TABLE_1_VL, SPEC_TABLE_1_VR]),
    "to_flc": (("D", "Psi"), [SPEC_TABLE_2_VL, SPEC_TABLE_2_VR]),
}


# -- the packaged controllers ---------------------------------------------------------------


def test_builtin_names() -> None:
    assert builtin_systems() == [
        "oa_flc",
        "oa_flc_tuned",
        "plus_heading",
        "plus_risk",
        "plus_speed",
        "to_flc",
        "to_flc_tuned",
    ]


@pytest.mark.parametrize("name", ["oa_flc", "to_flc"])
def test_rule_tables_equal_spec_cell_by_cell(name: str) -> None:
    system = load_system(name)
    inputs, spec_tables = SPEC_TABLES[name]
    assert system.input_names == inputs
    assert system.output_names == ("v_L", "v_R")
    for text in spec_tables:
        output, header, rows = parse_markdown_table(text)
        assert list(system.inputs[1].term_names) == header
        assert list(system.inputs[0].term_names) == list(rows)
        table = system.table(output)
        assert table.shape == (len(rows), len(header))
        for i, (row_term, cells) in enumerate(rows.items()):
            for j, (col_term, cell) in enumerate(zip(header, cells, strict=True)):
                assert table[i, j] == cell, f"{name} {output}: ({row_term}, {col_term})"


@pytest.mark.parametrize("name", ["oa_flc", "to_flc"])
def test_membership_functions_equal_spec(name: str) -> None:
    system = load_system(name)
    for var, (vname, universe, periodic, terms) in zip(
        system.inputs, EXPECTED_VARIABLES[name]["inputs"], strict=True
    ):
        assert var.name == vname
        assert var.universe == universe
        assert var.periodic is periodic
        assert var.term_names == tuple(terms)
        for t in var.terms:
            assert t.params == tuple(float(p) for p in terms[t.name])
    for out in system.outputs:
        assert out.universe == (-1, 1)
        assert not out.periodic
        assert {t.name: t.params for t in out.terms} == {
            k: tuple(map(float, v)) for k, v in WHEEL_TERMS.items()
        }
        assert out.term_names == tuple(WHEEL_TERMS)


def test_units_and_yaml_layout_read_like_the_paper() -> None:
    oa = load_system("oa_flc")
    assert [v.unit for v in oa.inputs] == ["s", "deg"]
    assert [v.unit for v in load_system("to_flc").inputs] == ["robot radii", "deg"]
    text = dump_system(oa)
    assert "S: [PB, PB, NB, NB, NS, PB, PB, PS]" in text
    assert "header: [RB, R, RF, F, LF, L, LB, BK]" in text
    assert "VB: [2, 3, 6, 6]" in text


# -- round trips ----------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["oa_flc", "to_flc"])
def test_dict_and_yaml_round_trip_builtin(name: str, tmp_path: Path) -> None:
    system = load_system(name)
    assert FuzzySystem.from_dict(system.to_dict()) == system
    path = save_system(system, tmp_path / f"{name}.yaml")
    again = load_system(path)
    assert again == system
    assert hash(again) == hash(system)
    assert load_system(str(path)) == system


@settings(max_examples=60)
@given(systems())
def test_dict_and_yaml_round_trip_random(system: FuzzySystem) -> None:
    assert FuzzySystem.from_dict(system.to_dict()) == system
    assert parse_system(dump_system(system)) == system


@settings(max_examples=300)
@given(
    st.text(),
    st.lists(st.text(min_size=1).filter(str.strip), min_size=2, max_size=2, unique=True),
)
def test_yaml_round_trip_of_any_text(description: str, names: list[str]) -> None:
    """Descriptions and names survive YAML whatever they contain (quotes, colons, yes/no...)."""
    terms = (Term(names[1], (0, 0, 1)), Term(names[1] + "_hi", (0, 1, 1)))
    x = Variable(names[0], (0, 1), terms, unit=names[0])
    out_terms = (Term(names[0], (-1, -1, 0)), Term(names[1], (0, 1, 1)))
    y = Variable(names[0] + "_out", (-1, 1), out_terms)
    system = FuzzySystem(names[1], (x,), (y,), ((names[0], names[1]),), description=description)
    assert parse_system(dump_system(system)) == system


def test_modified_system_round_trips(tmp_path: Path) -> None:
    oa = load_system("oa_flc")
    changed = oa.with_rule("v_L", {"R": "S", "Phi": "F"}, "NS").with_term(
        "R", Term("M", (0, 1.5, 3))
    )
    assert changed != oa
    assert changed.table("v_L")[0, 3] == "NS"
    assert oa.table("v_L")[0, 3] == "NB"  # the original is untouched
    assert changed.variable("R").term("M").params == (0.0, 1.5, 3.0)
    assert load_system(save_system(changed, tmp_path / "c.yaml")) == changed
    assert oa.with_rule("v_R", ("VB", "BK"), "NB").table("v_R")[3, 7] == "NB"


def test_frozen() -> None:
    oa = load_system("oa_flc")
    with pytest.raises(dataclasses.FrozenInstanceError):
        oa.name = "x"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        oa.inputs[0].terms[0].params = (0, 1, 2)  # type: ignore[misc]
    assert isinstance(oa.rules, tuple) and isinstance(oa.rules[0][0], tuple)


def test_transposed_and_permuted_table_in_yaml() -> None:
    """A table may be written with rows/columns swapped and terms in any order."""
    data = load_system("to_flc").to_dict()
    spec = parse_markdown_table(SPEC_TABLE_2_VL)
    _, header, rows = spec
    transposed = {
        "rows": "Psi",
        "columns": "D",
        "header": list(reversed(rows)),
        "table": {c: [rows[r][j] for r in reversed(rows)] for j, c in enumerate(header)},
    }
    data["rules"]["v_L"] = transposed
    assert FuzzySystem.from_dict(data) == load_system("to_flc")


def test_one_and_three_input_formats() -> None:
    x = Variable("x", (0, 1), (Term("lo", (0, 0, 1)), Term("hi", (0, 1, 1))))
    z = Variable("z", (0, 1), (Term("lo", (0, 0, 1)), Term("hi", (0, 1, 1))))
    w = Variable("w", (0, 2), (Term("a", (0, 0, 2)), Term("b", (0, 2, 2))))
    y = Variable("y", (-1, 1), (Term("N", (-1, -1, 0)), Term("P", (0, 1, 1))))
    one = FuzzySystem("one", (x,), (y,), (("P", "N"),))
    assert one.to_dict()["rules"]["y"] == {"rows": "x", "table": {"lo": "P", "hi": "N"}}
    assert parse_system(dump_system(one)) == one
    cells = np.array(["P", "N"] * 4, dtype=object).reshape(2, 2, 2).tolist()
    three = FuzzySystem("three", (x, z, w), (y,), (cells,))
    assert three.to_dict()["rules"]["y"]["inputs"] == ["x", "z", "w"]
    assert parse_system(dump_system(three)) == three


# -- validation -----------------------------------------------------------------------------


def _x() -> Variable:
    return Variable("x", (0, 1), (Term("lo", (0, 0, 1)), Term("hi", (0, 1, 1))))


def _y() -> Variable:
    return Variable("y", (-1, 1), (Term("N", (-1, -1, 0)), Term("P", (0, 1, 1))))


@pytest.mark.parametrize(
    ("params", "match"),
    [
        ((0, 1), "3 numbers"),
        ((0, 1, 2, 3, 4), "3 numbers"),
        ((2, 1, 3), "non-decreasing"),
        ((1, 1, 1), "degenerate"),
        ((0, 0, 0, 0), "degenerate"),
        ((0, float("nan"), 1), "finite"),
        ((0, "a", 1), "numbers"),
        ((0, True, 1), "numbers"),
    ],
)
def test_bad_terms(params: tuple[object, ...], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        Term("t", params)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"universe": (1, 0)}, "lo < hi"),
        ({"universe": (0, float("inf"))}, "finite"),
        ({"terms": ()}, "at least one term"),
        ({"terms": (Term("a", (0, 0, 1)), Term("a", (0, 1, 1)))}, "duplicate term"),
        ({"terms": (Term("a", (-0.5, 0, 1)),)}, "outside the universe"),
        ({"terms": (Term("a", (0, 1, 1.5)),)}, "outside the universe"),
        ({"terms": (Term("a", (0.2, 0.2, 1)),)}, "vertical left edge"),
        ({"terms": (Term("a", (0, 0.5, 0.5)),)}, "vertical right edge"),
        ({"terms": (Term("a", (0, 0.5, 1)),), "periodic": "yes"}, "periodic must be"),
    ],
)
def test_bad_variables(kwargs: dict[str, object], match: str) -> None:
    args: dict[str, object] = {"name": "x", "universe": (0, 1), "terms": (Term("a", (0, 0.5, 1)),)}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        Variable(**args)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("terms", "match"),
    [
        ((Term("a", (-180, -180, 0)),), "vertical edge"),
        ((Term("a", (170, 190, 200)),), "core"),
        ((Term("a", (-200, 0, 200)),), "wider than the period"),
    ],
)
def test_bad_periodic_terms(terms: tuple[Term, ...], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        Variable("phi", (-180, 180), terms, periodic=True)


def test_periodic_term_may_cross_the_seam() -> None:
    v = Variable("phi", (-180, 180), (Term("BK", (135, 180, 225)),), periodic=True)
    assert v.term("BK").peak == 180


@pytest.mark.parametrize(
    ("rules", "match"),
    [
        ((("P", "X"),), "unknown term 'X'"),
        ((("P",),), "wrong table shape"),
        ((("P", "N", "P"),), "wrong table shape"),
        ((("P", "N"), ("P", "N")), "2 rule table"),
        (((("P",), "N"),), "output term name"),
        ((("P", True),), "output term name"),
        ("PN", "one table per output"),
    ],
)
def test_bad_rule_tables(rules: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        FuzzySystem("s", (_x(),), (_y(),), rules)  # type: ignore[arg-type]


def test_bad_table_shape_two_inputs_names_the_row() -> None:
    z = Variable("z", (0, 1), (Term("a", (0, 0, 1)), Term("b", (0, 1, 1)), Term("c", (0, 1, 1))))
    with pytest.raises(ValueError, match=r"x=lo.*2 columns, expected 3"):
        FuzzySystem("s", (_x(), z), (_y(),), ((("P", "N"), ("P", "N", "P")),))


def test_bad_systems() -> None:
    with pytest.raises(ValueError, match="duplicate variable"):
        FuzzySystem("s", (_x(),), (dataclasses.replace(_y(), name="x"),), (("P", "N"),))
    per = Variable("p", (-1, 1), (Term("a", (-1, 0, 1)),), periodic=True)
    with pytest.raises(ValueError, match="cannot be periodic"):
        FuzzySystem("s", (_x(),), (per,), (("a", "a"),))
    with pytest.raises(ValueError, match="at least one input"):
        FuzzySystem("s", (), (_y(),), ())
    s = FuzzySystem("s", (_x(),), (_y(),), (("P", "N"),))
    with pytest.raises(ValueError, match="no term 'mid'"):
        s.with_rule("y", ("mid",), "P")
    with pytest.raises(ValueError, match="unknown term"):
        s.with_rule("y", ("lo",), "Q")
    with pytest.raises(ValueError, match="did you mean 'y'"):
        s.table("yy")
    with pytest.raises(ValueError, match="no term 'new'"):
        s.with_term("x", Term("new", (0, 0.5, 1)))


def test_yaml_errors_name_the_problem(tmp_path: Path) -> None:
    text = dump_system(load_system("oa_flc"))
    with pytest.raises(ValueError, match=r"unknown key 'termz' \(did you mean 'terms'\?\)"):
        bad = yaml.safe_load(text)
        bad["inputs"][0]["termz"] = bad["inputs"][0].pop("terms")
        FuzzySystem.from_dict(bad)
    # an unquoted NO is a boolean in YAML: the message says so
    broken = text.replace(
        "S: [PB, PB, NB, NB, NS, PB, PB, PS]", "S: [PB, PB, NB, NO, NS, PB, PB, PS]"
    )
    path = tmp_path / "b.yaml"
    path.write_text(broken)
    with pytest.raises(ValueError, match=r"b\.yaml: .*R=S/Phi=F.*quote it"):
        load_system(path)
    with pytest.raises(ValueError, match="wrong table shape"):
        parse_system(text.replace("S: [PB, PB, NB, NB, NS, PB, PB, PS]", "S: [PB, PB, NB, NB]"))
    with pytest.raises(ValueError, match="header"):
        parse_system(text.replace("header: [RB, R, RF, F, LF, L, LB, BK]", "header: [RB, R]", 1))
    with pytest.raises(ValueError, match="invalid YAML"):
        parse_system("name: [unclosed")
    with pytest.raises(ValueError, match="unknown built-in fuzzy system 'oa_fcl'"):
        load_system("oa_fcl")
    with pytest.raises(FileNotFoundError):
        load_system(tmp_path / "missing.yaml")


@pytest.mark.parametrize(
    "params, periodic, edge",
    [
        ((0.0, 5e-324, 1.0), False, "left"),  # a subnormal rise: its slope overflows
        ((0.0, 0.5, 1.0 - 1e-14, 1.0), False, "right"),
        ((-10.0, -10.0 + 1e-12, 10.0), True, "left"),
    ],
)
def test_an_edge_too_narrow_to_be_sloped_is_refused(params, periodic, edge):
    lo, hi = (-180.0, 180.0) if periodic else (0.0, 1.0)
    with pytest.raises(ValueError, match=f"the {edge} edge is .* narrower than 1e-12"):
        Variable("x", (lo, hi), (Term("T", params),), periodic=periodic)
    # at the limit itself, and vertical edges where they are allowed, are fine
    Variable("x", (0.0, 1.0), (Term("T", (0.0, 1e-12, 1.0)),))
    Variable("x", (0.0, 1.0), (Term("T", (0.0, 0.0, 1.0)),))
