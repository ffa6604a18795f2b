"""Polygon obstacles: validated as simple polygons, sensed and collided with exactly.

Oracles: shapely (GEOS) geometry for what the sensors see, the clearances and the layout
checks; exact integer orientation tests for what a simple polygon is; the closed-form
position at which a robot driving straight meets a known edge.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, event, given
from hypothesis import strategies as st
from pydantic import ValidationError
from shapely.geometry import LinearRing, LineString, Point, Polygon

from fuzzynav.config import SensorParams
from fuzzynav.controllers.base import Decision, Observation
from fuzzynav.errors import InputError
from fuzzynav.io import dump_scenario, parse_yaml, scenario_from_dict
from fuzzynav.scenario import PolygonObstacleSpec, Scenario
from fuzzynav.sensors import SENSOR_BEARINGS_RAD, read_sensors
from fuzzynav.simulate import run
from fuzzynav.trajectory import COLLIDED
from fuzzynav.world import Layout

#: A U-shaped (non-convex) polygon opening to the west: its pocket is x in [30, 46],
#: y in [24, 36]; the pocket's back wall is the edge x = 46.
U_SHAPE = [(30, 20), (50, 20), (50, 40), (30, 40), (30, 36), (46, 36), (46, 24), (30, 24)]


def robot(name: str = "R1", start: Any = (0, 0), target: Any = (50, 50), **kw: Any) -> dict:
    return {"name": name, "start": start, "target": target, **kw}


# -- random polygons ------------------------------------------------------------------------


@st.composite
def star_polygons(draw: st.DrawFn, box: float = 20.0) -> list[tuple[float, float]]:
    """A random simple polygon, star-shaped about a random centre (often non-convex)."""
    n = draw(st.integers(3, 9))
    cx = draw(st.floats(-box, box))
    cy = draw(st.floats(-box, box))
    gaps = draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n))
    radii = draw(st.lists(st.floats(1.0, 15.0), min_size=n, max_size=n))
    phase = draw(st.floats(0.0, 2 * math.pi))
    angles = phase + 2 * math.pi * np.cumsum(gaps) / sum(gaps)
    verts = [
        (cx + r * math.cos(a), cy + r * math.sin(a)) for a, r in zip(angles, radii, strict=True)
    ]
    try:
        PolygonObstacleSpec(name="P", vertices=verts)
    except ValidationError:
        assume(False)
    return verts


def cone_distance_oracle(
    origin: np.ndarray, direction: float, beta: float, reach: float, shape: Any
) -> float:
    """Distance from ``origin`` to the nearest point of the filled ``shape`` inside the beam
    (a cone of half-angle ``beta`` about ``direction``), if below ``reach``; else inf.

    The triangle (apex, two edge points at ``reach / cos(beta)``) contains the cone's
    sector of radius ``reach`` and lies inside the cone, so the distance to its
    intersection with the shape is the cone distance whenever that is below ``reach``.
    """
    length = reach / math.cos(beta) * 1.01
    tri = Polygon(
        [
            tuple(origin),
            tuple(
                origin + length * np.array([math.cos(direction - beta), math.sin(direction - beta)])
            ),
            tuple(
                origin + length * np.array([math.cos(direction + beta), math.sin(direction + beta)])
            ),
        ]
    )
    part = tri.intersection(shape)
    if part.is_empty:
        return math.inf
    d = Point(origin).distance(part)
    return d if d < reach else math.inf


def ray_sampled_distance(
    origin: np.ndarray, direction: float, beta: float, reach: float, rings: list[LinearRing]
) -> float:
    """Nearest boundary crossing over 41 rays sampled across the beam (inf if none)."""
    best = math.inf
    for a in np.linspace(direction - beta, direction + beta, 41):
        ray = LineString(
            [tuple(origin), tuple(origin + reach * np.array([math.cos(a), math.sin(a)]))]
        )
        for ring in rings:
            hit = ray.intersection(ring)
            if not hit.is_empty:
                best = min(best, Point(origin).distance(hit))
    return best


@given(
    polys=st.lists(star_polygons(), min_size=1, max_size=2),
    x=st.floats(-45, 45),
    y=st.floats(-45, 45),
    heading=st.floats(-math.pi, math.pi),
)
def test_polygons_are_sensed_exactly(polys, x, y, heading):
    shapes = [Polygon(v) for v in polys]
    assume(len(shapes) == 1 or shapes[0].distance(shapes[1]) > 0)
    origin = np.array([x, y])
    assume(all(not s.intersects(Point(origin)) for s in shapes))  # sensing from outside
    union = shapes[0] if len(shapes) == 1 else shapes[0].union(shapes[1])

    sc = Scenario(
        name="s",
        robots=[robot(start=(1000, 1000), target=(1100, 1000))],
        polygon_obstacles=[{"name": f"P{i + 1}", "vertices": v} for i, v in enumerate(polys)],
    )
    layout = Layout.from_scenario(sc, 4.0)
    assert layout.wall_kinds == ("polygon",) * sum(len(v) for v in polys)
    params = SensorParams()
    r = 4.0
    readings, hit = read_sensors(
        origin[None, :], np.array([heading]), np.array([r]), origin[None, :], np.array([r]),
        np.array([0]), layout.walls_a, layout.walls_b, params,
    )  # fmt: skip

    beta = math.radians(params.beam_half_angle)
    rho = params.range
    event(f"beams with an echo: {int((readings < rho).sum())}")
    for j, bearing in enumerate(SENSOR_BEARINGS_RAD):
        direction = heading + bearing
        d = cone_distance_oracle(origin, direction, beta, rho + r, union)
        assume(not math.isfinite(d) or abs(d - r - rho) > 1e-6)  # not on the range's edge
        expected = rho if not math.isfinite(d) else max(d - r, 0.0)
        assert readings[0, j] == pytest.approx(expected, abs=1e-7), (j, d)
        if expected < rho:
            name = layout.wall_names[hit[0, j] - 1]  # disk 0 is the robot itself
            owner = [s for s in shapes if s.exterior.distance(Point(origin)) <= d + 1e-7]
            assert name in {f"P{i + 1}" for i, s in enumerate(shapes) if s in owner}
            # every sampled ray of the beam meets the boundary no nearer than the exact value
            rings = [s.exterior for s in shapes]
            assert ray_sampled_distance(origin, direction, beta, rho + r, rings) >= d - 1e-7
        else:
            assert hit[0, j] == -1


def test_a_beam_sees_into_the_pocket_of_a_concave_polygon():
    """From the pocket's mouth (20, 30): a thin front beam reads the back wall x = 46; a
    30 deg cone reaches the arm y = 24 where its edge ray meets it (the corner (30, 24) is
    31 deg off axis); a 35 deg cone contains that corner, the nearest point."""
    sc = Scenario(name="u", robots=[robot(start=(20, 30), target=(0, 60))],
                  polygon_obstacles=[{"name": "U", "vertices": U_SHAPE}])  # fmt: skip
    layout = Layout.from_scenario(sc, 4.0)
    o = np.array([[20.0, 30.0]])

    def front(beta_deg: float) -> float:
        params = SensorParams(beam_half_angle=beta_deg)
        walls = layout.walls_a, layout.walls_b
        readings, _ = read_sensors(o, np.array([0.0]), np.array([4.0]), o, np.array([4.0]),
                                   np.array([0]), *walls, params)  # fmt: skip
        return float(readings[0, 0])

    assert front(0.0) == pytest.approx(46 - 20 - 4)
    assert front(30.0) == pytest.approx(6 / math.sin(math.radians(30)) - 4)
    assert front(35.0) == pytest.approx(math.hypot(10, 6) - 4)


# -- collisions ----------------------------------------------------------------------------


class Straight:
    """Drives every robot straight ahead at half speed."""

    def reset(self, n: int) -> None:
        pass

    def step(self, obs: Observation) -> Decision:
        n = obs.readings.shape[0]
        z = np.zeros(n)
        return Decision(
            np.full((n, 2), 0.5), np.zeros(n, np.int8), z, z, z, z, z, np.zeros(n, np.int8)
        )


def collision_scenario() -> Scenario:
    return Scenario(
        name="hits",
        time_limit=80,
        arena={"width": 120, "height": 80, "walls": True},
        robots=[
            # targets off their paths: driving straight, none arrives before a hit
            robot("R1", (5, 30), (100, 8), heading=0),  # into the U's pocket
            robot("R2", (5, 55), (110, 8), heading=0),  # into the wall W
            robot("R3", (5, 72), (90, 8), heading=0),  # into the arena's east side
        ],
        walls=[{"name": "W", "a": (25, 45), "b": (25, 65)}],
        polygon_obstacles=[{"name": "P1", "vertices": U_SHAPE}],
    )


def test_a_robot_driven_into_a_polygon_collides_at_the_right_tick_with_its_name():
    sc = collision_scenario()
    layout = Layout.from_scenario(sc, 4.0)
    assert layout.wall_kinds == ("wall",) * 5 + ("polygon",) * len(U_SHAPE)
    assert layout.wall_names[5:] == ("P1",) * len(U_SHAPE)
    traj = run(sc, controller=Straight())
    hits = {e.robot: e for e in traj.events if e.kind == "collision"}
    assert {k: (e.other, e.other_kind) for k, e in hits.items()} == {
        "R1": ("P1", "polygon"),
        "R2": ("W", "wall"),
        "R3": ("arena-east", "wall"),
    }
    x = traj.pose[:, 0, 0]
    assert np.all(traj.pose[:, 0, 1] == 30.0)  # straight along y = 30, the pocket's axis
    # closed form: the disk meets the back wall x = 46 once its centre passes x = 42
    k = int(np.argmax(x > 46 - 4))
    assert hits["R1"].time == pytest.approx(traj.t[k])
    # independent check with shapely on every logged pose before the hit
    u = Polygon(U_SHAPE)
    gaps = [u.exterior.distance(Point(p)) - 4 for p in traj.pose[:, 0, :2]]
    assert min(gaps[:k]) >= 0 > gaps[k]
    assert np.all(traj.branch[k:, 0] == COLLIDED)
    assert np.all(traj.pose[k:, 0] == traj.pose[k, 0])  # stopped for good
    m = traj.metrics()
    assert m["robots"][0]["outcome"] == "collided"


def test_clearance_to_polygons_matches_shapely():
    sc = collision_scenario()
    traj = run(sc, controller=Straight())
    u = Polygon(U_SHAPE)
    wall = LineString([(25, 45), (25, 65)])
    arena = LinearRing([(0, 0), (120, 0), (120, 80), (0, 80)])
    for k in range(0, traj.t.shape[0], 7):
        p = traj.pose[k, :, :2]
        c = Point(p[0])
        robots = min(math.dist(p[0], q) - 8 for q in p[1:])
        expected = min(u.exterior.distance(c) - 4, wall.distance(c) - 4,
                       arena.distance(c) - 4, robots)  # fmt: skip
        assert traj.clearance[k, 0] == pytest.approx(expected, abs=1e-9)


def test_the_navigator_drives_around_a_polygon(tmp_path: Path):
    """`fuzzynav run` on a YAML file with a polygon across the path: the robot arrives, the
    saved run reads the polygon back, and the path graph draws it."""
    from fuzzynav.cli import main
    from fuzzynav.runlog import load_run

    p = tmp_path / "poly.yaml"
    p.write_text(
        "name: poly\ntime_limit: 60\n"
        "robots:\n  - {name: R1, start: [0, 30], target: [80, 30]}\n"
        "polygon_obstacles:\n"
        "  - {name: P1, vertices: [[34, 22], [46, 28], [44, 38], [38, 33], [33, 38]]}\n"
    )
    out = tmp_path / "run"
    assert main(["run", str(p), "--out", str(out), "--quiet"]) == 0
    traj = load_run(out)
    assert traj.scenario.polygon_obstacles[0].vertices[1] == (46.0, 28.0)
    m = traj.metrics()
    assert m["success"]
    # it never touched the polygon (shapely on the logged path)
    shape = Polygon(traj.scenario.polygon_obstacles[0].vertices)
    assert min(shape.distance(Point(q)) for q in traj.pose[:, 0, :2]) > 4.0
    assert (out / "paths.png").stat().st_size > 0


# -- drawing ---------------------------------------------------------------------------------


def test_path_graph_and_replay_draw_polygons():
    import matplotlib

    matplotlib.use("Agg")
    from fuzzynav.plot.run import path_graph
    from fuzzynav.replay import decode_replay, replay_html

    traj = run(collision_scenario(), controller=Straight())
    art = path_graph(traj)
    assert len(art.polygons) == 1
    xy = np.asarray(art.polygons[0].get_xy())
    np.testing.assert_array_equal(xy[: len(U_SHAPE)], np.asarray(U_SHAPE, dtype=float))
    assert art.polygons[0].get_fill()
    assert Polygon(U_SHAPE).contains(Point(art.polygon_labels[0].get_position()))
    lo, hi = art.ax.get_xlim(), art.ax.get_ylim()
    assert lo[0] <= 30 and lo[1] >= 50 and hi[0] <= 20 and hi[1] >= 40
    labels = [t.get_text() for t in art.legend.get_texts()]
    assert "static obstacle" in labels

    scene = decode_replay(replay_html(traj)).meta["scene"]
    # the replay gets the polygon itself (drawn filled), not its edges as walls
    (poly,) = [p for p in scene["polygon_obstacles"] if p["name"] == "P1"]
    assert [tuple(v) for v in poly["vertices"]] == [tuple(map(float, v)) for v in U_SHAPE]
    assert not [w for w in scene["walls"] if w["name"] == "P1"]


# -- validation ------------------------------------------------------------------------------


def rejected(data: dict[str, Any], field: str, phrase: str) -> None:
    with pytest.raises(InputError) as info:
        scenario_from_dict(data, "my.yaml")
    err = info.value
    assert (err.file, err.field) == ("my.yaml", field), str(err)
    assert phrase in err.reason, str(err)
    assert "\n" not in str(err)


def with_polygons(*polys: Any, **kw: Any) -> dict[str, Any]:
    out: dict[str, Any] = {"name": "t", "robots": [robot()]}
    out["polygon_obstacles"] = [
        p if isinstance(p, dict) else {"name": f"P{i + 1}", "vertices": p}
        for i, p in enumerate(polys)
    ]
    out.update(kw)
    return out


SQUARE = [[20, 20], [30, 20], [30, 30], [20, 30]]


@pytest.mark.parametrize(
    ("data", "field", "phrase"),
    [
        (with_polygons(SQUARE, [[20, 20], [30, 30], [30, 20], [20, 30]]),
         "polygon_obstacles[1].vertices", "edge 0 (vertices[0] to vertices[1]) and edge 2"),
        (with_polygons([[20, 20], [30, 20]]), "polygon_obstacles[0].vertices",
         "at least 3 vertices, got 2"),
        (with_polygons([[20, 20], [30, 20], [40, 20]]), "polygon_obstacles[0].vertices",
         "not a simple polygon"),
        (with_polygons([[20, 20], [30, 20], [30, 30], [20, 20]]),
         "polygon_obstacles[0].vertices[3]", "do not repeat the first vertex"),
        (with_polygons([[20, 20], [30, 20], [30, 20], [20, 30]]),
         "polygon_obstacles[0].vertices[2]", "zero length"),
        (with_polygons([[20, 20], [30, 20], [25, 25], [30, 30], [20, 30], [25, 25]]),
         "polygon_obstacles[0].vertices", "not a simple polygon"),  # touches itself
        (with_polygons([[20, 20], [30, 20], [float("nan"), 30]]),
         "polygon_obstacles[0].vertices[2][0]", "finite"),
        (with_polygons([[20, 20], [30, 20], [30]]), "polygon_obstacles[0].vertices[2]",
         "2 numbers"),
        (with_polygons({"name": "P1", "vertices": SQUARE, "vertex": 1}),
         "polygon_obstacles[0].vertex", "did you mean 'vertices'"),
        (with_polygons({"name": "", "vertices": SQUARE}), "polygon_obstacles[0].name",
         "must not be empty"),
        (with_polygons({"name": "R1", "vertices": SQUARE}), "polygon_obstacles[0].name",
         "duplicate name 'R1'"),
        (with_polygons([[-5, -5], [5, -5], [5, 5], [-5, 5]]), "robots[0].start",
         "starts inside polygon obstacle 'P1'"),
        (with_polygons([[2, -5], [5, -5], [5, 5], [2, 5]]), "robots[0].start",
         "starts overlapping polygon obstacle 'P1' (distance 2 to its boundary < radius 4)"),
        (with_polygons([[45, 45], [55, 45], [55, 55], [45, 55]]), "robots[0].target",
         "unreachable: the target of robot 'R1' lies inside polygon obstacle 'P1'"),
        (with_polygons([[51, 40], [60, 40], [60, 60], [51, 60]]), "robots[0].target",
         "would overlap polygon obstacle 'P1' (distance 1 to its boundary"),
    ],
)  # fmt: skip
def test_bad_polygons_are_refused_naming_the_field(data, field, phrase):
    rejected(data, field, phrase)


def test_touching_a_polygon_is_allowed_and_polygons_round_trip_through_yaml():
    s = scenario_from_dict(with_polygons([[4, -5], [9, -5], [9, 5], [4, 5]]))  # start touches
    assert s.polygon_obstacles[0].vertices[0] == (4.0, -5.0)
    assert scenario_from_dict(parse_yaml(dump_scenario(s))) == s
    s = scenario_from_dict(with_polygons(U_SHAPE, arena={"walls": True},
                                         robots=[robot(start=(10, 10))],
                                         walls=[{"a": [60, 60], "b": [70, 70]}]))  # fmt: skip
    walls = s.all_walls()
    assert [w.name for w in walls][:5] == ["", "arena-south", "arena-east", "arena-north",
                                           "arena-west"]  # fmt: skip
    edges = walls[5:]
    assert [(e.a, e.b) for e in edges] == [
        (tuple(map(float, U_SHAPE[k])), tuple(map(float, U_SHAPE[(k + 1) % 8]))) for k in range(8)
    ]
    assert {e.name for e in edges} == {"P1"}
    assert s.wall_kinds() == ["wall"] * 5 + ["polygon"] * 8


@given(x=st.floats(0, 60), y=st.floats(10, 50), r=st.floats(0.5, 6))
def test_start_and_target_checks_agree_with_shapely_on_a_concave_polygon(x, y, r):
    """A robot may start (and end) in the U's pocket if it fits, never on or in the U."""
    u = Polygon(U_SHAPE)
    d = u.distance(Point(x, y))  # 0 inside the filled polygon
    assume(abs(d - r) > 1e-9)
    for key in ("start", "target"):
        spot = {"start": (x, y), "target": (100, 100)}
        if key == "target":
            spot = {"start": (100, 100), "target": (x, y)}
        data = with_polygons(U_SHAPE, robots=[robot(radius=r, **spot)])
        if d >= r:
            scenario_from_dict(data)
        else:
            rejected(data, f"robots[0].{key}", "polygon obstacle 'P1'")


