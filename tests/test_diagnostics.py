"""A controller's diagnostics (``Decision.extra``, ``Decision.snapshot``) from the tick
loop to the Trajectory, the run folder, the replay page and the animation.

The controller under test is a real one written here: the ``goal`` baseline, unchanged,
plus diagnostics computed from what it observes: its sub-goal (the target), one fake
track on the nearest echo point, an echo count and mask, and every 10 ticks an
occupancy-like map of every echo point seen so far. The expected values are recomputed
from the logged readings and odometry with plain loops.
"""

from __future__ import annotations

import base64
import contextlib
import dataclasses
import io
import math
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from fuzzynav.config import Config
from fuzzynav.controllers.base import Decision, Observation
from fuzzynav.controllers.baselines import GoalSeeker, body_pose, sensed_points
from fuzzynav.errors import InputError
from fuzzynav.kinematics import body_center
from fuzzynav.plot.animate import Animator, MapError
from fuzzynav.replay import FIELD_DECIMALS, decode_replay, replay_html, write_replay
from fuzzynav.reproducibility import log_digest
from fuzzynav.runlog import SNAPSHOTS_FILE, load_run, save_run, trajectory_table
from fuzzynav.scenario import Scenario
from fuzzynav.sensors import SENSOR_BEARINGS_RAD
from fuzzynav.simulate import run
from fuzzynav.trajectory import (
    SnapshotSeries,
    Trajectory,
    odometry_to_world,
    odometry_vectors_to_world,
)

#: The map of the test controller: 2-unit cells over the 60 x 40 arena, origin (0, 0).
CELL, H, W = 2.0, 20, 30
UNKNOWN, OCCUPIED, FREE = 128, 255, 0
SNAPSHOT_EVERY = 10
K_TRACKS = 8
TRACK_VELOCITY = (1.0, -0.5)  # [units/s], a fake constant estimate
TRACK_RADIUS = 1.5  # [units]


def scenario(time_limit: float = 16.0) -> Scenario:
    """Two robots driving straight past two static disks and a moving one; both arrive."""
    return Scenario(
        name="diagnostics",
        time_limit=time_limit,
        arena={"width": 60, "height": 40},
        robots=[
            {"name": "A", "start": (5, 20), "target": (55, 20)},
            {"name": "B", "start": (5, 5), "target": (55, 5)},
        ],
        static_obstacles=[
            {"name": "S1", "center": (20, 28), "radius": 3},
            {"name": "S2", "center": (35, 13), "radius": 2},
        ],
        moving_obstacles=[
            {"name": "M1", "radius": 2, "vertices": [(50, 35), (50, 5)], "speeds": [0.5]}
        ],
    )


class DiagnosedGoal:
    """The ``goal`` controller, with diagnostics (see the module docstring)."""

    def __init__(self, config: Config, *, bad: str = "") -> None:
        self.config = config
        self.inner = GoalSeeker(config)
        self.bad = bad  # "rows": an extra with the wrong leading dimension; "shape": it changes

    def reset(self, n_robots: int) -> None:
        self.inner.reset(n_robots)
        self.tick = 0
        self.map = np.full((n_robots, H, W), UNKNOWN, dtype=np.uint8)

    def step(self, obs: Observation) -> Decision:
        d = self.inner.step(obs)
        n = obs.odom.shape[0]
        rho = self.config.sensors.range
        centre, heading = body_pose(obs.odom, self.config.robot.axle_offset)
        points, echo = sensed_points(centre, heading, obs.radius, obs.readings, rho)
        tracks = np.full((n, K_TRACKS, 5), np.nan)
        nearest = np.argmin(obs.readings, axis=1)
        has = echo.any(axis=1)
        tracks[has, 0, :2] = points[has, nearest[has]]
        tracks[has, 0, 2:4] = TRACK_VELOCITY
        tracks[has, 0, 4] = TRACK_RADIUS
        extra = {
            "subgoal": obs.target.copy(),
            "tracks": tracks,
            "n_echoes": echo.sum(axis=1),
            "echo": echo,
        }
        if self.bad == "rows":
            extra["subgoal"] = obs.target[:1]
        if self.bad == "shape" and self.tick == 3:
            extra["tracks"] = tracks[:, :4]
        # the map: the robot's own cell free, every echo point seen so far occupied
        for i in range(n):
            for p in points[i, echo[i]]:
                r, c = _cell(p)
                if r is not None:
                    self.map[i, r, c] = OCCUPIED
            r, c = _cell(obs.odom[i, :2])
            if r is not None:
                self.map[i, r, c] = FREE
        snapshot = None
        if self.tick % SNAPSHOT_EVERY == 0:
            snapshot = {
                "map": self.map,  # the live buffer: the simulator must copy it
                "map_origin": np.zeros((n, 2)),
                "map_cell": np.full(n, CELL),
            }
        self.tick += 1
        return dataclasses.replace(d, extra=extra, snapshot=snapshot)


