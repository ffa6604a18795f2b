"""Tests of the replay figures and animations (fuzzynav.plot.animate) on a short real run."""

from __future__ import annotations

import dataclasses
import io
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.colors import to_rgb, to_rgba
from PIL import Image, ImageSequence

from fuzzynav.plot.animate import (
    _ARC_POINTS,
    BRANCH_COLORS,
    NO_ECHO_RGBA,
    _gif_durations,
    auto_times,
    draw_frame,
    frame_grid,
    frame_row,
    frame_times,
    make_animator,
    oa_entries,
    obstacle_headings,
    save_animation,
)
from fuzzynav.scenario import Scenario
from fuzzynav.sensors import N_SENSORS, SENSOR_BEARINGS_RAD
from fuzzynav.simulate import run
from fuzzynav.trajectory import ARRIVED, OA, OA_SPECIAL, TO, Trajectory

DPI = 40  # small frames keep the animation tests fast
FPS, SPEED = 10, 2.0  # 0.2 s of simulated time per frame = 2 ticks of 0.1 s


def crossing_scenario(time_limit: float = 30.0) -> Scenario:
    """Two robots whose straight paths cross at (25, 25), and one obstacle moving to and fro."""
    return Scenario(
        name="crossing",
        time_limit=time_limit,
        arena={"width": 60, "height": 80},
        robots=[
            {"name": "R1", "start": (0, 0), "target": (50, 50)},
            {"name": "R2", "start": (50, 0), "target": (0, 50)},
        ],
        moving_obstacles=[
            {"name": "M1", "radius": 3, "vertices": [(10, 75), (60, 75)], "speeds": [0.5]}
        ],
    )


@pytest.fixture(scope="module")
def traj() -> Trajectory:
    tr = run(crossing_scenario())
    # What the tests below rely on: both arrive, and both had to avoid each other.
    assert tr.branch[-1].tolist() == [ARRIVED, ARRIVED]
    assert np.isin(tr.branch, (OA, OA_SPECIAL)).any(axis=0).all()
    return tr


@pytest.fixture(scope="module")
def gif(traj, tmp_path_factory) -> tuple[Path, int, list[tuple[int, int]]]:
    path = tmp_path_factory.mktemp("anim") / "crossing.gif"
    calls: list[tuple[int, int]] = []
    n = save_animation(
        traj, path, fps=FPS, speed=SPEED, dpi=DPI, progress=lambda d, t: calls.append((d, t))
    )
    return path, n, calls


def gif_frames(path: Path) -> list[np.ndarray]:
    with Image.open(path) as im:
        return [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(im)]


def head(traj: Trajectory, rows: int) -> Trajectory:
    """The first ``rows`` rows of a run, as a Trajectory of its own."""
    per_tick = [f.name for f in dataclasses.fields(Trajectory)]
    cut = {
        name: getattr(traj, name)[:rows]
        for name in per_tick
        if isinstance(getattr(traj, name), np.ndarray)
    }
    return dataclasses.replace(traj, **cut, events=())


def expected_frames(n_rows: int, ticks_per_frame: int) -> int:
    """Frames every ``ticks_per_frame`` rows from row 0, plus the last row if off that grid."""
    last = n_rows - 1
    return last // ticks_per_frame + 1 + (last % ticks_per_frame != 0)


# --------------------------------------------------------------------------- frame times


def test_frame_times_formula_on_a_known_log():
    log = SimpleNamespace(t=np.arange(592) * 0.1, dt=0.1)  # 59.1 s, like paper-dynamic
    times = frame_times(log, fps=20, speed=2.0)
    assert len(times) == 592
    np.testing.assert_allclose(times, log.t, atol=1e-9)
    assert times[-1] == log.t[-1]
    # 0.25 s per frame: 0, 0.25, ..., 59.0 (237 frames), then the end 59.1
    times = frame_times(log, fps=4, speed=1.0)
    assert len(times) == 238
    assert times[-2] == pytest.approx(59.0) and times[-1] == log.t[-1]
    np.testing.assert_allclose(np.diff(times[:-1]), 0.25)
    with pytest.raises(ValueError, match="fps"):
        frame_times(log, fps=0, speed=1.0)
    with pytest.raises(ValueError, match="speed"):
        frame_times(log, fps=10, speed=-1.0)


