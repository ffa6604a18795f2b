"""Replay a run: single frames, snapshot grids (like the paper's Fig. 11) and animations.

A *frame* shows the world at one simulated time ``t`` [s]: the arena, the static
obstacles, the moving obstacles at their logged positions (with their dashed
paths and a heading arrow), and every robot as a disk filled with the colour of
the branch it used at that tick (:data:`BRANCH_COLORS`), outlined and labelled in
its own colour (:func:`~fuzzynav.plot.run.robot_color`), with its trail, a heading
arrow, its 16 sensor beams (wedges from the body surface to the reading, coloured
by the reading) and a clock.

Time convention (see :mod:`fuzzynav.trajectory`): row ``k`` of the log describes
the instant ``t[k]`` and holds over ``[t[k], t[k] + dt)``, so the frame at time
``t`` shows row ``k = max{k : t[k] <= t}`` (:func:`frame_row`).

Optionally (``map_robot``) a frame also shows one robot's occupancy map, as its
controller logged it (``Trajectory.snapshots["map"]``, with ``"map_origin"`` and
``"map_cell"``; see ``docs/controllers.md``): the latest snapshot at or before the
frame's row, under the scene, in grey from white (0, free) to black (255, occupied),
placed relative to the true robot as the robot placed it relative to its odometry
pose (:func:`~fuzzynav.trajectory.odometry_to_world`).

The background (arena, obstacles, paths, targets) is drawn by
:func:`fuzzynav.plot.run.path_graph`, whose robot-specific artists are removed, so
both figures share one look. :class:`Animator` builds the artists once and then
only moves them; :meth:`Animator.render` redraws just the moving artists over a
cached background, which makes hundreds of frames cheap. No pyplot state is
used except when a function is called without axes.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from fuzzynav.plot.animate import auto_times, frame_grid, save_animation
>>> save_animation(traj, "run.mp4", fps=20, speed=2.0)  # doctest: +SKIP
592
>>> frame_grid(traj, auto_times(traj)).savefig("frames.png")  # doctest: +SKIP
"""

from __future__ import annotations

import itertools
import math
import string
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.collections import PolyCollection
from matplotlib.colors import Normalize, to_rgba
from matplotlib.figure import Figure
from matplotlib.image import AxesImage
from matplotlib.layout_engine import LayoutEngine, PlaceHolderLayoutEngine
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, FancyArrow, Patch
from matplotlib.patches import Polygon as PolygonPatch
from matplotlib.patheffects import withStroke
from matplotlib.transforms import Affine2D
from numpy.typing import ArrayLike, NDArray

from fuzzynav.plot.run import (
    MOVING_COLOR,
    MOVING_END,
    PEDESTRIAN_END,
    STATIC_EDGE,
    STATIC_FACE,
    PathGraphArtists,
    path_graph,
    robot_color,
)
from fuzzynav.record import BRANCHES, OA, OA_SPECIAL, TO
from fuzzynav.runlog import atomic_write
from fuzzynav.sensors import N_SENSORS, SENSOR_BEARINGS_RAD

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.colorbar import Colorbar
    from matplotlib.legend import Legend
    from matplotlib.text import Text

    from fuzzynav.trajectory import Trajectory

__all__ = [
    "ANIMATION_FIGSIZE",
    "BEAM_CMAP",
    "BRANCH_COLORS",
    "BRANCH_LABELS",
    "MAP_KEYS",
    "Animator",
    "FrameArtists",
    "MapError",
    "auto_times",
    "beam_colorbar",
    "beam_polygons",
    "draw_frame",
    "frame_grid",
    "frame_legend_handles",
    "frame_row",
    "frame_times",
    "make_animator",
    "map_robot_index",
    "oa_entries",
    "obstacle_headings",
    "save_animation",
]

#: Fill colour of a robot's disk for each branch code, in :data:`.BRANCHES` order:
#: TO (light blue), OA (orange), OA+special (deep orange), arrived (green), collided (red).
BRANCH_COLORS: tuple[str, ...] = ("#bcd7ee", "#fdae6b", "#e6550d", "#74c476", "#e31a1c")
#: Legend text of each branch code, in :data:`.BRANCHES` order.
BRANCH_LABELS: tuple[str, ...] = (
    "TO-FLC: to target",
    "OA-FLC: avoiding",
    "OA-FLC, special situation",
    "arrived",
    "collided",
)
#: Colormap of the sensor beams, over the reading in [0, range]: near (dark red) to far (yellow).
BEAM_CMAP = "YlOrRd_r"
BEAM_ALPHA = 0.6  # echoing beams
NO_ECHO_RGBA = (0.55, 0.55, 0.55, 0.07)  # beams without echo: faint grey, out to the range
#: Size of an animation frame [in] (width, height).
ANIMATION_FIGSIZE: tuple[float, float] = (7.6, 8.0)
MIN_BEAM_HALF_ANGLE = 1.5  # [deg] a thinner beam (beta = 0 is a ray) is drawn this wide
_ARC_POINTS = 6  # vertices per arc of a beam wedge
#: Time tolerance when looking up rows, as a fraction of dt (frame times are j * speed / fps).
_ROW_TOLERANCE = 1e-6

#: The snapshots a robot's map is drawn from: cells (N, H, W) [0 free .. 255 occupied;
#: row = y, column = x], the outer corner of cell (0, 0) (N, 2) [units, odometry frame],
#: the cell side (N,) [units].
MAP_KEYS: tuple[str, str, str] = ("map", "map_origin", "map_cell")
MAP_CMAP = "Greys"  # 0 (free) white .. 255 (occupied) black
MAP_ALPHA = 0.55
MAP_ZORDER = 0.4  # under the arena's outline, the walls and every body

if len(BRANCH_COLORS) != len(BRANCHES) or len(BRANCH_LABELS) != len(BRANCHES):
    raise RuntimeError("BRANCH_COLORS / BRANCH_LABELS must have one entry per branch code")


# --------------------------------------------------------------------------- pure helpers


def frame_row(t: ArrayLike, time: float, dt: float | None = None) -> int:
    """The log row shown at simulated time ``time``: the last row with ``t[k] <= time``.

    Parameters
    ----------
    t : (T,) [s]
        Increasing row times.
    time : float
        Simulated time [s]; clipped to the log (before ``t[0]`` gives row 0).
    dt : float, optional
        Tick [s]; times within ``1e-6 dt`` below a row count as that row (so that
        ``3 * 0.1`` shows row 3). Default ``t[1] - t[0]``.

    Returns
    -------
    int
        Row index in ``[0, T - 1]``.

    Examples
    --------
    >>> frame_row([0.0, 0.1, 0.2], 0.15), frame_row([0.0, 0.1, 0.2], 0.2), frame_row([0.0], 9.0)
    (1, 2, 0)
    """
    tt = np.asarray(t, dtype=float).ravel()
    if tt.size == 0:
        raise ValueError("empty log")
    if dt is None:
        dt = float(tt[1] - tt[0]) if tt.size > 1 else 1.0
    k = int(np.searchsorted(tt, time + _ROW_TOLERANCE * dt, side="right")) - 1
    return min(max(k, 0), tt.size - 1)


