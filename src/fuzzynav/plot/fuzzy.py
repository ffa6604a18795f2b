"""Plots of a fuzzy system: membership functions and control surfaces.

Every function takes an optional ``ax`` (or ``axes``) and returns its artists; none calls
``plt.show()``. :func:`controller_figure` builds a stand-alone :class:`~matplotlib.figure.Figure`
(no pyplot state) with both kinds of panel.

Examples
--------
>>> from fuzzynav.fuzzy import load_system
>>> fig = controller_figure(load_system("oa_flc"))
>>> len(fig.axes)  # 4 membership panels, 2 surfaces, 2 colour bars
8
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import QuadMesh
from matplotlib.figure import Figure, SubFigure
from matplotlib.lines import Line2D
from numpy.typing import NDArray

from fuzzynav.fuzzy import FuzzySystem, Variable, evaluate, memberships

__all__ = [
    "comparison_figure",
    "controller_figure",
    "plot_memberships",
    "plot_surface",
    "plot_variable",
]


def _new_axes(n: int, width: float = 3.2, height: float = 2.4) -> list[Axes]:
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(width * n, height), layout="constrained")
    return list(fig.subplots(1, n, squeeze=False)[0])


def _label(variable: Variable) -> str:
    return f"{variable.name} [{variable.unit}]" if variable.unit else variable.name


def _breakpoints(variable: Variable) -> NDArray[np.float64]:
    """Points at which every term of ``variable`` is linear in between (exact plotting)."""
    lo, hi = variable.universe
    pts = [lo, hi]
    for t in variable.terms:
        pts.extend(t.vertices)
    x = np.asarray(pts, dtype=np.float64)
    if variable.periodic:
        x = lo + np.mod(x - lo, variable.period)
        x = np.append(x, hi)  # show the seam value at both ends
    return np.unique(np.clip(x, lo, hi))


def plot_variable(
    variable: Variable, ax: Axes | None = None, *, labels: bool = True
) -> list[Line2D]:
    """Plot the membership functions of one variable, one line per term.

    The functions are piecewise linear, so they are drawn exactly through their
    breakpoints. A periodic variable's terms wrap (Phi's BK shows at both ends).

    Parameters
    ----------
    variable
        The variable.
    ax
        Axes to draw on; a new figure if None.
    labels
        Write each term's name above its peak.

    Returns
    -------
    list of Line2D
        One line per term, in term order (``line.get_label()`` is the term name).
    """
    if ax is None:
        ax = _new_axes(1)[0]
    x = _breakpoints(variable)
    mu = memberships(variable, x)
    lo, hi = variable.universe
    lines: list[Line2D] = []
    for k, term in enumerate(variable.terms):
        (line,) = ax.plot(x, mu[:, k], label=term.name, linewidth=1.5)
        lines.append(line)
        if labels:
            ax.annotate(
                term.name,
                (term.peak, 1.0),  # the core lies inside [lo, hi] (validated)
                xytext=(0, 2),
                textcoords="offset points",
                ha="center",
                va="bottom",
                fontsize=8,
                color=line.get_color(),
            )
    ax.set_xlim(lo, hi)
    ax.set_ylim(-0.03, 1.15)
    ax.set_xlabel(_label(variable) + (" (periodic)" if variable.periodic else ""))
    ax.set_ylabel("membership")
    return lines


def plot_memberships(
    system: FuzzySystem, axes: Sequence[Axes] | None = None, *, labels: bool = True
) -> list[list[Line2D]]:
    """Plot the membership functions of every variable, one panel per variable.

    Parameters
    ----------
    system
        The fuzzy system.
    axes
        One Axes per variable (inputs, then outputs); a new figure if None.
    labels
        Write term names above their peaks.

    Returns
    -------
    list of list of Line2D
        Per variable (inputs then outputs), one line per term; ``lines[i][0].axes`` is
        the panel of variable ``i``.
    """
    variables = (*system.inputs, *system.outputs)
    if axes is None:
        axes = _new_axes(len(variables))
    axes = list(axes)
    if len(axes) != len(variables):
        raise ValueError(f"need {len(variables)} axes (one per variable), got {len(axes)}")
    out = []
    for var, ax in zip(variables, axes, strict=True):
        out.append(plot_variable(var, ax, labels=labels))
        ax.set_title(f"{system.name}: {var.name}", fontsize=9)
    return out


def plot_surface(
    system: FuzzySystem,
    output: str | int,
    ax: Axes | None = None,
    *,
    resolution: int = 181,
    cmap: str = "RdBu",
) -> QuadMesh:
    """Plot one output of a two-input system over its whole input space.

    Input 1 runs along x, input 0 along y, so the picture reads like the rule table
    (rows = input 0). Each pixel is an exact :func:`~fuzzynav.fuzzy.evaluate`.

    Parameters
    ----------
    system
        A fuzzy system with exactly two inputs.
    output
        Output name or index.
    ax
        Axes to draw on; a new figure if None.
    resolution
        Number of grid points per input (>= 2).
    cmap
        Colour map; the colour scale spans the output's universe.

    Returns
    -------
    QuadMesh
        The ``pcolormesh`` artist (``.get_array()`` holds the outputs).
    """
    if len(system.inputs) != 2:
        raise ValueError(
            f"a control surface needs exactly two inputs; {system.name!r} has {len(system.inputs)}"
        )
    if resolution < 2:
        raise ValueError(f"resolution must be at least 2, got {resolution}")
    o = system.output_index(output)
    row_var, col_var = system.inputs
    out_var = system.outputs[o]
    ys = np.linspace(*row_var.universe, resolution)
    xs = np.linspace(*col_var.universe, resolution)
    gx, gy = np.meshgrid(xs, ys)
    z = evaluate(system, np.column_stack([gy.ravel(), gx.ravel()]))[:, o].reshape(gx.shape)
    if ax is None:
        ax = _new_axes(1, 4.0, 3.2)[0]
    mesh = ax.pcolormesh(
        gx, gy, z, shading="nearest", cmap=cmap, vmin=out_var.universe[0], vmax=out_var.universe[1]
    )
    ax.set_xlabel(_label(col_var))
    ax.set_ylabel(_label(row_var))
    ax.set_title(f"{system.name}: {_label(out_var)}", fontsize=9)
    return mesh


def controller_figure(system: FuzzySystem, *, resolution: int = 181) -> Figure:
    """A figure of a controller: membership functions on top, control surfaces below.

    Parameters
    ----------
    system
        The fuzzy system; surfaces are drawn only if it has two inputs.
    resolution
        Grid points per input of each surface.

    Returns
    -------
    Figure
        A stand-alone figure (not registered with pyplot); save it with ``savefig``.
    """
    variables = (*system.inputs, *system.outputs)
    surfaces = len(system.inputs) == 2
    fig = Figure(figsize=(3.2 * len(variables), 6.4 if surfaces else 2.8), layout="constrained")
    top: Figure | SubFigure = fig
    bottom: SubFigure | None = None
    if surfaces:
        subfigs = fig.subfigures(2, 1, height_ratios=[1.0, 1.4])
        top, bottom = subfigs[0], subfigs[1]  # type: ignore[index]
    axes = top.subplots(1, len(variables), squeeze=False)[0]
    plot_memberships(system, axes)
    if bottom is not None:
        saxes = bottom.subplots(1, len(system.outputs), squeeze=False)[0]
        for o, ax in enumerate(saxes):
            mesh = plot_surface(system, o, ax, resolution=resolution)
            bottom.colorbar(mesh, ax=ax, label=_label(system.outputs[o]))
    title = system.name
    if system.description:
        title += ": " + system.description.split(". ")[0].rstrip(".")
    fig.suptitle(title)
    return fig


def comparison_figure(
    tuned: Sequence[FuzzySystem],
    original: Sequence[FuzzySystem],
    *,
    title: str = "",
) -> Figure:
    """The membership functions of tuned systems drawn over their originals.

    One row per system, one panel per variable (inputs, then outputs); in each panel
    every term of the tuned system as a solid line and the same term of the original
    as a dashed line of the same colour. Used by ``docs/tuning.md``.

    Parameters
    ----------
    tuned, original
        Systems of the same structure, pairwise (same names, variables and terms).
    title
        The figure's title.

    Returns
    -------
    Figure
        A stand-alone figure; ``fig.axes[k].get_lines()`` holds, for panel ``k``, the
        tuned lines (one per term, labelled with the term name) and then the original
        ones (labelled ``"<term> (original)"``).

    Raises
    ------
    ValueError
        The two lists differ in length, or a pair differs in its variables or terms.
    """
    if len(tuned) != len(original):
        raise ValueError(f"{len(tuned)} tuned systems against {len(original)} originals")
    for t_sys, o_sys in zip(tuned, original, strict=True):
        t_shape = [(v.name, v.term_names) for v in (*t_sys.inputs, *t_sys.outputs)]
        o_shape = [(v.name, v.term_names) for v in (*o_sys.inputs, *o_sys.outputs)]
        if t_shape != o_shape:
            raise ValueError(
                f"{t_sys.name!r} and {o_sys.name!r} differ in their variables or terms"
            )
    width = max((len(s.inputs) + len(s.outputs) for s in tuned), default=1)
    fig = Figure(figsize=(3.2 * width, 2.6 * max(1, len(tuned))), layout="constrained")
    grid = fig.subplots(max(1, len(tuned)), width, squeeze=False)
    for row, (t_sys, o_sys) in enumerate(zip(tuned, original, strict=True)):
        t_vars = (*t_sys.inputs, *t_sys.outputs)
        o_vars = (*o_sys.inputs, *o_sys.outputs)
        for col in range(width):
            ax = grid[row][col]
            if col >= len(t_vars):
                ax.set_axis_off()
                continue
            lines = plot_variable(t_vars[col], ax)
            x = _breakpoints(o_vars[col])
            mu = memberships(o_vars[col], x)
            for k, term in enumerate(o_vars[col].terms):
                ax.plot(
                    x, mu[:, k], linestyle="--", linewidth=1.0, alpha=0.8,
                    color=lines[k].get_color(), label=f"{term.name} (original)",
                )  # fmt: skip
            ax.set_title(f"{t_sys.name}: {t_vars[col].name}", fontsize=9)
    if title:
        fig.suptitle(title)
    return fig
