"""Scenario families: valid, reproducible, round-trip through YAML, honour their parameters,
keep every target reachable, and fail with one clear line (API: ValueError; CLI: exit 2).

Oracles: the scenario validator; shapely geometry and a grid flood fill of the free
configuration space (scipy) for reachability; closed forms for the time limit and the
families' geometric promises.
"""

from __future__ import annotations

import itertools
import math
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy import ndimage
from shapely import contains_xy
from shapely.geometry import LineString, Point, Polygon

from fuzzynav.config import Config
from fuzzynav.errors import InputError
from fuzzynav.families import (
    DENSITY_MAX,
    SPARE,
    FamilyError,
    family_description,
    family_names,
    family_parameters,
    generate,
    register_family,
)
from fuzzynav.io import dump_scenario, load_scenario, parse_yaml, scenario_from_dict
from fuzzynav.metrics import time_limit_for
from fuzzynav.scenario import Scenario
from fuzzynav.simulate import run

ROOT = Path(__file__).resolve().parent.parent
FAMILIES = [
    "circle",
    "corridor",
    "crossing",
    "crowd",
    "moving",
    "moving-polygons",
    "polygons",
    "random",
    "random-walk",
]
SEEDS = range(200)


def fuzzynav(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fuzzynav.cli", *args], capture_output=True, text=True, cwd=cwd
    )


def test_the_registry_lists_every_family_with_its_parameters():
    assert family_names() == FAMILIES
    for name in FAMILIES:
        params = family_parameters(name)
        assert params and all(not k.startswith("_") for k in params)
        assert family_description(name)
        assert params["robot_radius"] == 4.0  # the paper's (RobotSpec's default)
        # the defaults, passed explicitly, change nothing
        assert generate(name, 5, **params) == generate(name, 5)


# -- 200 seeds: valid, round trip, promises ---------------------------------------------------


def _endpoints(s: Scenario) -> list[tuple[tuple[float, float], float]]:
    return [(p, r.radius) for r in s.robots for p in (r.start, r.target)]


def _check_promises(s: Scenario, family: str, seed: int) -> None:
    """What every family promises, checked with shapely and closed forms."""
    r = s.robots[0].radius
    # name and time limit
    assert re.fullmatch(rf"{re.escape(family)}-n{len(s.robots)}(-[0-9a-f]{{6}})?-s{seed}", s.name)
    assert s.seed == seed
    d = [math.dist(rb.start, rb.target) for rb in s.robots]
    assert s.time_limit == float(np.max(time_limit_for(np.array(d), Config().robot.v_max)))
    # rounded to 0.001 units
    coords = [c for rb in s.robots for p in (rb.start, rb.target) for c in p]
    assert all(round(c, 3) == c for c in coords)
    # starts (and targets) of two robots are 2 r + SPARE apart
    for key in ("start", "target"):
        pts = np.array([getattr(rb, key) for rb in s.robots])
        gaps = np.linalg.norm(pts[:, None] - pts[None], axis=2) + np.eye(len(pts)) * 1e9
        assert gaps.min() >= 2 * r + SPARE - 1e-9
    # every start and target keeps SPARE from every obstacle surface and moving path
    shapes = [Point(o.center).buffer(o.radius, 64) for o in s.static_obstacles]
    shapes += [Polygon(p.vertices) for p in s.polygon_obstacles]
    shapes += [LineString([w.a, w.b]) for w in s.walls]
    for p, rad in _endpoints(s):
        for sh in shapes:
            assert sh.distance(Point(p)) >= rad + SPARE - 0.01  # buffer(64) is inscribed
        for m in s.moving_obstacles:
            v = list(m.vertices)
            path = LineString([*v, v[0]])
            assert path.distance(Point(p)) >= rad + m.radius + SPARE - 1e-9
        for mp in s.moving_polygons:  # the area it sweeps: its path widened by its reach
            reach = max(Point(v).distance(Point(0, 0)) for v in mp.vertices)
            path = LineString([*mp.path, mp.path[0]])
            assert path.distance(Point(p)) >= rad + reach + SPARE - 1e-9


