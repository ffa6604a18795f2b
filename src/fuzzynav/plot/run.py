"""The paper's run figures: path graphs (Figs. 7, 9, 11) and wheel speeds (Figs. 8, 10, 12).

Every function here takes a :class:`~fuzzynav.trajectory.Trajectory` (or plain
arrays) and draws on the axes it is given, returning the artists it made.
:func:`run_figures` builds both figures as bare :class:`matplotlib.figure.Figure`
objects, so no pyplot state and no GUI backend are involved; pyplot is imported
only when a function is called without axes.

Time convention (see :mod:`fuzzynav.trajectory`): row ``k`` of a per-tick array
describes the instant ``t[k]`` and the command applied over ``[t[k], t[k] + dt)``.
Wheel speeds are therefore drawn as post-steps, and a run of rows ``k0..k1`` in
obstacle avoidance is shaded over ``[t[k0], t[k1] + dt)``.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from fuzzynav.plot.run import run_figures
>>> figs = run_figures(traj)  # doctest: +SKIP
>>> figs["paths"].savefig("paths.png")  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.collections import LineCollection, PathCollection, PolyCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, FancyArrow, Patch, Rectangle
from matplotlib.patches import Polygon as PolygonPatch
from numpy.typing import ArrayLike, NDArray

from fuzzynav.record import OA, OA_SPECIAL
from fuzzynav.sensor_layout import SENSOR_BEARINGS_DEG

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.legend import Legend
    from matplotlib.text import Text

    from fuzzynav.trajectory import Trajectory

__all__ = [
    "MAX_DETAILED_ROBOTS",
    "MAX_OBSTACLE_LABELS",
    "MAX_WHEEL_PANELS",
    "SENSOR_BEARINGS_DEG",
    "PathGraphArtists",
    "WheelPanelArtists",
    "WheelSpeedArtists",
    "branch_intervals",
    "figure_builders",
    "mark_indices",
    "path_graph",
    "paths_figure",
    "robot_color",
    "run_figures",
    "wheel_panel_robots",
    "wheel_speeds",
    "wheels_figure",
]

#: Above this many robots the path graph is a summary (see :func:`path_graph`).
MAX_DETAILED_ROBOTS = 40
#: Above this many static and polygon obstacles they are drawn without their names.
MAX_OBSTACLE_LABELS = 30
#: The wheel-speed figure shows at most this many robots (see :func:`wheel_panel_robots`).
MAX_WHEEL_PANELS = 12

#: Robot colours, in robot order (no red: red marks collisions; no grey: grey is obstacles).
ROBOT_COLORS: tuple[str, ...] = (
    "tab:blue",
    "tab:orange",
    "tab:green",
    "tab:purple",
    "tab:brown",
    "tab:pink",
    "tab:olive",
    "tab:cyan",
)

STATIC_FACE = "0.62"
STATIC_EDGE = "0.35"
MOVING_COLOR = "0.25"
# Patch/Circle keyword styles (Any: matplotlib types each keyword differently)
MOVING_START: dict[str, Any] = {
    "facecolor": "white",
    "edgecolor": "0.35",
    "linewidth": 0.9,
    "linestyle": "--",
}
MOVING_END: dict[str, Any] = {
    "facecolor": "0.85",
    "edgecolor": "0.2",
    "linewidth": 0.9,
    "hatch": "//////",
}
#: Pedestrians (social force, :mod:`fuzzynav.crowd`): dotted paths, violet disks.
PEDESTRIAN_COLOR = "#7b5aa6"
PEDESTRIAN_END: dict[str, Any] = {
    "facecolor": "#d9c8ee",
    "edgecolor": PEDESTRIAN_COLOR,
    "linewidth": 0.9,
}
OA_SHADE = "#fde6cc"  # light orange: OA-FLC
SPECIAL_SHADE = "#f6b87a"  # deeper orange: OA-FLC with a special situation (SPEC §6)
LEFT_COLOR = "tab:blue"
RIGHT_COLOR = "tab:red"
COLLISION_COLOR = "red"
ARRIVAL_COLOR = "tab:green"


def robot_color(i: int) -> str:
    """Colour of robot ``i`` (0-based), shared by the path graph and the wheel panels."""
    return ROBOT_COLORS[i % len(ROBOT_COLORS)]


# --------------------------------------------------------------------------- pure helpers


def branch_intervals(
    branch_1d: ArrayLike,
    t: ArrayLike,
    codes: Iterable[int],
    dt: float | None = None,
) -> list[tuple[float, float]]:
    """Time intervals during which a robot's branch code is one of ``codes``.

    Row ``k`` covers ``[t[k], t[k+1])``; the last row covers ``[t[-1], t[-1] + dt)``.
    Consecutive rows whose code is in ``codes`` merge into one interval.

    Parameters
    ----------
    branch_1d : (T,) int
        Branch codes of one robot (:data:`fuzzynav.record.BRANCHES`).
    t : (T,) [s]
        Strictly increasing times of the rows.
    codes : iterable of int
        The codes to collect, e.g. ``{OA, OA_SPECIAL}``.
    dt : float, optional
        Length of the last row's interval [s]; default ``t[-1] - t[-2]`` (0 for ``T = 1``).

    Returns
    -------
    list of (t0, t1)
        Disjoint intervals [s], in time order, ``t0 < t1``.

    Examples
    --------
    >>> branch_intervals([0, 1, 1, 0, 1], [0.0, 0.1, 0.2, 0.3, 0.4], {1})
    [(0.1, 0.3), (0.4, 0.5)]
    """
    b = np.asarray(branch_1d).ravel()
    tt = np.asarray(t, dtype=float).ravel()
    if b.shape != tt.shape:
        raise ValueError(f"branch_1d and t must have the same length, got {b.size} and {tt.size}")
    if b.size == 0:
        return []
    if dt is None:
        dt = float(tt[-1] - tt[-2]) if tt.size > 1 else 0.0
    ends = np.append(tt[1:], tt[-1] + dt)
    inside = np.isin(b, np.fromiter(codes, dtype=np.int64)).astype(np.int8)
    edges = np.diff(np.concatenate(([0], inside, [0])))
    first = np.flatnonzero(edges == 1)  # first row of each run
    last = np.flatnonzero(edges == -1) - 1  # last row of each run
    return [(float(tt[i]), float(ends[j])) for i, j in zip(first, last, strict=True)]


def mark_indices(t: ArrayLike, every: float) -> NDArray[np.intp]:
    """Rows nearest to the times ``t[0], t[0] + every, t[0] + 2 every, ... <= t[-1]``.

    The paper records the robots' positions once a second (``every = 1``).

    Parameters
    ----------
    t : (T,) [s]
        Increasing times of the rows.
    every : float
        Marking period [s], > 0.

    Returns
    -------
    (K,) int
        Row indices, ``K = floor((t[-1] - t[0]) / every) + 1``.

    Examples
    --------
    >>> mark_indices([0.0, 0.5, 1.0, 1.5, 2.0, 2.5], 1.0).tolist()
    [0, 2, 4]
    """
    tt = np.asarray(t, dtype=float).ravel()
    if every <= 0:
        raise ValueError(f"every must be > 0, got {every}")
    if tt.size == 0:
        return np.zeros(0, dtype=np.intp)
    n = int(np.floor((tt[-1] - tt[0]) / every + 1e-9))
    times = tt[0] + every * np.arange(n + 1)
    hi = np.clip(np.searchsorted(tt, times), 0, tt.size - 1)
    lo = np.clip(hi - 1, 0, tt.size - 1)
    nearer_lo = np.abs(tt[lo] - times) < np.abs(tt[hi] - times)
    return np.where(nearer_lo, lo, hi).astype(np.intp)


def _row_at(t: NDArray[np.float64], time: float) -> int:
    """Index of the row nearest to ``time``."""
    return int(np.argmin(np.abs(t - time)))


def _unit(angle_rad: float) -> NDArray[np.float64]:
    return np.array([np.cos(angle_rad), np.sin(angle_rad)])


def _inside_point(verts: NDArray[np.float64]) -> tuple[float, float]:
    """A point inside the polygon ``verts (K, 2)`` [units], for its label."""
    from shapely.geometry import Polygon

    p = Polygon(verts).representative_point()
    return float(p.x), float(p.y)


def _target_label(name: str, i: int) -> str:
    """``R3`` -> ``T3``; any other robot name -> ``T<i+1>``."""
    if len(name) > 1 and name[0] in "Rr" and name[1:].isdigit():
        return "T" + name[1:]
    return f"T{i + 1}"


# --------------------------------------------------------------------------- path graph


@dataclass
class PathGraphArtists:
    """The artists :func:`path_graph` drew; lists are in scenario order."""

    ax: Axes
    arena: Rectangle
    walls: list[Line2D] = field(default_factory=list)
    static_disks: list[Circle] = field(default_factory=list)
    static_labels: list[Text] = field(default_factory=list)
    polygons: list[PolygonPatch] = field(default_factory=list)
    polygon_labels: list[Text] = field(default_factory=list)
    moving_paths: list[Line2D] = field(default_factory=list)
    moving_start: list[Circle] = field(default_factory=list)
    moving_end: list[Circle] = field(default_factory=list)
    moving_labels: list[Text] = field(default_factory=list)
    moving_end_labels: list[Text] = field(default_factory=list)
    pedestrian_paths: list[Line2D] = field(default_factory=list)
    pedestrian_end: list[Circle] = field(default_factory=list)
    #: moving polygons: path (dashed), the polygon at the first and the last row, labels
    moving_polygon_paths: list[Line2D] = field(default_factory=list)
    moving_polygon_start: list[PolygonPatch] = field(default_factory=list)
    moving_polygon_end: list[PolygonPatch] = field(default_factory=list)
    moving_polygon_labels: list[Text] = field(default_factory=list)
    paths: list[Line2D] = field(default_factory=list)
    markers: list[Line2D] = field(default_factory=list)
    start_disks: list[Circle] = field(default_factory=list)
    end_disks: list[Circle] = field(default_factory=list)
    headings: list[FancyArrow] = field(default_factory=list)
    targets: list[Line2D] = field(default_factory=list)
    robot_labels: list[Text] = field(default_factory=list)
    target_labels: list[Text] = field(default_factory=list)
    collisions: Line2D | None = None
    sensors: list[LineCollection] = field(default_factory=list)
    legend: Legend | None = None
    #: The summary drawing of a large run (``detail=False``): every path in one
    #: collection, the final positions and the targets as two scatters.
    path_collection: LineCollection | None = None
    end_points: PathCollection | None = None
    target_points: PathCollection | None = None


def _moving_polygons(
    ax: Axes,
    art: PathGraphArtists,
    traj: Trajectory,
    label: bool,
    grow: Callable[..., None],
) -> None:
    """Draw each moving polygon's path and the polygon at the first and the last logged
    time (poses from :class:`fuzzynav.polygon_motion.PolygonMotion`, a function of time)."""
    sc = traj.scenario
    if not sc.moving_polygons:
        return
    from fuzzynav.polygon_motion import PolygonMotion

    motion = PolygonMotion.from_specs(sc.moving_polygons, traj.config.robot.v_max)
    t = np.asarray(traj.t, dtype=float)
    t0, t1 = (float(t[0]), float(t[-1])) if t.size else (0.0, 0.0)
    first, last = motion.polygons(t0), motion.polygons(t1)
    for p, spec in enumerate(sc.moving_polygons):
        path = np.asarray(spec.path, dtype=float)
        if len(path) >= 3:
            path = np.vstack([path, path[:1]])
        (line,) = ax.plot(path[:, 0], path[:, 1], color=MOVING_COLOR, lw=1.0, ls="--", zorder=1.5)
        art.moving_polygon_paths.append(line)
        for v in path:
            grow(*v, pad=0.0)
        for style, verts, out, z in (
            (MOVING_START, first[p], art.moving_polygon_start, 2.0),
            (MOVING_END, last[p], art.moving_polygon_end, 2.2),
        ):
            patch = PolygonPatch(verts, closed=True, zorder=z, **style)
            ax.add_patch(patch)
            out.append(patch)
            for v in verts:
                grow(*v, pad=0.0)
        if label:
            at = _inside_point(last[p])
            art.moving_polygon_labels.append(
                ax.text(*at, spec.name, ha="center", va="center", fontsize=8, zorder=3)
            )


def path_graph(
    traj: Trajectory,
    ax: Axes | None = None,
    *,
    mark_every: float | None = 1.0,
    show_sensors: bool = False,
    legend: bool = True,
    title: str | None = None,
    detail: bool | None = None,
) -> PathGraphArtists:
    """Draw the robots' paths among the obstacles, like the paper's Figs. 7, 9 and 11.

    Draws the arena outline (solid when walled, dashed otherwise), extra walls, the
    static obstacles (grey disks, labelled with their names), the polygon obstacles
    (grey filled polygons, labelled), each moving obstacle's
    polyline (dashed, closed for three or more vertices) with the obstacle at its
    start (dashed outline, labelled) and final (filled) positions, each moving polygon's
    path (dashed) with the polygon at the first and the last logged time (outlined,
    filled, labelled at the last), and for every
    robot: its true axle-centre path, a marker every ``mark_every`` seconds, its body
    outline at the start (dashed) and the end (solid) with a heading arrow, and its
    target (``x``, labelled ``T1``...). Collisions are red stars at the robot's
    position at the collision time.

    Parameters
    ----------
    traj : Trajectory
        The run to draw.
    ax : matplotlib.axes.Axes, optional
        Where to draw; default: a new pyplot figure (7 x 7 in).
    mark_every : float or None, optional
        Period of the position markers [s]; ``None`` draws no markers.
    show_sensors : bool, optional
        Also draw each robot's echoing sensor beams at the final row, as rays from
        the body centre to the sensed surface.
    legend : bool, optional
        Add a legend below the axes.
    title : str, optional
        Axes title; default: the scenario name (with "reconstructed layout" when so).
    detail : bool, optional
        Draw each robot in full (markers, bodies, arrows, labels). Default: only up to
        :data:`MAX_DETAILED_ROBOTS` robots; a larger run is drawn as a summary: all paths
        in one collection, the final positions as dots, the targets as small crosses, no
        robot labels. Obstacle names are written only up to
        :data:`MAX_OBSTACLE_LABELS` static and polygon obstacles (moving ones likewise).

    Returns
    -------
    PathGraphArtists
        The artists, e.g. ``.paths[i]`` is robot ``i``'s path line, whose data is
        ``traj.pose[:, i, 0]``, ``traj.pose[:, i, 1]``.
    """
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.figure(figsize=(7, 7), layout="constrained").add_subplot()

    sc = traj.scenario
    if detail is None:
        detail = traj.n_robots <= MAX_DETAILED_ROBOTS
    label_static = len(sc.static_obstacles) + len(sc.polygon_obstacles) <= MAX_OBSTACLE_LABELS
    label_moving = len(sc.moving_obstacles) <= MAX_OBSTACLE_LABELS
    pose = np.asarray(traj.pose, dtype=float)
    t = np.asarray(traj.t, dtype=float)
    d_axle = traj.config.robot.axle_offset
    # Bounding box of everything drawn: rows of [x_min, y_min, x_max, y_max].
    boxes: list[list[float]] = []

    def _box(x: float, y: float, *, pad: float = 0.0) -> None:
        boxes.append([x - pad, y - pad, x + pad, y + pad])

    # Arena and walls.
    w, h = sc.arena.width, sc.arena.height
    arena = Rectangle(
        (0.0, 0.0),
        w,
        h,
        fill=False,
        edgecolor="0.2" if sc.arena.walls else "0.55",
        linewidth=1.6 if sc.arena.walls else 0.9,
        linestyle="-" if sc.arena.walls else (0, (5, 4)),
        zorder=0.5,
    )
    ax.add_patch(arena)
    _box(0.0, 0.0)
    _box(w, h)
    art = PathGraphArtists(ax=ax, arena=arena)
    for wall in sc.walls:
        (line,) = ax.plot(
            [wall.a[0], wall.b[0]], [wall.a[1], wall.b[1]], color="0.15", lw=2.5, zorder=1
        )
        art.walls.append(line)
        _box(*wall.a)
        _box(*wall.b)

    # Static obstacles.
    for obs in sc.static_obstacles:
        disk = Circle(obs.center, obs.radius, facecolor=STATIC_FACE, edgecolor=STATIC_EDGE, lw=0.8)
        ax.add_patch(disk)
        art.static_disks.append(disk)
        _box(*obs.center, pad=obs.radius)
        if not label_static:
            continue
        if obs.radius >= 2.5:
            xy, ha, va = obs.center, "center", "center"
        else:
            xy = (obs.center[0] + 0.8 * obs.radius + 1, obs.center[1] + 0.8 * obs.radius + 1)
            ha, va = "left", "bottom"
        art.static_labels.append(
            ax.text(*xy, obs.name, ha=ha, va=va, fontsize=8, color="black", zorder=3)
        )

    # Polygon obstacles: filled, labelled at a point inside.
    for poly in sc.polygon_obstacles:
        verts = np.asarray(poly.vertices, dtype=float)
        patch = PolygonPatch(
            verts, closed=True, facecolor=STATIC_FACE, edgecolor=STATIC_EDGE, lw=0.8
        )
        ax.add_patch(patch)
        art.polygons.append(patch)
        boxes.append([*verts.min(axis=0), *verts.max(axis=0)])
        if not label_static:
            continue
        label_at = _inside_point(verts)
        art.polygon_labels.append(
            ax.text(*label_at, poly.name, ha="center", va="center", fontsize=8, zorder=3)
        )

    # Moving obstacles: polyline, start and final position.
    obstacles = np.asarray(traj.obstacles, dtype=float)
    for j, mob in enumerate(sc.moving_obstacles):
        verts = np.asarray(mob.vertices, dtype=float)
        if len(verts) >= 3:
            verts = np.vstack([verts, verts[:1]])
        (line,) = ax.plot(verts[:, 0], verts[:, 1], color=MOVING_COLOR, lw=1.0, ls="--", zorder=1.5)
        art.moving_paths.append(line)
        for v in verts:
            _box(*v, pad=mob.radius)
        if obstacles.ndim == 3 and j < obstacles.shape[1] and len(obstacles) > 0:
            start, end = obstacles[0, j], obstacles[-1, j]
        else:
            start = end = verts[0]
        c0 = Circle(tuple(start), mob.radius, zorder=2, **MOVING_START)
        c1 = Circle(tuple(end), mob.radius, zorder=2.2, **MOVING_END)
        ax.add_patch(c0)
        ax.add_patch(c1)
        art.moving_start.append(c0)
        art.moving_end.append(c1)
        # (the label's anchor, the list it goes in, its Text keywords)
        label_specs: tuple[tuple[NDArray[np.float64], list[Text], dict[str, Any]], ...] = (
            (start, art.moving_labels, {"color": "0.4", "fontstyle": "italic"}),
            (end, art.moving_end_labels, {"color": "0.05"}),
        )
        for anchor, labels, style in label_specs[: 2 if label_moving else 0]:
            off = anchor + (mob.radius + 1.2) * _unit(np.pi / 4)
            labels.append(
                ax.text(
                    off[0], off[1], mob.name, ha="left", va="bottom", fontsize=8, zorder=3, **style
                )
            )
            _box(*off, pad=3.0)

    # Pedestrians: their walked paths (broken while absent), and where the present ones end.
    peds = np.asarray(traj.pedestrians, dtype=float)
    for j, ped in enumerate(sc.pedestrians[: peds.shape[1]]):
        walked = peds[:, j]
        (line,) = ax.plot(
            walked[:, 0], walked[:, 1], color=PEDESTRIAN_COLOR, lw=0.8, ls=":", zorder=1.6
        )
        art.pedestrian_paths.append(line)
        seen = walked[np.isfinite(walked[:, 0])]
        for v in seen[[0, -1]] if len(seen) else ():
            _box(*v, pad=ped.radius)
        if len(walked) and np.isfinite(walked[-1]).all():
            disk = Circle(tuple(walked[-1]), ped.radius, zorder=2.3, **PEDESTRIAN_END)
            ax.add_patch(disk)
            art.pedestrian_end.append(disk)
    _moving_polygons(ax, art, traj, label_moving, _box)

    # Robots.
    if not detail:
        _robot_summary(art, traj, pose, boxes)
    for i, spec in enumerate(sc.robots[: pose.shape[1]] if detail else ()):
        color = robot_color(i)
        x, y, th = pose[:, i, 0], pose[:, i, 1], pose[:, i, 2]
        r = spec.radius
        (path,) = ax.plot(x, y, color=color, lw=1.6, label=spec.name, zorder=4)
        art.paths.append(path)
        if mark_every is not None:
            k = mark_indices(t, mark_every)
            (marks,) = ax.plot(
                x[k], y[k], ls="none", marker="o", ms=3.6, mfc=color, mec=color, mew=0.5,
                zorder=4.5,
            )  # fmt: skip
            art.markers.append(marks)
        boxes.append([x.min() - r, y.min() - r, x.max() + r, y.max() + r])

        centre0 = pose[0, i, :2] + d_axle * _unit(th[0])
        centre1 = pose[-1, i, :2] + d_axle * _unit(th[-1])
        c0 = Circle(tuple(centre0), r, fill=False, edgecolor=color, lw=1.0, ls="--", zorder=4.2)
        c1 = Circle(tuple(centre1), r, facecolor="white", edgecolor=color, lw=1.4, zorder=4.6)
        ax.add_patch(c0)
        ax.add_patch(c1)
        art.start_disks.append(c0)
        art.end_disks.append(c1)
        head = _unit(th[-1])
        arrow = FancyArrow(
            centre1[0] - 0.55 * r * head[0],
            centre1[1] - 0.55 * r * head[1],
            1.6 * r * head[0],
            1.6 * r * head[1],
            width=0.16 * r,
            head_width=0.6 * r,
            head_length=0.5 * r,
            length_includes_head=True,
            color=color,
            zorder=4.8,
        )
        ax.add_patch(arrow)
        art.headings.append(arrow)
        _box(*(centre1 + 1.1 * r * head))

        (tgt,) = ax.plot(
            *spec.target, ls="none", marker="X", ms=9, mfc=color, mec="black", mew=0.6, zorder=5
        )
        art.targets.append(tgt)
        # Labels: the robot's behind its start (turned 45 deg left), the target's beyond the
        # target (turned 45 deg right), so R1 and T2 sharing a corner do not overlap.
        course = np.arctan2(spec.target[1] - spec.start[1], spec.target[0] - spec.start[0])
        p_r = centre0 + (r + 3.5) * _unit(course + np.pi + np.pi / 4)
        p_t = np.asarray(spec.target) + (r + 1.0) * _unit(course - np.pi / 4)
        kw: dict[str, Any] = {
            "ha": "center",
            "va": "center",
            "fontsize": 10,
            "fontweight": "bold",
            "zorder": 6,
        }
        art.robot_labels.append(ax.text(p_r[0], p_r[1], spec.name, color=color, **kw))
        art.target_labels.append(
            ax.text(p_t[0], p_t[1], _target_label(spec.name, i), color=color, **kw)
        )
        _box(*p_r, pad=3.0)
        _box(*p_t, pad=3.0)

        if show_sensors:
            reads = np.asarray(traj.readings[-1, i], dtype=float)
            echo = reads < traj.config.sensors.range
            ang = th[-1] + np.radians(SENSOR_BEARINGS_DEG[echo])
            u = np.stack([np.cos(ang), np.sin(ang)], axis=1)
            seg = np.stack([centre1 + r * u, centre1 + (r + reads[echo])[:, None] * u], axis=1)
            beams = LineCollection(list(seg), colors=color, linewidths=0.8, alpha=0.7, zorder=3.5)
            ax.add_collection(beams, autolim=False)
            art.sensors.append(beams)

    # Collisions.
    hits = [e for e in traj.events if e.kind == "collision"]
    if hits:
        index = {name: i for i, name in enumerate(traj.robot_names)}
        hit_xy = np.array(
            [pose[_row_at(t, e.time), index[e.robot], :2] for e in hits if e.robot in index]
        ).reshape(-1, 2)
        (stars,) = ax.plot(
            hit_xy[:, 0], hit_xy[:, 1], ls="none", marker="*", ms=16, mfc=COLLISION_COLOR,
            mec="darkred", mew=0.8, zorder=7, label="collision",
        )  # fmt: skip
        art.collisions = stars

    # Limits, aspect, labels.
    bb = np.array(boxes)
    lo, hi = bb[:, :2].min(axis=0), bb[:, 2:].max(axis=0)
    pad = 0.03 * float(max(hi - lo))
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [units]")
    ax.set_ylabel("y [units]")
    if title is None:
        title = sc.name + (" (reconstructed layout)" if sc.reconstructed else "")
    ax.set_title(title)

    if legend:
        handles: list[Line2D | Patch] = list(art.paths)
        if art.path_collection is not None:
            handles.append(
                Line2D([], [], color=robot_color(0), lw=1.0, label=f"{traj.n_robots} robots' paths")
            )
            handles.append(
                Line2D([], [], ls="none", marker="o", ms=3, color="0.3", label="final position")
            )
        if art.markers:
            handles.append(
                Line2D([], [], ls="none", marker="o", ms=3.6, color="0.3",
                       label=f"position every {mark_every:g} s")
            )  # fmt: skip
        handles.append(
            Line2D([], [], ls="none", marker="X", ms=8, mfc="0.6", mec="black", mew=0.6,
                   label="target")
        )  # fmt: skip
        if sc.static_obstacles or sc.polygon_obstacles:
            handles.append(
                Patch(facecolor=STATIC_FACE, edgecolor=STATIC_EDGE, label="static obstacle")
            )
        if sc.moving_obstacles or sc.moving_polygons:
            handles.append(
                Line2D([], [], color=MOVING_COLOR, ls="--", lw=1.0, label="moving obstacle: path")
            )
            handles.append(Patch(**MOVING_START, label="… at t = 0"))
            handles.append(Patch(**MOVING_END, label=f"… at t = {t[-1]:.1f} s"))
        if sc.pedestrians:
            handles.append(
                Line2D([], [], color=PEDESTRIAN_COLOR, ls=":", lw=0.8, label="pedestrian: path")
            )
            handles.append(Patch(**PEDESTRIAN_END, label=f"… at t = {t[-1]:.1f} s"))
        if art.collisions is not None:
            handles.append(art.collisions)
        art.legend = ax.legend(
            handles=handles,
            loc="upper center",
            bbox_to_anchor=(0.5, -0.09),
            ncol=min(len(handles), 4),
            fontsize="small",
            frameon=False,
        )
    return art


def _robot_summary(
    art: PathGraphArtists, traj: Trajectory, pose: NDArray[np.float64], boxes: list[list[float]]
) -> None:
    """The robots of a large run: paths in one collection, ends and targets as scatters."""
    ax = art.ax
    n = pose.shape[1]
    colors = [robot_color(i) for i in range(n)]
    paths = LineCollection(
        list(np.swapaxes(pose[:, :, :2], 0, 1)), colors=colors, linewidths=0.7, zorder=4
    )
    ax.add_collection(paths, autolim=False)
    art.path_collection = paths
    art.end_points = ax.scatter(
        pose[-1, :, 0], pose[-1, :, 1], s=4, c=colors, linewidths=0, zorder=4.6
    )
    targets = np.array([spec.target for spec in traj.scenario.robots[:n]], dtype=float)
    art.target_points = ax.scatter(
        targets[:, 0], targets[:, 1], s=6, marker="x", c=colors, linewidths=0.6, zorder=5
    )
    r = max((spec.radius for spec in traj.scenario.robots[:n]), default=0.0)
    xy = pose[:, :, :2].reshape(-1, 2)
    boxes.append([*(xy.min(axis=0) - r), *(xy.max(axis=0) + r)])
    boxes.append([*targets.min(axis=0), *targets.max(axis=0)])


# --------------------------------------------------------------------------- wheel speeds


@dataclass
class WheelPanelArtists:
    """One robot's wheel-speed panel."""

    ax: Axes
    left: Line2D
    right: Line2D
    oa: PolyCollection
    special: PolyCollection
    events: list[Line2D] = field(default_factory=list)


