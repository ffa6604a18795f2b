"""Moving polygons: rigid polygons travelling polylines and rotating, sensed and collided
with exactly; and the continuous (swept) collision check.

Oracles: shapely (GEOS) for the polygons' world poses (``affinity.rotate`` and
``translate`` of the spec, with the body origin's position walked along the path by a
plain loop), for what the sensors see (the cone clipped against the polygon, as in
tests/test_polygons.py) and for when a robot's disk meets a polygon; closed forms for the
tick at which a fast body crossing a robot touches it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError
from shapely import affinity
from shapely.geometry import Point, Polygon

from fuzzynav.config import Config, SensorParams
from fuzzynav.errors import InputError
from fuzzynav.io import dump_scenario, parse_yaml, scenario_from_dict
from fuzzynav.polygon_motion import PolygonMotion
from fuzzynav.scenario import MovingPolygonSpec, Scenario
from fuzzynav.sensors import SENSOR_BEARINGS_RAD, read_sensors
from fuzzynav.sim import Simulator
from fuzzynav.world import Layout

V_MAX = 4.0


def robot(name: str = "R1", start: Any = (0, 0), target: Any = (90, 90), **kw: Any) -> dict:
    return {"name": name, "start": start, "target": target, **kw}


@st.composite
def body_polygons(draw: st.DrawFn) -> list[tuple[float, float]]:
    """A random simple polygon about the body origin (star-shaped, often non-convex)."""
    n = draw(st.integers(3, 8))
    gaps = draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n))
    radii = draw(st.lists(st.floats(1.0, 8.0), min_size=n, max_size=n))
    phase = draw(st.floats(0.0, 2 * math.pi))
    cx, cy = draw(st.floats(-2, 2)), draw(st.floats(-2, 2))
    angles = phase + 2 * math.pi * np.cumsum(gaps) / sum(gaps)
    verts = [
        (cx + r * math.cos(a), cy + r * math.sin(a)) for a, r in zip(angles, radii, strict=True)
    ]
    assume(Polygon(verts).is_valid)
    return verts


@st.composite
def moving_polygons(draw: st.DrawFn) -> dict[str, Any]:
    verts = draw(body_polygons())
    n = draw(st.integers(2, 4))
    path = draw(
        st.lists(
            st.tuples(st.floats(0, 100), st.floats(0, 100)), min_size=n, max_size=n, unique=True
        )
    )
    segs = 2 if n == 2 else n
    for k in range(segs if n > 2 else 1):
        assume(math.dist(path[k], path[(k + 1) % n]) > 1.0)
    speeds = draw(st.lists(st.floats(0.1, 3.0), min_size=segs, max_size=segs))
    spec: dict[str, Any] = {"name": "M", "vertices": verts, "path": path, "speeds": speeds}
    if draw(st.booleans()):
        spec["heading"] = "path"
    else:
        spec["heading"] = draw(st.floats(-360, 360))
        spec["angular_speed"] = draw(st.floats(-180, 180))
    return spec


def origin_oracle(spec: MovingPolygonSpec, t: float) -> tuple[float, float, int]:
    """The body origin at ``t`` [s] and the segment it travels, walked step by step."""
    pts = list(spec.path)
    segs = [(pts[0], pts[1]), (pts[1], pts[0])] if len(pts) == 2 else [
        (pts[k], pts[(k + 1) % len(pts)]) for k in range(len(pts))
    ]  # fmt: skip
    durations = [
        math.dist(a, b) / (s * V_MAX) for (a, b), s in zip(segs, spec.segment_speeds(), strict=True)
    ]
    tau = math.fmod(t, sum(durations))
    for k, ((a, b), d) in enumerate(zip(segs, durations, strict=True)):
        if tau < d or k == len(segs) - 1:
            f = min(tau / d, 1.0)
            return a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), k
        tau -= d
    raise AssertionError  # pragma: no cover


def shapely_polygon(spec: MovingPolygonSpec, t: float) -> Polygon:
    """The polygon at ``t``: the spec's body polygon rotated about the body origin, then
    translated to the origin's place on its path (shapely's own trigonometry)."""
    x, y, k = origin_oracle(spec, t)
    if spec.follows_path:
        pts = list(spec.path)
        a, b = (pts[k], pts[(k + 1) % len(pts)]) if len(pts) > 2 else [
            (pts[0], pts[1]), (pts[1], pts[0])
        ][k]  # fmt: skip
        angle = math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))
    else:
        angle = float(spec.heading) + (spec.angular_speed or 0.0) * t
    body = Polygon(spec.vertices)
    return affinity.translate(affinity.rotate(body, angle, origin=(0, 0)), x, y)


# -- poses -----------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(spec=moving_polygons(), t=st.floats(0.0, 500.0))
def test_world_vertices_match_shapely_at_random_times(spec, t):
    mp = MovingPolygonSpec(**spec)
    motion = PolygonMotion.from_specs([mp], V_MAX)
    x, y, _ = origin_oracle(mp, t)
    # away from a segment's end, where a rounding can pick either segment
    o = motion.origins
    tau = math.fmod(t, float(o.period[0]))
    assume(np.abs(o.t_start[0][np.isfinite(o.durations[0])] - tau).min() > 1e-6)
    got = motion.vertices(t)
    want = np.asarray(shapely_polygon(mp, t).exterior.coords)[:-1]
    assert got.shape == want.shape
    assert got == pytest.approx(want, abs=1e-7)
    _, b = motion.edges(t)
    assert b == pytest.approx(np.roll(want, -1, axis=0), abs=1e-7)
    assert motion.poses(t)[0, :2] == pytest.approx([x, y], abs=1e-9)


@settings(max_examples=40, deadline=None)
@given(spec=moving_polygons(), t=st.floats(0.0, 200.0))
def test_corner_velocities_are_the_derivative_of_the_corners(spec, t):
    mp = MovingPolygonSpec(**spec)
    motion = PolygonMotion.from_specs([mp], V_MAX)
    o, h = motion.origins, 1e-5
    tau = math.fmod(t, float(o.period[0]))
    assume(np.abs(o.t_start[0][np.isfinite(o.durations[0])] - tau).min() > 10 * h)
    assume(float(o.period[0]) - tau > 10 * h)
    central = (shapely_polygon(mp, t + h), shapely_polygon(mp, t - h))
    a, b = (np.asarray(c.exterior.coords)[:-1] for c in central)
    assert motion.corner_velocities(t) == pytest.approx((a - b) / (2 * h), abs=1e-4)


def test_heading_path_turns_at_the_ends_of_a_back_and_forth_path():
    mp = MovingPolygonSpec(
        name="M", vertices=[(-2, -1), (2, -1), (3, 0), (2, 1), (-2, 1)],
        path=[(10, 10), (30, 10)], speeds=[0.5], heading="path",
    )  # fmt: skip
    motion = PolygonMotion.from_specs([mp], V_MAX)  # 10 s out, 10 s back
    assert motion.poses(5.0)[0] == pytest.approx([20, 10, 0.0])
    assert motion.poses(15.0)[0] == pytest.approx([20, 10, -math.pi])  # [-pi, pi)
    assert motion.vertices(15.0)[2] == pytest.approx([17, 10])  # the nose points west


# -- sensing and collisions ------------------------------------------------------------------


def cone_distance_oracle(origin, direction, beta, reach, shape) -> float:
    """Nearest point of the filled ``shape`` inside the cone (below ``reach``, else inf):
    the cone's triangle clipped against the shape (as tests/test_polygons.py)."""
    length = reach / math.cos(beta) * 1.01
    angles = [direction - beta, direction + beta]
    corners = [tuple(origin + length * np.array([math.cos(a), math.sin(a)])) for a in angles]
    part = Polygon([tuple(origin), *corners]).intersection(shape)
    if part.is_empty:
        return math.inf
    d = Point(origin).distance(part)
    return d if d < reach else math.inf


