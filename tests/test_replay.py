"""The replay page (pure Python): self-contained, its payload decodes back to the run within
the quantisation step, it stays small, it is written atomically and it ships as package data."""

from __future__ import annotations

import dataclasses
import os
import re
import stat
import subprocess
import sys
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from fuzzynav.io import load_scenario
from fuzzynav.replay import (
    FIELD_DECIMALS,
    decode_replay,
    replay_html,
    write_replay,
)
from fuzzynav.scenario import Scenario
from fuzzynav.simulate import run
from fuzzynav.trajectory import Trajectory

ROOT = Path(__file__).resolve().parent.parent


def short_scenario(name: str = "replay-short") -> Scenario:
    """Two robots, a static and a moving obstacle and a wall; both arrive within 22 s."""
    return Scenario(
        name=name,
        time_limit=30,
        arena={"width": 60, "height": 40},
        robots=[
            {"name": "A", "start": (5, 20), "target": (55, 20)},
            {"name": "B", "start": (30, 4), "target": (30, 36)},
        ],
        static_obstacles=[{"name": "S1", "center": (20, 20), "radius": 3}],
        moving_obstacles=[
            {"name": "M1", "radius": 3, "vertices": [(45, 5), (45, 35)], "speeds": [0.4]}
        ],
        walls=[{"name": "W1", "a": (1, 2), "b": (1, 12)}],
    )


#: An L-shaped (concave) polygon obstacle: a bar along the floor and an arm up its left end.
L_SHAPE = [(20, 5), (40, 5), (40, 10), (26, 10), (26, 20), (20, 20)]


def polygon_scenario() -> Scenario:
    """One robot along y = 30; a concave polygon, a static disk, a wall and arena walls."""
    return Scenario(
        name="replay-polygon",
        time_limit=30,
        arena={"width": 60, "height": 40, "walls": True},
        robots=[{"name": "A", "start": (5, 30), "target": (55, 30)}],
        static_obstacles=[{"name": "S1", "center": (50, 12), "radius": 3}],
        polygon_obstacles=[{"name": "P1", "vertices": L_SHAPE}],
        walls=[{"name": "W1", "a": (8, 2), "b": (8, 12)}],
    )


@pytest.fixture(scope="module")
def traj() -> Trajectory:
    return run(short_scenario())


@pytest.fixture(scope="module")
def page(traj: Trajectory) -> str:
    return replay_html(traj)


def _close(decoded: np.ndarray, logged: np.ndarray, decimals: int, *, angle: bool = False):
    """Decoded values equal the logged ones within half a quantisation step (non-finite kept)."""
    assert decoded.shape == logged.shape
    np.testing.assert_array_equal(np.isnan(decoded), np.isnan(logged))
    np.testing.assert_array_equal(np.isposinf(decoded), np.isposinf(logged))
    np.testing.assert_array_equal(np.isneginf(decoded), np.isneginf(logged))
    fin = np.isfinite(logged)
    err = decoded[fin] - logged[fin]
    if angle:
        err = (err + 180.0) % 360.0 - 180.0
    half_step = 0.5 * 10.0**-decimals
    assert np.abs(err).max(initial=0.0) <= half_step * (1 + 1e-9) + 1e-12


# -- self-contained -----------------------------------------------------------------------


def test_page_loads_nothing_from_anywhere(page: str):
    assert "http://" not in page and "https://" not in page
    # no attribute that could fetch something: src/href/action/poster/srcset/... pointing out
    assert not re.search(r"""\b(?:src|href|action|poster|srcset|data|xlink:href)\s*=""", page)
    assert not re.search(r"url\(|@import", page)  # CSS fetches
    for api in ("fetch(", "XMLHttpRequest", "WebSocket", "EventSource", "sendBeacon", "import("):
        assert api not in page, api
    # every script is inline, and the browser is told to refuse every request anyway
    scripts = re.findall(r"<script\b[^>]*>", page)
    assert len(scripts) == 3 and all("src" not in s for s in scripts)
    assert "default-src 'none'" in page
    assert "connect-src" not in page


def test_page_structure(page: str):
    assert page.startswith("<!DOCTYPE html>")
    for element_id in ("view", "slider", "play", "speed", "clock", "panel", "polar", "wheels"):
        assert f'id="{element_id}"' in page, element_id
    for name in ("R", "Phi", "phi", "Psi", "D", "branch", "special", "x", "y", "vL", "vR"):
        assert f'id="value-{name}"' in page, name
    assert "window.fuzzynavReplay" in page
    assert "DecompressionStream" in page
    # the placeholders are all filled
    assert "/*@" not in page


