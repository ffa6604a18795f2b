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
        np.array([100.0]), np.ones(1, dtype=bool), nav._cand_cos, nav._cand_sin,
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
