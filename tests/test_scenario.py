"""Scenario validation: every rejected input names its field and says why, on one line."""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydantic import ValidationError

from fuzzynav.errors import InputError, from_validation_error
from fuzzynav.io import scenario_from_dict
from fuzzynav.scenario import (
    MovingObstacleSpec,
    RobotSpec,
    Scenario,
    point_segment_distance,
)


def robot(name: str = "R1", **kw: Any) -> dict[str, Any]:
    out: dict[str, Any] = {"name": name, "start": [0, 0], "target": [50, 50]}
    out.update(kw)
    return out


def scenario(**kw: Any) -> dict[str, Any]:
    out: dict[str, Any] = {"name": "t", "robots": [robot()]}
    out.update(kw)
    return out


def moving(name: str = "M1", **kw: Any) -> dict[str, Any]:
    out: dict[str, Any] = {
        "name": name,
        "radius": 2,
        "vertices": [[20, 80], [80, 80]],
        "speeds": [0.5],
    }
    out.update(kw)
    return out


def rejected(data: dict[str, Any], field: str, phrase: str) -> InputError:
    """Validate ``data``; assert an InputError on ``field`` whose reason contains ``phrase``."""
    with pytest.raises(InputError) as info:
        scenario_from_dict(data, "my.yaml")
    err = info.value
    message = str(err)
    assert err.file == "my.yaml"
    assert err.field == field, message
    assert phrase in err.reason, message
    assert "\n" not in message
    assert message.startswith(f"my.yaml: {field}: "), message
    return err


# -- InputError and the converter ----------------------------------------------------------


def test_input_error_message_is_file_field_reason() -> None:
    err = InputError("my.yaml", "robots[0].radus", "unknown key; did you mean 'radius'?")
    assert str(err) == "my.yaml: robots[0].radus: unknown key; did you mean 'radius'?"
    assert (err.file, err.field) == ("my.yaml", "robots[0].radus")


def test_input_error_without_file_or_field() -> None:
    assert str(InputError(None, "", "bad")) == "bad"
    assert str(InputError(None, "dt", "bad")) == "dt: bad"


def test_input_error_reason_is_collapsed_to_one_line() -> None:
    err = InputError("f", "x", "first\n  second")
    assert str(err) == "f: x: first second"


def test_input_error_is_picklable() -> None:
    import pickle

    err = InputError("f", "a.b", "why", [("c", "other")])
    back = pickle.loads(pickle.dumps(err))
    assert str(back) == str(err)


def test_several_errors_stay_on_one_line() -> None:
    err = rejected(
        scenario(robots=[robot(radius=-1), robot("R2", start=[1, math.inf])]),
        "robots[0].radius",
        "must be at least 0.001",
    )
    assert err.others == (("robots[1].start[1]", "must be finite, got inf"),)
    assert "(and 1 more error: robots[1].start[1]: must be finite, got inf)" in str(err)


def test_converter_works_on_a_nested_model_directly() -> None:
    with pytest.raises(ValidationError) as info:
        RobotSpec(name="R1", start=(0, 0), target=(1, 1), radus=3)  # type: ignore[call-arg]
    err = from_validation_error(info.value, RobotSpec, "x.yaml", prefix="robots[2]")
    assert str(err) == "x.yaml: robots[2].radus: unknown key; did you mean 'radius'?"


# -- unknown keys ------------------------------------------------------------------------


def test_unknown_key_nested_suggests_nearest() -> None:
    rejected(scenario(robots=[robot(radus=3)]), "robots[0].radus", "did you mean 'radius'?")


def test_unknown_key_in_second_robot() -> None:
    data = scenario(robots=[robot(), robot("R2", start=[90, 90], targt=[1, 1])])
    rejected(data, "robots[1].targt", "did you mean 'target'?")


def test_unknown_key_top_level_suggests_nearest() -> None:
    data = scenario(time_limt=100)
    rejected(data, "time_limt", "did you mean 'time_limit'?")


def test_misspelled_required_key_is_reported_once_as_unknown() -> None:
    data = {"name": "t", "robts": [robot()]}
    err = rejected(data, "robts", "did you mean 'robots'?")
    assert err.others == ()  # "robots: required field is missing" is implied, not repeated