@pytest.mark.parametrize("family", FAMILIES)
def test_every_family_is_valid_and_round_trips_through_yaml_for_200_seeds(family: str):
    for seed in SEEDS:
        s = generate(family, seed)
        text = dump_scenario(s)
        again = scenario_from_dict(parse_yaml(text, "gen.yaml"), "gen.yaml")
        assert again == s, (family, seed)
        assert dump_scenario(again) == text
        _check_promises(s, family, seed)


#: The extremes of every family's documented parameter range (the grids of the standard
#: suite, docs/benchmark.md; density up to DENSITY_MAX) and how many seeds each must place.
EXTREMES = [
    ("random", {"density": DENSITY_MAX}, 200),
    ("random", {"density": 0.04}, 25),
    ("random", {"density": 0.0}, 10),
    ("circle", {"n": 4}, 25),
    ("circle", {"n": 12}, 25),
    ("moving", {"m": 2}, 25),
    ("moving", {"m": 6}, 25),
    ("random-walk", {"m": 2}, 25),
    ("random-walk", {"m": 4}, 25),
    ("moving-polygons", {"k": 1}, 25),
    ("moving-polygons", {"k": 6}, 25),
    ("polygons", {"k": 3}, 25),
    ("polygons", {"k": 6}, 25),
    ("corridor", {"n": 2}, 25),
    ("corridor", {"n": 6}, 25),
    ("crossing", {"streams": 2, "per_stream": 3}, 25),
    ("crossing", {"streams": 4, "per_stream": 3}, 25),
    ("crowd", {"n": 1, "k": 0}, 10),
    ("crowd", {"n": 6, "k": 16, "blind": 1.0}, 25),
]


@pytest.mark.parametrize(("family", "params", "seeds"), EXTREMES)
def test_every_seed_places_at_the_extremes_of_the_documented_ranges(family, params, seeds):
    """No error rows: every seed gives a valid scenario with every body asked for. Before
    the fallback, ``random`` at density 0.2 failed on 20 of the first 300 seeds (8, 59,
    89, 94, 101, ...: 19 of 20 disks); seed 8 left 7 error rows in the standard suite."""
    for seed in range(seeds):
        s = generate(family, seed, **params)
        _check_promises(s, family, seed)
        if family == "random":
            mean_area = math.pi * (9 + 24 + 64) / 3  # E[R^2] for R uniform in [3, 8]
            assert len(s.static_obstacles) == round(params["density"] * 100 * 100 / mean_area)
            disks = s.static_obstacles
            for i, a in enumerate(disks):  # room for a robot between any two disks
                assert 3.0 <= a.radius <= 8.0
                for b in disks[:i]:
                    assert math.dist(a.center, b.center) - a.radius - b.radius >= 8 + SPARE - 1e-9


def test_the_fallback_placement_is_deterministic_per_seed():
    """Seeds 8 and 59 at density 0.2 need the grid fallback; it draws from the seed's
    stream only, so the same seed gives the same file."""
    for seed in (8, 59):
        s = generate("random", seed, density=0.2)
        assert dump_scenario(s) == dump_scenario(generate("random", seed, density=0.2))
        assert len(s.static_obstacles) == 20


@pytest.mark.parametrize("family", FAMILIES)
def test_same_seed_same_yaml_and_different_seeds_differ(family: str):
    texts = [dump_scenario(generate(family, seed)) for seed in range(12)]
    assert texts == [dump_scenario(generate(family, seed)) for seed in range(12)]
    bodies = {t.split("robots:", 1)[1] for t in texts}  # the layout, without name/seed
    assert len(bodies) == len(texts)


def test_obstacle_parameters_do_not_move_the_robots():
    """Robots and obstacles draw from separate streams."""
    a, b = generate("random", 3, density=0.02), generate("random", 3, density=0.12)
    assert a.robots == b.robots and len(a.static_obstacles) < len(b.static_obstacles)
    assert generate("moving", 3, m=1).robots == generate("moving", 3, m=6).robots


# -- reachability: a flood fill of the free configuration space ------------------------------