@settings(max_examples=40, deadline=None)
@given(
    spec=moving_polygons(),
    t=st.floats(0.0, 200.0),
    dx=st.floats(-30, 30),
    dy=st.floats(-30, 30),
    heading=st.floats(-math.pi, math.pi),
)
def test_readings_against_a_moving_polygon_match_shapely(spec, t, dx, dy, heading):
    mp = MovingPolygonSpec(**spec)
    shape = shapely_polygon(mp, t)
    x, y, _ = origin_oracle(mp, t)
    origin = np.array([x + dx, y + dy])  # near the polygon
    assume(shape.distance(Point(origin)) > 1e-6)  # sensing from outside
    sc = Scenario(
        name="s", robots=[robot(start=(1000, 1000), target=(1100, 1000))], moving_polygons=[spec]
    )
    layout = Layout.from_scenario(sc, V_MAX).at(t)
    assert layout.wall_kinds == ("moving-polygon",) * len(mp.vertices)
    params, r = SensorParams(), 4.0
    readings, hit = read_sensors(
        origin[None, :], np.array([heading]), np.array([r]), origin[None, :], np.array([r]),
        np.array([0]), layout.walls_a, layout.walls_b, params,
    )  # fmt: skip
    beta, rho = math.radians(params.beam_half_angle), params.range
    event(f"beams with an echo: {min(int((readings < rho).sum()), 4)}+")
    for j, bearing in enumerate(SENSOR_BEARINGS_RAD):
        d = cone_distance_oracle(origin, heading + bearing, beta, rho + r, shape)
        assume(not math.isfinite(d) or abs(d - r - rho) > 1e-6)
        expected = rho if not math.isfinite(d) else max(d - r, 0.0)
        assert readings[0, j] == pytest.approx(expected, abs=1e-6), (j, d)
        if expected < rho:
            assert layout.wall_names[hit[0, j] - 1] == "M"