@pytest.mark.parametrize(("fps", "speed", "ticks"), [(10, 2.0, 2), (20, 2.0, 1), (10, 3.0, 3)])
def test_frame_times_match_fps_and_speed(traj, fps, speed, ticks):
    times = frame_times(traj, fps, speed)
    n_rows = len(traj.t)
    assert len(times) == expected_frames(n_rows, ticks)
    assert times[0] == traj.t[0] and times[-1] == traj.t[-1]
    rows = [frame_row(traj.t, t) for t in times]
    assert rows[:-1] == list(range(0, n_rows - 1, ticks))[: len(rows) - 1]
    assert rows[-1] == n_rows - 1


def test_frame_row_is_the_last_row_at_or_before_t():
    t = np.arange(5) * 0.1
    assert [frame_row(t, x) for x in (-1.0, 0.0, 0.05, 0.1, 3 * 0.1, 0.399, 0.4, 9.0)] == [
        0, 0, 0, 1, 3, 3, 4, 4,
    ]  # fmt: skip


# --------------------------------------------------------------------------- GIF and MP4


def test_gif_has_one_frame_per_frame_time(traj, gif):
    path, n, calls = gif
    expected = expected_frames(len(traj.t), 2)
    assert n == len(frame_times(traj, FPS, SPEED)) == expected
    with Image.open(path) as im:
        assert im.format == "GIF"
        assert im.n_frames == n
        assert im.info.get("loop") == 0
        durations = [f.info["duration"] for f in ImageSequence.Iterator(im)]
    assert durations == [1000 / FPS] * n
    assert calls == [(j, n) for j in range(1, n + 1)]
    assert not [p for p in path.parent.iterdir() if p != path]  # no temporary file left


def test_gif_durations_keep_time_for_any_fps():
    for fps in (10, 20, 25, 30, 24, 7):
        d = np.array(_gif_durations(100, fps))
        assert np.all(d % 10 == 0) and np.all(d > 0)
        assert np.all(np.abs(np.cumsum(d) - np.arange(1, 101) * 1000 / fps) <= 5)


def test_gif_keeps_frames_that_show_the_same_row(traj, tmp_path):
    short = head(traj, 11)  # 1 s
    path = tmp_path / "slow.gif"
    n = save_animation(short, path, fps=20, speed=0.25, dpi=DPI)  # 80 frames per second of log
    assert n == len(frame_times(short, 20, 0.25)) == 81
    with Image.open(path) as im:
        assert im.n_frames == 81


def test_mp4_writes_and_reads_back(traj, tmp_path):
    imageio = pytest.importorskip("imageio.v2")
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    path = tmp_path / "crossing.mp4"
    n = save_animation(traj, path, fps=FPS, speed=SPEED, dpi=41)  # 311.6 x 328 px -> even
    assert n == len(frame_times(traj, FPS, SPEED))
    reader = imageio.get_reader(path, format="FFMPEG")
    try:  # closed before the end of the stream: imageio-ffmpeg leaks its pipes at EOF
        meta = reader.get_meta_data()
        first = np.asarray(reader.get_data(0))
    finally:
        reader.close()
    n_read, _ = imageio_ffmpeg.count_frames_and_secs(path)
    h, w = first.shape[:2]
    raw = subprocess.run(
        [imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(path), "-f", "rawvideo",
         "-pix_fmt", "rgb24", "-"],
        capture_output=True, check=True,
    ).stdout  # fmt: skip
    frames = np.frombuffer(raw, dtype=np.uint8).reshape(-1, h, w, 3)
    assert n_read == len(frames)
    np.testing.assert_array_equal(frames[0], first)
    assert len(frames) == n
    assert meta["codec"] == "h264" and meta["pix_fmt"].startswith("yuv420p")
    assert meta["fps"] == FPS
    assert (w, h) == (312, 328)
    # the last frame shows each robot at its target, in the "arrived" colour
    anim = make_animator(traj, dpi=41)
    anim.render(float(traj.t[-1]))
    for i in range(traj.n_robots):
        px = pixel_of(anim, traj.pose[-1, i], traj.scenario.robots[i].radius)
        assert close(frames[-1][px], BRANCH_COLORS[ARRIVED], tol=30)