def _cell(p: np.ndarray) -> tuple[int | None, int | None]:
    """Map cell (row = y, column = x) holding point p [units], or (None, None) outside."""
    c, r = math.floor(p[0] / CELL), math.floor(p[1] / CELL)
    return (r, c) if 0 <= r < H and 0 <= c < W else (None, None)


# -- oracles: the diagnostics recomputed from the logged inputs with plain loops ------------


def _echo_points(traj: Trajectory, j: int, i: int) -> list[tuple[float, float, float]]:
    """(reading, x, y) of every echo of robot i at row j, on the beam axes [odometry frame]."""
    x, y, th = traj.odom[j, i]
    d = traj.config.robot.axle_offset
    cx, cy = x + d * math.cos(th), y + d * math.sin(th)
    r = traj.scenario.robots[i].radius
    out = []
    for s, reading in enumerate(traj.readings[j, i]):
        if reading < traj.config.sensors.range:
            a = th + SENSOR_BEARINGS_RAD[s]
            reach = r + reading
            out.append((reading, cx + reach * math.cos(a), cy + reach * math.sin(a)))
    return out


def _expected_track(traj: Trajectory, j: int, i: int) -> np.ndarray:
    tracks = np.full((K_TRACKS, 5), np.nan)
    echoes = _echo_points(traj, j, i)
    if echoes:
        _, x, y = min(echoes, key=lambda e: e[0])  # the first of equal readings, as argmin
        tracks[0] = [x, y, *TRACK_VELOCITY, TRACK_RADIUS]
    return tracks


def _expected_map(traj: Trajectory, last_row: int, i: int) -> np.ndarray:
    grid = np.full((H, W), UNKNOWN, dtype=np.uint8)
    for j in range(last_row + 1):
        for _, x, y in _echo_points(traj, j, i):
            r, c = _cell(np.array([x, y]))
            if r is not None:
                grid[r, c] = OCCUPIED
        r, c = _cell(traj.odom[j, i, :2])
        if r is not None:
            grid[r, c] = FREE
    return grid


# -- fixtures --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def plain() -> Trajectory:
    return run(scenario(), controller="goal")


@pytest.fixture(scope="module")
def traj() -> Trajectory:
    return run(scenario(), controller=DiagnosedGoal(Config()))


@pytest.fixture(scope="module")
def noisy() -> Trajectory:
    """With encoder noise: odometry drifts from the true pose."""
    cfg = Config().model_copy(
        update={"robot": Config().robot.model_copy(update={"encoder_noise": 0.2})}
    )
    return run(scenario(), cfg, seed=4, controller=DiagnosedGoal(cfg))


# -- the log ---------------------------------------------------------------------------------


def test_existing_controllers_log_no_diagnostics(plain: Trajectory):
    assert plain.extras == {} and plain.snapshots == {}
    assert "extras" not in repr(plain) and "snapshots" not in repr(plain)
    assert plain.snapshot_index("map", 5.0) == -1


def test_diagnostics_change_nothing_else(traj: Trajectory, plain: Trajectory):
    """The wrapped controller drives exactly as ``goal``: without its diagnostics, its log
    equals (and hashes like) the plain run's."""
    bare = dataclasses.replace(traj, extras={}, snapshots={})
    assert bare == plain
    assert log_digest(bare) == log_digest(plain)
    assert traj != plain
    assert log_digest(traj) != log_digest(plain)
    assert "extras=subgoal,tracks,n_echoes,echo" in repr(traj)
    assert "snapshots=map,map_origin,map_cell" in repr(traj)