def frame_times(traj: Trajectory, fps: float, speed: float = 1.0) -> NDArray[np.float64]:
    """Simulated times of the frames of an animation.

    Frame ``j`` shows the simulated time ``t[0] + j * speed / fps`` [s], for every
    such time up to the end of the log ``t[-1]``; if the end is not one of them it
    is appended, so the last frame always shows the final poses. Hence::

        F = floor((t[-1] - t[0]) * fps / speed) + 1      (+ 1 if the end is off the grid)

    e.g. a 59.1 s log at ``fps = 20``, ``speed = 2`` has frames every 0.1 s: F = 592.

    Parameters
    ----------
    traj : Trajectory
        The run (only ``traj.t`` and ``traj.dt`` are used).
    fps : float
        Frames per second of the video [1/s], > 0.
    speed : float, optional
        Simulated seconds per second of video, > 0 (2 = twice as fast as real time).

    Returns
    -------
    (F,) float array
        Increasing times [s], ``times[0] = t[0]``, ``times[-1] = t[-1]``.
    """
    if not (fps > 0 and math.isfinite(fps)):
        raise ValueError(f"fps must be a positive number, got {fps}")
    if not (speed > 0 and math.isfinite(speed)):
        raise ValueError(f"speed must be a positive number, got {speed}")
    t = np.asarray(traj.t, dtype=float)
    t0, t1 = float(t[0]), float(t[-1])
    step = speed / fps
    tol = _ROW_TOLERANCE * traj.dt
    n = int(np.floor((t1 - t0) / step + 1e-9))
    times = t0 + step * np.arange(n + 1)
    if t1 - times[-1] > tol:
        times = np.append(times, t1)
    else:
        times[-1] = t1
    return times.astype(np.float64, copy=False)


def oa_entries(traj: Trajectory) -> list[tuple[float, int]]:
    """Every moment a robot enters obstacle avoidance.

    An entry is a row ``k >= 1`` whose branch is OA or OA+special while row ``k - 1``
    was TO.

    Returns
    -------
    list of (time, robot)
        Entry time ``t[k]`` [s] and robot index, sorted by time then robot.
    """
    b = np.asarray(traj.branch)
    t = np.asarray(traj.t, dtype=float)
    avoiding = np.isin(b, (OA, OA_SPECIAL))
    rows, robots = np.nonzero((b[:-1] == TO) & avoiding[1:])
    out = [(float(t[k + 1]), int(i)) for k, i in zip(rows, robots, strict=True)]
    return sorted(out)


def _spread_out(fixed: list[float], candidates: list[float], n: int) -> list[float]:
    """Pick ``n`` of ``candidates`` by farthest-point selection around the ``fixed`` times."""
    chosen = list(fixed)
    rest = list(candidates)
    picked: list[float] = []
    while rest and len(picked) < n:
        gaps = [min(abs(c - s) for s in chosen) if chosen else 0.0 for c in rest]
        best = int(np.argmax(gaps))  # first maximum: the earliest on ties
        picked.append(rest.pop(best))
        chosen.append(picked[-1])
    return picked


def auto_times(traj: Trajectory, max_frames: int = 10, *, min_gap: float = 2.0) -> list[float]:
    """Interesting moments of a run, for :func:`frame_grid`.

    The start, the end, and the moments some robot *enters* obstacle avoidance
    (:func:`oa_entries`), thinned as follows:

    1. per robot, an entry less than ``min_gap`` after that robot's previous entry
       continues the same avoidance episode and is dropped (the controller often
       flickers between TO and OA);
    2. over all robots, in time order, an episode start less than ``min_gap`` after
       the last time kept (the start counts as kept) or less than ``min_gap``
       before the end is merged into it;
    3. if more than ``max_frames - 2`` remain, each robot's first remaining episode
       start is kept first, then the most spread-out others (farthest-point
       selection).

    Parameters
    ----------
    traj : Trajectory
        The run.
    max_frames : int, optional
        Most times returned, >= 2.
    min_gap : float, optional
        Merging distance [s].

    Returns
    -------
    list of float
        Increasing row times [s] (values of ``traj.t``), starting with ``t[0]`` and
        ending with ``t[-1]``.
    """
    if max_frames < 2:
        raise ValueError(f"max_frames must be >= 2, got {max_frames}")
    t = np.asarray(traj.t, dtype=float)
    t0, t1 = float(t[0]), float(t[-1])
    if t1 == t0:
        return [t0]
    last_entry: dict[int, float] = {}
    episodes: list[tuple[float, int]] = []
    for time, i in oa_entries(traj):
        if i not in last_entry or time - last_entry[i] >= min_gap:
            episodes.append((time, i))
        last_entry[i] = time
    kept: list[tuple[float, int]] = []
    last = t0
    firsts: set[int] = set()  # robots whose first episode is represented by a kept time
    for time, i in sorted(episodes):
        if time - last >= min_gap and t1 - time >= min_gap:
            kept.append((time, i))
            last = time
            if i not in firsts:
                firsts.add(i)
                kept[-1] = (time, -1 - i)  # mark: a robot's first entry
    room = max_frames - 2
    first_times = [time for time, i in kept if i < 0]
    others = [time for time, i in kept if i >= 0]
    chosen = first_times[:room]
    if len(chosen) < room:
        chosen += _spread_out([t0, t1, *chosen], others, room - len(chosen))
    elif len(first_times) > room:
        chosen = _spread_out([t0, t1], first_times, room)
    return [t0, *sorted(chosen), t1]


def obstacle_headings(obstacles: ArrayLike) -> NDArray[np.float64]:
    """Direction of travel of each moving obstacle at each row, from its logged centres.

    Row ``k`` uses the motion over ``[t[k], t[k+1])`` (the last row uses the motion
    into it); a row where the obstacle does not move keeps the previous direction
    (0 if it never moved).

    Parameters
    ----------
    obstacles : (T, M, 2) [units, world frame]
        Logged centres.

    Returns
    -------
    (T, M) float array
        Headings [rad, world frame, counter-clockwise from +x].
    """
    p = np.asarray(obstacles, dtype=float)
    t_rows, m = p.shape[:2]
    if t_rows < 2 or m == 0:
        return np.zeros((t_rows, m))
    d = np.diff(p, axis=0)
    d = np.concatenate([d, d[-1:]], axis=0)  # (T, M, 2)
    moving = np.hypot(d[..., 0], d[..., 1]) > 1e-12
    heading = np.arctan2(d[..., 1], d[..., 0])
    # forward-fill rows without motion with the last direction of travel
    idx = np.where(moving, np.arange(t_rows)[:, None], -1)
    idx = np.maximum.accumulate(idx, axis=0)
    cols = np.arange(m)[None, :]
    return np.where(idx >= 0, heading[np.maximum(idx, 0), cols], 0.0)