def test_interrupted_save_leaves_no_file(traj, tmp_path):
    path = tmp_path / "out.gif"

    def stop(done, total):
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        save_animation(traj, path, fps=FPS, speed=SPEED, dpi=DPI, progress=stop)
    assert list(tmp_path.iterdir()) == []
    path.write_bytes(b"old")
    with pytest.raises(KeyboardInterrupt):
        save_animation(traj, path, fps=FPS, speed=SPEED, dpi=DPI, progress=stop)
    assert path.read_bytes() == b"old" and list(tmp_path.iterdir()) == [path]
    with pytest.raises(ValueError, match="unsupported"):
        save_animation(traj, tmp_path / "out.avi")


# --------------------------------------------------------------------------- pixels


def pixel_of(anim, pose: np.ndarray, radius: float) -> tuple[int, int]:
    """(row, col) of the image pixel 0.45 r left of the body centre (clear of arrow and label)."""
    left = pose[2] + np.pi / 2
    xy = pose[:2] + 0.45 * radius * np.array([np.cos(left), np.sin(left)])
    x, y = anim.artists.ax.transData.transform(xy)
    height = anim.canvas.get_width_height()[1]
    return int(height - y), int(x)


def close(rgb: np.ndarray, color: str, tol: float) -> bool:
    want = 255 * np.array(to_rgb(color))
    return bool(np.all(np.abs(np.asarray(rgb[:3], dtype=float) - want) <= tol))


def test_first_and_last_frames_show_start_and_end_poses(traj, gif):
    path, _, _ = gif
    frames = gif_frames(path)
    anim = make_animator(traj, dpi=DPI)  # the same figure as save_animation's
    anim.render(0.0)
    for i, spec in enumerate(traj.scenario.robots):
        start = pixel_of(anim, traj.pose[0, i], spec.radius)
        end = pixel_of(anim, traj.pose[-1, i], spec.radius)
        assert close(frames[0][start], BRANCH_COLORS[traj.branch[0, i]], tol=10)
        assert close(frames[-1][end], BRANCH_COLORS[traj.branch[-1, i]], tol=10)
        # the robots moved: the last frame no longer has them at the start, nor the first at the end
        assert not close(frames[-1][start], BRANCH_COLORS[traj.branch[0, i]], tol=10)
        assert not close(frames[0][end], BRANCH_COLORS[traj.branch[-1, i]], tol=10)