def standing_run(sc: Scenario, config: Config | None = None) -> Simulator:
    """Run ``sc`` with every robot standing still; return the simulator at the end."""
    sim = Simulator(sc, config)
    sim.reset()
    while not sim.done:
        sim.step(np.zeros((sim.n_robots, 2)))
    return sim


@settings(max_examples=25, deadline=None)
@given(spec=moving_polygons(), x=st.floats(10, 90), y=st.floats(10, 90))
def test_a_robot_collides_exactly_when_shapely_says_its_disk_meets_the_polygon(spec, x, y):
    r, dt, limit = 4.0, 0.1, 6.0
    mp = MovingPolygonSpec(**spec)
    ticks = np.arange(round(limit / dt) + 1)
    gaps = []
    for k in ticks:
        shape = shapely_polygon(mp, round(k * dt, 9))
        inside = shape.contains(Point(x, y))
        gaps.append(-1.0 if inside else shape.exterior.distance(Point(x, y)) - r)
    gaps = np.array(gaps)
    assume(gaps[0] > 1e-6)  # a valid start
    assume(np.abs(gaps).min() > 1e-6)  # no touching within rounding
    sc = Scenario(
        name="c", time_limit=limit, robots=[robot(start=(x, y), target=(x + 200, y))],
        moving_polygons=[spec],
    )  # fmt: skip
    sim = standing_run(sc)
    hits = np.flatnonzero(gaps < 0)
    event("collision" if hits.size else "no collision")
    if hits.size == 0:
        assert sim.events == ()
    else:
        (ev,) = sim.events
        assert (ev.kind, ev.other, ev.other_kind) == ("collision", "M", "moving-polygon")
        assert ev.time == pytest.approx(hits[0] * dt)


