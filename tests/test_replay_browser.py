"""The replay page in a real headless browser (Debian's chromium, driven by Playwright).

The page is loaded from ``file://``; every test fails on a console error, a page error or
any request other than the page itself. Robots are clicked at the screen position of
their *logged* world position, mapped through the page's view transform.

Skipped only when ``/usr/bin/chromium`` or Playwright for Python is missing (CI installs
both: ``scripts/install-test-deps.sh`` and the ``test`` extra).
"""

from __future__ import annotations

import base64
import contextlib
import math
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from test_replay import (  # the same short runs as the pure-Python tests
    polygon_scenario,
    short_scenario,
)

from fuzzynav.io import load_scenario
from fuzzynav.kinematics import body_center
from fuzzynav.replay import FIELD_DECIMALS, replay_html, write_replay
from fuzzynav.simulate import run
from fuzzynav.trajectory import BRANCHES, OA, SPECIAL_SITUATIONS, Trajectory

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]
VIEWPORT = {"width": 1280, "height": 800}


def _missing() -> str | None:
    if not (CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK)):
        return f"{CHROMIUM} is missing (install Debian's chromium: scripts/install-test-deps.sh)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError as exc:
        return f"Playwright for Python is missing ({exc}); pip install playwright"
    return None


SKIP_REASON = _missing()
if SKIP_REASON:
    print(f"tests/test_replay_browser.py skipped: {SKIP_REASON}", file=sys.stderr)
pytestmark = pytest.mark.skipif(SKIP_REASON is not None, reason=f"{SKIP_REASON}")


@pytest.fixture(scope="module")
def traj() -> Trajectory:
    return run(short_scenario())