@dataclass
class WheelSpeedArtists:
    """The artists :func:`wheel_speeds` drew: one panel per robot, and the legend."""

    panels: list[WheelPanelArtists]
    legend: Legend | None = None


def _span_collection(
    ax: Axes, intervals: Sequence[tuple[float, float]], color: str
) -> PolyCollection:
    """Full-height shaded spans over ``intervals`` (x in data, y in axes coordinates)."""
    verts = [[(a, 0.0), (a, 1.0), (b, 1.0), (b, 0.0)] for a, b in intervals]
    coll = PolyCollection(
        verts, facecolors=color, edgecolors="none", transform=ax.get_xaxis_transform(), zorder=0.5
    )
    ax.add_collection(coll, autolim=False)
    return coll


def _outcome(traj: Trajectory, name: str) -> str:
    for e in traj.events:
        if e.robot == name and e.kind == "collision":
            return f"collided with {e.other or e.other_kind} at {e.time:.1f} s"
    for e in traj.events:
        if e.robot == name and e.kind == "arrived":
            return f"arrived at {e.time:.1f} s"
    return ""


def wheel_speeds(
    traj: Trajectory,
    axes: Sequence[Axes] | None = None,
    *,
    legend: bool = True,
    robots: Sequence[int] | None = None,
) -> WheelSpeedArtists:
    """Plot each robot's left and right wheel speeds over time, like Figs. 8, 10 and 12.

    One panel per robot. Speeds are drawn as post-steps (the speed of row ``k`` holds
    over ``[t[k], t[k] + dt)``). The rows where the robot used the OA-FLC are shaded
    light orange, the rows where it used the OA-FLC in a special situation (SPEC §6) a
    deeper orange (see :func:`branch_intervals`). Arrival and collision times are
    dotted / solid vertical lines.

    Parameters
    ----------
    traj : Trajectory
        The run to draw.
    axes : sequence of matplotlib.axes.Axes, optional
        One axes per robot drawn; default: a new pyplot figure with stacked panels
        sharing the time axis.
    legend : bool, optional
        Add one legend, above the first panel.
    robots : sequence of int, optional
        Indices of the robots to draw, in panel order; default: all N (see
        :func:`wheel_panel_robots` for a choice among many).

    Returns
    -------
    WheelSpeedArtists
        ``.panels[k]`` holds robot ``robots[k]``'s lines (``left``, ``right``), its shaded spans
        (``oa``, ``special``: one polygon per interval) and event lines.
    """
    chosen = list(range(traj.n_robots)) if robots is None else [int(i) for i in robots]
    n = len(chosen)
    if axes is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(8, 2.2 * n), layout="constrained")
        axes = list(fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0])
    axes = list(axes)
    if len(axes) != n:
        raise ValueError(f"need one axes per robot drawn ({n}), got {len(axes)}")

    t = np.asarray(traj.t, dtype=float)
    wheels = np.asarray(traj.wheels, dtype=float)
    branch = np.asarray(traj.branch)
    v_max = traj.config.robot.v_max
    dt = traj.dt
    t_end = t[-1] + dt if t.size else dt

    panels: list[WheelPanelArtists] = []
    for ax, i in zip(axes, chosen, strict=True):
        name = traj.robot_names[i]
        oa = _span_collection(ax, branch_intervals(branch[:, i], t, {OA}, dt), OA_SHADE)
        special = _span_collection(
            ax, branch_intervals(branch[:, i], t, {OA_SPECIAL}, dt), SPECIAL_SHADE
        )
        ax.axhline(0.0, color="0.6", lw=0.6, zorder=1)
        (left,) = ax.plot(
            t, wheels[:, i, 0], drawstyle="steps-post", color=LEFT_COLOR, lw=1.3, label="$v_L$",
            zorder=3,
        )  # fmt: skip
        (right,) = ax.plot(
            t, wheels[:, i, 1], drawstyle="steps-post", color=RIGHT_COLOR, lw=1.3, ls=(0, (4, 2)),
            label="$v_R$", zorder=3.2,
        )  # fmt: skip
        panel = WheelPanelArtists(ax=ax, left=left, right=right, oa=oa, special=special)
        for e in traj.events:
            if e.robot != name or e.kind not in ("arrived", "collision"):
                continue
            is_hit = e.kind == "collision"
            panel.events.append(
                ax.axvline(
                    e.time,
                    color=COLLISION_COLOR if is_hit else ARRIVAL_COLOR,
                    ls="-" if is_hit else ":",
                    lw=1.4,
                    zorder=2,
                )
            )
        ax.set_xlim(t[0] if t.size else 0.0, t_end)
        ax.set_ylim(-1.15 * v_max, 1.15 * v_max)
        ax.set_ylabel("speed [units/s]")
        ax.set_title(name, loc="left", fontsize="medium", fontweight="bold", color=robot_color(i))
        outcome = _outcome(traj, name)
        if outcome:
            ax.set_title(outcome, loc="right", fontsize="small", color="0.3")
        ax.grid(True, axis="y", color="0.9", lw=0.6)
        panels.append(panel)
    axes[-1].set_xlabel("time [s]")

    leg = None
    if legend and panels:
        handles: list[Line2D | Patch] = [
            Line2D([], [], color=LEFT_COLOR, lw=1.3, label="left wheel $v_L$"),
            Line2D([], [], color=RIGHT_COLOR, lw=1.3, ls=(0, (4, 2)), label="right wheel $v_R$"),
            Patch(facecolor=OA_SHADE, label="obstacle avoidance"),
            Patch(facecolor=SPECIAL_SHADE, label="OA, special situation"),
        ]
        kinds = {e.kind for e in traj.events}
        if "arrived" in kinds:
            handles.append(Line2D([], [], color=ARRIVAL_COLOR, ls=":", lw=1.4, label="arrived"))
        if "collision" in kinds:
            handles.append(Line2D([], [], color=COLLISION_COLOR, lw=1.4, label="collision"))
        leg = axes[0].legend(
            handles=handles,
            loc="lower center",
            bbox_to_anchor=(0.5, 1.12),
            ncol=min(len(handles), 3),
            fontsize="small",
            frameon=False,
        )
    return WheelSpeedArtists(panels=panels, legend=leg)