def test_extras_land_on_their_rows(traj: Trajectory):
    rows, n = traj.t.shape[0], traj.n_robots
    ex = traj.extras
    assert set(ex) == {"subgoal", "tracks", "n_echoes", "echo"}
    assert ex["subgoal"].shape == (rows, n, 2) and ex["subgoal"].dtype == np.float64
    assert ex["tracks"].shape == (rows, n, K_TRACKS, 5)
    assert ex["n_echoes"].dtype.kind == "i" and ex["echo"].dtype == np.bool_
    targets = np.array([r.target for r in traj.scenario.robots])
    np.testing.assert_array_equal(ex["subgoal"][:-1], np.broadcast_to(targets, (rows - 1, n, 2)))
    # the final row has no decision: NaN for floats, zero for integers and bools
    assert np.isnan(ex["subgoal"][-1]).all() and np.isnan(ex["tracks"][-1]).all()
    assert not ex["n_echoes"][-1].any() and not ex["echo"][-1].any()
    seen = 0
    for j in range(rows - 1):
        for i in range(n):
            expected = _expected_track(traj, j, i)
            np.testing.assert_allclose(ex["tracks"][j, i], expected, rtol=0, atol=1e-9)
            echoes = len(_echo_points(traj, j, i))
            assert ex["n_echoes"][j, i] == echoes
            seen += echoes > 0
    assert seen > 20  # the robots did see something


def test_snapshots_are_kept_with_their_tick_times(traj: Trajectory):
    n_dec = traj.t.shape[0] - 1  # ticks with a decision
    ticks = np.arange(0, n_dec, SNAPSHOT_EVERY)
    snaps = traj.snapshots
    assert set(snaps) == {"map", "map_origin", "map_cell"}
    for series in snaps.values():
        np.testing.assert_array_equal(series.t, traj.t[ticks])
    t, maps = snaps["map"]  # a (t, values) pair
    assert maps.shape == (ticks.size, traj.n_robots, H, W) and maps.dtype == np.uint8
    assert snaps["map_origin"].values.shape == (ticks.size, traj.n_robots, 2)
    np.testing.assert_array_equal(snaps["map_cell"].values, CELL)
    for s, k in enumerate(ticks):
        for i in range(traj.n_robots):
            np.testing.assert_array_equal(maps[s, i], _expected_map(traj, k, i))
    assert (maps[-1] == OCCUPIED).sum() > (maps[0] == OCCUPIED).sum()  # the map grew
    assert traj.snapshot_index("map", float(t[2])) == 2
    assert traj.snapshot_index("map", float(t[2]) + 0.05) == 2
    assert traj.snapshot_index("map", float(t[2]) - 0.05) == 1
    assert traj.snapshot_index("map", -1.0) == -1


def test_subsampled_logs_keep_extras_on_their_rows_and_every_snapshot(traj: Trajectory):
    sub = run(scenario(), controller=DiagnosedGoal(Config()), log_every=4)
    ticks = np.rint(sub.t / sub.dt).astype(int)
    for name, a in sub.extras.items():
        assert a.shape == (ticks.size, *traj.extras[name].shape[1:])
        np.testing.assert_array_equal(a[:-1], traj.extras[name][ticks[:-1]])
    assert sub.snapshots.keys() == traj.snapshots.keys()
    for name, (t, values) in sub.snapshots.items():
        np.testing.assert_array_equal(t, traj.snapshots[name].t)
        np.testing.assert_array_equal(values, traj.snapshots[name].values)
    outcomes = run(scenario(), controller=DiagnosedGoal(Config()), log_every=0)
    assert outcomes.snapshots == {}
    assert outcomes.extras["tracks"].shape[0] == 2
    np.testing.assert_array_equal(outcomes.extras["tracks"][0], traj.extras["tracks"][0])


def test_equality_sees_every_diagnostic(traj: Trajectory):
    again = run(scenario(), controller=DiagnosedGoal(Config()))
    assert again == traj and log_digest(again) == log_digest(traj)
    tracks = traj.extras["tracks"].copy()
    tracks[3, 0, 0, 0] += 1e-12
    assert dataclasses.replace(traj, extras={**traj.extras, "tracks": tracks}) != traj
    less = {k: v for k, v in traj.extras.items() if k != "echo"}
    assert dataclasses.replace(traj, extras=less) != traj
    t, maps = traj.snapshots["map"]
    maps = maps.copy()
    maps[1, 1, 0, 0] ^= 1
    changed = {**traj.snapshots, "map": SnapshotSeries(t, maps)}
    assert dataclasses.replace(traj, snapshots=changed) != traj
    later = {**traj.snapshots, "map": SnapshotSeries(t + 0.1, traj.snapshots["map"].values)}
    assert dataclasses.replace(traj, snapshots=later) != traj


class HugeExtra:
    """``goal`` with an extra of 40 MB a tick (a broadcast view: nothing is allocated)."""

    def __init__(self, config: Config) -> None:
        self.inner = GoalSeeker(config)

    def reset(self, n_robots: int) -> None:
        self.inner.reset(n_robots)

    def step(self, obs: Observation) -> Decision:
        huge = np.broadcast_to(np.zeros(1, dtype=np.uint8), (2, 20_000_000))
        return dataclasses.replace(self.inner.step(obs), extra={"huge": huge})