def test_fast_render_equals_full_draw(traj):
    anim = make_animator(traj, dpi=DPI)
    anim.render(0.0)
    t = float(traj.t[len(traj.t) // 2])
    fast = anim.render(t).copy()
    canvas = anim.canvas
    canvas.draw()
    full = np.asarray(canvas.buffer_rgba())
    assert fast.shape == full.shape
    assert np.mean(np.any(fast != full, axis=2)) < 5e-4
    # and the frame changed: a different time gives different pixels
    assert np.any(anim.render(float(traj.t[-1])) != fast)


# --------------------------------------------------------------------------- one frame


def test_draw_frame_artists_follow_the_log(traj):
    k = int(np.argmin(traj.readings.min(axis=(1, 2))))  # a row where something is close
    t = float(traj.t[k]) + 0.05  # between rows: shows row k
    art = draw_frame(traj, t)
    n = traj.n_robots
    assert len(art.bodies) == len(art.headings) == len(art.trails) == n
    assert len(art.obstacles) == len(art.obstacle_headings) == 1
    assert art.clock is not None and art.clock.get_text() == f"t = {t:.1f} s"
    for i in range(n):
        assert art.bodies[i].center == pytest.approx(traj.pose[k, i, :2])
        assert to_rgba(art.bodies[i].get_facecolor()) == to_rgba(BRANCH_COLORS[traj.branch[k, i]])
        np.testing.assert_array_equal(art.trails[i].get_xdata(), traj.pose[: k + 1, i, 0])
    assert art.obstacles[0].center == pytest.approx(traj.obstacles[k, 0])

    # beams: 16 per robot, from the body surface to the reading, around the sensor bearing
    paths = art.beams.get_paths()
    assert len(paths) == N_SENSORS * n
    colors = art.beams.get_facecolor()
    rho = traj.config.sensors.range
    for i in range(n):
        r = traj.scenario.robots[i].radius
        for s in range(N_SENSORS):
            v = paths[N_SENSORS * i + s].vertices[: 2 * _ARC_POINTS] - traj.pose[k, i, :2]
            dist = np.hypot(v[:, 0], v[:, 1])
            assert dist.min() == pytest.approx(r)
            assert dist.max() == pytest.approx(r + traj.readings[k, i, s])
            mid = np.angle(np.sum((v[:, 0] + 1j * v[:, 1]) / dist))  # circular mean
            bearing = traj.pose[k, i, 2] + SENSOR_BEARINGS_RAD[s]
            assert np.angle(np.exp(1j * (mid - bearing))) == pytest.approx(0, abs=1e-9)
            no_echo = traj.readings[k, i, s] >= rho
            assert (tuple(colors[N_SENSORS * i + s]) == NO_ECHO_RGBA) == no_echo
    assert (traj.readings[k] < rho).any()  # the row does have echoes

    short = draw_frame(traj, t, trail=1.0, beams=False)
    assert short.beams is None
    k0 = frame_row(traj.t, t - 1.0)
    assert k - k0 == 10
    np.testing.assert_array_equal(short.trails[0].get_xdata(), traj.pose[k0 : k + 1, 0, 0])


def test_obstacle_headings_from_logged_motion(traj):
    h = obstacle_headings(traj.obstacles)[:, 0]
    dx = np.diff(traj.obstacles[:, 0, 0])
    # M1 shuttles along y = 75: heading 0 while x grows, pi while it shrinks
    assert np.allclose(np.cos(h[:-1][dx > 1e-9]), 1.0)
    assert np.allclose(np.cos(h[:-1][dx < -1e-9]), -1.0)
    # a pause keeps the last direction; never moving gives 0
    p = np.zeros((5, 2, 2))
    p[:, 0] = [[0, 0], [0, 1], [0, 1], [0, 1], [1, 1]]
    got = obstacle_headings(p)
    np.testing.assert_allclose(got[:, 0], [np.pi / 2, np.pi / 2, np.pi / 2, 0.0, 0.0])
    np.testing.assert_allclose(got[:, 1], 0.0)


# --------------------------------------------------------------------------- snapshots


def first_entries(branch: np.ndarray, t: np.ndarray) -> list[float]:
    """Each robot's first TO -> OA/OA+special transition, by a plain loop."""
    out = []
    for i in range(branch.shape[1]):
        for k in range(1, branch.shape[0]):
            if branch[k - 1, i] == TO and branch[k, i] in (OA, OA_SPECIAL):
                out.append(float(t[k]))
                break
    return out


def test_auto_times_has_start_end_and_first_entries(traj):
    times = auto_times(traj)
    assert times[0] == traj.t[0] and times[-1] == traj.t[-1]
    assert times == sorted(times) and len(times) <= 10
    firsts = first_entries(traj.branch, traj.t)
    assert len(firsts) == traj.n_robots
    assert min(firsts) in times
    for e in firsts:
        assert min(abs(e - x) for x in times) < 2.0
    assert sorted(e for e, _ in oa_entries(traj))[0] == min(firsts)
    three = auto_times(traj, max_frames=3)
    assert three == [traj.t[0], min(firsts), traj.t[-1]]


def test_auto_times_merges_and_thins(traj):
    t = traj.t
    b = np.full_like(traj.branch, TO)
    b[30:40, 0] = OA  # robot 0 enters at row 30 ...
    b[41:45, 0] = OA  # ... flickers back in at rows 41 and 50: the same episode
    b[50:60, 0] = OA_SPECIAL
    b[31:35, 1] = OA  # robot 1 enters 0.1 s after robot 0: merged into t[30]
    b[100:110, 1] = OA  # a new episode
    b[len(t) - 5 :, 1] = OA  # too close to the end: merged into it
    synthetic = dataclasses.replace(traj, branch=b)
    assert auto_times(synthetic) == [t[0], t[30], t[100], t[-1]]
    b2 = b.copy()
    b2[5:8, 0] = OA  # 0.5 s after the start: merged into it
    assert auto_times(dataclasses.replace(traj, branch=b2)) == [t[0], t[30], t[100], t[-1]]
    # many episodes, room for few: the most spread-out are kept
    b3 = np.full_like(b, TO)
    for k in range(25, len(t) - 25, 25):
        b3[k : k + 3, 0] = OA
    times = auto_times(dataclasses.replace(traj, branch=b3), max_frames=4)
    assert len(times) == 4 and times[1] == t[25]  # robot 0's first entry comes first
    with pytest.raises(ValueError):
        auto_times(traj, max_frames=1)


def test_frame_grid_one_titled_panel_per_time(traj):
    times = auto_times(traj)
    fig = frame_grid(traj, times, ncols=3)
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(panels) == len(times)
    letters = "abcdefghij"
    assert [ax.get_title() for ax in panels] == [
        f"{letters[j]}) t = {x:.1f} s" for j, x in enumerate(times)
    ]
    for ax, x in zip(panels, times, strict=True):
        k = frame_row(traj.t, x)
        disks = [p for p in ax.patches if getattr(p, "radius", None) == 4.0]
        centers = sorted(tuple(np.round(d.center, 6)) for d in disks)
        assert centers == sorted(tuple(np.round(p, 6)) for p in traj.pose[k, :, :2])
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=40)
    assert buf.getvalue()[:4] == b"\x89PNG"


def test_animation_does_not_use_pyplot(tmp_path):
    code = f"""
import sys
from fuzzynav.plot.animate import frame_grid, save_animation
from fuzzynav.simulate import run
from fuzzynav.scenario import Scenario
robot = {{"name": "R1", "start": (0, 0), "target": (9, 9)}}
sc = Scenario(name="one", time_limit=1.0, robots=[robot])
traj = run(sc)
save_animation(traj, {str(tmp_path / "a.gif")!r}, fps=10, speed=1, dpi=20)
frame_grid(traj, [0.0, 1.0]).savefig({str(tmp_path / "g.png")!r}, dpi=20)
assert "matplotlib.pyplot" not in sys.modules, "pyplot imported"
"""
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "a.gif").stat().st_size > 0


