"""fuzzy-plus (issue 10): its decision kernels against brute force, and its behaviour."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzynav.config import Config
from fuzzynav.controllers import controller_names, make_controller
from fuzzynav.controllers.plus import PARTS, PlusNavigator, PlusParams, _features_kernel
from fuzzynav.sensors import N_SENSORS, SENSOR_BEARINGS_RAD


def test_registered_with_one_ablation_per_part() -> None:
    names = controller_names()
    assert "fuzzy-plus" in names
    for part in PARTS:
        assert f"fuzzy-plus-no-{part}" in names
        ctrl = make_controller(f"fuzzy-plus-no-{part}", Config())
        assert isinstance(ctrl, PlusNavigator)
        assert getattr(ctrl.params, part) is False
        others = [q for q in PARTS if q != part]
        assert all(getattr(ctrl.params, q) for q in others)
    with pytest.raises(ValueError, match="unknown part"):
        PlusParams().without("telepathy")


def _features(nav: PlusNavigator, heading: float, readings: np.ndarray, goal: np.ndarray):
    """Run the features kernel for one robot at the origin, no tracks."""
    m, k = nav.params.candidates, 8
    centre = np.zeros((1, 2))
    heading_in = np.zeros((m, 2))
    risk_in = np.zeros((m * k, 2))
    mask = np.zeros(m * k, dtype=bool)
    free = np.zeros((1, m))
    dirs = np.zeros((1, m, 2))
    sdev = np.zeros((1, m))
    _features_kernel(
        centre, np.array([heading]), np.array([4.0]), readings[None, :], goal[None, :],
        np.array([100.0]), np.ones(1, dtype=bool), nav._cand_angle, nav._cand_cos, nav._cand_sin,
        nav._beam_cos, nav._beam_sin, np.zeros((1, k, 2)), np.zeros((1, k, 2)),
        np.zeros((1, k)), np.zeros((1, k), dtype=bool), nav._feature_params,
        heading_in, risk_in, mask, free, dirs, sdev,
    )  # fmt: skip
    return free[0], heading_in, dirs[0]


@settings(max_examples=25, deadline=None)
@given(
    heading=st.floats(-3.0, 3.0),
    readings=st.lists(st.floats(0.0, 35.0), min_size=N_SENSORS, max_size=N_SENSORS),
)
def test_free_distance_equals_a_brute_force_sweep(heading: float, readings: list[float]) -> None:
    cfg = Config()
    nav = make_controller("fuzzy-plus", cfg)
    assert isinstance(nav, PlusNavigator)
    rho, r, margin = cfg.sensors.range, 4.0, nav.params.margin
    d = np.array(readings)
    goal = np.array([1e4, 0.0])  # far away: "clear to the goal" never applies
    free, heading_in, dirs = _features(nav, heading, d, goal)
    # the sensed points: every echo stands for the arc of its cone at its range
    half = np.radians(cfg.sensors.beam_half_angle)
    pts = []
    for j in range(N_SENSORS):
        if d[j] < rho:
            a0 = SENSOR_BEARINGS_RAD[j]
            for a in (a0 - half, a0, a0 + half):
                pts.append((r + d[j]) * np.array([np.cos(heading + a), np.sin(heading + a)]))
    pts = np.array(pts).reshape(-1, 2)
    step = 0.01
    s = np.arange(0.0, rho + step, step)
    for k in range(nav.params.candidates):
        u = dirs[k]
        assert abs(np.hypot(*u) - 1.0) < 1e-12
        want = rho
        if len(pts):
            # the disk of radius r + margin moving from the origin along u: the first s at
            # which it touches a point that lies ahead of its start (along > 0)
            ahead = pts[pts @ u > 0.0]
            if len(ahead):
                gap = np.linalg.norm(s[:, None, None] * u - ahead[None], axis=2).min(axis=1)
                touch = np.flatnonzero(gap < r + margin)
                if len(touch):
                    want = s[touch[0]]
        assert free[k] == pytest.approx(want, abs=step * 1.01), k
        assert heading_in[k, 0] == free[k]


# -- behaviour ------------------------------------------------------------------------------


def _scenario(robots, walls=(), time_limit=60.0):
    from fuzzynav.io import scenario_from_dict

    return scenario_from_dict(
        {
            "name": "test",
            "arena": {"width": 100, "height": 100, "walls": False},
            "time_limit": time_limit,
            "seed": 0,
            "robots": [
                {"name": f"R{i + 1}", "start": list(s), "target": list(t), "radius": 4}
                for i, (s, t) in enumerate(robots)
            ],
            "static_obstacles": [],
            "moving_obstacles": [],
            "walls": [
                {"name": f"W{i}", "a": list(a), "b": list(b)} for i, (a, b) in enumerate(walls)
            ],
        }
    )


def _passing_sides(traj) -> list[float]:
    """For each robot, the side on which it had the other at their closest approach:
    the cross product of its heading with the direction to the other (> 0: on its left)."""
    c = traj.pose[:, :, :2]
    gap = np.hypot(*(c[:, 1] - c[:, 0]).T)
    k = int(np.argmin(gap))
    sides = []
    for i, j in ((0, 1), (1, 0)):
        th = traj.pose[k, i, 2]
        d = c[k, j] - c[k, i]
        sides.append(float(np.cos(th) * d[1] - np.sin(th) * d[0]))
    return sides


@pytest.mark.parametrize("offset", [0.5, -0.5, 1e-9, -1e-9])
def test_manners_break_a_head_on_encounter_the_same_way_in_a_layout_and_its_mirror(offset):
    # Two robots head-on. A controller without a convention is mirror-symmetric: in the
    # mirror image (y -> -y) of a layout each robot passes on the other side. With the
    # manners every robot keeps the other on its left (both turn right), whatever the
    # side of the tiny offset that breaks the symmetry.
    from fuzzynav.metrics import summarize
    from fuzzynav.simulate import run

    scenario = _scenario(
        [((20.0, 50.0 + offset), (80.0, 50.0)), ((80.0, 50.0 - offset), (20.0, 50.0))]
    )
    traj = run(scenario, controller="fuzzy-plus")
    assert summarize(traj)["success"]
    left = _passing_sides(traj)
    assert all(s > 2.0 for s in left), left


def test_manners_are_what_sets_the_side():
    # without the manners, the side follows the layout's offset: mirrored layouts pass
    # on mirrored sides (so the test above can fail)
    from fuzzynav.simulate import run

    cfg = Config()
    sides = []
    for offset in (1.0, -1.0):
        scenario = _scenario(
            [((20.0, 50.0 + offset), (80.0, 50.0)), ((80.0, 50.0 - offset), (20.0, 50.0))]
        )
        nav = PlusNavigator.builtin(cfg, PlusParams().without("manners"))
        sides.append(np.sign(_passing_sides(run(scenario, cfg, controller=nav))))
    assert not (sides[0] == sides[1]).all(), sides


def _pocket():
    # a U of walls open to the west with the robot inside, facing its closed end; the
    # target lies beyond it, 43 units away
    walls = [
        ((45.0, 38.0), (45.0, 62.0)),
        ((25.0, 38.0), (45.0, 38.0)),
        ((25.0, 62.0), (45.0, 62.0)),
    ]
    return _scenario([((37.0, 50.0), (80.0, 50.0))], walls=walls, time_limit=60.0)


def test_the_map_gets_out_of_a_pocket_that_defeats_the_paper():
    from fuzzynav.metrics import summarize
    from fuzzynav.simulate import run

    outcome = {
        name: summarize(run(_pocket(), controller=name))["robots"][0]["outcome"]
        for name in ("fuzzy", "fuzzy-plus-no-mapping", "fuzzy-plus")
    }
    assert outcome == {
        "fuzzy": "timed_out",
        "fuzzy-plus-no-mapping": "timed_out",
        "fuzzy-plus": "arrived",
    }


def test_diagnostics_reach_the_log():
    from fuzzynav.io import load_scenario
    from fuzzynav.simulate import run

    traj = run(load_scenario("paper-static"), controller="fuzzy-plus")
    n = len(traj.robot_names)
    assert traj.extras["subgoal"].shape == (len(traj.t), n, 2)
    tracks = traj.extras["tracks"]
    assert tracks.shape == (len(traj.t), n, 8, 5)
    # tracks exist, and most sit on a body of the scenario: a static disk or another
    # robot (odometry = world frame here: no encoder noise)
    bodies = np.array([o.center for o in traj.scenario.static_obstacles])
    dist = []
    for k in range(len(traj.t)):
        for i in range(n):
            others = np.vstack([bodies, np.delete(traj.pose[k, :, :2], i, axis=0)])
            for t in tracks[k, i]:
                if not np.isnan(t[0]):
                    dist.append(np.hypot(*(others - t[:2]).T).min())
    assert len(dist) > 1000
    assert np.median(dist) < 1.5  # measured 1.0 (disks of radius 4-6 seen from outside)
    _times, maps = traj.snapshots["map"]
    assert maps.dtype == np.uint8 and maps.shape[1:] == (n, 128, 128)
    assert (maps == 255).any() and (maps == 0).any()
