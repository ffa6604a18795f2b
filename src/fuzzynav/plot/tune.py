"""The convergence plot of ``fuzzynav tune``: objective against evaluations.

:func:`plot_convergence` draws every evaluation's objective (dots), the best so far (a
step line) and each generation's best (crosses, at the generation's last evaluation),
against the evaluation's number (1 = the first evaluation of generation 0), and the
untuned controller's objective (a dashed line). Lower is better (:mod:`fuzzynav.tune.objective`).

Examples
--------
>>> artists = plot_convergence([2.0, 1.5, 1.8, 1.2], [0, 0, 1, 1])
>>> [a.get_label() for a in artists]
['evaluation', 'best so far', 'best of its generation']
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes

__all__ = ["convergence_figure", "plot_convergence"]


def plot_convergence(
    objectives: Sequence[float],
    generations: Sequence[int],
    ax: Axes | None = None,
    *,
    untuned: float | None = None,
    **kwargs: Any,
) -> list[Artist]:
    """Plot a search's objective values in evaluation order.

    Parameters
    ----------
    objectives : (E,) each evaluation's objective, in (generation, index) order
    generations : (E,) the generation of each
    ax : axes to draw on; a new figure if None
    untuned : the untuned controller's objective, drawn as a dashed line (None: not drawn)
    **kwargs : passed to the dots' ``ax.plot`` (matplotlib ``Line2D`` properties; an
        unknown one raises ``AttributeError``)

    Returns
    -------
    list of Artist
        The dots, the best-so-far line, the generations' bests (and the untuned line).
    """
    f = np.asarray(objectives, dtype=float)
    gen = np.asarray(generations, dtype=int)
    if f.shape != gen.shape:
        raise ValueError(f"objectives and generations differ in length: {f.size}, {gen.size}")
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.figure(figsize=(6.0, 3.6), layout="constrained").subplots()
    n = np.arange(1, f.size + 1)
    style = {"linestyle": "none", "marker": ".", "color": "0.6", "label": "evaluation"}
    (dots,) = ax.plot(n, f, **{**style, **kwargs})
    best = np.minimum.accumulate(f) if f.size else f
    (line,) = ax.step(n, best, where="post", color="C0", label="best so far")
    ends = [int(np.flatnonzero(gen == g)[-1]) for g in np.unique(gen)]
    gbest = [float(f[gen == g].min()) for g in np.unique(gen)]
    (cross,) = ax.plot(
        n[ends], gbest, linestyle="none", marker="x", color="C3", label="best of its generation"
    )
    artists: list[Artist] = [dots, line, cross]
    if untuned is not None:
        artists.append(ax.axhline(untuned, color="k", linestyle="--", linewidth=1, label="untuned"))
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective (lower is better)")
    ax.legend(loc="upper right", fontsize=8)
    return artists


def convergence_figure(
    objectives: Sequence[float], generations: Sequence[int], *, untuned: float | None = None
) -> Any:
    """A stand-alone :class:`~matplotlib.figure.Figure` (no pyplot state) with
    :func:`plot_convergence`."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.0, 3.6), layout="constrained")
    plot_convergence(objectives, generations, fig.subplots(), untuned=untuned)
    return fig