@pytest.fixture(scope="module")
def replay_file(traj: Trajectory, tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("replay") / "replay.html"
    write_replay(traj, path)
    return path


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        yield b
        b.close()


class Page:
    """A loaded replay page and what it logged."""

    def __init__(self, page: Any, url: str) -> None:
        self.page = page
        self.url = url
        self.errors: list[str] = []
        self.requests: list[str] = []
        page.on("console", self._console)
        page.on("pageerror", lambda exc: self.errors.append(f"page error: {exc}"))
        page.on("request", lambda req: self.requests.append(req.url))

    def _console(self, msg: Any) -> None:
        if msg.type in ("error", "warning") or "Content Security Policy" in msg.text:
            self.errors.append(f"console {msg.type}: {msg.text}")

    def load(self) -> dict[str, Any]:
        self.page.goto(self.url)
        return self.js("window.fuzzynavReplay.ready")

    def js(self, expression: str, arg: Any = None) -> Any:
        return self.page.evaluate(expression, arg)

    def hook(self, call: str) -> Any:
        return self.page.evaluate(f"window.fuzzynavReplay.{call}")

    def canvas_png(self, element_id: str = "view") -> bytes:
        url = self.js(f"document.getElementById('{element_id}').toDataURL('image/png')")
        return base64.b64decode(url.split(",", 1)[1])

    def slide_to(self, row: int) -> None:
        """Move the time slider (trajectory row = slider position at stride 1)."""
        self.page.locator("#slider").fill(str(row))

    def check_clean(self) -> None:
        assert not self.errors, self.errors
        assert all(u == self.url for u in self.requests), self.requests


@contextlib.contextmanager
def _open(browser: Any, path: Path) -> Iterator[Page]:
    context = browser.new_context(viewport=VIEWPORT, device_scale_factor=1)
    try:
        p = Page(context.new_page(), path.as_uri())
        yield p
        p.check_clean()
    finally:
        context.close()


@pytest.fixture
def page(browser: Any, replay_file: Path) -> Iterator[Page]:
    with _open(browser, replay_file) as p:
        yield p


def _expected(value: float, decimals: int) -> str:
    """What the panel shows for a logged value: the quantised code with its decimals."""
    if math.isnan(value):
        return "\u2014"
    if math.isinf(value):
        return "\u221e" if value > 0 else "-\u221e"
    code = int(np.rint(value * 10**decimals))
    return f"{code / 10**decimals:.{decimals}f}"


def _expected_panel(traj: Trajectory, k: int, i: int) -> dict[str, str]:
    heading = (math.degrees(traj.pose[k, i, 2]) + 180.0) % 360.0 - 180.0
    return {
        "R": _expected(traj.R[k, i], FIELD_DECIMALS["R"]),
        "Phi": _expected(traj.Phi[k, i], FIELD_DECIMALS["Phi"]),
        "phi": _expected(traj.phi[k, i], FIELD_DECIMALS["phi"]),
        "Psi": _expected(traj.Psi[k, i], FIELD_DECIMALS["Psi"]),
        "D": _expected(traj.D[k, i], FIELD_DECIMALS["D"]),
        "clearance": _expected(traj.clearance[k, i], FIELD_DECIMALS["clearance"]),
        "x": _expected(traj.pose[k, i, 0], FIELD_DECIMALS["position"]),
        "y": _expected(traj.pose[k, i, 1], FIELD_DECIMALS["position"]),
        "theta": _expected(heading, FIELD_DECIMALS["heading"]),
        "vL": _expected(traj.wheels[k, i, 0], FIELD_DECIMALS["wheels"]),
        "vR": _expected(traj.wheels[k, i, 1], FIELD_DECIMALS["wheels"]),
        "branch": BRANCHES[traj.branch[k, i]],
        "special": SPECIAL_SITUATIONS[traj.special[k, i]],
    }


def _click_robot(p: Page, traj: Trajectory, k: int, i: int) -> None:
    centre = body_center(traj.pose[k], traj.config.robot.axle_offset)[i]
    x, y = p.hook(f"worldToScreen({centre[0]}, {centre[1]})")
    p.page.mouse.click(x, y)


def _interesting_tick(traj: Trajectory, i: int) -> int:
    """A row where robot i avoids with a finite R and a risk direction, far from others."""
    n = traj.n_robots
    for k in range(traj.t.shape[0]):
        others = [j for j in range(n) if j != i]
        far = all(np.hypot(*(traj.pose[k, i, :2] - traj.pose[k, j, :2])) > 12 for j in others)
        if traj.branch[k, i] == OA and np.isfinite(traj.R[k, i]) and far:
            if np.isfinite(traj.phi[k, i]):
                return k
    raise AssertionError("no interesting tick in the test run")


# -- tests -------------------------------------------------------------------------------


def test_loads_without_errors(page: Page, traj: Trajectory):
    info = page.load()
    n_rows = traj.t.shape[0]
    assert info == {"rows": n_rows, "nRows": n_rows, "robots": 2, "stride": 1}
    assert page.js("document.getElementById('status').hidden") is True
    assert page.page.locator("#slider").get_attribute("max") == str(n_rows - 1)
    assert page.page.locator("#panel").is_hidden()
    assert page.page.locator("#clock").inner_text() == "t = 0.0 s"
    assert page.page.locator("#robot-list li").count() == 2
    assert page.page.locator("#event-list li").count() == len(traj.events)


def test_slider_changes_the_drawn_frame(page: Page, traj: Trajectory):
    page.load()
    a, b = 40, 120
    page.slide_to(a)
    assert page.hook("tick()") == a
    frame_a = page.canvas_png()
    page.slide_to(b)
    assert page.hook("tick()") == b
    assert page.page.locator("#clock").inner_text() == f"t = {traj.t[b]:.1f} s"
    assert page.page.locator("#tick-label").inner_text() == f"tick {b} / {traj.t.shape[0] - 1}"
    frame_b = page.canvas_png()
    page.slide_to(a)
    frame_a_again = page.canvas_png()
    assert frame_a != frame_b
    assert frame_a == frame_a_again
    # the slider also moves with the keyboard, one tick at a time
    page.page.locator("#slider").focus()
    page.page.keyboard.press("ArrowRight")
    assert page.hook("tick()") == a + 1
    assert page.canvas_png() != frame_a


def test_clicking_a_robot_shows_its_values_live(page: Page, traj: Trajectory):
    page.load()
    i = 0
    k = _interesting_tick(traj, i)
    page.slide_to(k)
    _click_robot(page, traj, k, i)
    assert page.hook("selected()") == i
    assert page.page.locator("#panel").is_visible()
    assert page.page.locator("#panel-title").inner_text() == traj.robot_names[i]
    shown = page.hook("panelValues()")
    assert shown == _expected_panel(traj, k, i)
    # every number is the logged value to the digits shown
    for name, decimals in (("R", 2), ("Phi", 1), ("Psi", 1), ("D", 2)):
        logged = getattr(traj, name)[k, i]
        assert abs(float(shown[name]) - logged) <= 0.5 * 10**-decimals + 1e-9, name
    polar_k, wheels_k = page.canvas_png("polar"), page.canvas_png("wheels")

    # live: the panel follows the clock
    k2 = k + 25
    page.slide_to(k2)
    assert page.hook("panelValues()") == _expected_panel(traj, k2, i)
    assert page.canvas_png("polar") != polar_k  # other readings
    assert page.canvas_png("wheels") != wheels_k  # the cursor moved

    # clicking the other robot switches the panel; clicking empty ground closes it
    _click_robot(page, traj, k2, 1)
    assert page.hook("selected()") == 1
    assert page.hook("panelValues()") == _expected_panel(traj, k2, 1)
    x, y = page.hook("worldToScreen(58, 38)")
    page.page.mouse.click(x, y)
    assert page.hook("selected()") == -1
    assert page.page.locator("#panel").is_hidden()


def test_play_advances_time_and_pause_stops_it(page: Page, traj: Trajectory):
    page.load()
    page.slide_to(0)
    page.page.click("#play")
    assert page.hook("playing()") is True
    page.page.wait_for_function("() => window.fuzzynavReplay.tick() >= 5", timeout=5000)
    page.page.click("#play")
    assert page.hook("playing()") is False
    stopped = page.hook("tick()")
    page.page.wait_for_timeout(300)
    assert page.hook("tick()") == stopped
    assert page.page.locator("#slider").input_value() == str(stopped)

    # 8x: the last 6 s of the run take 0.75 s, and play stops at the end
    last = traj.t.shape[0] - 1
    page.slide_to(last - 60)
    page.page.select_option("#speed", "8")
    assert page.hook("speed()") == 8
    page.page.click("#play")
    page.page.wait_for_timeout(400)
    assert page.hook("time()") > traj.t[last - 60] + 1.5  # at 1x it would be 0.4 s
    page.page.wait_for_function("() => !window.fuzzynavReplay.playing()", timeout=10000)
    assert page.hook("tick()") == last
    assert page.hook("time()") == traj.t[last]


def test_wheel_zooms_about_the_cursor_and_drag_pans(page: Page):
    page.load()
    box = page.page.locator("#view").bounding_box()
    # whole pixels: mouse events carry integer client coordinates
    cx, cy = round(box["x"] + box["width"] * 0.3), round(box["y"] + box["height"] * 0.6)
    before = page.hook(f"screenToWorld({cx}, {cy})")
    scale = page.hook("view()")["scale"]
    page.page.mouse.move(cx, cy)
    page.page.mouse.wheel(0, -240)
    page.page.wait_for_function(f"() => window.fuzzynavReplay.view().scale > {scale}")
    after = page.hook(f"screenToWorld({cx}, {cy})")
    np.testing.assert_allclose(after, before, atol=1e-6)

    origin = page.hook("worldToScreen(10, 10)")
    frame = page.canvas_png()
    page.page.mouse.move(cx, cy)
    page.page.mouse.down()
    page.page.mouse.move(cx + 20, cy + 12, steps=4)
    page.page.mouse.move(cx + 40, cy + 25, steps=4)
    page.page.mouse.up()
    moved = page.hook("worldToScreen(10, 10)")
    np.testing.assert_allclose(np.subtract(moved, origin), [40, 25], atol=0.5)
    assert page.hook("selected()") == -1  # a drag is not a click
    assert page.canvas_png() != frame
    page.page.click("#fit")
    assert page.hook("view()")["scale"] < scale * 1.01


def test_screenshot_with_a_panel_open(page: Page, traj: Trajectory, tmp_path: Path):
    page.load()
    k = _interesting_tick(traj, 0)
    page.slide_to(k)
    _click_robot(page, traj, k, 0)
    assert page.page.locator("#panel").is_visible()
    out = tmp_path / "replay.png"
    page.page.screenshot(path=str(out))
    png = out.read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
    assert (width, height) == (VIEWPORT["width"], VIEWPORT["height"])


def test_a_decimated_page_shows_the_rows_it_kept(browser: Any, traj: Trajectory, tmp_path: Path):
    path = tmp_path / "decimated.html"
    full = len(replay_html(traj, max_bytes=None).encode())
    write_replay(traj, path, max_bytes=full - 1)
    with _open(browser, path) as p:
        info = p.load()
        stride = info["stride"]
        assert stride > 1 and info["nRows"] == traj.t.shape[0]
        rows = p.hook("rows()")
        assert rows[0] == 0 and rows[-1] == traj.t.shape[0] - 1
        k = 5 * stride + 1  # not kept: the page shows the kept row before it
        assert p.hook(f"setTick({k})") == 5 * stride
        p.hook("selectRobot(0)")
        assert p.hook("panelValues()") == _expected_panel(traj, 5 * stride, 0)
        assert f"1 row in {stride}" in p.page.locator("#run-info").inner_text()


@pytest.mark.parametrize("name", ["paper-dynamic", "paper-no-obstacles"])
def test_paper_scenario_pages_in_the_browser(browser: Any, tmp_path: Path, name: str):
    traj = run(load_scenario(name))
    path = tmp_path / f"{name}.html"
    size = write_replay(traj, path)
    print(f"{name} replay: {size} bytes")
    with _open(browser, path) as p:
        info = p.load()
        assert info["rows"] == traj.t.shape[0] == info["nRows"]
        k = traj.t.shape[0] // 2
        p.hook(f"setTick({k})")
        assert p.hook("tick()") == k
        for i in range(traj.n_robots):
            p.hook(f"selectRobot({i})")
            assert p.hook("panelValues()") == _expected_panel(traj, k, i)
        p.hook("play()")
        p.page.wait_for_function(f"() => window.fuzzynavReplay.tick() > {k}", timeout=5000)
        p.hook("pause()")


def _pixels(p: Page, points: list[tuple[float, float]]) -> list[list[int]]:
    """RGBA of the view canvas at each world point (x, y) [units], from one readback
    (several ``getImageData`` calls make Chromium warn)."""
    return p.js(
        """(points) => {
            const c = document.getElementById('view');
            const r = c.getBoundingClientRect();
            const img = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
            return points.map(([x, y]) => {
                const [px, py] = window.fuzzynavReplay.worldToScreen(x, y);
                const i = Math.floor((px - r.left) * c.width / r.width);
                const j = Math.floor((py - r.top) * c.height / r.height);
                return Array.from(img.slice(4 * (j * c.width + i), 4 * (j * c.width + i) + 4));
            });
        }""",
        points,
    )


def test_polygons_are_filled_like_disks(browser: Any, tmp_path: Path):
    """Inside the L-shaped polygon the canvas has the disks' fill; in its notch it does not."""
    path = tmp_path / "polygon.html"
    write_replay(run(polygon_scenario()), path)
    inside = [(23.3, 16.7), (36.7, 7.3), (21.1, 6.1)]  # the arm, the bar, a corner
    with _open(browser, path) as p:
        p.load()
        # inside S1 (radius 3) clear of its name; in the notch of the L (outside it)
        disk, ground, *polygon = _pixels(p, [(50.3, 13.7), (33.3, 16.7), *inside])
        assert disk != ground
        assert polygon == [disk] * len(inside)
        legend = p.page.locator("#legend").inner_text()
        assert "polygon" in legend and "wall" in legend
        assert "polygon" in p.page.locator("#run-info").inner_text()


def test_legend_names_only_the_bodies_the_scene_has(page: Page):
    page.load()  # the short run: a wall and no polygon
    legend = page.page.locator("#legend").inner_text()
    assert "wall" in legend and "polygon" not in legend


def test_a_subsampled_log_is_labelled_with_its_ticks(browser: Any, tmp_path: Path):
    """A run logged every 5th tick: row j is tick 5 j, and the label says so."""
    sub = run(short_scenario(), log_every=5)
    path = tmp_path / "every5.html"
    write_replay(sub, path)
    with _open(browser, path) as p:
        p.load()
        last = round(sub.t[-1] / sub.dt)
        assert p.hook("setTick(12)") == 12
        assert p.page.locator("#tick-label").inner_text() == f"tick 60 / {last}"
        assert p.page.locator("#clock").inner_text() == "t = 6.0 s"


def test_pedestrians_are_drawn_where_logged_and_not_once_gone(browser: Any, tmp_path: Path):
    """A run with two pedestrians: the page draws each at its logged centre (its fill at
    that pixel), a dashed outline for the blind one, and nothing once one has left."""
    from fuzzynav.scenario import Scenario

    sc = Scenario(
        name="crowd-page",
        time_limit=12,
        robots=[{"name": "R1", "start": (10, 50), "target": (90, 50)}],
        pedestrians=[
            {"name": "H1", "start": (50, 10), "goal": (50, 40), "preferred_speed": 4},
            {"name": "H2", "start": (80, 90), "goal": (80, 20), "sees_robots": False},
        ],
    )
    traj = run(sc)
    gone = int(np.flatnonzero(np.isnan(traj.pedestrians[:, 0, 0]))[0])
    path = tmp_path / "crowd.html"
    write_replay(traj, path)
    with _open(browser, path) as p:
        p.load()
        assert "pedestrian" in p.page.locator("#legend").inner_text()
        assert "2 pedestrians" in p.page.locator("#run-info").inner_text()
        for k in (0, gone - 1, gone):
            assert p.hook(f"setTick({k})") == k
            want = [
                None if np.isnan(c).any() else [round(float(v), 2) for v in c]
                for c in traj.pedestrians[k]
            ]
            got = p.hook("pedestrians()")
            assert [None if g is None else [round(v, 2) for v in g] for g in got] == want
        p.hook("setTick(0)")
        h1 = [float(v) for v in traj.pedestrians[0, 0]]
        fill, ground = _pixels(p, [(h1[0] + 1.0, h1[1] + 1.0), (h1[0] + 8.0, h1[1] + 8.0)])
        assert fill[:3] == [196, 181, 253] and ground != fill  # #c4b5fd, the pedestrians'
    with _open(browser, path) as p:  # a fresh page: one readback each (Chromium warns)
        p.load()
        p.hook(f"setTick({gone})")
        h1_last = [float(v) for v in traj.pedestrians[gone - 1, 0]]
        (after,) = _pixels(p, [(h1_last[0], h1_last[1])])
        assert after[:3] != [196, 181, 253]  # where H1 was last, nothing is drawn


def test_a_moving_polygon_is_drawn_where_it_is_at_the_shown_row(browser: Any, tmp_path: Path):
    """The rotating box of tests/test_moving_polygons.py at two rows: a point inside it at
    row 20 (t = 2 s) has the moving bodies' fill; at row 60 the box has moved on."""
    from test_moving_polygons import corners, drawn_scenario

    sc = drawn_scenario()
    path = tmp_path / "moving-polygon.html"
    write_replay(run(sc), path)
    box = corners(sc, 2.0)  # origin (28, 50), turned 180 deg
    inner = tuple(0.8 * box[0] + 0.2 * box[2])  # off the centre, where the name is
    outer = (28.0, 54.5)  # 1.5 units above the box
    with _open(browser, path) as p:  # one readback per page (more make Chromium warn)
        p.load()
        p.hook("setTick(20)")
        fill, ground = _pixels(p, [inner, outer])
        assert fill[:3] == [0x47, 0x55, 0x69]  # #475569, as the moving disks
        assert ground != fill
        assert "moving polygon" in p.page.locator("#legend").inner_text()
        assert "1 moving polygon" in p.page.locator("#run-info").inner_text()
    with _open(browser, path) as p:
        p.load()
        p.hook("setTick(60)")
        (later,) = _pixels(p, [inner])
        assert later == ground