def test_unknown_key_in_moving_obstacle_and_arena() -> None:
    rejected(
        scenario(moving_obstacles=[moving(speed=[0.5])]),
        "moving_obstacles[0].speed",
        "did you mean 'speeds'?",
    )
    rejected(scenario(arena={"widht": 50}), "arena.widht", "did you mean 'width'?")


def test_unknown_key_far_from_everything_lists_valid_keys() -> None:
    rejected(scenario(arena={"colour": "red"}), "arena.colour", "valid keys are height, walls")


def test_non_string_key() -> None:
    rejected(scenario(robots=[{**robot(), 3: 4}]), "robots[0].3", "keys must be strings")


# -- missing fields and wrong types -----------------------------------------------------------


def test_missing_field() -> None:
    rejected(scenario(robots=[{"name": "R1", "start": [0, 0]}]), "robots[0].target", "missing")


def test_missing_robots() -> None:
    rejected({"name": "t"}, "robots", "required field is missing")


def test_no_robots() -> None:
    rejected(scenario(robots=[]), "robots", "needs at least 1 entry, got 0")


def test_wrong_type_number() -> None:
    rejected(
        scenario(robots=[robot(radius="abc")]), "robots[0].radius", "expected a number, got 'abc'"
    )


def test_wrong_type_in_coordinate() -> None:
    rejected(
        scenario(robots=[robot(start=[0, "north"])]),
        "robots[0].start[1]",
        "expected a number, got 'north'",
    )


def test_boolean_is_not_a_number() -> None:
    rejected(scenario(time_limit=True), "time_limit", "expected a number, got true")
    rejected(scenario(robots=[robot(start=[False, 0])]), "robots[0].start[0]", "got false")
    rejected(scenario(seed=True), "seed", "got true")


def test_point_with_wrong_length() -> None:
    rejected(scenario(robots=[robot(start=[1])]), "robots[0].start", "[x, y] of 2 numbers, got 1")
    rejected(scenario(robots=[robot(start=[1, 2, 3])]), "robots[0].start", "got 3")


def test_point_not_a_list() -> None:
    rejected(scenario(robots=[robot(start=5)]), "robots[0].start", "expected a point [x, y]")


def test_list_expected() -> None:
    rejected(scenario(robots="R1"), "robots", "expected a list")


def test_mapping_expected() -> None:
    rejected(scenario(arena=5), "arena", "expected a mapping")


def test_string_expected() -> None:
    rejected(scenario(robots=[robot(name=5)]), "robots[0].name", "expected a string, got 5")


def test_empty_name() -> None:
    rejected(scenario(robots=[robot(name="")]), "robots[0].name", "must not be empty")


def test_seed_must_be_whole_and_non_negative() -> None:
    rejected(scenario(seed=1.5), "seed", "whole number")
    rejected(scenario(seed=-1), "seed", "must be at least 0, got -1")


def test_top_level_not_a_mapping() -> None:
    with pytest.raises(InputError, match="top level must be a mapping"):
        scenario_from_dict([1, 2], "my.yaml")  # type: ignore[arg-type]


# -- finite numbers ------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_coordinate(bad: float) -> None:
    rejected(scenario(robots=[robot(target=[1, bad])]), "robots[0].target[1]", "must be finite")


@pytest.mark.parametrize(
    ("data", "field"),
    [
        (scenario(time_limit=math.inf), "time_limit"),
        (scenario(robots=[robot(heading=math.nan)]), "robots[0].heading"),
        (scenario(robots=[robot(radius=math.inf)]), "robots[0].radius"),
        (scenario(arena={"width": math.inf}), "arena.width"),
        (
            scenario(static_obstacles=[{"name": "O1", "center": [math.nan, 9], "radius": 1}]),
            "static_obstacles[0].center[0]",
        ),
        (
            scenario(moving_obstacles=[moving(vertices=[[20, 80], [80, math.inf]])]),
            "moving_obstacles[0].vertices[1][1]",
        ),
        (scenario(moving_obstacles=[moving(speeds=[math.inf])]), "moving_obstacles[0].speeds[0]"),
        (scenario(walls=[{"a": [math.nan, 0], "b": [1, 1]}]), "walls[0].a[0]"),
    ],
)
def test_non_finite_anywhere(data: dict[str, Any], field: str) -> None:
    rejected(data, field, "must be finite")


# -- bounds ----------------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [0, -1, 0.0009])
def test_radius_must_be_positive(bad: float) -> None:
    rejected(scenario(robots=[robot(radius=bad)]), "robots[0].radius", f"at least 0.001, got {bad}")