def test_an_extra_too_large_for_memory_is_refused_before_it_is_allocated():
    with pytest.raises(ValueError, match=r"Decision.extra\['huge'\] of 40000000 bytes a tick"):
        run(scenario(300.0), controller=HugeExtra(Config()))


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        ("rows", r"Decision.extra\['subgoal'\] has shape \(1, 2\) at tick 0; its leading"),
        ("shape", r"Decision.extra\['tracks'\] has shape \(2, 4, 5\) at tick 3, \(2, 8, 5\)"),
    ],
)
def test_malformed_diagnostics_are_refused_naming_the_key(bad: str, message: str):
    with pytest.raises(ValueError, match=message):
        run(scenario(2.0), controller=DiagnosedGoal(Config(), bad=bad))


# -- the run folder --------------------------------------------------------------------------


def test_the_run_folder_keeps_extras_and_snapshots(traj: Trajectory, tmp_path: Path):
    paths = save_run(traj, tmp_path / "run")
    assert paths["snapshots"] == tmp_path / "run" / SNAPSHOTS_FILE
    back = load_run(tmp_path / "run")
    assert back == traj  # every extra and snapshot, exactly, with its dtype
    for name, a in traj.extras.items():
        assert back.extras[name].dtype == a.dtype and back.extras[name].shape == a.shape
    for name, series in traj.snapshots.items():
        assert back.snapshots[name].values.dtype == series.values.dtype
    # the long table (to_frame's) has the extras as columns
    columns = set(trajectory_table(back).column_names)
    assert {"extra.subgoal", "extra.tracks", "extra.n_echoes", "extra.echo"} <= columns


def test_any_name_dtype_and_shape_survives_the_run_folder(plain: Trajectory, tmp_path: Path):
    """The storage is generic: scalars, empty trailing shapes, small and big-endian dtypes."""
    rows, n = plain.t.shape[0], plain.n_robots
    rng = np.random.default_rng(5)
    extras = {
        "a scalar": np.arange(rows * n, dtype=np.int16).reshape(rows, n),
        "none yet": np.zeros((rows, n, 0, 5)),
        "f32": rng.random((rows, n, 3, 2)).astype(np.float32),
        "big-endian": rng.random((rows, n, 2)).astype(">f8"),
    }
    snapshots = {
        "empty": SnapshotSeries(np.array([0.0, 0.5]), np.zeros((2, n, 0), np.float32)),
        "flags": SnapshotSeries(np.array([0.3]), rng.random((1, n, 4, 4)) < 0.5),
    }
    traj = dataclasses.replace(plain, extras=extras, snapshots=snapshots)
    save_run(traj, tmp_path / "run")
    back = load_run(tmp_path / "run")
    assert back == dataclasses.replace(
        traj, extras={**extras, "big-endian": extras["big-endian"].astype("=f8")}
    )
    assert back.extras["f32"].dtype == np.float32 and back.snapshots["flags"].values.dtype == bool


def test_a_run_without_diagnostics_writes_no_snapshot_file(plain: Trajectory, tmp_path: Path):
    import pyarrow.parquet as pq

    paths = save_run(plain, tmp_path / "run")
    assert "snapshots" not in paths and not (tmp_path / "run" / SNAPSHOTS_FILE).exists()
    schema = pq.read_schema(tmp_path / "run" / "log.parquet")
    assert b"fuzzynav.extras" not in schema.metadata
    assert not [c for c in schema.names if c.startswith("extra.")]
    back = load_run(tmp_path / "run")
    assert back == plain and back.extras == {} and back.snapshots == {}


def test_a_snapshot_file_of_another_run_is_refused(traj: Trajectory, tmp_path: Path):
    save_run(traj, tmp_path / "a")
    save_run(traj, tmp_path / "b")
    shutil.copy(tmp_path / "a" / SNAPSHOTS_FILE, tmp_path / "b" / SNAPSHOTS_FILE)
    with pytest.raises(InputError, match="files of different runs"):
        load_run(tmp_path / "b")


# -- frames ----------------------------------------------------------------------------------