def test_a_robot_swallowed_by_a_big_fast_polygon_collides():
    # a 40 x 40 square jumps 20 units a tick: at t = 0.5 the robot (r = 4) is deep inside,
    # more than 4 units from every edge; the tick check still sees it (containment)
    sc = Scenario(
        name="big", time_limit=1.0, robots=[robot(start=(60, 50), target=(200, 50))],
        moving_polygons=[{
            "name": "M", "vertices": [(-20, -20), (20, -20), (20, 20), (-20, 20)],
            "path": [(-50, 50), (250, 50)], "speeds": [50],
        }],
    )  # fmt: skip
    (ev,) = standing_run(sc).events
    assert (ev.time, ev.other, ev.other_kind) == (0.5, "M", "moving-polygon")


# -- continuous collision checking -----------------------------------------------------------


def bullet_world(body: str) -> Scenario:
    """A robot (r = 4) standing at (50, 50) and a body crossing it at 120 units/s (12 units a
    tick > 2 r + its size): at the ticks it is 6 units before and 6 units past the robot's
    centre, never overlapping; between t = 0.5 and 0.6 it passes through."""
    kw: dict[str, Any] = {}
    if body == "disk":
        kw["moving_obstacles"] = [
            {"name": "B", "radius": 0.5, "vertices": [(50, -16), (50, 116)], "speeds": [30]}
        ]
    else:  # a thin plank, 8 units wide across the motion, 1 unit thick, spinning
        kw["moving_polygons"] = [{
            "name": "B", "vertices": [(-0.5, -4), (0.5, -4), (0.5, 4), (-0.5, 4)],
            "path": [(50, -16), (50, 116)], "speeds": [30], "heading": 90, "angular_speed": 1,
        }]  # fmt: skip
    return Scenario(
        name="bullet", time_limit=2.0, robots=[robot(start=(50, 50), target=(90, 90))], **kw
    )


@pytest.mark.parametrize("body", ["disk", "polygon"])
def test_a_body_crossing_a_robot_within_one_tick_collides_only_with_continuous_checking(body):
    sc = bullet_world(body)
    off = standing_run(sc, Config(collisions={"continuous": False}))
    assert off.events == ()  # the tunnelling: missed at every tick
    assert (off.clearance > 0).all()
    on = standing_run(sc, Config(collisions={"continuous": True}))
    (ev,) = on.events
    kind = "moving" if body == "disk" else "moving-polygon"
    assert (ev.time, ev.robot, ev.kind, ev.other, ev.other_kind) == (
        0.6,
        "R1",
        "collision",
        "B",
        kind,
    )


def test_continuous_checking_finds_a_graze_between_ticks_and_no_more():
    # a fast disk passing 4.2 from the robot's centre (< 4 + 0.5) between two ticks, 7.3
    # away at both: a collision at the tick of the graze; 4.6 away (a gap of 0.1): none
    sc = Scenario(
        name="graze", time_limit=2.0, robots=[robot(start=(50, 50), target=(90, 90))],
        moving_obstacles=[
            {"name": "B", "radius": 0.5, "vertices": [(54.2, -16), (54.2, 116)], "speeds": [30]}
        ],
    )  # fmt: skip
    assert standing_run(sc, Config(collisions={"continuous": False})).events == ()
    (ev,) = standing_run(sc, Config(collisions={"continuous": True})).events
    assert (ev.time, ev.other) == (0.6, "B")
    # and one that passes 4.6 away (gap 0.1) is not a collision
    far = sc.model_copy(
        update={
            "moving_obstacles": [
                sc.moving_obstacles[0].model_copy(update={"vertices": [(54.6, -16), (54.6, 116)]})
            ]
        }
    )
    assert standing_run(far, Config(collisions={"continuous": True})).events == ()


# -- validation --------------------------------------------------------------------------------

BOX = [[-3, -2], [3, -2], [3, 2], [-3, 2]]


def with_movers(*movers: dict[str, Any]) -> dict[str, Any]:
    base = {"name": "M1", "vertices": BOX, "path": [[50, 20], [50, 80]], "speeds": [0.5]}
    return {
        "name": "t",
        "robots": [robot(start=(10, 10), target=(90, 10))],
        "moving_polygons": [base | m for m in movers],
    }