# --------------------------------------------------------------------------- both figures


def wheel_panel_robots(traj: Trajectory, limit: int = MAX_WHEEL_PANELS) -> tuple[list[int], str]:
    """The robots whose wheel speeds to draw when there are too many for one figure.

    All robots when there are at most ``limit``; else ``limit`` of them, those that
    collided first, then those that did not arrive, then the others, each group in
    robot order (the chosen ones are then drawn in robot order).

    Returns
    -------
    (indices, notice)
        Robot indices, increasing; and "" when all are drawn, else a one-line notice.
    """
    n = traj.n_robots
    if n <= limit:
        return list(range(n)), ""
    index = {name: i for i, name in enumerate(traj.robot_names)}
    collided = {index[e.robot] for e in traj.events if e.kind == "collision" and e.robot in index}
    arrived = {index[e.robot] for e in traj.events if e.kind == "arrived" and e.robot in index}
    rank = sorted(range(n), key=lambda i: (i not in collided, i in arrived, i))
    chosen = sorted(rank[:limit])
    return chosen, (
        f"wheel speeds of {limit} of {n} robots (those that collided first, then those "
        "that did not arrive)"
    )


def paths_figure(traj: Trajectory, *, mark_every: float | None = 1.0) -> Figure:
    """The path graph (Figs. 7, 9, 11) as a bare 7 x 7 in Figure (see :func:`path_graph`)."""
    fig = Figure(figsize=(7.0, 7.0), layout="constrained")
    path_graph(traj, fig.add_subplot(), mark_every=mark_every)
    return fig


