"""Plots of the fuzzy controllers (fuzzynav.plot.fuzzy): they run headless and show the data."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import QuadMesh
from matplotlib.figure import Figure

from fuzzynav.fuzzy import evaluate, load_system, memberships
from fuzzynav.fuzzy.system import FuzzySystem, Term
from fuzzynav.plot.fuzzy import (
    comparison_figure,
    controller_figure,
    plot_memberships,
    plot_surface,
    plot_variable,
)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.mark.parametrize("name", ["oa_flc", "to_flc"])
def test_plot_memberships_one_line_per_term(name: str) -> None:
    system = load_system(name)
    lines = plot_memberships(system)
    variables = (*system.inputs, *system.outputs)
    assert len(lines) == len(variables)
    axes = {id(panel[0].axes) for panel in lines}
    assert len(axes) == len(variables)  # one panel per variable
    for var, panel in zip(variables, lines, strict=True):
        assert [ln.get_label() for ln in panel] == list(var.term_names)
        assert len(panel[0].axes.get_lines()) == len(var.terms)
        assert panel[0].axes.get_xlim() == var.universe


def test_plotted_lines_are_the_membership_functions() -> None:
    phi = load_system("oa_flc").variable("Phi")
    _fig, ax = plt.subplots()
    lines = plot_variable(phi, ax)
    assert len(lines) == 8
    bk = lines[phi.index("BK")]
    x, y = bk.get_data()
    # BK wraps: 1 at both ends of the axis, 0 from -135 to 135
    assert y[0] == 1.0 and y[-1] == 1.0
    inside = (np.asarray(x) >= -135) & (np.asarray(x) <= 135)
    assert np.all(np.asarray(y)[inside] == 0.0)
    f = lines[phi.index("F")]
    fx, fy = f.get_data()
    assert np.interp(0.0, fx, fy) == 1.0 and np.interp(22.5, fx, fy) == 0.5


@pytest.mark.parametrize("name", ["oa_flc", "to_flc"])
def test_plot_surface_shows_evaluate(name: str) -> None:
    system = load_system(name)
    _fig, ax = plt.subplots()
    mesh = plot_surface(system, "v_R", ax, resolution=11)
    assert isinstance(mesh, QuadMesh)
    z = np.asarray(mesh.get_array()).reshape(11, 11)
    rows = np.linspace(*system.inputs[0].universe, 11)
    cols = np.linspace(*system.inputs[1].universe, 11)
    expected = evaluate(system, np.array([(r, c) for r in rows for c in cols]))[:, 1]
    np.testing.assert_allclose(z.ravel(), expected)
    assert ax.get_xlabel().startswith(system.inputs[1].name)
    assert ax.get_ylabel().startswith(system.inputs[0].name)


def test_plot_surface_needs_two_inputs() -> None:
    from fuzzynav.fuzzy import FuzzySystem, Term, Variable

    x = Variable("x", (0, 1), (Term("lo", (0, 0, 1)), Term("hi", (0, 1, 1))))
    y = Variable("y", (-1, 1), (Term("N", (-1, -1, 0)), Term("P", (0, 1, 1))))
    one = FuzzySystem("one", (x,), (y,), (("P", "N"),))
    with pytest.raises(ValueError, match="two inputs"):
        plot_surface(one, "y")
    fig = controller_figure(one)  # memberships only
    assert len(fig.axes) == 2


@pytest.mark.parametrize("name", ["oa_flc", "to_flc"])
def test_controller_figure(name: str, tmp_path: Path) -> None:
    system = load_system(name)
    fig = controller_figure(system, resolution=21)
    assert isinstance(fig, Figure)
    meshes = [
        c
        for ax in fig.axes
        for c in ax.collections
        if isinstance(c, QuadMesh) and np.asarray(c.get_array()).size == 21 * 21
    ]
    assert len(meshes) == 2  # one surface per output (colour bars aside)
    n_lines = sum(len(ax.get_lines()) for ax in fig.axes)
    assert n_lines == sum(len(v.terms) for v in (*system.inputs, *system.outputs))
    fig.savefig(tmp_path / "c.png")
    assert (tmp_path / "c.png").stat().st_size > 0


def _shifted(system: FuzzySystem, shift: float) -> FuzzySystem:
    """``system`` with every inner breakpoint of its first input moved by ``shift``
    (kept inside the universe), for a tuned-looking copy."""
    var = system.inputs[0]
    lo, hi = var.universe
    terms = [
        Term(t.name, tuple(min(max(p + shift, lo), hi) if lo < p < hi else p for p in t.params))
        for t in var.terms
    ]
    return dataclasses.replace(
        system, inputs=(dataclasses.replace(var, terms=tuple(terms)), *system.inputs[1:])
    )


def test_comparison_figure_draws_tuned_over_original() -> None:
    original = load_system("to_flc")
    tuned = _shifted(original, 0.5)
    assert tuned != original
    fig = comparison_figure([tuned], [original], title="t")
    variables = (*original.inputs, *original.outputs)
    panels = [ax for ax in fig.axes if ax.get_lines()]
    assert len(panels) == len(variables)
    for k, var in enumerate(variables):
        lines = panels[k].get_lines()
        names = list(var.term_names)
        assert [ln.get_label() for ln in lines] == names + [f"{n} (original)" for n in names]
        tuned_var = (*tuned.inputs, *tuned.outputs)[k]
        for j in range(len(var.terms)):
            for line, v in ((lines[j], tuned_var), (lines[len(names) + j], var)):
                x, y = (np.asarray(a, dtype=float) for a in line.get_data())
                # the drawn polyline is the membership function at its breakpoints
                assert np.array_equal(y, memberships(v, x)[:, j])
            assert lines[j].get_color() == lines[len(names) + j].get_color()
            assert lines[len(names) + j].get_linestyle() == "--"
    # the first input's tuned lines differ from the originals; the others do not
    first = panels[0].get_lines()
    n0 = len(original.inputs[0].terms)
    assert any(
        not np.array_equal(first[j].get_ydata(), first[n0 + j].get_ydata())
        or not np.array_equal(first[j].get_xdata(), first[n0 + j].get_xdata())
        for j in range(n0)
    )


def test_comparison_figure_refuses_different_structures() -> None:
    with pytest.raises(ValueError, match="differ"):
        comparison_figure([load_system("oa_flc")], [load_system("to_flc")])
    with pytest.raises(ValueError, match="against"):
        comparison_figure([load_system("oa_flc")], [])