@pytest.mark.parametrize(
    ("data", "field", "phrase"),
    [
        (with_movers({"vertices": [[0, 0], [1, 0]]}), "moving_polygons[0].vertices",
         "at least 3 vertices, got 2"),
        (with_movers({"vertices": [[0, 0], [2, 2], [2, 0], [0, 2]]}),
         "moving_polygons[0].vertices", "not a simple polygon"),
        (with_movers({"vertices": [[0, 0], [1, 0], [1, 0], [0, 1]]}),
         "moving_polygons[0].vertices[2]", "zero length"),
        (with_movers({"vertices": [[0, 0], [1, 0], [float("inf"), 1]]}),
         "moving_polygons[0].vertices[2][0]", "finite"),
        (with_movers({"path": [[50, 20]]}), "moving_polygons[0].path", "at least 2"),
        (with_movers({"path": [[50, 20], [50, 20]]}), "moving_polygons[0].path[1]",
         "zero length"),
        (with_movers({"speeds": [1, 2, 3]}), "moving_polygons[0].speeds", "1 value or one per"),
        (with_movers({"speeds": [0]}), "moving_polygons[0].speeds[0]", "greater than 0"),
        (with_movers({"heading": "along"}), "moving_polygons[0].heading",
         "expected a number [deg] or 'path', got 'along'"),
        (with_movers({"heading": float("nan")}), "moving_polygons[0].heading", "finite"),
        (with_movers({"heading": "path", "angular_speed": 10}),
         "moving_polygons[0].angular_speed", "left out with 'heading: path'"),
        (with_movers({"angular_speed": True}), "moving_polygons[0].angular_speed", "number"),
        (with_movers({"spin": 3}), "moving_polygons[0].spin", "unknown key"),
        (with_movers({"name": "R1"}), "moving_polygons[0].name", "duplicate name 'R1'"),
        (with_movers({"path": [[12, 10], [50, 80]]}), "robots[0].start",
         "starts overlapping moving polygon 'M1' at t = 0"),
        (with_movers({"path": [[14, 13], [50, 80]], "heading": "path"}), "robots[0].start",
         "starts overlapping moving polygon 'M1' at t = 0 (distance"),
    ],
)  # fmt: skip
def test_bad_moving_polygons_are_refused_naming_the_field(data, field, phrase):
    with pytest.raises(InputError) as info:
        scenario_from_dict(data, "my.yaml")
    err = info.value
    assert (err.file, err.field) == ("my.yaml", field), str(err)
    assert phrase in err.reason, str(err)
    assert "\n" not in str(err)


def test_moving_polygons_round_trip_through_yaml():
    sc = scenario_from_dict(with_movers({"angular_speed": 30}, {"name": "M2", "heading": "path"}))
    assert scenario_from_dict(parse_yaml(dump_scenario(sc))) == sc
    with pytest.raises(ValidationError):
        MovingPolygonSpec(name="x", vertices=BOX, path=[(0, 0), (1, 0)], speeds=[1], heading=None)


def test_the_start_check_uses_the_pose_at_time_zero():
    # heading: path turns the 6 x 4 box along the path: a robot 2.5 units beside the path
    # overlaps the box only when the box lies across the path (heading 90)
    clear = with_movers({"path": [[10, 20], [80, 20]], "heading": "path"})
    clear["robots"] = [robot(start=(10, 26.5), target=(90, 90))]
    scenario_from_dict(clear)  # box along x: half-height 2, gap 4.5 - 4 = 0.5
    across = with_movers({"path": [[10, 20], [80, 20]], "heading": 90})
    across["robots"] = clear["robots"]
    with pytest.raises(InputError, match=r"robots\[0\]\.start"):
        scenario_from_dict(across)  # box across: half-height 3, gap -0.5


# -- the batched worlds ----------------------------------------------------------------------