def _reachable(s: Scenario, cell: float = 0.5, pad: float = 25.0) -> bool:
    """Every robot's target lies in the same free region as its start.

    The free configuration space of a robot of radius r (its centre's positions where the
    disk overlaps no static disk, polygon or wall) is sampled on a grid of ``cell`` units
    and labelled into 4-connected regions.
    """
    r = s.robots[0].radius
    w, h = s.arena.width, s.arena.height
    xs = np.arange(-pad, w + pad, cell)
    ys = np.arange(-pad, h + pad, cell)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    blocked = np.zeros(gx.shape, dtype=bool)
    for o in s.static_obstacles:
        blocked |= np.hypot(gx - o.center[0], gy - o.center[1]) < o.radius + r
    for p in s.polygon_obstacles:
        blocked |= contains_xy(Polygon(p.vertices).buffer(r, 32), gx, gy)
    for wall in s.walls:
        blocked |= contains_xy(LineString([wall.a, wall.b]).buffer(r, 32), gx, gy)
    labels, _ = ndimage.label(~blocked)

    def label(p: tuple[float, float]) -> int:
        i, j = round((p[0] + pad) / cell), round((p[1] + pad) / cell)
        return int(labels[i, j])

    return all(label(rb.start) == label(rb.target) != 0 for rb in s.robots)


@pytest.mark.parametrize(
    ("family", "params"),
    [
        ("random", {}),
        ("random", {"density": 0.2, "radius_min": 4.0, "radius_max": 10.0}),
        ("polygons", {}),
        ("polygons", {"k": 8, "concave_fraction": 1.0, "extent_max": 16.0}),
        ("corridor", {"n": 6}),
    ],
)
def test_every_target_is_reachable_from_its_start(family: str, params: dict[str, Any]):
    for seed in range(8):
        assert _reachable(generate(family, seed, **params)), (family, seed)


def test_the_flood_fill_oracle_sees_an_enclosed_target():
    """The oracle itself: a target in the hollow of a square ring (one simple polygon whose
    slit, 0.2 wide, no robot fits through) is unreachable; without the ring it is not."""
    hollow = [(30, 30), (70, 30), (70, 70), (30, 70), (30, 50.1), (40, 50.1), (40, 60),
              (60, 60), (60, 40), (40, 40), (40, 49.9), (30, 49.9)]  # fmt: skip
    data = {"name": "boxed", "robots": [{"name": "R1", "start": (5, 5), "target": (50, 50)}]}
    assert _reachable(Scenario.model_validate(data))
    trapped = Scenario.model_validate(
        {**data, "polygon_obstacles": [{"name": "H", "vertices": hollow}]}
    )
    assert not _reachable(trapped)


# -- the families' own parameters ------------------------------------------------------------


def test_circle_is_an_antipodal_swap_of_n_robots_on_the_circle():
    s = generate("circle", 4, n=10, radius=35.0, jitter=1.5)
    c = s.arena.width / 2
    for rb in s.robots:
        assert abs(math.dist(rb.start, (c, c)) - 35.0) <= 1.5 + 1e-3
        mid = ((rb.start[0] + rb.target[0]) / 2, (rb.start[1] + rb.target[1]) / 2)
        assert math.dist(mid, (c, c)) <= 1e-3  # the target is the antipode
    angles = sorted(math.atan2(rb.start[1] - c, rb.start[0] - c) for rb in s.robots)
    steps = np.diff([*angles, angles[0] + 2 * math.pi])
    assert np.allclose(steps, 2 * math.pi / 10, atol=2 * math.asin(1.5 / 35) + 1e-6)


def test_random_places_k_disks_or_as_many_as_the_density_asks():
    assert len(generate("random", 1, k=3).static_obstacles) == 3
    assert len(generate("random", 1, density=0.0).static_obstacles) == 0
    s = generate("random", 1, density=0.1, radius_min=5.0, radius_max=5.0)
    assert len(s.static_obstacles) == round(0.1 * 100 * 100 / (math.pi * 25))
    for o in s.static_obstacles:
        assert o.radius == 5.0
    for seed in range(20):
        for o in generate("random", seed).static_obstacles:
            assert 3.0 <= o.radius <= 8.0
        disks = generate("random", seed).static_obstacles
        for i, a in enumerate(disks):  # room for a robot between any two disks
            for b in disks[:i]:
                assert math.dist(a.center, b.center) - a.radius - b.radius >= 8 + SPARE - 1e-9