def beam_polygons(
    centers: ArrayLike,
    headings: ArrayLike,
    radii: ArrayLike,
    readings: ArrayLike,
    half_angle: float,
    arc_points: int = _ARC_POINTS,
) -> NDArray[np.float64]:
    """Outlines of the sensor beams as annular wedges, from the body surface to the reading.

    Beam ``s`` of robot ``i`` spans the bearings ``SENSOR_BEARINGS_RAD[s] ± half_angle``
    around the heading, between the radii ``radii[i]`` (the surface) and
    ``radii[i] + readings[i, s]`` from the body centre (the beam apex).

    Parameters
    ----------
    centers : (N, 2) [units, world frame]
        Body centres.
    headings : (N,) [rad, world frame]
        Robot headings theta.
    radii : (N,) [units]
        Body radii.
    readings : (N, 16) [units]
        Sensor readings, from the surface.
    half_angle : float
        Drawn half-width of a beam [rad].
    arc_points : int, optional
        Vertices per arc.

    Returns
    -------
    (16 N, 2 arc_points, 2) float array
        Polygon vertices [units, world frame], robot-major: polygon ``16 i + s`` is
        beam ``s`` of robot ``i``; the inner arc first, then the outer arc reversed.
    """
    c = np.asarray(centers, dtype=float).reshape(-1, 2)
    n = c.shape[0]
    th = np.asarray(headings, dtype=float).reshape(n)
    r = np.broadcast_to(np.asarray(radii, dtype=float), (n,))
    reads = np.asarray(readings, dtype=float).reshape(n, N_SENSORS)
    spread = np.linspace(-half_angle, half_angle, arc_points)
    ang = th[:, None, None] + SENSOR_BEARINGS_RAD[None, :, None] + spread  # (N, 16, A)
    u = np.stack([np.cos(ang), np.sin(ang)], axis=-1)  # (N, 16, A, 2)
    inner = c[:, None, None, :] + r[:, None, None, None] * u
    outer = c[:, None, None, :] + (r[:, None] + reads)[:, :, None, None] * u[:, :, ::-1]
    return np.concatenate([inner, outer], axis=2).reshape(n * N_SENSORS, -1, 2)


def _clock_decimals(times: ArrayLike) -> int:
    """Fewest decimals (>= 1) that print consecutive frame times differently."""
    tt = np.asarray(times, dtype=float).ravel()
    for d in range(1, 7):
        labels = [f"{x:.{d}f}" for x in tt]
        if all(a != b for a, b in itertools.pairwise(labels)):
            return d
    return 6


def _unit(angle: NDArray[np.float64] | float) -> NDArray[np.float64]:
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def _set_arrow(arrow: FancyArrow, center: NDArray[np.float64], heading: float, r: float) -> None:
    """Point ``arrow`` from ``center`` along ``heading``, 1.8 r long."""
    u = _unit(heading)
    arrow.set_data(x=center[0], y=center[1], dx=1.8 * r * u[0], dy=1.8 * r * u[1])


def _new_arrow(ax: Axes, r: float, color: str, zorder: float) -> FancyArrow:
    arrow = FancyArrow(
        0.0, 0.0, 1.8 * r, 0.0,
        width=0.18 * r, head_width=0.7 * r, head_length=0.55 * r, length_includes_head=True,
        facecolor=color, edgecolor="white", linewidth=0.5, zorder=zorder,
    )  # fmt: skip
    ax.add_patch(arrow)
    return arrow


# --------------------------------------------------------------------------- one frame


@dataclass
class FrameArtists:
    """The artists of one frame; lists are in scenario order.

    ``background`` holds what :func:`~fuzzynav.plot.run.path_graph` drew and the
    frame keeps (arena, walls, static obstacles, moving-obstacle paths, targets).
    ``pedestrians`` are the pedestrians' disks, hidden while a pedestrian is absent.
    ``bodies`` are centred on the body centre, ``trails`` follow the axle centre
    (as the path graph's paths). ``beams`` holds one polygon per beam, ``16 N`` in
    all, robot-major (see :func:`beam_polygons`); ``None`` when beams are off.
    """

    ax: Axes
    background: PathGraphArtists
    bodies: list[Circle] = field(default_factory=list)
    headings: list[FancyArrow] = field(default_factory=list)
    labels: list[Text] = field(default_factory=list)
    trails: list[Line2D] = field(default_factory=list)
    obstacles: list[Circle] = field(default_factory=list)
    obstacle_headings: list[FancyArrow] = field(default_factory=list)
    obstacle_labels: list[Text] = field(default_factory=list)
    pedestrians: list[Circle] = field(default_factory=list)
    #: the moving polygons at the frame's row, and their names
    polygons: list[PolygonPatch] = field(default_factory=list)
    polygon_labels: list[Text] = field(default_factory=list)
    beams: PolyCollection | None = None
    clock: Text | None = None
    legend: Legend | None = None
    colorbar: Colorbar | None = None
    map: AxesImage | None = None

    @property
    def dynamic(self) -> list[Artist]:
        """The artists that change from frame to frame."""
        out: list[Artist] = [*self.trails, *self.bodies, *self.headings, *self.labels]
        out += [*self.obstacles, *self.obstacle_headings, *self.obstacle_labels]
        out += self.pedestrians
        out += [*self.polygons, *self.polygon_labels]
        if self.beams is not None:
            out.append(self.beams)
        if self.clock is not None:
            out.append(self.clock)
        return out


def frame_legend_handles(
    traj: Trajectory, *, beams: bool = True, ncol: int = 5, map_robot: str | None = None
) -> list[Line2D | Patch]:
    """Legend entries of a frame, ordered for a legend of ``ncol`` columns.

    The first row holds the branch colours (:data:`BRANCH_COLORS`); the rows below
    the robots' trails, the target, the obstacles (static disks, polygons, walls and
    moving obstacles, each only when the scenario has some), the beams without echo and,
    with ``map_robot`` (a robot's name), its map. The list is in matplotlib's
    column-major legend order, padded with blank entries.
    """
    branch: list[Line2D | Patch] = [
        Patch(facecolor=c, edgecolor="0.3", label=lab)
        for c, lab in zip(BRANCH_COLORS, BRANCH_LABELS, strict=True)
    ]
    other: list[Line2D | Patch] = [
        Line2D([], [], color=robot_color(i), lw=2.0, label=f"{name}: trail")
        for i, name in enumerate(traj.robot_names)
    ]
    other.append(
        Line2D([], [], ls="none", marker="X", ms=8, mfc="0.6", mec="black", mew=0.6,
               label="target")
    )  # fmt: skip
    sc = traj.scenario
    if sc.static_obstacles:
        other.append(Patch(facecolor=STATIC_FACE, edgecolor=STATIC_EDGE, label="static obstacle"))
    if sc.polygon_obstacles:
        other.append(Patch(facecolor=STATIC_FACE, edgecolor=STATIC_EDGE, label="polygon obstacle"))
    if sc.walls or sc.arena.walls:
        # the style path_graph (fuzzynav.plot.run) draws the scenario's walls in
        other.append(Line2D([], [], color="0.15", lw=2.5, label="wall"))
    if sc.moving_obstacles:
        other.append(Patch(**MOVING_END, label="moving obstacle"))
    if sc.moving_polygons:
        other.append(Patch(**MOVING_END, label="moving polygon"))
        other.append(Line2D([], [], color=MOVING_COLOR, ls="--", lw=1.0, label="… its path"))
    if sc.pedestrians:
        other.append(Patch(**PEDESTRIAN_END, label="pedestrian"))
    if beams:
        other.append(Patch(facecolor=NO_ECHO_RGBA[:3], alpha=0.25, label="beam: no echo"))
    if map_robot is not None:
        other.append(Patch(facecolor="0.5", alpha=MAP_ALPHA, label=f"{map_robot}'s map"))
    ncol = max(ncol, len(branch))
    rows = [branch, *(other[r : r + ncol] for r in range(0, len(other), ncol))]
    blank = Line2D([], [], ls="none", label=" ")
    grid = [row + [blank] * (ncol - len(row)) for row in rows]
    return [grid[r][c] for c in range(ncol) for r in range(len(grid))]


