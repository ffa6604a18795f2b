"""The paper's three built-in scenarios: exact where the paper is, sensible where reconstructed."""

from __future__ import annotations

import itertools
import math

import pytest

from fuzzynav.io import builtin_scenarios, load_scenario
from fuzzynav.scenario import Scenario, point_segment_distance

PAPER = ["paper-no-obstacles", "paper-static", "paper-dynamic"]
STARTS = {"R1": (0.0, 0.0), "R2": (100.0, 100.0), "R3": (0.0, 50.0)}
TARGETS = {"R1": (100.0, 100.0), "R2": (0.0, 0.0), "R3": (100.0, 50.0)}
TABLE_4 = {
    "M1": (3.5, [(20, 70), (50, 20)], [0.9]),
    "M2": (4.0, [(70, 90), (70, 30)], [0.3]),
    "M3": (3.0, [(25, 40), (90, 70), (70, 15)], [0.75, 0.3, 0.35]),
    "M4": (4.0, [(45, 25), (100, 35), (40, 80)], [0.7, 0.6, 0.3]),
}


def endpoints(s: Scenario) -> list[tuple[float, float]]:
    return [p for r in s.robots for p in (r.start, r.target)]


def blocked_paths(s: Scenario, center: tuple[float, float], radius: float) -> list[str]:
    """Robots whose straight start-target segment a disk blocks (robot disk would touch it)."""
    return [
        r.name
        for r in s.robots
        if point_segment_distance(center, r.start, r.target) < radius + r.radius
    ]


def test_builtins_are_listed_with_one_line_descriptions() -> None:
    names = builtin_scenarios()
    assert sorted(names) == sorted(PAPER)
    for description in names.values():
        assert description and "\n" not in description


@pytest.mark.parametrize("name", PAPER)
def test_paper_robots_are_exact(name: str) -> None:
    s = load_scenario(name)
    assert s.name == name
    assert [r.name for r in s.robots] == ["R1", "R2", "R3"]
    for r in s.robots:
        assert r.start == STARTS[r.name]
        assert r.target == TARGETS[r.name]
        assert r.radius == 4.0
        assert r.heading is None
    assert (s.arena.width, s.arena.height, s.arena.walls) == (100.0, 100.0, False)
    assert s.all_walls() == []
    assert 120 <= s.time_limit <= 200


def test_no_obstacles_is_paper_exact() -> None:
    s = load_scenario("paper-no-obstacles")
    assert not s.reconstructed
    assert s.static_obstacles == [] and s.moving_obstacles == []


def test_static_has_eight_reconstructed_disks() -> None:
    s = load_scenario("paper-static")
    assert s.reconstructed
    assert "reconstruct" in s.description.lower()
    assert [o.name for o in s.static_obstacles] == [f"O{i}" for i in range(1, 9)]
    radii = [o.radius for o in s.static_obstacles]
    assert all(3 <= r <= 8 for r in radii)
    assert len(set(radii)) >= 4  # "of different radius"
    assert s.moving_obstacles == []


def test_dynamic_moving_obstacles_are_table_4() -> None:
    s = load_scenario("paper-dynamic")
    assert s.reconstructed
    assert [m.name for m in s.moving_obstacles] == list(TABLE_4)
    for m in s.moving_obstacles:
        radius, vertices, speeds = TABLE_4[m.name]
        assert m.radius == radius
        assert m.vertices == [(float(x), float(y)) for x, y in vertices]
        assert m.segment_speeds()[: len(speeds)] == speeds
    assert s.moving_obstacles[0].segment_speeds() == [0.9, 0.9]  # back and forth
    assert s.moving_obstacles[2].n_segments == 3  # around the triangle


def test_dynamic_has_two_reconstructed_static_disks() -> None:
    s = load_scenario("paper-dynamic")
    assert [o.name for o in s.static_obstacles] == ["O1", "O2"]
    assert all(5 <= o.radius <= 6 for o in s.static_obstacles)
    assert "reconstruct" in s.description.lower()


@pytest.mark.parametrize("name", ["paper-static", "paper-dynamic"])
def test_reconstructed_obstacles_lie_across_straight_paths(name: str) -> None:
    s = load_scenario(name)
    crossing = [o for o in s.static_obstacles if blocked_paths(s, o.center, o.radius)]
    assert crossing, "no reconstructed obstacle crosses a straight-line robot path"
    if name == "paper-static":
        # every robot's straight path is blocked by at least two obstacles
        for r in s.robots:
            hits = [o for o in s.static_obstacles if r.name in blocked_paths(s, o.center, o.radius)]
            assert len(hits) >= 2, r.name
        assert len(crossing) >= 6
    else:
        assert len(crossing) == 2


@pytest.mark.parametrize("name", ["paper-static", "paper-dynamic"])
def test_reconstructed_obstacles_keep_clear_of_starts_targets_and_centre(name: str) -> None:
    s = load_scenario(name)
    for o in s.static_obstacles:
        for p in endpoints(s):
            assert math.dist(o.center, p) - o.radius >= 10, (o.name, p)
        # the three straight paths cross at (50, 50): the robots must still meet there
        assert math.dist(o.center, (50, 50)) - o.radius >= 12, o.name


def test_static_gaps_let_a_robot_through() -> None:
    s = load_scenario("paper-static")
    for a, b in itertools.combinations(s.static_obstacles, 2):
        gap = math.dist(a.center, b.center) - a.radius - b.radius
        assert gap >= 14, (a.name, b.name, gap)


def test_dynamic_static_disks_clear_of_moving_obstacles() -> None:
    s = load_scenario("paper-dynamic")
    for o in s.static_obstacles:
        for m in s.moving_obstacles:
            v = m.vertices
            assert math.dist(o.center, v[0]) > o.radius + m.radius, (o.name, m.name)
            segments = list(zip(v, v[1:] + v[:1], strict=True)) if len(v) > 2 else [(v[0], v[1])]
            clearance = min(point_segment_distance(o.center, a, b) for a, b in segments)
            assert clearance - o.radius - m.radius >= 5, (o.name, m.name)