def test_the_batched_worlds_refuse_moving_polygons_and_continuous_checking():
    from fuzzynav.sim.batch import BatchSimulator
    from fuzzynav.simulate import run

    plain = Scenario(name="p", robots=[robot(start=(10, 10), target=(30, 10))])
    movers = scenario_from_dict(with_movers({"angular_speed": 30}))
    with pytest.raises(ValueError, match=r"^scenarios\[1\]: moving_polygons: "):
        BatchSimulator([plain, movers])
    with pytest.raises(ValueError, match=r"^config.collisions.continuous: "):
        BatchSimulator([plain], Config(collisions={"continuous": True}))
    # run() (the Simulator) runs them: the robot drives below the spinning box's path
    traj = run(movers, Config(collisions={"continuous": True}), seed=0)
    assert traj.outcome() == "1 arrived"
    mp = movers.moving_polygons[0]
    poses = zip(traj.t, traj.pose[:, 0, :2], strict=True)
    gaps = [shapely_polygon(mp, t).distance(Point(*p)) for t, p in poses]
    assert min(gaps) > 4.0


def test_the_collision_option_leaves_the_config_hash_alone_while_it_is_off():
    from fuzzynav.bench.suite import config_hash

    # the hash of the default configuration since 02521cd (tests/test_bench.py)
    want = "cb7c35766c962a7f2738faf9fb649377c2c3a911a67618164b29a2cc5e678558"
    assert config_hash(Config(collisions={"continuous": False})) == want
    assert config_hash(Config(collisions={"continuous": True})) != want


# -- drawing -------------------------------------------------------------------------------


def drawn_scenario() -> Scenario:
    """A 10 x 6 box sliding east at 4 units/s and turning at 90 deg/s, far from the robot."""
    return Scenario(
        name="drawn", time_limit=8.0, robots=[robot(start=(10, 10), target=(90, 10))],
        moving_polygons=[{
            "name": "M", "vertices": [(-5, -3), (5, -3), (5, 3), (-5, 3)],
            "path": [(20, 50), (80, 50)], "speeds": [1], "angular_speed": 90,
        }],
    )  # fmt: skip


def corners(sc: Scenario, t: float) -> np.ndarray:
    return np.asarray(shapely_polygon(sc.moving_polygons[0], t).exterior.coords)[:-1]


def test_the_path_graph_and_the_animation_draw_the_polygon_where_it_is():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fuzzynav.plot.animate import Animator
    from fuzzynav.plot.run import path_graph
    from fuzzynav.simulate import run

    sc = drawn_scenario()
    traj = run(sc)
    art = path_graph(traj)
    first = np.asarray(art.moving_polygon_start[0].get_xy())[:4]
    last = np.asarray(art.moving_polygon_end[0].get_xy())[:4]
    assert first == pytest.approx(corners(sc, 0.0), abs=1e-9)
    assert last == pytest.approx(corners(sc, float(traj.t[-1])), abs=1e-9)
    path = np.asarray(art.moving_polygon_paths[0].get_xydata())
    assert path.tolist() == [[20, 50], [80, 50]]
    lo, hi = art.ax.get_xlim(), art.ax.get_ylim()
    assert lo[1] >= last[:, 0].max() and hi[1] >= last[:, 1].max()
    plt.close("all")

    anim = Animator(traj)
    for t in (0.0, 1.5, 3.3):
        k = anim.row(t)
        drawn = np.asarray(anim.update(t).polygons[0].get_xy())[:4]
        assert drawn == pytest.approx(corners(sc, float(traj.t[k])), abs=1e-9)
    assert len(anim.artists.polygons) == 1
    assert anim.artists.polygons[0] in anim.artists.dynamic
    legend = [h.get_label() for h in anim.artists.legend.legend_handles]
    assert "moving polygon" in legend
    plt.close("all")


