"""The paper's navigator, piece by piece (SPEC §4, §6, §7)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzynav.controllers.paper import (
    AHEAD,
    ASTERN,
    LEFT,
    NONE,
    RIGHT,
    classify_situation,
    danger_coefficients,
    danger_input,
    risk_direction,
    sensed_points,
    special_phi,
    target_inputs,
)
from fuzzynav.sensors import SENSOR_BEARINGS_DEG

RHO = 30.0


def dc(prev, now, dt=0.1):
    return danger_coefficients(
        np.atleast_2d(np.asarray(prev, float)), np.atleast_2d(np.asarray(now, float)), dt, RHO, 1e-6
    )


class TestDangerCoefficient:
    def test_approaching(self):
        # closing at 10 units/s, 5 units away: 0.5 s to collision (eqs. 4-5)
        assert dc([6.0], [5.0])[0, 0] == pytest.approx(0.5)

    def test_receding_and_static_are_infinite(self):
        assert np.isinf(dc([5.0], [6.0])[0, 0])
        assert np.isinf(dc([5.0], [5.0])[0, 0])

    def test_no_echo_on_either_tick_is_infinite(self):
        assert np.isinf(dc([RHO], [5.0])[0, 0])  # body just appeared
        assert np.isinf(dc([5.0], [RHO])[0, 0])  # body just vanished

    def test_first_tick_is_infinite(self):
        assert np.isinf(dc([np.nan], [5.0])[0, 0])

    @given(
        st.lists(st.floats(0, 29.9), min_size=16, max_size=16),
        st.lists(st.floats(0, 29.9), min_size=16, max_size=16),
    )
    def test_min_and_index_match_a_loop(self, prev, now):
        r = dc(prev, now)
        R, idx = danger_input(r)
        best, best_i = np.inf, 0
        for i in range(16):
            v = (prev[i] - now[i]) / 0.1
            ri = now[i] / v if v > 1e-6 else np.inf
            if ri < best:
                best, best_i = ri, i
        assert R[0] == pytest.approx(best) or (np.isinf(R[0]) and np.isinf(best))
        if np.isfinite(best):
            assert idx[0] == best_i

    def test_ties_go_to_the_lower_index(self):
        prev = np.full(16, 10.0)
        now = np.full(16, 10.0)
        prev[[3, 7]] = 11.0
        now[[3, 7]] = 10.0
        R, idx = danger_input(dc(prev, now))
        assert idx[0] == 3 and R[0] == pytest.approx(1.0)


def test_sensed_points_and_static_body_gives_phi_equal_Phi():
    # robot at origin heading +x sees a wall point 5 ahead with s0, then moves 1 forward
    odom1 = np.array([[0.0, 0.0, 0.0]])
    odom2 = np.array([[1.0, 0.0, 0.0]])
    r = np.array([4.0])
    s1 = np.full((1, 16), RHO)
    s2 = np.full((1, 16), RHO)
    s1[0, 0], s2[0, 0] = 5.0, 4.0
    p1, p2 = sensed_points(odom1, r, s1), sensed_points(odom2, r, s2)
    np.testing.assert_allclose(p1[0, 0], [9.0, 0.0])
    np.testing.assert_allclose(p2[0, 0], [9.0, 0.0])
    phi = risk_direction(p1[:, 0], p2[:, 0], odom2[:, 2], np.array([0.0]), 0.1, 0.5)
    assert phi[0] == 0.0  # static: phi = Phi


def test_risk_direction_is_opposite_to_the_body_velocity():
    # a body moving towards -x (from the robot's front, heading +y): risk comes from the right
    heading = np.array([np.pi / 2])
    phi = risk_direction(
        np.array([[5.0, 0.0]]), np.array([[4.0, 0.0]]), heading, np.array([0.0]), 0.1, 0.5
    )
    # -v_o points to +x, which is the robot's right (bearing -90)
    assert phi[0] == pytest.approx(-90.0)


@pytest.mark.parametrize(
    ("phi", "expected"),
    [
        (0.0, AHEAD),
        (33.0, AHEAD),
        (-33.0, AHEAD),
        (40.0, NONE),
        (-90.0, RIGHT),
        (-60.0, RIGHT),
        (-120.0, RIGHT),
        (90.0, LEFT),
        (120.0, LEFT),
        (-180.0, ASTERN),
        (150.0, ASTERN),
        (-150.0, ASTERN),
        (135.0, NONE),
        (-45.0, NONE),
    ],
)
def test_situation_sectors(phi, expected):
    assert classify_situation(np.array([phi]))[0] == expected


def test_sector_membership_matches_the_listed_sensor_bearings():
    """phi belongs to a situation iff it is within 11.25 deg of one of its sensors (SPEC §6)."""
    groups = {AHEAD: [0, 1, 2], RIGHT: [6, 8, 10], LEFT: [5, 7, 9], ASTERN: [13, 14, 15]}
    for phi in np.linspace(-180, 179.9, 3600):
        want = NONE
        for code, sensors in groups.items():
            diffs = (phi - SENSOR_BEARINGS_DEG[sensors] + 180) % 360 - 180
            if np.any(np.abs(diffs) <= 11.25 + 1e-9):
                want = code
        assert classify_situation(np.array([phi]))[0] == want, phi


def test_special_phi_eq9_eq10():
    s = np.full((8, 16), 20.0)
    sit = np.array([AHEAD, AHEAD, RIGHT, RIGHT, LEFT, LEFT, ASTERN, ASTERN], dtype=np.int8)
    s[0, [1, 3]] = 25.0  # more room front-left: turn left -> RF (-45)
    s[1, [2, 4]] = 25.0  # more room front-right: turn right -> LF (+45)
    s[2, [4, 6]] = 25.0  # more room right-front: forward -> RB (-135)
    s[3, [10, 12]] = 25.0  # more room right-back: backward -> F (0)
    s[4, [3, 5]] = 25.0  # left: forward -> LB (135)
    s[5, [9, 11]] = 25.0  # left: backward -> F (0)
    s[6, [11, 13]] = 25.0  # astern: forward-left -> BK (-180)
    s[7, [12, 14]] = 25.0  # astern: forward-right -> RB (-135)
    np.testing.assert_array_equal(
        special_phi(sit, s), [-45.0, 45.0, -135.0, 0.0, 135.0, 0.0, -180.0, -135.0]
    )
    assert np.isnan(special_phi(np.array([NONE], dtype=np.int8), s[:1]))[0]


def test_target_inputs():
    odom = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, np.pi / 2], [10.0, 10.0, np.pi]])
    target = np.array([[8.0, 0.0], [8.0, 0.0], [10.0, 18.0]])
    D, Psi = target_inputs(odom, target, np.array([4.0, 4.0, 2.0]))
    np.testing.assert_allclose(D, [2.0, 2.0, 4.0])
    # Psi = theta - psi_t: heading +y with target on +x -> +90 (target to the right)
    np.testing.assert_allclose(Psi, [0.0, 90.0, 90.0])
