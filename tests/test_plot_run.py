"""Tests of the run figures (fuzzynav.plot.run) on a hand-built synthetic trajectory."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.figure import Figure

from fuzzynav.config import Config
from fuzzynav.plot.run import (
    SENSOR_BEARINGS_DEG,
    branch_intervals,
    mark_indices,
    path_graph,
    run_figures,
    wheel_speeds,
)
from fuzzynav.scenario import Scenario
from fuzzynav.trajectory import ARRIVED, OA, OA_SPECIAL, TO, Event, Trajectory

DT = 0.1
T_END = 3.5  # s: 36 rows, whole seconds 0, 1, 2, 3


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def make_traj(*, events: tuple[Event, ...] | None = None, sensor_range: float = 30.0) -> Trajectory:
    """Two robots on straight lines, one static and two moving obstacles."""
    scenario = Scenario(
        name="synthetic",
        robots=[
            {"name": "R1", "start": (10, 10), "target": (45, 45)},
            {"name": "R2", "start": (60, 20), "target": (20, 20)},
        ],
        static_obstacles=[{"name": "O1", "center": (50, 60), "radius": 5}],
        moving_obstacles=[
            {
                "name": "M1",
                "radius": 3,
                "vertices": [(20, 70), (80, 70), (50, 90)],
                "speeds": [1.0],
            },
            {"name": "M2", "radius": 4, "vertices": [(80, 10), (80, 50)], "speeds": [0.5]},
        ],
    )
    config = Config(dt=DT, sensors={"range": sensor_range})
    t = np.arange(round(T_END / DT) + 1) * DT
    T, N, M = t.size, 2, 2
    pose = np.zeros((T, N, 3))
    pose[:, 0, 0] = 10 + 2.0 * t  # R1 along the diagonal, 2 units/s per axis
    pose[:, 0, 1] = 10 + 2.0 * t
    pose[:, 0, 2] = np.pi / 4
    pose[:, 1, 0] = 60 - 3.0 * t  # R2 to the left
    pose[:, 1, 1] = 20.0
    pose[:, 1, 2] = np.pi
    wheels = np.zeros((T, N, 2))
    wheels[:, 0] = [2.8, 2.8]
    wheels[:, 1, 0] = np.linspace(3.0, -4.0, T)
    wheels[:, 1, 1] = np.linspace(-1.0, 4.0, T)
    wheels[-1] = 0.0
    branch = np.full((T, N), TO, dtype=np.int8)
    branch[10:20, 0] = OA  # R1: OA over rows 10..19 -> [1.0, 2.0)
    branch[5:8, 1] = OA  # R2: OA, then OA+special, then OA again, and OA in the last row
    branch[8:12, 1] = OA_SPECIAL
    branch[12:14, 1] = OA
    branch[20:25, 1] = OA_SPECIAL
    branch[-1, 1] = OA
    branch[-1, 0] = ARRIVED
    obstacles = np.zeros((T, M, 2))
    obstacles[:, 0, 0] = 20 + 4.0 * t
    obstacles[:, 0, 1] = 70.0
    obstacles[:, 1, 0] = 80.0
    obstacles[:, 1, 1] = 10 + 2.0 * t
    readings = np.full((T, N, 16), sensor_range)
    readings[-1, 0, [0, 3, 8]] = [5.0, 12.0, 20.0]  # three echoes for R1 at the end
    nan = np.full((T, N), np.nan)
    if events is None:
        events = (Event(time=3.5, robot="R1", kind="arrived"),)
    return Trajectory(
        scenario=scenario,
        config=config,
        seed=0,
        robot_names=("R1", "R2"),
        obstacle_names=("M1", "M2"),
        t=t,
        pose=pose,
        odom=pose + np.array([0.5, -0.5, 0.01]),  # drifted estimate: the plots show the true pose
        wheels=wheels,
        command=wheels / config.robot.v_max,
        readings=readings,
        R=np.full((T, N), np.inf),
        Phi=nan,
        phi=nan,
        Psi=nan,
        D=nan,
        branch=branch,
        special=np.zeros((T, N), dtype=np.int8),
        obstacles=obstacles,
        clearance=np.full((T, N), 10.0),
        events=events,
    )


def _span_extents(coll) -> list[tuple[float, float]]:
    """(x0, x1) of each polygon in a shaded-span collection."""
    out = []
    for path in coll.get_paths():
        xs = path.vertices[:, 0]
        out.append((float(xs.min()), float(xs.max())))
    return out


def assert_spans(got, expected) -> None:
    """Two lists of (t0, t1) intervals are equal to rounding error."""
    assert len(got) == len(expected), (got, expected)
    np.testing.assert_allclose(np.reshape(got, (-1, 2)), np.reshape(expected, (-1, 2)), atol=1e-12)


# --------------------------------------------------------------------------- pure helpers


def test_branch_intervals_one_run():
    t = np.arange(36) * DT
    b = np.zeros(36, dtype=np.int8)
    b[10:20] = OA
    assert_spans(branch_intervals(b, t, {OA}), [(1.0, 2.0)])
    assert branch_intervals(b, t, {OA_SPECIAL}) == []


def test_branch_intervals_edges_and_merging():
    t = np.arange(8) * 0.5
    b = np.array([OA, OA, TO, OA_SPECIAL, OA, TO, TO, OA])
    # First row included from t[0]; the last row covers [t[-1], t[-1] + dt).
    assert_spans(branch_intervals(b, t, [OA]), [(0.0, 1.0), (2.0, 2.5), (3.5, 4.0)])
    # OA followed by OA+special merges when both codes are asked for.
    assert_spans(branch_intervals(b, t, {OA, OA_SPECIAL}), [(0.0, 1.0), (1.5, 2.5), (3.5, 4.0)])
    assert_spans(branch_intervals(b, t, [OA], dt=0.1), [(0.0, 1.0), (2.0, 2.5), (3.5, 3.6)])
    assert_spans(branch_intervals(np.full(8, OA), t, [OA]), [(0.0, 4.0)])
    assert branch_intervals([], [], [OA]) == []
    with pytest.raises(ValueError, match="same length"):
        branch_intervals(b[:-1], t, [OA])


def test_mark_indices():
    t = np.arange(36) * DT
    idx = mark_indices(t, 1.0)
    assert idx.tolist() == [0, 10, 20, 30]
    assert t[idx] == pytest.approx([0.0, 1.0, 2.0, 3.0])
    assert mark_indices(t, 0.5).tolist() == [0, 5, 10, 15, 20, 25, 30, 35]
    # Not a multiple of dt: nearest rows.
    assert mark_indices(np.arange(11) * 0.3, 1.0).tolist() == [0, 3, 7, 10]
    with pytest.raises(ValueError):
        mark_indices(t, 0.0)


# --------------------------------------------------------------------------- path graph


def test_path_lines_equal_pose():
    traj = make_traj()
    art = path_graph(traj)
    assert len(art.paths) == 2
    for i, line in enumerate(art.paths):
        np.testing.assert_array_equal(line.get_xdata(), traj.pose[:, i, 0])
        np.testing.assert_array_equal(line.get_ydata(), traj.pose[:, i, 1])
    assert art.paths[0].get_color() != art.paths[1].get_color()
    assert art.ax.get_aspect() == 1.0
    assert "units" in art.ax.get_xlabel() and "units" in art.ax.get_ylabel()


def test_markers_once_a_second():
    traj = make_traj()
    art = path_graph(traj)
    whole_seconds = int(np.floor(traj.t[-1]))
    for i, marks in enumerate(art.markers):
        assert len(marks.get_xdata()) == whole_seconds + 1
        np.testing.assert_allclose(marks.get_xdata(), traj.pose[[0, 10, 20, 30], i, 0])
        np.testing.assert_allclose(marks.get_ydata(), traj.pose[[0, 10, 20, 30], i, 1])
    assert len(path_graph(traj, mark_every=0.5).markers[0].get_xdata()) == 8
    assert path_graph(traj, mark_every=None).markers == []


def test_robots_targets_and_labels():
    traj = make_traj()
    art = path_graph(traj)
    for i, spec in enumerate(traj.scenario.robots):
        assert art.start_disks[i].center == pytest.approx(traj.pose[0, i, :2])
        assert art.end_disks[i].center == pytest.approx(traj.pose[-1, i, :2])
        assert art.end_disks[i].radius == spec.radius
        np.testing.assert_allclose(
            np.c_[art.targets[i].get_xdata(), art.targets[i].get_ydata()], [spec.target]
        )
    assert [x.get_text() for x in art.robot_labels] == ["R1", "R2"]
    assert [x.get_text() for x in art.target_labels] == ["T1", "T2"]
    # The heading arrow of R1 points along +45 deg: its tip is up and right of the centre.
    tip = art.headings[0].get_xy().max(axis=0)
    assert np.all(tip > traj.pose[-1, 0, :2] + 0.5 * 4)


def test_obstacles_drawn():
    traj = make_traj()
    art = path_graph(traj)
    (disk,) = art.static_disks
    assert disk.center == (50, 60) and disk.radius == 5
    assert [x.get_text() for x in art.static_labels] == ["O1"]
    # Three vertices: closed polygon (4 points); two vertices: back and forth (2 points).
    m1, m2 = art.moving_paths
    np.testing.assert_array_equal(m1.get_xdata(), [20, 80, 50, 20])
    np.testing.assert_array_equal(m1.get_ydata(), [70, 70, 90, 70])
    assert len(m2.get_xdata()) == 2
    assert m1.get_linestyle() == "--"
    for j in range(2):
        assert art.moving_start[j].center == pytest.approx(traj.obstacles[0, j])
        assert art.moving_end[j].center == pytest.approx(traj.obstacles[-1, j])
    assert [x.get_text() for x in art.moving_labels] == ["M1", "M2"]
    assert [x.get_text() for x in art.moving_end_labels] == ["M1", "M2"]
    # Everything is inside the view: arena and the robot's start disk at (10, 10) - 4.
    x0, x1 = art.ax.get_xlim()
    y0, y1 = art.ax.get_ylim()
    assert x0 < 0 and y0 < 0 and x1 > 100 and y1 > 100


def test_collision_star():
    assert path_graph(make_traj()).collisions is None
    hit = Event(time=2.0, robot="R2", kind="collision", other="O1", other_kind="static")
    art = path_graph(make_traj(events=(hit,)))
    assert art.collisions is not None
    assert art.collisions.get_marker() == "*"
    np.testing.assert_allclose(
        np.c_[art.collisions.get_xdata(), art.collisions.get_ydata()], [[60 - 3.0 * 2.0, 20.0]]
    )


def test_sensor_beams():
    traj = make_traj()
    assert path_graph(traj).sensors == []
    art = path_graph(traj, show_sensors=True)
    segs = art.sensors[0].get_segments()
    assert len(segs) == 3 and len(art.sensors[1].get_segments()) == 0
    # s0 looks along the heading (+45 deg); the beam runs from the surface to 5 units out.
    centre, u = traj.pose[-1, 0, :2], np.array([1.0, 1.0]) / np.sqrt(2)
    np.testing.assert_allclose(segs[0], [centre + 4 * u, centre + 9 * u])


def test_the_plot_uses_the_one_table_of_sensor_bearings():
    import fuzzynav.plot.run as plot_run
    import fuzzynav.sensors as sensors

    # One source of truth (SPEC §3: s15 at -180 deg), shared with the sensor model.
    assert plot_run.SENSOR_BEARINGS_DEG is sensors.SENSOR_BEARINGS_DEG is SENSOR_BEARINGS_DEG
    assert SENSOR_BEARINGS_DEG[[1, 2, 15]].tolist() == [22.5, -22.5, -180.0]


def test_the_plot_code_does_not_import_numba():
    import subprocess
    import sys

    code = "import sys, fuzzynav.plot.run, fuzzynav.runlog; print('numba' in sys.modules)"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert res.stdout.strip() == "False"


# --------------------------------------------------------------------------- wheel speeds


def test_wheel_lines_and_limits():
    traj = make_traj()
    art = wheel_speeds(traj)
    assert len(art.panels) == 2
    for i, p in enumerate(art.panels):
        np.testing.assert_array_equal(p.left.get_xdata(), traj.t)
        np.testing.assert_array_equal(p.left.get_ydata(), traj.wheels[:, i, 0])
        np.testing.assert_array_equal(p.right.get_ydata(), traj.wheels[:, i, 1])
        assert p.left.get_drawstyle() == "steps-post"
        lo, hi = p.ax.get_ylim()
        v_max = traj.config.robot.v_max
        assert -1.3 * v_max < lo < -v_max and v_max < hi < 1.3 * v_max
    assert art.panels[0].ax.get_shared_x_axes().joined(art.panels[0].ax, art.panels[1].ax)
    assert art.panels[-1].ax.get_xlabel() == "time [s]"
    labels = [x.get_text() for x in art.legend.get_texts()]
    assert any("v_L" in s for s in labels) and any("special" in s for s in labels)


def test_wheel_spans_match_branch_intervals():
    traj = make_traj()
    art = wheel_speeds(traj)
    r1, r2 = art.panels
    # R1: OA on rows 10..19 -> exactly one span [1.0, 2.0); no special situation.
    assert_spans(_span_extents(r1.oa), [(1.0, 2.0)])
    assert _span_extents(r1.special) == []
    # R2: the spans are branch_intervals, OA and OA+special shaded differently.
    assert_spans(_span_extents(r2.oa), branch_intervals(traj.branch[:, 1], traj.t, {OA}, DT))
    assert_spans(_span_extents(r2.oa), [(0.5, 0.8), (1.2, 1.4), (3.5, 3.6)])
    assert_spans(_span_extents(r2.special), [(0.8, 1.2), (2.0, 2.5)])
    assert not np.allclose(r2.oa.get_facecolor(), r2.special.get_facecolor())
    # Spans cover the full panel height (y in axes coordinates).
    ys = r2.oa.get_paths()[0].vertices[:, 1]
    assert ys.min() == 0.0 and ys.max() == 1.0
    # The arrival of R1 is marked.
    assert len(r1.events) == 1 and r1.events[0].get_xdata()[0] == pytest.approx(3.5)


def test_wheel_speeds_on_given_axes():
    traj = make_traj()
    fig = Figure()
    axes = fig.subplots(2, 1)
    art = wheel_speeds(traj, list(axes), legend=False)
    assert [p.ax for p in art.panels] == list(axes) and art.legend is None
    with pytest.raises(ValueError, match="one axes per robot"):
        wheel_speeds(traj, [axes[0]])


# --------------------------------------------------------------------------- figures


def test_run_figures_without_pyplot_and_save(tmp_path: Path):
    traj = make_traj(
        events=(Event(time=2.0, robot="R2", kind="collision", other="O1", other_kind="static"),)
    )
    figs = run_figures(traj)
    assert set(figs) == {"paths", "wheels"}
    assert all(isinstance(f, Figure) for f in figs.values())
    assert plt.get_fignums() == []  # no pyplot state
    assert tuple(figs["paths"].get_size_inches()) == pytest.approx((7.0, 7.0))
    assert figs["wheels"].get_size_inches()[1] >= 2.2 * traj.n_robots
    assert len(figs["wheels"].axes) == traj.n_robots
    for name, fig in figs.items():
        out = tmp_path / f"{name}.png"
        fig.savefig(out, dpi=60)
        data = out.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5_000


def test_default_axes_use_pyplot_and_close():
    traj = make_traj()
    path_graph(traj)
    wheel_speeds(traj)
    assert len(plt.get_fignums()) == 2
    plt.close("all")
    assert plt.get_fignums() == []


# --------------------------------------------------------------------------- large runs


def make_crowd(n: int, k_static: int, collided: tuple[int, ...] = ()) -> Trajectory:
    """``n`` robots on parallel straight lines, ``k_static`` small posts; 6 rows."""
    side = max(int(np.ceil(np.sqrt(k_static))), 1)
    scenario = Scenario(
        name="crowd",
        arena={"width": 20.0 * n + 20, "height": 400.0},
        robots=[
            {"name": f"R{i + 1}", "start": (10 + 20 * i, 10), "target": (10 + 20 * i, 300)}
            for i in range(n)
        ],
        static_obstacles=[
            {"name": f"P{j}", "center": (15 + 20 * (j % side), 350 + 4 * (j // side)), "radius": 1}
            for j in range(k_static)
        ],
    )
    config = Config(dt=DT)
    t = np.arange(6) * DT
    pose = np.zeros((t.size, n, 3))
    pose[:, :, 0] = 10 + 20 * np.arange(n)
    pose[:, :, 1] = 10 + 5 * t[:, None] + np.arange(n)[None, :] * 0.01
    pose[:, :, 2] = np.pi / 2
    nan = np.full((t.size, n), np.nan)
    events = [
        Event(time=0.3, robot=f"R{i + 1}", kind="collision", other_kind="wall") for i in collided
    ]
    events += [Event(time=0.5, robot=f"R{i + 1}", kind="arrived") for i in range(0, n, 2)]
    return Trajectory(
        scenario=scenario,
        config=config,
        seed=0,
        robot_names=tuple(r.name for r in scenario.robots),
        obstacle_names=(),
        t=t,
        pose=pose,
        odom=pose,
        wheels=np.ones((t.size, n, 2)),
        command=np.ones((t.size, n, 2)) / config.robot.v_max,
        readings=np.full((t.size, n, 16), 30.0),
        R=np.full((t.size, n), np.inf),
        Phi=nan,
        phi=nan,
        Psi=nan,
        D=nan,
        branch=np.full((t.size, n), TO, dtype=np.int8),
        special=np.zeros((t.size, n), dtype=np.int8),
        obstacles=np.zeros((t.size, 0, 2)),
        clearance=np.full((t.size, n), 5.0),
        events=tuple(events),
    )


def test_a_large_run_is_drawn_as_a_summary_with_every_path():
    from fuzzynav.plot.run import MAX_DETAILED_ROBOTS

    n = MAX_DETAILED_ROBOTS + 1
    traj = make_crowd(n, 3)
    art = path_graph(traj)
    assert art.paths == [] and art.robot_labels == [] and art.target_labels == []
    assert art.headings == [] and art.start_disks == []
    segs = art.path_collection.get_segments()
    assert len(segs) == n
    for i, seg in enumerate(segs):
        np.testing.assert_array_equal(seg, traj.pose[:, i, :2])
    np.testing.assert_array_equal(art.end_points.get_offsets(), traj.pose[-1, :, :2])
    targets = np.array([r.target for r in traj.scenario.robots])
    np.testing.assert_array_equal(art.target_points.get_offsets(), targets)
    # Every path and target is inside the axes limits.
    (x0, x1), (y0, y1) = art.ax.get_xlim(), art.ax.get_ylim()
    pts = np.vstack([traj.pose[:, :, :2].reshape(-1, 2), targets])
    assert np.all((pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0) & (pts[:, 1] < y1))
    # One robot fewer: every robot drawn in full again.
    small = path_graph(make_crowd(MAX_DETAILED_ROBOTS, 3))
    assert len(small.paths) == len(small.robot_labels) == MAX_DETAILED_ROBOTS
    assert small.path_collection is None


def test_many_obstacles_are_drawn_but_not_named():
    from fuzzynav.plot.run import MAX_OBSTACLE_LABELS

    few = path_graph(make_crowd(2, MAX_OBSTACLE_LABELS))
    assert [x.get_text() for x in few.static_labels] == [
        f"P{j}" for j in range(MAX_OBSTACLE_LABELS)
    ]
    many = path_graph(make_crowd(2, MAX_OBSTACLE_LABELS + 1))
    assert len(many.static_disks) == MAX_OBSTACLE_LABELS + 1
    assert many.static_labels == []


def test_wheel_figure_of_a_large_run_shows_the_collided_robots_first():
    from fuzzynav.plot.run import MAX_WHEEL_PANELS, figure_builders, wheel_panel_robots

    n = 3 * MAX_WHEEL_PANELS
    collided = (5, 30, 17)
    traj = make_crowd(n, 0, collided=collided)
    chosen, notice = wheel_panel_robots(traj)
    # Oracle: the collided, then the robots that did not arrive (odd indices), in order.
    not_arrived = [i for i in range(n) if i % 2 and i not in collided]
    expected = sorted([*sorted(collided), *not_arrived][:MAX_WHEEL_PANELS])
    assert chosen == expected
    assert f"{MAX_WHEEL_PANELS} of {n}" in notice
    fig, fig_notice = figure_builders(traj)["wheels"]()
    panels = [ax for ax in fig.axes if ax.get_title(loc="left")]
    assert [ax.get_title(loc="left") for ax in panels] == [traj.robot_names[i] for i in chosen]
    assert fig_notice == notice
    assert wheel_panel_robots(make_crowd(MAX_WHEEL_PANELS, 0)) == (
        list(range(MAX_WHEEL_PANELS)),
        "",
    )