def test_moving_and_random_walk_paths_follow_their_parameters():
    v_lo, v_hi = 0.25, 0.5
    for seed in range(10):
        s = generate("moving", seed, m=5, vertices_max=4, speed_min=v_lo, speed_max=v_hi)
        assert len(s.moving_obstacles) == 5
        for m in s.moving_obstacles:
            assert 2 <= len(m.vertices) <= 4
            assert all(v_lo - 1e-3 <= v <= v_hi + 1e-3 for v in m.segment_speeds())
            assert all(0 <= c <= 100 for p in m.vertices for c in p)
        w = generate("random-walk", seed, m=2, waypoints=6, step_min=8.0, step_max=12.0)
        for m in w.moving_obstacles:
            v = list(m.vertices)
            assert len(v) == 6 and m.n_segments == 6  # a closed loop through 6 waypoints
            steps = [math.dist(a, b) for a, b in itertools.pairwise(v)]
            assert all(8.0 - 2e-3 <= d <= 12.0 + 2e-3 for d in steps)
            assert all(0 <= c <= 100 for p in v for c in p)


def test_polygons_are_irregular_and_some_are_not_convex():
    for seed in range(20):
        s = generate("polygons", seed, k=6, concave_fraction=0.5)
        assert len(s.polygon_obstacles) == 6
        concave = 0
        for p in s.polygon_obstacles:
            shape = Polygon(p.vertices)
            assert shape.is_valid and 3 <= len(p.vertices) <= 9
            concave += shape.convex_hull.area - shape.area >= 0.1 * shape.convex_hull.area - 1e-6
        assert concave >= 3
        convex_only = generate("polygons", seed, k=4, concave_fraction=0.0)
        for p in convex_only.polygon_obstacles:
            shape = Polygon(p.vertices)
            assert shape.convex_hull.area - shape.area < 1e-6


def test_corridor_has_two_walls_and_oncoming_robots():
    s = generate("corridor", 2, n=5, length=120.0, width=26.0, zone=30.0)
    assert [(w.a, w.b) for w in s.walls] == [((0, 0), (120, 0)), ((0, 26), (120, 26))]
    east = [rb for rb in s.robots if rb.target[0] > rb.start[0]]
    west = [rb for rb in s.robots if rb.target[0] < rb.start[0]]
    assert (len(east), len(west)) == (3, 2)
    for rb in east:
        assert rb.start[0] <= 30 and rb.target[0] >= 90
    for rb in west:
        assert rb.start[0] >= 90 and rb.target[0] <= 30
    for rb in s.robots:
        for p in (rb.start, rb.target):
            assert 4 + SPARE - 1e-9 <= p[1] <= 26 - 4 - SPARE + 1e-9


@pytest.mark.parametrize("streams", [2, 4])
def test_crossing_streams_are_perpendicular_columns(streams: int):
    s = generate("crossing", 0, streams=streams, per_stream=3, spacing=11.0)
    assert len(s.robots) == 3 * streams
    directions = set()
    for rb in s.robots:
        d = np.subtract(rb.target, rb.start)
        u = d / np.linalg.norm(d)
        directions.add((round(u[0]), round(u[1])))
        assert np.isclose(np.linalg.norm(d), 100 + 2 * 11.0, atol=1e-2)  # the same distance
    expected = [(1, 0), (0, 1), (-1, 0), (0, -1)][:streams]
    assert directions == set(expected)


def test_crowd_crosses_the_robots_with_pedestrians_both_ways_some_blind():
    for seed in range(20):
        s = generate("crowd", seed, k=10, blind=0.3)
        size, zone = 100.0, 15.0
        peds = s.pedestrians
        assert len(peds) == 10 and sum(not p.sees_robots for p in peds) == 3
        north = [p for p in peds if p.goal[0][1] > p.start[1]]
        assert len(north) == 5  # ceil(k / 2) northbound, the others southbound
        for p in peds:
            gy, sy = p.goal[0][1], p.start[1]
            near, far = (sy, gy) if p in north else (size - sy, size - gy)
            assert -zone <= near <= zone and size - zone <= far <= size + zone
            assert 2.0 <= p.preferred_speed <= 3.0 and p.respawn
        for rb in s.robots:
            assert -zone <= rb.start[0] <= zone and size - zone <= rb.target[0] <= size + zone
            # robots' ends keep r + q + SPARE from the pedestrians' ends
            ends = [pt for p in peds for pt in (p.start, p.goal[0])]
            for pt in (rb.start, rb.target):
                assert min(math.dist(pt, e) for e in ends) >= 8.0 + SPARE - 1e-9
        # the robots' stream does not depend on the pedestrians'
        assert generate("crowd", seed, k=4).robots == s.robots
    assert generate("crowd", 0, respawn=False).pedestrians[0].respawn is False


