"""Plots of the fuzzy controllers (fuzzynav.plot.fuzzy): they run headless and show the data."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import QuadMesh
from matplotlib.figure import Figure

from fuzzynav.fuzzy import evaluate, load_system
from fuzzynav.plot.fuzzy import controller_figure, plot_memberships, plot_surface, plot_variable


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