@given(
    st.lists(st.floats(-50, 50), min_size=6, max_size=6),
    st.lists(st.floats(-50, 50), min_size=4, max_size=4),
)
def test_odometry_to_world_is_the_rigid_motion_from_belief_to_truth(a: list[float], p: list[float]):
    """Odometry maps to the true pose, distances and bearings seen from the robot are kept."""
    pose = np.array([a[0], a[1], a[2] / 10.0])
    odom = np.array([a[3], a[4], a[5] / 10.0])
    pts = np.array([[odom[0], odom[1]], [p[0], p[1]], [p[2], p[3]]])
    out = odometry_to_world(pts[None], pose[None], odom[None])[0]
    np.testing.assert_allclose(out[0], pose[:2], atol=1e-9)
    for q, w in zip(pts[1:], out[1:], strict=True):
        rel_o, rel_w = q - odom[:2], w - pose[:2]
        assert math.hypot(*rel_w) == pytest.approx(math.hypot(*rel_o), abs=1e-9)
        if math.hypot(*rel_o) > 1e-3:  # the bearing from the robot's heading
            b_o = math.atan2(rel_o[1], rel_o[0]) - odom[2]
            b_w = math.atan2(rel_w[1], rel_w[0]) - pose[2]
            assert math.remainder(b_w - b_o, 2 * math.pi) == pytest.approx(0.0, abs=1e-6)
    v = np.array([[p[0], p[1]]])
    vw = odometry_vectors_to_world(v[None], pose[None], odom[None])[0, 0]
    assert math.hypot(*vw) == pytest.approx(math.hypot(*v[0]), abs=1e-9)
    # a vector is turned as the difference of two points is
    two = odometry_to_world(np.array([[[0.0, 0.0], [p[0], p[1]]]]), pose[None], odom[None])[0]
    np.testing.assert_allclose(vw, two[1] - two[0], atol=1e-9)


# -- the replay page -------------------------------------------------------------------------


def test_the_replay_embeds_subgoal_and_tracks_where_the_robot_placed_them(noisy: Trajectory):
    """With drifting odometry, each is placed relative to the true robot as the robot placed
    it relative to its odometry pose: same distance, same bearing from the heading."""
    data = decode_replay(replay_html(noisy, max_bytes=None))
    rows, n = noisy.t.shape[0], noisy.n_robots
    assert data.subgoal is not None and data.tracks is not None
    assert data.subgoal.shape == (rows, n, 2) and data.tracks.shape == (rows, n, K_TRACKS, 5)
    drift = np.abs(noisy.pose[:, :, :2] - noisy.odom[:, :, :2]).max()
    assert drift > 0.05  # the odometry did drift, so the placement matters
    step = 10.0 ** -FIELD_DECIMALS["subgoal"]
    for j in range(0, rows - 1, 7):
        for i in range(n):
            pose, odom = noisy.pose[j, i], noisy.odom[j, i]
            for shown, believed in [
                (data.subgoal[j, i], noisy.extras["subgoal"][j, i]),
                *[
                    (data.tracks[j, i, s, :2], noisy.extras["tracks"][j, i, s, :2])
                    for s in range(K_TRACKS)
                    if np.isfinite(noisy.extras["tracks"][j, i, s, 0])
                ],
            ]:
                rel_w, rel_o = shown - pose[:2], believed - odom[:2]
                assert math.hypot(*rel_w) == pytest.approx(math.hypot(*rel_o), abs=2 * step)
                b_w = math.atan2(rel_w[1], rel_w[0]) - pose[2]
                b_o = math.atan2(rel_o[1], rel_o[0]) - odom[2]
                assert abs(math.remainder(b_w - b_o, 2 * math.pi)) < 2 * step / math.hypot(*rel_o)
            tracks = noisy.extras["tracks"][j, i]
            empty = np.isnan(tracks[:, 0])
            assert np.isnan(data.tracks[j, i][empty]).all()
            np.testing.assert_allclose(  # speeds and radii are kept
                np.hypot(*data.tracks[j, i][~empty, 2:4].T),
                np.hypot(*tracks[~empty, 2:4].T),
                atol=2 * step,
            )
            np.testing.assert_allclose(data.tracks[j, i][~empty, 4], TRACK_RADIUS, atol=step)


def test_a_replay_without_diagnostics_embeds_none(plain: Trajectory):
    data = decode_replay(replay_html(plain))
    assert data.subgoal is None and data.tracks is None
    assert "subgoal" not in data.meta["payload"]["fields"]


def test_a_misshapen_diagnostic_is_refused_by_the_replay(traj: Trajectory):
    bad = dataclasses.replace(traj, extras={"tracks": traj.extras["tracks"][..., :4]})
    with pytest.raises(ValueError, match=r"extras\['tracks'\] has shape .* \(T, N, K, 5\)"):
        replay_html(bad)


CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run"]


def _browser_missing() -> str | None:
    if not CHROMIUM.is_file():
        return f"{CHROMIUM} is missing (scripts/install-test-deps.sh)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError as exc:
        return f"Playwright for Python is missing ({exc})"
    return None


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    missing = _browser_missing()
    if missing:
        pytest.skip(missing)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        yield b
        b.close()


@contextlib.contextmanager
def _page(browser: Any, path: Path) -> Iterator[Any]:
    """The page at ``path``, loaded; fails on any console error or request elsewhere."""
    context = browser.new_context(viewport={"width": 1280, "height": 800}, device_scale_factor=1)
    errors: list[str] = []
    requests: list[str] = []
    try:
        page = context.new_page()
        page.on("console", lambda m: m.type in ("error", "warning") and errors.append(m.text))
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.on("request", lambda req: requests.append(req.url))
        page.goto(path.as_uri())
        page.evaluate("window.fuzzynavReplay.ready")
        yield page
        assert not errors, errors
        assert requests == [path.as_uri()], requests
    finally:
        context.close()


def _pixels(page: Any, points: list[tuple[float, float]]) -> list[tuple[int, ...]]:
    """RGBA of the view canvas at world points [units] (from its PNG: repeated
    ``getImageData`` calls make Chromium warn)."""
    from PIL import Image

    url = page.evaluate("document.getElementById('view').toDataURL('image/png')")
    image = Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).convert("RGBA")
    left, top = page.evaluate(
        "(() => { const r = document.getElementById('view').getBoundingClientRect();"
        " return [r.left, r.top]; })()"
    )
    out = []
    for x, y in points:
        px, py = page.evaluate(f"window.fuzzynavReplay.worldToScreen({x}, {y})")
        out.append(image.getpixel((math.floor(px - left), math.floor(py - top))))
    return out


def _clear_track_row(traj: Trajectory, i: int) -> int:
    """A row where robot i has a track whose centre is 6+ units from every robot."""
    centres = body_center(traj.pose.reshape(-1, 3), traj.config.robot.axle_offset)
    centres = centres.reshape(*traj.pose.shape[:2], 2)
    for j in range(20, traj.t.shape[0] - 1):
        x = traj.extras["tracks"][j, i, 0, :2]
        if np.isfinite(x).all() and np.hypot(*(centres[j] - x).T).min() > 6:
            return j
    raise AssertionError("no row with a clear track")


def test_clicking_a_robot_shows_its_tracks_and_subgoal(
    browser: Any, traj: Trajectory, tmp_path: Path
):
    """The hook reports what is drawn; the pixels differ from those of the same page made
    without the diagnostics, at the same row with the same robot selected."""
    path, bare_path = tmp_path / "replay.html", tmp_path / "bare.html"
    write_replay(traj, path)
    write_replay(dataclasses.replace(traj, extras={}), bare_path)
    i = 0
    k = _clear_track_row(traj, i)
    track = traj.extras["tracks"][k, i, 0]
    subgoal = traj.extras["subgoal"][k, i]
    probe = [(float(track[0]), float(track[1])), (float(subgoal[0]), float(subgoal[1]))]
    with _page(browser, bare_path) as page:
        page.evaluate(f"window.fuzzynavReplay.setTick({k})")
        page.evaluate(f"window.fuzzynavReplay.selectRobot({i})")
        bare = _pixels(page, probe)
    with _page(browser, path) as page:
        legend = page.locator("#legend").inner_text()
        assert "track" in legend and "sub-goal" in legend
        assert page.evaluate(f"window.fuzzynavReplay.setTick({k})") == k
        unselected = _pixels(page, probe)
        assert page.evaluate("window.fuzzynavReplay.diagnostics()") is None
        centre = body_center(traj.pose[k], traj.config.robot.axle_offset)[i]
        x, y = page.evaluate(f"window.fuzzynavReplay.worldToScreen({centre[0]}, {centre[1]})")
        page.mouse.click(x, y)
        assert page.evaluate("window.fuzzynavReplay.selected()") == i
        shown = page.evaluate("window.fuzzynavReplay.diagnostics()")
        step = 10.0 ** -FIELD_DECIMALS["tracks"]
        np.testing.assert_allclose(shown["subgoal"], subgoal, atol=step / 2 + 1e-9)
        assert len(shown["tracks"]) == 1  # the one slot filled, the 7 NaN ones not drawn
        np.testing.assert_allclose(shown["tracks"][0], track, atol=step / 2 + 1e-9)
        selected = _pixels(page, probe)
        assert selected[0] != bare[0]  # the track's disk is filled
        assert selected[1] != bare[1]  # the sub-goal's marker covers the target
        assert page.locator("#diag").inner_text() == (
            f"controller: 1 track, sub-goal ({subgoal[0]:.2f}, {subgoal[1]:.2f})"
        )
        # the other robot: its own diagnostics
        page.evaluate("window.fuzzynavReplay.selectRobot(1)")
        other = page.evaluate("window.fuzzynavReplay.diagnostics()")
        np.testing.assert_allclose(other["subgoal"], traj.extras["subgoal"][k, 1], atol=step)
        assert len(other["tracks"]) == int(np.isfinite(traj.extras["tracks"][k, 1, :, 0]).sum())
        # deselected: nothing drawn, the frame as before
        page.evaluate("window.fuzzynavReplay.selectRobot(-1)")
        assert _pixels(page, probe) == unselected