@pytest.mark.parametrize("bad", [0, -2.5])
def test_obstacle_radius_must_be_positive(bad: float) -> None:
    data = scenario(static_obstacles=[{"name": "O1", "center": [80, 10], "radius": bad}])
    rejected(data, "static_obstacles[0].radius", "must be at least 0.001")
    rejected(scenario(moving_obstacles=[moving(radius=bad)]), "moving_obstacles[0].radius", "0")


@pytest.mark.parametrize("bad", [0, -0.3])
def test_speed_must_be_positive(bad: float) -> None:
    data = scenario(moving_obstacles=[moving(speeds=[bad])])
    rejected(data, "moving_obstacles[0].speeds[0]", f"must be greater than 0, got {bad}")


def test_time_limit_must_be_positive() -> None:
    rejected(scenario(time_limit=0), "time_limit", "must be greater than 0, got 0")


# -- moving obstacles ---------------------------------------------------------------------------


def test_one_vertex_polyline() -> None:
    data = scenario(moving_obstacles=[moving(vertices=[[20, 80]])])
    rejected(data, "moving_obstacles[0].vertices", "a polyline needs at least 2 vertices, got 1")


def test_speeds_count_must_match_segments() -> None:
    data = scenario(moving_obstacles=[moving(speeds=[0.1, 0.2, 0.3])])
    rejected(data, "moving_obstacles[0].speeds", "one per segment (2 for 2 vertices), got 3")


def test_no_speeds() -> None:
    rejected(
        scenario(moving_obstacles=[moving(speeds=[])]), "moving_obstacles[0].speeds", "at least 1"
    )


def test_repeated_vertex() -> None:
    data = scenario(moving_obstacles=[moving(vertices=[[20, 80], [20, 80]])])
    rejected(data, "moving_obstacles[0].vertices[1]", "zero length")


def test_closing_segment_of_zero_length() -> None:
    data = scenario(moving_obstacles=[moving(vertices=[[20, 80], [60, 80], [20, 80]])])
    rejected(data, "moving_obstacles[0].vertices[0]", "equals vertices[2]")


def test_segment_speeds() -> None:
    m = MovingObstacleSpec(name="M", radius=1, vertices=[(0, 0), (1, 0), (1, 1)], speeds=[0.5])
    assert m.n_segments == 3
    assert m.segment_speeds() == [0.5, 0.5, 0.5]
    two = MovingObstacleSpec(name="M", radius=1, vertices=[(0, 0), (1, 0)], speeds=[0.2, 0.4])
    assert two.segment_speeds() == [0.2, 0.4]


# -- walls ---------------------------------------------------------------------------------------


def test_zero_length_wall() -> None:
    rejected(scenario(walls=[{"a": [70, 0], "b": [70, 0]}]), "walls[0].b", "zero length")


def test_arena_walls() -> None:
    s = Scenario(
        name="t",
        arena={"width": 50, "height": 40, "walls": True},
        robots=[robot(start=[10, 10], target=[30, 30])],
    )
    names = [w.name for w in s.all_walls()]
    assert names == ["arena-south", "arena-east", "arena-north", "arena-west"]
    assert s.all_walls()[1].a == (50.0, 0.0)


# -- layout ---------------------------------------------------------------------------------------


def test_duplicate_robot_names() -> None:
    data = scenario(robots=[robot(), robot(start=[90, 90])])
    rejected(data, "robots[1].name", "duplicate name 'R1' (also robots[0].name)")


def test_duplicate_name_across_kinds() -> None:
    data = scenario(
        static_obstacles=[{"name": "O1", "center": [80, 10], "radius": 2}],
        moving_obstacles=[moving("O1")],
    )
    rejected(
        data, "moving_obstacles[0].name", "duplicate name 'O1' (also static_obstacles[0].name)"
    )


def test_duplicate_wall_names() -> None:
    walls = [{"name": "w", "a": [70, 0], "b": [70, 10]}, {"name": "w", "a": [80, 0], "b": [80, 9]}]
    rejected(scenario(walls=walls), "walls[1].name", "duplicate name 'w'")


def test_unnamed_walls_are_not_duplicates() -> None:
    walls = [{"a": [70, 0], "b": [70, 10]}, {"a": [80, 0], "b": [80, 9]}]
    assert len(scenario_from_dict(scenario(walls=walls)).walls) == 2


