"""The Trajectory object: equality (array-wise, exact) and its one-line repr."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fuzzynav.config import Config
from fuzzynav.metrics import summarize
from fuzzynav.runlog import load_run, save_run
from fuzzynav.scenario import Scenario
from fuzzynav.simulate import run
from fuzzynav.trajectory import ARRAY_FIELDS, Trajectory


def _mixed_scenario() -> Scenario:
    """Goal-seekers: R1 and R2 meet head on (collide), R3 arrives, R4 is too far (times out);
    a moving obstacle far from them all."""
    return Scenario(
        name="mixed",
        time_limit=12.0,
        seed=3,
        robots=[
            {"name": "R1", "start": (10, 50), "target": (90, 50)},
            {"name": "R2", "start": (90, 50), "target": (10, 50)},
            {"name": "R3", "start": (10, 10), "target": (30, 10)},
            {"name": "R4", "start": (10, 90), "target": (190, 90)},
        ],
        moving_obstacles=[
            {"name": "M1", "radius": 3, "vertices": [(150, 10), (180, 10)], "speeds": [0.5]}
        ],
    )


@pytest.fixture(scope="module")
def mixed() -> Trajectory:
    return run(_mixed_scenario(), Config(), controller="goal")


def test_same_run_twice_is_equal_and_does_not_raise(mixed):
    again = run(_mixed_scenario(), Config(), controller="goal")
    assert again is not mixed
    assert mixed == again  # the dataclass eq over arrays raised ValueError here
    assert not (mixed != again)
    assert mixed == mixed
    # NaN (phi of robots not in OA) equals NaN: a log equals a bit-identical copy
    assert np.isnan(mixed.phi).any()
    # the controller's wall time is a measurement, not part of the log
    assert mixed == dataclasses.replace(mixed, controller_seconds=123.0)


def test_a_run_equals_itself_read_back_from_its_run_folder(mixed, tmp_path):
    save_run(mixed, tmp_path)
    back = load_run(tmp_path)
    assert back == mixed


@pytest.mark.parametrize("name", ARRAY_FIELDS)
def test_one_changed_element_of_any_array_makes_it_unequal(mixed, name):
    arr = getattr(mixed, name).copy()
    assert arr.size > 0
    flat = arr.reshape(-1)
    j = flat.size // 2
    if arr.dtype.kind == "f":
        flat[j] = 7.5 if not np.isfinite(flat[j]) else np.nextafter(flat[j], np.inf)
    else:
        flat[j] = flat[j] + 1
    changed = dataclasses.replace(mixed, **{name: arr})
    assert changed != mixed
    assert not (changed == mixed)


def test_shape_dtype_and_other_fields_count(mixed):
    assert dataclasses.replace(mixed, branch=mixed.branch.astype(np.int64)) != mixed
    assert dataclasses.replace(mixed, t=mixed.t[:-1]) != mixed
    assert dataclasses.replace(mixed, seed=mixed.seed + 1) != mixed
    assert dataclasses.replace(mixed, events=mixed.events[:-1]) != mixed
    assert dataclasses.replace(mixed, robot_names=tuple(reversed(mixed.robot_names))) != mixed
    other_config = Config.model_validate({"dt": 0.05})
    assert dataclasses.replace(mixed, config=other_config) != mixed


def test_not_equal_to_other_types_and_not_hashable(mixed):
    assert mixed != "mixed"
    assert mixed != None  # noqa: E711 -- the comparison itself is under test
    assert mixed in [1, mixed]
    with pytest.raises(TypeError):
        hash(mixed)


def test_repr_is_one_short_line_with_the_summary(mixed):
    text = repr(mixed)
    assert "\n" not in text and len(text) < 200  # the old repr printed every array
    assert text.startswith("Trajectory(")
    assert "scenario='mixed'" in text
    assert "robots=4" in text
    assert f"rows={mixed.t.size}" in text
    assert f"duration={float(mixed.t[-1]):g} s" in text
    assert "seed=3" in text
    # independent oracle: the SPEC §10 outcomes of summarize()
    outcomes = [r["outcome"] for r in summarize(mixed)["robots"]]
    assert outcomes == ["collided", "collided", "arrived", "timed_out"]
    assert "outcome='1 arrived, 2 collided, 1 timed out'" in text
    assert str(mixed) == text


def test_repr_of_a_subsampled_log_counts_its_rows():
    traj = run(_mixed_scenario(), Config(), controller="goal", log_every=0)
    assert "rows=2," in repr(traj)
    assert traj.outcome() == "1 arrived, 2 collided, 1 timed out"