def _beam_norm(traj: Trajectory) -> Normalize:
    return Normalize(0.0, traj.config.sensors.range)


def beam_colorbar(
    traj: Trajectory, fig: Figure, ax: Axes | Sequence[Axes], **kwargs: object
) -> Colorbar:
    """Add the colour scale of the sensor beams (reading [units], 0 to the range) next to ``ax``.

    ``kwargs`` go to :meth:`matplotlib.figure.Figure.colorbar` (default ``shrink=0.6``).
    """
    sm = ScalarMappable(norm=_beam_norm(traj), cmap=BEAM_CMAP)
    opts: dict[str, object] = {"shrink": 0.6, "pad": 0.02, "aspect": 30} | kwargs
    cbar = fig.colorbar(sm, ax=ax, **opts)  # type: ignore[arg-type]
    cbar.set_label("sensor reading [units]")
    cbar.set_alpha(BEAM_ALPHA)
    return cbar


class MapError(ValueError):
    """A robot's map was asked for but the log has none (or no such robot)."""


def map_robot_index(traj: Trajectory, robot: str | int) -> int:
    """The index of ``robot`` (a name, or an index) whose map ``traj`` can draw.

    Raises
    ------
    MapError
        No such robot, or the log has no map snapshots (:data:`MAP_KEYS`), or they
        do not have the documented shapes; the message is one line.
    """
    names = traj.robot_names
    if isinstance(robot, str):
        if robot not in names:
            raise MapError(f"no robot {robot!r}; the robots are {', '.join(names)}")
        i = names.index(robot)
    else:
        i = int(robot)
        if not 0 <= i < len(names):
            raise MapError(f"no robot {robot}; there are {len(names)}")
    missing = [key for key in MAP_KEYS if key not in traj.snapshots]
    if missing:
        raise MapError(
            f"the log has no map: its controller {traj.controller!r} gave no "
            f"{'/'.join(missing)} snapshot"
        )
    n = len(names)
    (_, cells), (_, origin), (_, cell) = (traj.snapshots[key] for key in MAP_KEYS)
    if cells.ndim != 4 or origin.shape[1:] != (n, 2) or cell.shape[1:] != (n,):
        raise MapError(
            f"the map snapshots have shapes {cells.shape}, {origin.shape}, {cell.shape}; "
            f"expected (S, {n}, H, W), (S, {n}, 2), (S, {n})"
        )
    return i


