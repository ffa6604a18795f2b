"""Differential-drive kinematics against closed-form motion (SPEC §2)."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from fuzzynav.kinematics import arc_step, body_center, body_velocity, limit_wheels

finite = st.floats(-4, 4, allow_nan=False)


def test_straight_line_and_spin_in_place():
    pose = np.array([[1.0, 2.0, np.pi / 2]])
    v, w = body_velocity(np.array([[3.0, 3.0]]), 8.0)
    assert w[0] == 0.0
    out = arc_step(pose, v, w, 2.0)
    np.testing.assert_allclose(out, [[1.0, 8.0, np.pi / 2]], atol=1e-12)
    v, w = body_velocity(np.array([[-2.0, 2.0]]), 8.0)
    assert v[0] == 0.0 and w[0] == 0.5  # right wheel forward turns left (CCW): SPEC's correction
    out = arc_step(pose, v, w, 1.0)
    np.testing.assert_allclose(out[0, :2], [1.0, 2.0], atol=1e-12)
    np.testing.assert_allclose(out[0, 2], np.pi / 2 + 0.5)


def test_full_circle_returns_to_start_and_stays_on_the_circle():
    # v_L = 1, v_R = 3, L = 8: v = 2, omega = 0.25 rad/s, radius 8 around (0, 8)
    v, w = body_velocity(np.array([[1.0, 3.0]]), 8.0)
    pose = np.array([[0.0, 0.0, 0.0]])
    dt = 0.1
    steps = round(2 * np.pi / (w[0] * dt))
    pts = []
    for _ in range(steps):
        pose = arc_step(pose, v, w, dt)
        pts.append(pose[0, :2].copy())
    pts = np.array(pts)
    np.testing.assert_allclose(np.hypot(pts[:, 0], pts[:, 1] - 8.0), 8.0, atol=1e-9)
    # after 2*pi/(omega) seconds rounded to ticks we are back within one tick's travel
    assert np.hypot(*pose[0, :2]) < v[0] * dt


@given(x=finite, y=finite, th=st.floats(-3.1, 3.1), vl=finite, vr=finite, dt=st.floats(0.01, 1))
def test_nonholonomic_constraint_eq2(x, y, th, vl, vr, dt):
    """The displacement of every sub-step is along the heading (eq. 2): exact arc."""
    v, w = body_velocity(np.array([[vl, vr]]), 8.0)
    pose = np.array([[x, y, th]])
    # integrate in 64 sub-steps; each one's displacement must be along its mean heading,
    # and the chain must land where one big step lands (consistency of the exact arc)
    p = pose
    for _ in range(64):
        q = arc_step(p, v, w, dt / 64)
        d = q[0, :2] - p[0, :2]
        mid = p[0, 2] + 0.5 * w[0] * dt / 64
        assert abs(d[0] * np.sin(mid) - d[1] * np.cos(mid)) < 1e-12
        p = q
    big = arc_step(pose, v, w, dt)
    np.testing.assert_allclose(p[0, :2], big[0, :2], atol=1e-9)
    assert abs(np.angle(np.exp(1j * (p[0, 2] - big[0, 2])))) < 1e-9


def test_zero_turn_limit_is_smooth():
    pose = np.array([[0.0, 0.0, 0.3]] * 3)
    out = arc_step(pose, np.array([2.0, 2.0, 2.0]), np.array([0.0, 1e-12, -1e-12]), 1.0)
    np.testing.assert_allclose(out[1:], out[[0, 0]], atol=1e-11)


def test_wheel_limits():
    cur = np.array([[0.0, 0.0], [4.0, -4.0]])
    cmd = np.array([[10.0, -1.0], [-4.0, 4.0]])
    out = limit_wheels(cur, cmd, 4.0, 8.0, 0.1)
    np.testing.assert_allclose(out, [[0.8, -0.8], [3.2, -3.2]])
    np.testing.assert_allclose(limit_wheels(cur, cmd, 4.0, np.inf, 0.1), [[4, -1], [-4, 4]])


def test_body_center_offset():
    pose = np.array([[1.0, 1.0, np.pi / 2]])
    np.testing.assert_allclose(body_center(pose, 2.0), [[1.0, 3.0]], atol=1e-12)