def test_a_page_without_diagnostics_draws_none(browser: Any, plain: Trajectory, tmp_path: Path):
    path = tmp_path / "plain.html"
    write_replay(plain, path)
    with _page(browser, path) as page:
        assert "track" not in page.locator("#legend").inner_text()
        page.evaluate("window.fuzzynavReplay.selectRobot(0)")
        assert page.evaluate("window.fuzzynavReplay.diagnostics()") is None
        assert page.locator("#diag").is_hidden()


# -- the animation ---------------------------------------------------------------------------


def _animator(traj: Trajectory, **kwargs: Any) -> Animator:
    """An animator without beams (so that the map is seen plainly) on an Agg figure."""
    fig = Figure(figsize=(6.0, 4.4), dpi=60)
    FigureCanvasAgg(fig)
    return Animator(traj, fig.add_subplot(), beams=False, colorbar=False, **kwargs)


def _pixel(anim: Animator, frame: np.ndarray, x: float, y: float) -> np.ndarray:
    """RGB of ``frame`` (a render of ``anim``) at world point (x, y) [units]."""
    px, py = anim.artists.ax.transData.transform((x, y))
    return frame[frame.shape[0] - 1 - int(py), int(px), :3].astype(int)


def _open_cells(traj: Trajectory, s: int, i: int, value: int) -> list[tuple[float, float]]:
    """Centres [units] of the map cells of ``value`` in snapshot s of robot i that lie
    clear of every body and label at that time, and of the robots' trails and the
    obstacle paths (so that nothing is drawn over them)."""
    k = int(np.flatnonzero(traj.t == traj.snapshots["map"].t[s])[0])
    centres = body_center(traj.pose[k], traj.config.robot.axle_offset)
    # a robot and its label; an obstacle (a moving one with its label)
    bodies = [(c, r.radius + 7) for c, r in zip(centres, traj.scenario.robots, strict=True)]
    bodies += [(np.array(o.center), o.radius + 1.5) for o in traj.scenario.static_obstacles]
    bodies += [
        (traj.obstacles[k, m], o.radius + 6) for m, o in enumerate(traj.scenario.moving_obstacles)
    ]
    out = []
    for r, c in zip(*np.nonzero(traj.snapshots["map"].values[s, i] == value), strict=True):
        p = np.array([(c + 0.5) * CELL, (r + 0.5) * CELL])
        near_path = min(abs(p[1] - 20), abs(p[1] - 5), abs(p[0] - 50)) < 1.5  # trails, M1's
        if not near_path and all(np.hypot(*(p - b)) > rad for b, rad in bodies):
            out.append((float(p[0]), float(p[1])))
    return out


def test_the_animation_draws_the_robots_map_under_the_scene(traj: Trajectory):
    s = 8
    t = float(traj.snapshots["map"].t[s])
    with_map = _animator(traj, map_robot="A")
    plain = _animator(traj)
    a, b = with_map.render(t).copy(), plain.render(t).copy()
    occupied = _open_cells(traj, s, 0, OCCUPIED)
    unknown = _open_cells(traj, s, 0, UNKNOWN)[::25]
    assert occupied and unknown
    for x, y in occupied + unknown:
        assert (_pixel(with_map, a, x, y) != _pixel(plain, b, x, y)).any(), (x, y)
    # occupied cells are darker than unknown ones; outside the map nothing changed
    dark = np.mean([_pixel(with_map, a, x, y).sum() for x, y in occupied])
    grey = np.mean([_pixel(with_map, a, x, y).sum() for x, y in unknown])
    assert dark < grey - 60
    x0 = with_map.artists.ax.get_xlim()[0]
    assert x0 < -1.0  # a margin left of the arena (and of the map)
    np.testing.assert_array_equal(_pixel(with_map, a, x0 / 2, 20.0), _pixel(plain, b, x0 / 2, 20))
    assert with_map.artists.ax.get_xlim() == plain.artists.ax.get_xlim()  # the map moved no limit
    assert "A's map" in [h.get_text() for h in with_map.artists.legend.get_texts()]