class Animator:
    """The frame artists of one run, built once and moved by :meth:`update`.

    Parameters
    ----------
    traj : Trajectory
        The run to show.
    ax : matplotlib.axes.Axes, optional
        Where to draw; default: a new pyplot figure (7.6 x 8 in).
    trail : float, optional
        Length of the robots' trails [s of simulated time]; default: the whole path
        so far.
    beams : bool, optional
        Draw the 16 sensor beams of each robot.
    legend : bool, "axes" or "figure", optional
        Add a legend: ``"axes"`` below the axes, ``"figure"`` at the bottom of the
        figure (needs its constrained layout to make room); ``True`` is
        ``"figure"`` when the animator makes the figure, ``"axes"`` otherwise.
    colorbar : bool, optional
        Add the beams' colour scale (only with ``beams``).
    clock : bool, optional
        Show "t = 12.3 s" in the upper-left corner.
    clock_decimals : int, optional
        Decimals of the clock [s].
    title : str, optional
        Axes title; default: the scenario name.
    map_robot : str or int, optional
        Draw this robot's occupancy map under the scene (see the module docstring);
        raises :class:`MapError` when the log has none.

    Examples
    --------
    >>> anim = Animator(traj, ax)  # doctest: +SKIP
    >>> for t in frame_times(traj, fps=20, speed=2):  # doctest: +SKIP
    ...     pixels = anim.render(t)  # (H, W, 4) uint8, RGBA
    """

    def __init__(
        self,
        traj: Trajectory,
        ax: Axes | None = None,
        *,
        trail: float | None = None,
        beams: bool = True,
        legend: bool | Literal["axes", "figure"] = True,
        colorbar: bool = True,
        clock: bool = True,
        clock_decimals: int = 1,
        title: str | None = None,
        map_robot: str | int | None = None,
    ) -> None:
        self._map_robot = None if map_robot is None else map_robot_index(traj, map_robot)
        own_figure = ax is None
        if ax is None:
            import matplotlib.pyplot as plt

            ax = plt.figure(figsize=ANIMATION_FIGSIZE, layout="constrained").add_subplot()
        if legend is True:
            legend = "figure" if own_figure else "axes"
        if legend not in (False, "axes", "figure"):
            raise ValueError(f"legend must be True, False, 'axes' or 'figure', got {legend!r}")
        if trail is not None and not trail >= 0:
            raise ValueError(f"trail must be >= 0 seconds or None, got {trail}")
        self.traj = traj
        self.trail = trail
        self.clock_decimals = int(clock_decimals)
        self._t = np.asarray(traj.t, dtype=float)
        self._pose = np.asarray(traj.pose, dtype=float)
        self._readings = np.asarray(traj.readings, dtype=float)
        self._branch = np.asarray(traj.branch)
        self._obstacles = np.asarray(traj.obstacles, dtype=float)
        self._obstacle_heading = obstacle_headings(self._obstacles)
        self._pedestrians = np.asarray(traj.pedestrians, dtype=float)
        sc = traj.scenario
        n = self._pose.shape[1]
        self._radii = np.array([r.radius for r in sc.robots[:n]], dtype=float)
        self._axle = traj.config.robot.axle_offset
        beta = max(traj.config.sensors.beam_half_angle, MIN_BEAM_HALF_ANGLE)
        self._half_angle = float(np.radians(beta))
        self._range = float(traj.config.sensors.range)
        self._cmap = ScalarMappable(norm=_beam_norm(traj), cmap=BEAM_CMAP)
        self._background: object | None = None
        self._background_key: tuple[object, ...] | None = None
        self._redraw: list[Artist] = []
        self._layout_engine: LayoutEngine | None = None

        bg = path_graph(traj, ax, mark_every=None, legend=False, title=title)
        for a in (
            *bg.paths, *bg.start_disks, *bg.end_disks, *bg.headings, *bg.robot_labels,
            *bg.moving_start, *bg.moving_end, *bg.moving_labels, *bg.moving_end_labels,
            *bg.pedestrian_paths, *bg.pedestrian_end,
            *bg.moving_polygon_start, *bg.moving_polygon_end, *bg.moving_polygon_labels,
        ):  # fmt: skip
            a.remove()
        bg.moving_polygon_start, bg.moving_polygon_end, bg.moving_polygon_labels = [], [], []
        if bg.collisions is not None:
            bg.collisions.remove()
        bg.paths, bg.start_disks, bg.end_disks, bg.headings, bg.robot_labels = [], [], [], [], []
        bg.moving_start, bg.moving_end, bg.moving_labels, bg.moving_end_labels = [], [], [], []
        bg.pedestrian_paths, bg.pedestrian_end = [], []
        bg.collisions = None
        art = FrameArtists(ax=ax, background=bg)
        stroke = [withStroke(linewidth=2.5, foreground="white")]
        self._map_index = -2  # the snapshot shown (-1: none yet)
        self._map_affine = Affine2D()
        if self._map_robot is not None:
            art.map = self._new_map_image(ax)

        if beams:
            verts = np.zeros((n * N_SENSORS, 2 * _ARC_POINTS, 2))
            art.beams = PolyCollection(
                list(verts), facecolors="none", edgecolors="white", linewidths=0.3, zorder=3.4
            )
            ax.add_collection(art.beams, autolim=False)
        for mob in sc.moving_obstacles[: self._obstacles.shape[1]]:
            disk = Circle((0.0, 0.0), mob.radius, zorder=3.6, **MOVING_END)
            ax.add_patch(disk)
            art.obstacles.append(disk)
            art.obstacle_headings.append(_new_arrow(ax, mob.radius, MOVING_COLOR, 3.7))
            art.obstacle_labels.append(
                ax.text(0.0, 0.0, mob.name, ha="left", va="bottom", fontsize=8, color="0.1",
                        zorder=3.8, path_effects=stroke)
            )  # fmt: skip
        for ped in sc.pedestrians[: self._pedestrians.shape[1]]:
            disk = Circle((0.0, 0.0), ped.radius, zorder=3.65, **PEDESTRIAN_END)
            ax.add_patch(disk)
            art.pedestrians.append(disk)
        self._polygon_motion = None
        if sc.moving_polygons:
            from fuzzynav.polygon_motion import PolygonMotion

            self._polygon_motion = PolygonMotion.from_specs(
                sc.moving_polygons, traj.config.robot.v_max
            )
            for mp in sc.moving_polygons:
                patch = PolygonPatch(np.zeros((len(mp.vertices), 2)), closed=True, zorder=3.6,
                                     **MOVING_END)  # fmt: skip
                ax.add_patch(patch)
                art.polygons.append(patch)
                art.polygon_labels.append(
                    ax.text(0.0, 0.0, mp.name, ha="center", va="center", fontsize=8,
                            color="0.1", zorder=3.8, path_effects=stroke)
                )  # fmt: skip
        for i, spec in enumerate(sc.robots[:n]):
            color = robot_color(i)
            (line,) = ax.plot([], [], color=color, lw=1.5, alpha=0.9, zorder=4.0)
            art.trails.append(line)
            disk = Circle((0.0, 0.0), spec.radius, facecolor=BRANCH_COLORS[TO], edgecolor=color,
                          lw=2.0, zorder=5.5)  # fmt: skip
            ax.add_patch(disk)
            art.bodies.append(disk)
            art.headings.append(_new_arrow(ax, spec.radius, color, 5.7))
            art.labels.append(
                ax.text(0.0, 0.0, spec.name, ha="left", va="bottom", fontsize=10,
                        fontweight="bold", color=color, zorder=6.5, path_effects=stroke)
            )  # fmt: skip
        if clock:
            art.clock = ax.text(
                0.02, 0.98, "", transform=ax.transAxes, ha="left", va="top", fontsize=12,
                family="monospace", zorder=8,
                bbox={"boxstyle": "round,pad=0.3", "facecolor": "white", "edgecolor": "0.6",
                      "alpha": 0.9},
            )  # fmt: skip
        fig = ax.get_figure()
        assert isinstance(fig, Figure)
        map_name = None if self._map_robot is None else traj.robot_names[self._map_robot]
        handles = frame_legend_handles(traj, beams=beams, ncol=5, map_robot=map_name)
        style = {"ncol": 5, "fontsize": "small", "frameon": False, "columnspacing": 1.2}
        if legend == "axes":
            art.legend = ax.legend(
                handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.08), **style
            )
            art.legend.set_zorder(2.0)  # outside the axes: part of the cached background
        elif legend == "figure":
            art.legend = fig.legend(handles=handles, loc="outside lower center", **style)
        if colorbar and beams:
            art.colorbar = beam_colorbar(traj, fig, ax)
        for a in art.dynamic:
            a.set_in_layout(False)  # moving labels must not move the axes between frames
        self.artists = art
        self.time: float | None = None

    def _new_map_image(self, ax: Axes) -> AxesImage:
        """The map's image, in cell units moved by ``self._map_affine`` (set per frame),
        so that a new origin, cell size or drift changes no extent and no axes limit."""
        cells = self.traj.snapshots["map"].values
        h, w = cells.shape[2:]
        limits, aspect = (ax.get_xlim(), ax.get_ylim()), ax.get_aspect()
        auto = ax.get_autoscalex_on(), ax.get_autoscaley_on()
        image = ax.imshow(
            np.zeros((h, w)), cmap=MAP_CMAP, vmin=0, vmax=255, alpha=MAP_ALPHA,
            origin="lower", extent=(0.0, float(w), 0.0, float(h)), interpolation="nearest",
            zorder=MAP_ZORDER, transform=self._map_affine + ax.transData, visible=False,
        )  # fmt: skip
        image.set_in_layout(False)
        ax.set_xlim(*limits[0])
        ax.set_ylim(*limits[1])
        ax.set_aspect(aspect)
        ax.set_autoscalex_on(auto[0])
        ax.set_autoscaley_on(auto[1])
        return image

    def _update_map(self, k: int) -> None:
        """Show the robot's latest map snapshot at or before row ``k``."""
        image, i = self.artists.map, self._map_robot
        if image is None or i is None:
            return
        traj, when = self.traj, float(self._t[k])
        s = traj.snapshot_index("map", when)
        so, sc = traj.snapshot_index("map_origin", when), traj.snapshot_index("map_cell", when)
        if min(s, so, sc) < 0:
            image.set_visible(False)
            return
        if s != self._map_index:
            image.set_data(np.asarray(traj.snapshots["map"].values[s, i], dtype=float))
            self._map_index = s
        ox, oy = (float(v) for v in traj.snapshots["map_origin"].values[so, i])
        cell = float(traj.snapshots["map_cell"].values[sc, i])
        px, py, th = (float(v) for v in self._pose[k, i])
        qx, qy, tho = (float(v) for v in np.asarray(traj.odom[k, i], dtype=float))
        # cells -> odometry frame -> relative to the odometry pose -> the true pose
        self._map_affine.clear().scale(cell).translate(ox - qx, oy - qy).rotate(th - tho)
        self._map_affine.translate(px, py)
        image.set_visible(True)

    # ------------------------------------------------------------------ updating

    def row(self, t: float) -> int:
        """The log row shown at time ``t`` [s] (:func:`frame_row`)."""
        return frame_row(self._t, t, self.traj.dt)

    def update(self, t: float) -> FrameArtists:
        """Move every artist to the state at simulated time ``t`` [s]; draws nothing.

        Returns
        -------
        FrameArtists
            The (same) artists, now showing row :meth:`row` ``(t)``.
        """
        k = self.row(t)
        art = self.artists
        pose = self._pose[k]
        centers = pose[:, :2] + self._axle * _unit(pose[:, 2])
        k0 = 0 if self.trail is None else frame_row(self._t, t - self.trail, self.traj.dt)
        for i, disk in enumerate(art.bodies):
            r = self._radii[i]
            c = centers[i]
            disk.set_center((float(c[0]), float(c[1])))
            disk.set_facecolor(BRANCH_COLORS[int(self._branch[k, i])])
            _set_arrow(art.headings[i], c, float(pose[i, 2]), r)
            art.labels[i].set_position((c[0] + 0.8 * r + 0.6, c[1] + 0.8 * r + 0.6))
            art.trails[i].set_data(self._pose[k0 : k + 1, i, 0], self._pose[k0 : k + 1, i, 1])
        for j, disk in enumerate(art.obstacles):
            c = self._obstacles[k, j]
            r = float(disk.radius)
            disk.set_center((float(c[0]), float(c[1])))
            _set_arrow(art.obstacle_headings[j], c, float(self._obstacle_heading[k, j]), r)
            art.obstacle_labels[j].set_position((c[0] + 0.8 * r + 0.5, c[1] + 0.8 * r + 0.5))
        for j, disk in enumerate(art.pedestrians):  # hidden while absent (NaN)
            c = self._pedestrians[k, j]
            here = bool(np.isfinite(c).all())
            disk.set_visible(here)
            if here:
                disk.set_center((float(c[0]), float(c[1])))
        if self._polygon_motion is not None:
            shapes = self._polygon_motion.polygons(float(self._t[k]))
            for patch, label, verts in zip(art.polygons, art.polygon_labels, shapes, strict=True):
                patch.set_xy(verts)
                label.set_position(tuple(verts.mean(axis=0)))
        if art.beams is not None:
            reads = self._readings[k]
            verts = beam_polygons(centers, pose[:, 2], self._radii, reads, self._half_angle)
            art.beams.set_verts(verts)  # type: ignore[arg-type]  # (P, V, 2) arrays are fine
            colors = self._cmap.to_rgba(reads.ravel(), alpha=BEAM_ALPHA)
            colors[reads.ravel() >= self._range] = NO_ECHO_RGBA
            art.beams.set_facecolor(colors)  # type: ignore[arg-type]
        if art.clock is not None:
            art.clock.set_text(f"t = {t:.{self.clock_decimals}f} s")
        self._update_map(k)
        self.time = float(t)
        return art

    # ------------------------------------------------------------------ fast rendering

    @property
    def figure(self) -> Figure:
        """The figure the frame is drawn on."""
        fig = self.artists.ax.get_figure(root=True)
        assert isinstance(fig, Figure)
        return fig

    @property
    def canvas(self) -> FigureCanvasAgg:
        """The figure's Agg canvas (what :meth:`render` draws on)."""
        return self._canvas()

    def _canvas(self) -> FigureCanvasAgg:
        canvas = self.figure.canvas
        if not isinstance(canvas, FigureCanvasAgg):
            raise TypeError(
                "Animator.render needs an Agg canvas: FigureCanvasAgg(fig) or the Agg backend"
            )
        return canvas

    def _cache_background(self, canvas: FigureCanvasAgg, *, relayout: bool = True) -> None:
        """Draw the figure without the moving artists (and whatever lies above them).

        ``relayout=False`` (the map changed, not the canvas): keep the frozen layout
        and draw only once.
        """
        ax = self.artists.ax
        dynamic = self.artists.dynamic
        lowest = min((a.get_zorder() for a in dynamic), default=np.inf)
        dyn_ids = {id(a) for a in dynamic}
        above = [
            a
            for a in ax.get_children()
            if id(a) not in dyn_ids and a.get_visible() and a.get_zorder() >= lowest
            and a is not ax.patch
        ]  # fmt: skip
        # Within an axes, artists are drawn by zorder, ties in order of addition.
        order = {id(a): n for n, a in enumerate(ax.get_children())}
        self._redraw = sorted(
            [*dynamic, *above], key=lambda a: (a.get_zorder(), order.get(id(a), 1 << 30))
        )
        fig = canvas.figure
        # Lay the figure out once with everything visible, then freeze that layout, so
        # the background and the moving artists share one set of transforms.
        if relayout:
            if self._layout_engine is not None:
                fig.set_layout_engine(self._layout_engine)
            canvas.draw()
            engine = fig.get_layout_engine()
            if engine is not None and not isinstance(engine, PlaceHolderLayoutEngine):
                self._layout_engine = engine
                fig.set_layout_engine("none")
        hidden = [a for a in self._redraw if a.get_visible()]
        for a in hidden:
            a.set_visible(False)
        try:
            canvas.draw()
        finally:
            for a in hidden:
                a.set_visible(True)
        self._background = canvas.copy_from_bbox(fig.bbox)
        self._background_key = self._frame_key(canvas)

    def _frame_key(self, canvas: FigureCanvasAgg) -> tuple[object, ...]:
        """What the cached background depends on: the canvas size and, with a map, the
        snapshot shown and where (the map is part of the background, which is redrawn
        when either changes)."""
        key: tuple[object, ...] = (*canvas.get_width_height(), canvas.figure.dpi)
        image = self.artists.map
        if image is not None:
            place = np.round(self._map_affine.get_matrix(), 9).tobytes()
            key += (image.get_visible(), self._map_index, place)
        return key

    def render(self, t: float) -> NDArray[np.uint8]:
        """Update to time ``t`` [s] and draw the frame; the figure needs an Agg canvas.

        The first call lays the figure out and then freezes that layout (the figure's
        layout engine is set to ``"none"``; it is restored for a new layout if the
        canvas size changes), draws the figure once without the moving artists and
        caches the pixels; every call restores them and draws only the moving
        artists (and any static ones above them), which gives the same pixels as a
        full draw. A robot's map (``map_robot``) belongs to the background, which is
        drawn again whenever the map shown, or its placement, changes.

        Returns
        -------
        (H, W, 4) uint8 array
            The canvas' RGBA buffer (a view: copy it to keep it past the next call).
        """
        canvas = self._canvas()
        self.update(t)
        key, cached = self._frame_key(canvas), self._background_key
        if self._background is None or cached is None or key[:3] != cached[:3]:
            self._cache_background(canvas)
        elif key != cached:  # only the map changed
            self._cache_background(canvas, relayout=False)
        canvas.restore_region(self._background)
        renderer = canvas.get_renderer()
        for a in self._redraw:
            if a.get_visible():
                a.draw(renderer)
        return np.asarray(canvas.buffer_rgba())