# -- errors ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "seed", "params", "param", "phrase"),
    [
        ("circel", 0, {}, "", "did you mean 'circle'"),
        ("circle", 0, {"nn": 3}, "nn", "unknown parameter; did you mean 'n'"),
        ("circle", 0, {"n": "8"}, "n", "expected a whole number"),
        ("circle", 0, {"n": 8.0}, "n", "expected a whole number"),
        ("circle", 0, {"n": True}, "n", "expected a whole number"),
        ("circle", 0, {"radius": math.nan}, "radius", "must be finite"),
        ("circle", 0, {"n": 0}, "n", "must be at least 1"),
        ("circle", 0, {"n": 60}, "n", "do not fit on a circle"),
        ("circle", -1, {}, "seed", "whole number >= 0"),
        ("random", 0, {"density": 0.5}, "density", "must be between 0 and 0.2"),
        ("random", 0, {"density": 0.21}, "density", "must be between 0 and 0.2"),
        ("random", 0, {"k": 200}, "k", "at most 60 fit in the box (too dense)"),
        ("random", 0, {"radius_min": 9.0}, "radius_min", "must not exceed radius_max"),
        ("random", 0, {"min_distance": 500.0}, "min_distance", "no two points"),
        ("moving", 0, {"m": 2, "radius_min": 30.0, "radius_max": 30.0}, "m", "too crowded"),
        ("polygons", 0, {"k": 200}, "k", "too dense"),
        ("polygons", 0, {"concave_fraction": 2.0}, "concave_fraction", "between 0 and 1"),
        ("corridor", 0, {"width": 5.0}, "width", "must be at least 12"),
        ("corridor", 0, {"n": 40}, "n", "too crowded"),
        ("crossing", 0, {"streams": 3}, "streams", "must be 2 or 4"),
        ("crossing", 0, {"spacing": 5.0}, "spacing", "must be at least 10"),
        ("crowd", 0, {"k": 200}, "k", "could place only"),
        ("crowd", 0, {"zone": 45.0}, "zone", "must be between 6 and 39"),
        ("crowd", 0, {"blind": 1.5}, "blind", "must be between 0 and 1"),
        ("crowd", 0, {"speed_min": 4.0}, "speed_min", "must not exceed speed_max"),
        ("random-walk", 0, {"waypoints": 2}, "waypoints", "must be at least 3"),
    ],
)
def test_bad_requests_raise_a_value_error_naming_the_parameter(name, seed, params, param, phrase):
    with pytest.raises(ValueError, match=re.escape(phrase)) as info:
        generate(name, seed, **params)
    err = info.value
    assert isinstance(err, FamilyError)
    assert (err.family, err.param) == (name, param)
    assert "\n" not in str(err)


def test_register_family_refuses_duplicates_and_positional_parameters():
    with pytest.raises(ValueError, match="already registered"):
        register_family("circle")(lambda streams, *, n=1: None)  # type: ignore[arg-type,return-value]
    with pytest.raises(TypeError, match="keyword-only"):
        register_family("bad-family")(lambda streams, n=1: None)  # type: ignore[arg-type,return-value]
    assert "bad-family" not in family_names()


# -- a short run per family ---------------------------------------------------------------


@pytest.mark.parametrize("family", FAMILIES)
def test_smoke_run_starts_clear_and_reports_bodies_by_name(family: str):
    params = {"streams": 2, "per_stream": 1} if family == "crossing" else {"n": 2}
    s = generate(family, 1, **params)
    short = s.model_copy(update={"time_limit": 15.0})
    traj = run(short)
    # the family's promise, seen by the simulator: every robot starts SPARE clear
    assert traj.clearance[0].min() >= SPARE - 1e-9
    names = {b.name: kind for kind, group in (("robot", s.robots),
             ("static", s.static_obstacles), ("moving", s.moving_obstacles),
             ("polygon", s.polygon_obstacles), ("wall", s.walls),
             ("pedestrian", s.pedestrians),
             ("moving-polygon", s.moving_polygons)) for b in group}  # fmt: skip
    for e in traj.events:
        if e.kind == "collision":
            assert names[e.other] == e.other_kind
    m = traj.metrics()
    assert len(m["robots"]) == len(s.robots)
    assert traj.t[-1] <= 15.0 + 1e-9