def test_robot_starts_in_static_obstacle() -> None:
    data = scenario(static_obstacles=[{"name": "O1", "center": [3, 3], "radius": 1}])
    rejected(data, "robots[0].start", "starts overlapping static obstacle 'O1'")


def test_robot_starts_in_wall() -> None:
    data = scenario(walls=[{"name": "w1", "a": [-10, 2], "b": [10, 2]}])
    rejected(data, "robots[0].start", "starts overlapping wall 'w1' (distance 2 < radius 4)")


def test_robot_starts_in_unnamed_wall() -> None:
    data = scenario(walls=[{"a": [-10, 2], "b": [10, 2]}])
    rejected(data, "robots[0].start", "overlapping wall walls[0]")


def test_robot_starts_on_walled_arena_corner() -> None:
    data = scenario(arena={"walls": True})
    rejected(data, "robots[0].start", "overlapping wall 'arena-south'")


def test_robot_starts_on_moving_obstacle_start() -> None:
    data = scenario(moving_obstacles=[moving(vertices=[[2, 0], [30, 0]])])
    rejected(data, "robots[0].start", "overlapping moving obstacle 'M1' at its first vertex")


def test_robot_start_on_later_vertex_is_allowed() -> None:
    s = scenario_from_dict(scenario(moving_obstacles=[moving(vertices=[[30, 0], [0, 0]])]))
    assert s.moving_obstacles[0].vertices[1] == (0.0, 0.0)


def test_two_robots_overlap_at_start() -> None:
    data = scenario(robots=[robot(), robot("R2", start=[7, 0], target=[0, 90])])
    rejected(data, "robots[1].start", "starts overlapping robot 'R1'")


def test_robots_touching_at_start_is_allowed() -> None:
    s = scenario_from_dict(scenario(robots=[robot(), robot("R2", start=[8, 0], target=[0, 90])]))
    assert len(s.robots) == 2


def test_target_inside_static_obstacle() -> None:
    data = scenario(static_obstacles=[{"name": "O1", "center": [53, 53], "radius": 1}])
    rejected(data, "robots[0].target", "unreachable: robot 'R1' at its target would overlap")


def test_target_next_to_obstacle_without_overlap_is_allowed() -> None:
    # centres 10 apart, radii 4 + 5: the robot at its target clears the obstacle
    s = scenario_from_dict(
        scenario(static_obstacles=[{"name": "O1", "center": [60, 50], "radius": 5}])
    )
    assert s.static_obstacles[0].name == "O1"


def test_target_against_wall() -> None:
    data = scenario(walls=[{"name": "w", "a": [0, 52], "b": [90, 52]}])
    rejected(data, "robots[0].target", "would overlap wall 'w'")


def test_shared_target_is_allowed() -> None:
    s = scenario_from_dict(scenario(robots=[robot(), robot("R2", start=[90, 0])]))
    assert s.robots[0].target == s.robots[1].target


def test_start_and_target_outside_arena_are_allowed() -> None:
    s = scenario_from_dict(scenario(robots=[robot(start=[-20, -20], target=[150, 150])]))
    assert s.robots[0].start == (-20.0, -20.0)


def test_scenario_is_frozen() -> None:
    s = scenario_from_dict(scenario())
    with pytest.raises(ValidationError):
        s.name = "other"  # type: ignore[misc]


def test_initial_heading() -> None:
    s = scenario_from_dict(scenario(robots=[robot(), robot("R2", start=[90, 0], heading=90)]))
    assert s.robots[0].initial_heading_rad == pytest.approx(math.pi / 4)
    assert s.robots[1].initial_heading_rad == pytest.approx(math.pi / 2)


# -- the geometry helper ----------------------------------------------------------------------

coord = st.floats(-100, 100, allow_nan=False)


@given(coord, coord, coord, coord, coord, coord)
def test_point_segment_distance_against_sampling(
    px: float, py: float, ax: float, ay: float, bx: float, by: float
) -> None:
    d = point_segment_distance((px, py), (ax, ay), (bx, by))
    samples = [
        math.hypot(px - (ax + t * (bx - ax)), py - (ay + t * (by - ay)))
        for t in (i / 400 for i in range(401))
    ]
    assert d <= min(samples) + 1e-9
    assert d >= min(samples) - math.hypot(bx - ax, by - ay) / 400 - 1e-9