def _legend_texts(art) -> list[str]:
    return [t.get_text() for t in art.legend.get_texts() if t.get_text().strip()]


def test_legend_names_polygons_and_walls_when_the_scenario_has_them():
    from matplotlib.patches import Polygon as PolygonPatch

    s = Scenario(
        name="bodies",
        time_limit=1.0,
        arena={"width": 60, "height": 40},
        robots=[{"name": "R1", "start": (5, 30), "target": (55, 30)}],
        static_obstacles=[{"name": "S1", "center": (50, 12), "radius": 3}],
        polygon_obstacles=[{"name": "P1", "vertices": [(20, 5), (40, 5), (40, 10), (20, 10)]}],
        walls=[{"name": "W1", "a": (8, 2), "b": (8, 12)}],
    )
    art = draw_frame(run(s), 0.0)
    texts = _legend_texts(art)
    for name in ("static obstacle", "polygon obstacle", "wall"):
        assert texts.count(name) == 1, (name, texts)
    # each entry looks like what the frame draws: the polygon's fill, the wall's line
    labels = [t.get_text() for t in art.legend.get_texts()]
    handles = dict(zip(labels, art.legend.legend_handles, strict=True))
    square = np.array(s.polygon_obstacles[0].vertices, dtype=float)
    (drawn,) = [
        p
        for p in art.ax.patches
        if isinstance(p, PolygonPatch) and np.array_equal(p.get_xy()[:4], square)
    ]
    assert to_rgba(handles["polygon obstacle"].get_facecolor()) == to_rgba(drawn.get_facecolor())
    (wall,) = [ln for ln in art.ax.lines if list(ln.get_xdata()) == [8, 8]]
    assert to_rgb(handles["wall"].get_color()) == to_rgb(wall.get_color())
    assert handles["wall"].get_linewidth() == wall.get_linewidth()


def test_legend_leaves_out_bodies_the_scenario_lacks(traj):
    texts = _legend_texts(draw_frame(traj, 0.0))  # the crossing: a moving obstacle only
    assert "moving obstacle" in texts
    assert not {"static obstacle", "polygon obstacle", "wall"} & set(texts)