def test_user_text_cannot_break_out_of_the_page(traj: Trajectory):
    evil = "</script><img src=x onerror=alert(1)>&amp;"
    scenario = short_scenario(name=evil)
    evil_traj = dataclasses.replace(traj, scenario=scenario)
    page = replay_html(evil_traj)
    assert evil not in page
    assert "<img" not in page
    title = re.search(r"<title>(.*?)</title>", page, re.S).group(1)
    assert "&lt;/script&gt;" in title
    assert decode_replay(page).meta["scene"]["name"] == evil


# -- the payload -------------------------------------------------------------------------


def test_payload_round_trips(traj: Trajectory, page: str):
    data = decode_replay(page)
    n_rows = traj.t.shape[0]
    np.testing.assert_array_equal(data.rows, np.arange(n_rows))
    np.testing.assert_array_equal(data.t, traj.t)
    np.testing.assert_array_equal(data.branch, traj.branch)
    np.testing.assert_array_equal(data.special, traj.special)
    _close(data.position, traj.pose[:, :, :2], FIELD_DECIMALS["position"])
    _close(data.heading, np.degrees(traj.pose[:, :, 2]), FIELD_DECIMALS["heading"], angle=True)
    assert data.heading.min() >= -180.0 and data.heading.max() < 180.0
    for name in ("wheels", "readings", "R", "Phi", "phi", "Psi", "D", "clearance"):
        _close(getattr(data, name), getattr(traj, name), FIELD_DECIMALS[name])
    _close(data.obstacles, traj.obstacles, FIELD_DECIMALS["obstacles"])
    # the run really has the cases the encoding must carry
    assert np.isinf(traj.R).any() and np.isfinite(traj.R).any() and np.isnan(traj.phi).any()

    meta = data.meta
    assert meta["n_rows"] == n_rows and meta["stride"] == 1 and meta["dt"] == traj.dt
    assert meta["robot_names"] == ["A", "B"] and meta["obstacle_names"] == ["M1"]
    assert meta["sensor_bearings_deg"][:3] == [0.0, 22.5, -22.5]
    assert meta["sensor_bearings_deg"][15] == -180.0
    assert [(e["time"], e["robot"], e["kind"]) for e in meta["events"]] == [
        (e.time, e.robot, e.kind) for e in traj.events
    ]
    scene = meta["scene"]
    assert scene["arena"] == {"width": 60, "height": 40, "walls": False}
    assert scene["static_obstacles"] == [{"name": "S1", "center": [20, 20], "radius": 3}]
    assert scene["moving_obstacles"][0]["vertices"] == [[45, 5], [45, 35]]
    assert scene["walls"] == [{"name": "W1", "a": [1, 2], "b": [1, 12]}]
    assert [r["target"] for r in scene["robots"]] == [[55, 20], [30, 36]]
    assert scene["config"]["sensor_range"] == traj.config.sensors.range


def test_payload_carries_every_non_finite_value_and_huge_numbers(traj: Trajectory):
    R = traj.R.copy()
    R[0, 0], R[1, 0], R[2, 0] = np.inf, -np.inf, np.nan
    Psi = traj.Psi.copy()
    Psi[3, 1] = 1e15  # does not fit int32 codes: stored as float64
    odd = dataclasses.replace(traj, R=R, Psi=Psi)
    data = decode_replay(replay_html(odd))
    fields = data.meta["payload"]["fields"]
    assert fields["R"]["dtype"] in ("i2", "i4") and fields["R"]["sentinels"]
    assert fields["Psi"]["dtype"] == "f8"
    _close(data.R, R, FIELD_DECIMALS["R"])
    np.testing.assert_array_equal(data.Psi, Psi)


def test_paper_dynamic_page_is_small():
    traj = run(load_scenario("paper-dynamic"))
    page = replay_html(traj)
    size = len(page.encode("utf-8"))
    print(f"paper-dynamic replay: {size} bytes ({traj.t.shape[0]} rows)")
    assert size < 500_000  # the target is "well under 2 MB"; today it is about 120 kB
    data = decode_replay(page)
    assert data.meta["stride"] == 1 and data.rows.shape == traj.t.shape
    _close(data.readings, traj.readings, FIELD_DECIMALS["readings"])


@pytest.mark.parametrize("name", ["paper-no-obstacles", "paper-static"])
def test_runs_without_moving_obstacles(name: str):
    traj = run(load_scenario(name))
    data = decode_replay(replay_html(traj))
    assert data.obstacles.shape == (traj.t.shape[0], 0, 2)
    _close(data.position, traj.pose[:, :, :2], FIELD_DECIMALS["position"])
    assert data.meta["scene"]["moving_obstacles"] == []