def draw_frame(
    traj: Trajectory,
    t: float,
    ax: Axes | None = None,
    *,
    trail: float | None = None,
    beams: bool = True,
    legend: bool | Literal["axes", "figure"] = True,
    colorbar: bool = True,
    clock: bool = True,
    title: str | None = None,
    map_robot: str | int | None = None,
) -> FrameArtists:
    """Draw the world at simulated time ``t`` [s] (log row :func:`frame_row` ``(traj.t, t)``).

    Parameters
    ----------
    traj : Trajectory
        The run.
    t : float
        Simulated time [s].
    ax : matplotlib.axes.Axes, optional
        Where to draw; default: a new pyplot figure.
    trail, beams, legend, colorbar, clock, title, map_robot
        As for :class:`Animator`.

    Returns
    -------
    FrameArtists
        E.g. ``.bodies[i].center`` is robot ``i``'s body centre at that row and
        ``.beams`` holds its ``16 N`` beam wedges.
    """
    anim = Animator(
        traj, ax, trail=trail, beams=beams, legend=legend, colorbar=colorbar, clock=clock,
        title=title, map_robot=map_robot,
    )  # fmt: skip
    return anim.update(t)


# --------------------------------------------------------------------------- animation


def make_animator(
    traj: Trajectory,
    *,
    dpi: float = 100,
    figsize: tuple[float, float] = ANIMATION_FIGSIZE,
    trail: float | None = None,
    clock_decimals: int = 1,
    map_robot: str | int | None = None,
) -> Animator:
    """An :class:`Animator` on a new pyplot-free Agg figure whose pixel size is even.

    Parameters
    ----------
    traj : Trajectory
        The run.
    dpi : float, optional
        Pixels per inch.
    figsize : (float, float), optional
        Size [in]; rounded so that width and height in pixels are even (needed by
        yuv420p video).
    trail, clock_decimals, map_robot
        As for :class:`Animator`.
    """
    w, h = (2 * max(1, round(s * dpi / 2)) for s in figsize)
    fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return Animator(
        traj,
        fig.add_subplot(),
        trail=trail,
        clock_decimals=clock_decimals,
        legend="figure",
        map_robot=map_robot,
    )