# -- command line ---------------------------------------------------------------------------


def test_cli_writes_a_file_that_check_accepts(tmp_path: Path):
    out = tmp_path / "c.yaml"
    res = fuzzynav("scenarios", "generate", "circle", "--seed", "3", "--param", "n=6",
                   "-p", "jitter=0.5", "-o", str(out))  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert out.read_text() == dump_scenario(generate("circle", 3, n=6, jitter=0.5))
    assert load_scenario(out).name == generate("circle", 3, n=6, jitter=0.5).name
    res = fuzzynav("check", str(out))
    assert res.returncode == 0 and "6 robots" in res.stdout
    # without -o: the YAML on standard output
    res = fuzzynav("scenarios", "generate", "polygons", "--seed", "2", "-p", "k=2")
    assert res.returncode == 0
    assert res.stdout == dump_scenario(generate("polygons", 2, k=2))


def test_cli_lists_the_families_and_their_parameters():
    res = fuzzynav("scenarios", "families")
    assert res.returncode == 0
    for name in FAMILIES:
        assert re.search(rf"^{re.escape(name)} ", res.stdout, re.M)
        for key in family_parameters(name):
            assert f"{key}=" in res.stdout
    assert "k=null" in res.stdout


@pytest.mark.parametrize(
    ("args", "phrase"),
    [
        (("circel",), "circel: unknown scenario family; did you mean 'circle'?"),
        (("circle", "-p", "nn=3"), "circle: --param nn: unknown parameter; did you mean 'n'?"),
        (("circle", "-p", "n=abc"), "circle: --param n: expected a whole number, got 'abc'"),
        (("circle", "-p", "n=0"), "circle: --param n: must be at least 1, got 0"),
        (("random", "-p", "density=0.5"), "random: --param density: must be between 0 and 0.2"),
        (("random", "-p", "k=200"), "random: --param k: 200 static disks asked, at most 60 fit"),
        (("circle", "-p", "n=3", "-p", "n=4"), "circle: --param n: given twice"),
        (("circle", "-p", "n"), "expected key=value"),
        (("circle", "--seed", "-2"), "--seed: must be at least 0"),
        (("circle", "-o", "/nonexistent-dir/x.yaml"), "-o: the folder /nonexistent-dir"),
    ],
)
def test_cli_errors_are_one_line_with_exit_status_2(args: tuple[str, ...], phrase: str):
    res = fuzzynav("scenarios", "generate", *args)
    assert res.returncode == 2
    assert "Traceback" not in res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and phrase in lines[0], res.stderr
    assert lines[0].startswith("fuzzynav")


def test_docs_describe_every_family_and_parameter():
    text = (ROOT / "docs" / "scenarios.md").read_text()
    section = text.split("## Scenario families", 1)[1]
    for name in FAMILIES:
        assert f"`{name}`" in section
        for key in family_parameters(name):
            assert f"`{key}`" in section, (name, key)


def test_docstring_examples_run():
    import doctest

    import fuzzynav.families
    import fuzzynav.scenario

    for module in (fuzzynav.families, fuzzynav.scenario):
        result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert result.attempted > 0 and result.failed == 0, module.__name__


def test_the_fast_yaml_loader_reads_files_as_the_pure_python_one():
    """``parse_yaml`` reads through libyaml when it can: same data as the pure-Python
    loader on generated and built-in files, and the pure-Python loader's messages."""
    import yaml

    from fuzzynav import io

    texts = [dump_scenario(generate(f, seed)) for f in FAMILIES for seed in range(3)]
    data = ROOT / "src" / "fuzzynav" / "data"
    texts += [p.read_text() for p in sorted(data.glob("*/*.yaml"))]
    for text in texts:
        assert parse_yaml(text) == yaml.load(text, Loader=io._Loader)  # a SafeLoader
    with pytest.raises(InputError, match="line 2, column 1: duplicate key 'a'"):
        parse_yaml("a: 1\na: 2\n", "d.yaml")