def test_the_map_shown_is_the_latest_snapshot_at_or_before_the_frame(traj: Trajectory):
    anim = _animator(traj, map_robot="B")
    t_snap, maps = traj.snapshots["map"]
    for s in (0, 3, len(t_snap) - 1):
        for t in (float(t_snap[s]), float(t_snap[s]) + 0.05):
            anim.update(t)
            image = anim.artists.map
            assert image is not None and image.get_visible()
            np.testing.assert_array_equal(image.get_array(), maps[s, 1])
    # the fast render (cached background) gives the pixels of a full draw, also when the
    # map changes from one frame to the next
    frames = []
    for t in (t_snap[2] + 0.05, t_snap[3] - 0.05, t_snap[3], t_snap[3] + 0.05):
        fast = anim.render(float(t)).copy()
        anim.canvas.draw()
        np.testing.assert_array_equal(fast, np.asarray(anim.canvas.buffer_rgba()))
        frames.append(fast)
    assert (frames[1] != frames[2]).any()


def test_the_map_is_placed_where_the_robot_believes_it_is(noisy: Trajectory):
    """Corner (0, 0) of the map goes where the odometry origin lies relative to the robot."""
    anim = _animator(noisy, map_robot="A")
    k = noisy.t.shape[0] - 2
    anim.update(float(noisy.t[k]))
    image = anim.artists.map
    s = noisy.snapshot_index("map", float(noisy.t[k]))
    origin = noisy.snapshots["map_origin"].values[s, 0]
    h, w = noisy.snapshots["map"].values.shape[2:]
    corners = np.array([[0.0, 0.0], [w, h]])  # cell units
    believed = origin + CELL * corners  # odometry frame
    expected = odometry_to_world(believed[None], noisy.pose[k, :1], noisy.odom[k, :1])[0]
    data_to_screen = anim.artists.ax.transData
    np.testing.assert_allclose(
        image.get_transform().transform(corners), data_to_screen.transform(expected), atol=1e-6
    )
    assert np.abs(expected - believed).max() > 0.05  # the drift moved it


def test_asking_for_a_map_the_log_lacks_is_one_clear_error(plain: Trajectory, traj: Trajectory):
    with pytest.raises(MapError, match=r"the log has no map: its controller 'goal' gave no map"):
        _animator(plain, map_robot="A")
    with pytest.raises(MapError, match=r"no robot 'Z'; the robots are A, B"):
        _animator(traj, map_robot="Z")
    no_cells = {k: v for k, v in traj.snapshots.items() if k != "map_cell"}
    with pytest.raises(MapError, match="gave no map_cell snapshot"):
        _animator(dataclasses.replace(traj, snapshots=no_cells), map_robot=0)


def test_fuzzynav_animate_map(
    traj: Trajectory, plain: Trajectory, tmp_path: Path, capsys: pytest.CaptureFixture[str]
):
    from PIL import Image

    from fuzzynav.cli import main
    from fuzzynav.plot.animate import frame_times

    save_run(traj, tmp_path / "diag")
    save_run(plain, tmp_path / "plain")
    gif = tmp_path / "map.gif"
    args = ["-o", str(gif), "-q", "--fps", "1", "--speed", "3"]
    assert main(["animate", str(tmp_path / "diag"), "--map", "A", *args]) == 0
    with Image.open(gif) as image:
        assert image.n_frames == len(frame_times(traj, 1, 3.0))
        image.seek(1)
        with_map = np.asarray(image.convert("RGB")).copy()
    assert main(["animate", str(tmp_path / "diag"), *args]) == 0
    with Image.open(gif) as image:
        image.seek(1)
        assert (np.asarray(image.convert("RGB")) != with_map).any()
    capsys.readouterr()
    for run_dir, robot, phrase in [
        ("plain", "A", "--map: the log has no map: its controller 'goal' gave no map"),
        ("diag", "Z", "--map: no robot 'Z'; the robots are A, B"),
    ]:
        assert main(["animate", str(tmp_path / run_dir), "--map", robot, "-o", str(gif)]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and phrase in err, err