ProgressCallback = Callable[[int, int], object]


def save_animation(
    traj: Trajectory,
    path: str | Path,
    *,
    fps: float = 20,
    speed: float = 1.0,
    dpi: float = 100,
    trail: float | None = None,
    progress: ProgressCallback | None = None,
    map_robot: str | int | None = None,
) -> int:
    """Write an animation of the run as GIF (Pillow) or MP4 (imageio-ffmpeg), by suffix.

    The frames are :func:`frame_times` ``(traj, fps, speed)``, rendered by
    :meth:`Animator.render` on a 7.6 x 8 in figure. The file is written under a
    temporary name in the same folder and renamed at the end, so ``path`` never
    holds a half-written file.

    Parameters
    ----------
    traj : Trajectory
        The run.
    path : str or Path
        Output file; its suffix (``.gif`` or ``.mp4``, any case) picks the format.
    fps : float, optional
        Frames per second of the video [1/s]. A GIF stores durations in 10 ms steps;
        they are rounded so that frame ``j`` starts at ``round(100 j / fps) * 10`` ms
        (exact when ``fps`` divides 100, e.g. 10, 20, 25, 50).
    speed : float, optional
        Simulated seconds per second of video.
    dpi : float, optional
        Pixels per inch; the default gives 760 x 800 pixels.
    trail : float, optional
        Length of the robots' trails [s]; default the whole path so far.
    progress : callable, optional
        ``progress(done, total)`` after each frame (``done`` = 1 .. ``total``).
    map_robot : str or int, optional
        Draw this robot's occupancy map under the scene (:class:`Animator`); raises
        :class:`MapError` before anything is rendered when the log has none.

    Returns
    -------
    int
        The number of frames written, ``len(frame_times(traj, fps, speed))``.

    Notes
    -----
    MP4: H.264 (libx264), pixel format yuv420p, ``fps`` frames per second; the clock
    shows enough decimals that consecutive frames always differ, so a GIF keeps
    every frame (Pillow merges identical consecutive frames).
    """
    path = Path(path)
    kind = path.suffix.lower()
    if kind not in (".gif", ".mp4"):
        raise ValueError(f"unsupported animation format {path.suffix!r}: use .gif or .mp4")
    times = frame_times(traj, fps, speed)
    anim = make_animator(
        traj, dpi=dpi, trail=trail, clock_decimals=_clock_decimals(times), map_robot=map_robot
    )
    total = len(times)

    def frames():
        for j, t in enumerate(times):
            yield anim.render(float(t))
            if progress is not None:
                progress(j + 1, total)

    if kind == ".gif":
        picks = np.unique(np.linspace(0, total - 1, min(total, 6)).round().astype(int))
        palette = _gif_palette([anim.render(float(times[k])).copy() for k in picks])
        durations = _gif_durations(total, fps)

    def write(tmp: Path) -> None:
        if kind == ".gif":
            _write_gif(tmp, frames(), durations, palette)
        else:
            _write_mp4(tmp, frames(), fps, anim)

    atomic_write(path, write)  # also gives the file ordinary permissions
    return total


def _gif_durations(total: int, fps: float) -> list[int]:
    """Frame durations [ms, multiples of 10] whose running sums stay on ``j * 1000 / fps``."""
    ends = np.round(np.arange(total + 1) * 100.0 / fps).astype(np.int64) * 10
    return np.maximum(np.diff(ends), 10).tolist()


_GIF_TRANSPARENT = 255  # palette index reserved for "unchanged since the previous frame"