def wheels_figure(traj: Trajectory, robots: Sequence[int] | None = None) -> Figure:
    """The wheel speeds (Figs. 8, 10, 12) of ``robots`` (default all) as a bare Figure."""
    chosen = list(range(traj.n_robots)) if robots is None else list(robots)
    n = len(chosen)
    fig = Figure(figsize=(8.0, max(2.2 * n, 3.0) + 0.5), layout="constrained")
    axes = fig.subplots(max(n, 1), 1, sharex=True, squeeze=False)[:, 0]
    wheel_speeds(traj, list(axes[:n]), robots=chosen)
    title = traj.scenario.name + ": wheel speeds"
    if n < traj.n_robots:
        title += f" of {n} of {traj.n_robots} robots"
    fig.suptitle(title, fontsize="medium")
    return fig


def figure_builders(
    traj: Trajectory, *, mark_every: float | None = 1.0
) -> dict[str, Callable[[], tuple[Figure, str]]]:
    """The run's figures, each as a function that draws it: ``name -> () -> (fig, notice)``.

    ``notice`` is "" or one line saying how the figure was reduced for a large run.
    Drawing is deferred so that a caller can show progress between figures.
    """

    def paths() -> tuple[Figure, str]:
        notice = ""
        if traj.n_robots > MAX_DETAILED_ROBOTS:
            notice = f"a summary of {traj.n_robots} robots' paths (no per-robot labels)"
        sc = traj.scenario
        if len(sc.static_obstacles) + len(sc.polygon_obstacles) > MAX_OBSTACLE_LABELS:
            notice += ("; " if notice else "") + "obstacles unlabelled"
        return paths_figure(traj, mark_every=mark_every), notice

    def wheels() -> tuple[Figure, str]:
        chosen, notice = wheel_panel_robots(traj)
        return wheels_figure(traj, chosen), notice

    return {"paths": paths, "wheels": wheels}


def run_figures(traj: Trajectory, *, mark_every: float | None = 1.0) -> dict[str, Figure]:
    """Build the paper's two figures for one run, without touching pyplot.

    Parameters
    ----------
    traj : Trajectory
        The run to draw.
    mark_every : float or None, optional
        Period of the position markers on the path graph [s].

    Returns
    -------
    dict
        ``{"paths": Figure (7 x 7 in), "wheels": Figure (8 x 2.2 N in)}``; plain
        :class:`matplotlib.figure.Figure` objects, to save with ``fig.savefig``. A
        large run is drawn reduced: see :func:`figure_builders`.
    """
    return {
        name: build()[0] for name, build in figure_builders(traj, mark_every=mark_every).items()
    }