def test_max_bytes_decimates_and_keeps_the_last_row(traj: Trajectory):
    full = len(replay_html(traj, max_bytes=None).encode())
    budget = full - 1  # one byte too few for every row
    page = replay_html(traj, max_bytes=budget)
    assert len(page.encode()) <= budget
    data = decode_replay(page)
    stride = data.meta["stride"]
    n_rows = traj.t.shape[0]
    assert stride > 1
    assert data.rows[0] == 0 and data.rows[-1] == n_rows - 1
    np.testing.assert_array_equal(
        data.rows[:-1], np.arange(0, n_rows, stride)[: len(data.rows) - 1]
    )
    np.testing.assert_array_equal(data.t, traj.t[data.rows])
    _close(data.D, traj.D[data.rows], FIELD_DECIMALS["D"])
    with pytest.raises(ValueError, match="max_bytes"):
        replay_html(traj, max_bytes=1000)


def test_decode_rejects_other_pages():
    with pytest.raises(ValueError, match="not a fuzzynav replay"):
        decode_replay("<!DOCTYPE html><html><body>hello</body></html>")


# -- writing -----------------------------------------------------------------------------


def test_write_replay_returns_the_bytes_written(traj: Trajectory, page: str, tmp_path: Path):
    out = tmp_path / "replay.html"
    n = write_replay(traj, out)
    assert n == out.stat().st_size == len(page.encode("utf-8"))
    assert out.read_text(encoding="utf-8") == page
    assert sorted(p.name for p in tmp_path.iterdir()) == ["replay.html"]
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask  # not mkstemp's 0600
    out.chmod(0o640)
    write_replay(traj, out)
    assert stat.S_IMODE(out.stat().st_mode) == 0o640  # a replaced page keeps its mode


def test_write_replay_is_atomic(traj: Trajectory, tmp_path: Path, monkeypatch):
    out = tmp_path / "replay.html"
    out.write_text("old page")
    renames: list[tuple[str, str]] = []

    def failing_replace(src, dst):
        renames.append((os.fspath(src), os.fspath(dst)))
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OSError, match="disk full"):
        write_replay(traj, out)
    monkeypatch.undo()
    # the page went to a temporary file in the same folder, renamed onto the target ...
    assert len(renames) == 1
    assert Path(renames[0][0]).parent == tmp_path and Path(renames[0][1]) == out
    # ... and a failed rename leaves the old file and no temporary file behind
    assert out.read_text() == "old page"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["replay.html"]


# -- packaging and layering --------------------------------------------------------------

TEMPLATE_FILES = ("replay.html", "replay.js", "replay.css")


def test_template_files_are_package_data():
    folder = resources.files("fuzzynav") / "data" / "replay"
    for name in TEMPLATE_FILES:
        assert (folder / name).is_file(), name
    # pyproject's package-data globs must match them, or a wheel ships without them
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    patterns = config["tool"]["setuptools"]["package-data"]["fuzzynav"]
    package_dir = ROOT / "src" / "fuzzynav"
    shipped = {p.resolve() for pattern in patterns for p in package_dir.glob(pattern)}
    missing = [
        n for n in TEMPLATE_FILES if (package_dir / "data/replay" / n).resolve() not in shipped
    ]
    assert not missing, f"pyproject package-data {patterns} does not ship data/replay/{missing}"


def test_template_cannot_close_its_own_elements():
    folder = resources.files("fuzzynav") / "data" / "replay"
    assert "</script" not in (folder / "replay.js").read_text().lower()
    assert "</style" not in (folder / "replay.css").read_text().lower()


def test_replay_does_not_load_matplotlib():
    code = "import sys, fuzzynav.replay; print('matplotlib' in sys.modules)"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert res.stdout.strip() == "False"


def test_polygons_are_sent_as_polygons_not_as_wall_lines():
    """The page fills polygons: it gets their vertices, and their edges are not walls."""
    traj = run(polygon_scenario())
    scene = decode_replay(replay_html(traj)).meta["scene"]
    assert scene["polygon_obstacles"] == [{"name": "P1", "vertices": [list(v) for v in L_SHAPE]}]
    walls = [w["name"] for w in scene["walls"]]
    assert walls == ["W1", "arena-south", "arena-east", "arena-north", "arena-west"]
    # the simulator still senses and collides with every polygon edge
    assert sum(w.name == "P1" for w in traj.scenario.all_walls()) == len(L_SHAPE)