def _gif_palette(samples: Sequence[NDArray[np.uint8]]) -> NDArray[np.uint8]:
    """One 256-colour palette for all frames: 255 colours, and the transparency slot.

    The colours come from a median cut of a few sample frames (RGBA, (H, W, 4)) and
    swatches of every colour a frame can show (branch fills, robot colours, beam
    colours), so that a colour absent from the samples still maps to itself.

    Returns
    -------
    (256, 3) uint8 array
        Entry 255 repeats entry 0; it is never chosen for a pixel.
    """
    from PIL import Image

    swatch_colors = [to_rgba(c) for c in BRANCH_COLORS]
    swatch_colors += [to_rgba(robot_color(i)) for i in range(8)]
    beam = ScalarMappable(norm=Normalize(0.0, 1.0), cmap=BEAM_CMAP)
    for x in np.linspace(0.0, 1.0, 16):  # beams over white, as drawn
        rgba = np.asarray(beam.to_rgba(x))
        swatch_colors.append((*(BEAM_ALPHA * rgba[:3] + (1 - BEAM_ALPHA)), 1.0))
    width = samples[0].shape[1]
    block = max(1, width // len(swatch_colors))
    strip = np.full((24, block * len(swatch_colors), 3), 255, dtype=np.uint8)
    for n, c in enumerate(swatch_colors):
        strip[:, n * block : (n + 1) * block] = np.round(255 * np.asarray(c[:3]))
    strip = np.pad(strip, ((0, 0), (0, max(0, width - strip.shape[1])), (0, 0)), mode="edge")
    stack = np.concatenate([np.asarray(f)[..., :3] for f in samples] + [strip[:, :width]])
    quant = Image.fromarray(np.ascontiguousarray(stack)).quantize(
        colors=255, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )
    pal = np.zeros((256, 3), dtype=np.uint8)
    got = np.asarray(quant.getpalette() or [], dtype=np.uint8).reshape(-1, 3)[:255]
    pal[: len(got)] = got
    pal[len(got) :] = got[0]
    return pal


def _write_gif(
    tmp: Path, frames: Iterator[NDArray[np.uint8]], durations: Sequence[int], palette: NDArray
) -> None:
    """Stream the frames into a looping GIF with one global palette.

    Every frame after the first stores only the bounding box of the pixels that
    changed, with the unchanged ones transparent (disposal 1: drawn over the
    previous frame), so the file stays small and memory use does not grow with the
    number of frames. A frame identical to the previous one is still written (as a
    transparent 1 x 1 patch), so the GIF has exactly one frame per frame time.
    """
    from PIL import GifImagePlugin, Image

    pal_img = Image.new("P", (1, 1))
    pal_img.putpalette(palette.ravel().tolist())
    flat_palette = palette.ravel().tolist()

    def as_gif_image(index: NDArray[np.uint8]) -> Image.Image:
        im = Image.fromarray(np.ascontiguousarray(index), mode="P")
        im.putpalette(flat_palette)
        return im

    previous: NDArray[np.uint8] | None = None
    with open(tmp, "wb") as fh:
        for j, rgba in enumerate(frames):
            rgb = Image.fromarray(np.ascontiguousarray(rgba[..., :3]))
            quant = rgb.quantize(palette=pal_img, dither=Image.Dither.NONE)
            index = np.array(quant, dtype=np.uint8)
            index[index == _GIF_TRANSPARENT] = 0  # same colour, see _gif_palette
            if previous is None:
                first = as_gif_image(index)
                header, _ = GifImagePlugin.getheader(first, info={"loop": 0})
                fh.writelines(header)
                data = GifImagePlugin.getdata(first, (0, 0), duration=durations[j], disposal=1)
            else:
                changed = index != previous
                if changed.any():
                    rows = np.flatnonzero(changed.any(axis=1))
                    cols = np.flatnonzero(changed.any(axis=0))
                    y0, y1, x0, x1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
                    patch = index[y0:y1, x0:x1].copy()
                    patch[~changed[y0:y1, x0:x1]] = _GIF_TRANSPARENT
                else:
                    y0 = x0 = 0
                    patch = np.full((1, 1), _GIF_TRANSPARENT, dtype=np.uint8)
                data = GifImagePlugin.getdata(
                    as_gif_image(patch), (int(x0), int(y0)), duration=durations[j], disposal=1,
                    transparency=_GIF_TRANSPARENT,
                )  # fmt: skip
            fh.writelines(data)
            previous = index
        fh.write(b";")  # GIF trailer


def _write_mp4(tmp: Path, frames: Iterator[NDArray[np.uint8]], fps: float, anim: Animator) -> None:
    from fuzzynav.extras import require

    imageio_ffmpeg = require("imageio_ffmpeg", "MP4 animations")  # the `mp4` extra

    w, h = anim.canvas.get_width_height()
    writer = imageio_ffmpeg.write_frames(
        str(tmp), (w, h), pix_fmt_in="rgba", pix_fmt_out="yuv420p", fps=fps, codec="libx264",
        macro_block_size=2, quality=None, ffmpeg_log_level="error",
        output_params=["-f", "mp4", "-preset", "veryfast", "-crf", "20", "-movflags", "+faststart"],
    )  # fmt: skip
    writer.send(None)
    try:
        for rgba in frames:
            writer.send(np.ascontiguousarray(rgba))
    finally:
        writer.close()


# --------------------------------------------------------------------------- snapshot grid


def _panel_letter(j: int) -> str:
    letters = string.ascii_lowercase
    return letters[j] if j < len(letters) else letters[j // 26 - 1] + letters[j % 26]


def frame_grid(
    traj: Trajectory,
    times: Sequence[float],
    *,
    ncols: int | None = None,
    trail: float | None = None,
    beams: bool = True,
    panel_size: float = 3.4,
) -> Figure:
    """Snapshots of the run at ``times``, like the paper's Fig. 11 a)–j).

    Each panel is :func:`draw_frame` at one time, titled "a) t = 5.0 s", ...; one
    legend and one colour scale of the beams serve all panels.

    Parameters
    ----------
    traj : Trajectory
        The run.
    times : sequence of float
        Simulated times [s], e.g. :func:`auto_times` ``(traj)``.
    ncols : int, optional
        Panels per row; default ``min(len(times), 5)``.
    trail : float, optional
        Trail length [s]; default the whole path so far.
    beams : bool, optional
        Draw the sensor beams.
    panel_size : float, optional
        Width of one panel [in].

    Returns
    -------
    matplotlib.figure.Figure
        A bare figure (no pyplot), with one axes per time (plus the colour bar's).
    """
    times = [float(x) for x in times]
    if not times:
        raise ValueError("times must not be empty")
    ncols = min(len(times), 5) if ncols is None else int(ncols)
    if ncols < 1:
        raise ValueError(f"ncols must be >= 1, got {ncols}")
    nrows = math.ceil(len(times) / ncols)
    fig = Figure(
        figsize=(panel_size * ncols + 0.9, (panel_size + 0.15) * nrows + 1.0), layout="constrained"
    )
    axes = list(fig.subplots(nrows, ncols, squeeze=False).ravel())
    decimals = _clock_decimals(times)
    for j, (ax, t) in enumerate(zip(axes, times, strict=False)):
        art = draw_frame(
            traj, t, ax, trail=trail, beams=beams, legend=False, colorbar=False, clock=False,
            title=f"{_panel_letter(j)}) t = {t:.{decimals}f} s",
        )  # fmt: skip
        ax.title.set_fontsize(10)
        for text in (*art.background.static_labels, *art.background.target_labels):
            text.set_fontsize(7)
        for text in (*art.labels, *art.obstacle_labels):
            text.set_fontsize(7)
        ax.tick_params(labelsize=7)
        ax.xaxis.label.set_visible(j + ncols >= len(times))  # no panel below
        ax.yaxis.label.set_visible(j % ncols == 0)
    for ax in axes[len(times) :]:
        ax.remove()
    used = axes[: len(times)]
    if beams:
        beam_colorbar(traj, fig, used, shrink=0.5)
    ncol = max(5, math.ceil((traj.n_robots + 5) / 2))
    fig.legend(
        handles=frame_legend_handles(traj, beams=beams, ncol=ncol), loc="outside lower center",
        ncol=ncol, fontsize="small", frameon=False,
    )  # fmt: skip
    title = traj.scenario.name + (" (reconstructed layout)" if traj.scenario.reconstructed else "")
    fig.suptitle(f"{title}: snapshots", fontsize="medium")
    return fig