def test_the_replay_carries_the_polygon_at_every_row():
    from fuzzynav.replay import decode_replay, replay_html
    from fuzzynav.simulate import run

    sc = drawn_scenario()
    traj = run(sc)
    data = decode_replay(replay_html(traj))
    (meta,) = data.meta["scene"]["moving_polygons"]
    assert meta == {"name": "M", "n_vertices": 4, "path": [[20, 50], [80, 50]], "closed": False}
    assert data.polygons is not None
    assert data.polygons.shape == (len(traj.t), 4, 2)
    for k in range(0, len(traj.t), 7):
        assert data.polygons[k] == pytest.approx(corners(sc, float(traj.t[k])), abs=0.0051)
    # a scenario without moving polygons has no such field
    plain = decode_replay(replay_html(run(Scenario(name="p", robots=[robot(target=(20, 0))]))))
    assert plain.polygons is None


# -- the family ----------------------------------------------------------------------------


def test_the_moving_polygons_family_follows_its_parameters():
    from fuzzynav.families import family_parameters, generate

    p = family_parameters("moving-polygons")
    for seed in range(20):
        sc = generate("moving-polygons", seed, k=5)
        assert len(sc.moving_polygons) == 5
        follow = [mp for mp in sc.moving_polygons if mp.follows_path]
        assert len(follow) == round(p["follow_fraction"] * 5)
        for mp in sc.moving_polygons:
            assert len(mp.vertices) in (4, 5, 6)  # box, cart, L
            shape = Polygon(mp.vertices)
            assert shape.is_valid
            if len(mp.vertices) < 6:  # the box and the cart hold their body origin
                assert shape.contains(Point(0, 0))
            assert math.dist(*mp.path) >= p["path_min"]
            assert all(p["speed_min"] <= s <= p["speed_max"] for s in mp.speeds)
            if not mp.follows_path:
                assert abs(mp.angular_speed) <= p["spin_max"]
        assert all(0 <= c <= p["size"] for mp in sc.moving_polygons for v in mp.path for c in v)


def test_a_moving_polygons_world_runs_with_the_continuous_configuration():
    from fuzzynav.families import generate
    from fuzzynav.io import load_config
    from fuzzynav.simulate import run

    cfg = load_config("continuous")
    assert cfg.collisions.continuous  # and nothing else changed
    others = {"collisions": Config().collisions, "name": "default", "description": ""}
    assert cfg.model_copy(update=others) == Config()
    sc = generate("moving-polygons", 3, n=3).model_copy(update={"time_limit": 20.0})
    traj = run(sc, cfg, seed=0)
    names = {mp.name for mp in sc.moving_polygons}
    for e in traj.events:
        if e.kind == "collision" and e.other_kind == "moving-polygon":
            assert e.other in names
    # every robot that did not collide stayed clear of every polygon at every logged row
    for i, rb in enumerate(sc.robots):
        if any(e.robot == rb.name and e.kind == "collision" for e in traj.events):
            continue
        for k in range(0, len(traj.t), 5):
            here = Point(*traj.pose[k, i, :2])
            for mp in sc.moving_polygons:
                assert shapely_polygon(mp, float(traj.t[k])).distance(here) >= rb.radius - 1e-9


def test_the_cli_checks_a_moving_polygon_file_in_one_line(tmp_path):
    import subprocess
    import sys

    good = tmp_path / "mp.yaml"
    good.write_text(dump_scenario(scenario_from_dict(with_movers({"angular_speed": 45}))))
    bad = tmp_path / "bad.yaml"
    bad.write_text(good.read_text().replace("heading: 0.0", "heading: path"))

    def check(path):
        cmd = [sys.executable, "-m", "fuzzynav.cli", "check", str(path)]
        return subprocess.run(cmd, capture_output=True, text=True)

    res = check(good)
    assert res.returncode == 0 and "1 moving polygons" in res.stdout, res.stderr
    res = check(bad)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    (line,) = res.stderr.strip().splitlines()
    assert "bad.yaml: moving_polygons[0].angular_speed: must be left out" in line