def _orient(p: tuple[int, int], q: tuple[int, int], s: tuple[int, int]) -> int:
    v = (q[0] - p[0]) * (s[1] - p[1]) - (q[1] - p[1]) * (s[0] - p[0])
    return (v > 0) - (v < 0)


def _on(p: tuple[int, int], q: tuple[int, int], s: tuple[int, int]) -> bool:
    """``s`` on the segment p-q, given the three are collinear."""
    return (min(p[0], q[0]) <= s[0] <= max(p[0], q[0])
            and min(p[1], q[1]) <= s[1] <= max(p[1], q[1]))  # fmt: skip


def _meet(a: Any, b: Any, c: Any, d: Any) -> bool:
    """Closed segments a-b and c-d share a point (exact, integer coordinates)."""
    o1, o2, o3, o4 = _orient(a, b, c), _orient(a, b, d), _orient(c, d, a), _orient(c, d, b)
    if o1 != o2 and o3 != o4:
        return True
    return ((o1 == 0 and _on(a, b, c)) or (o2 == 0 and _on(a, b, d))
            or (o3 == 0 and _on(c, d, a)) or (o4 == 0 and _on(c, d, b)))  # fmt: skip


def _is_simple(v: list[tuple[int, int]]) -> bool:
    """Brute force: no repeated consecutive vertex; two consecutive edges share only their
    common vertex (they do not fold back onto each other); other edges share nothing."""
    n = len(v)
    if any(v[i] == v[(i + 1) % n] for i in range(n)):
        return False
    edges = [(v[i], v[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                # common vertex s, far ends x (of edge i) and y (of edge j)
                s, x, y = (v[j], v[i], v[(j + 1) % n]) if j == i + 1 else (v[0], v[1], v[n - 1])
                dot = (x[0] - s[0]) * (y[0] - s[0]) + (x[1] - s[1]) * (y[1] - s[1])
                if _orient(s, x, y) == 0 and dot > 0:
                    return False
            elif _meet(*edges[i], *edges[j]):
                return False
    return True


@given(st.lists(st.tuples(st.integers(0, 5), st.integers(0, 5)), min_size=3, max_size=6))
def test_simple_polygon_check_agrees_with_brute_force(vertices):
    simple = _is_simple(vertices)
    try:
        PolygonObstacleSpec(name="P", vertices=vertices)
        accepted = True
    except ValidationError:
        accepted = False
    event(f"simple: {simple}")
    assert accepted == simple, vertices
