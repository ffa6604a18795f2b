"""Differential-drive kinematics: exact arc step, wheel limits, odometry (SPEC §2).

All functions are pure and vectorised over robots. Poses are ``(N, 3)`` arrays
``[x, y, theta]`` of the wheel-axis centre P_W, in the world frame: x, y in
units, theta in radians counter-clockwise from +x.

Correction to the paper: eq. 1 prints ``theta_dot = (v_L - v_R) / L``. With that
sign, Table 2 steers robots away from their targets; this module uses
``omega = (v_R - v_L) / L`` in the counter-clockwise frame (SPEC §2).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fuzzynav import fpmath as fm
from fuzzynav.geometry import wrap_rad

FloatArray = NDArray[np.float64]

_EPS = float(np.finfo(np.float64).eps)  # what np.sinc puts in for 0


def body_velocity(wheels: FloatArray, wheel_base: float) -> tuple[FloatArray, FloatArray]:
    """Linear and angular velocity from wheel speeds.

    Parameters
    ----------
    wheels : (N, 2) wheel speeds [v_L, v_R] [units/s]
    wheel_base : wheel separation L [units]

    Returns
    -------
    v : (N,) forward speed of P_W [units/s]
    omega : (N,) turn rate [rad/s, counter-clockwise positive]

    Examples
    --------
    >>> v, w = body_velocity(np.array([[1.0, 3.0]]), 8.0)
    >>> float(v[0]), float(w[0])
    (2.0, 0.25)
    """
    v = 0.5 * (wheels[:, 0] + wheels[:, 1])
    omega = (wheels[:, 1] - wheels[:, 0]) / wheel_base
    return v, omega


def arc_step(pose: FloatArray, v: FloatArray, omega: FloatArray, dt: float) -> FloatArray:
    """Integrate one period with constant ``(v, omega)`` exactly.

    The robot follows a circular arc (a straight line when ``omega == 0``). The
    displacement is the arc's chord ``2 (v/omega) sin(omega dt / 2)`` along the
    mean heading ``theta + omega dt / 2``, written with ``numpy.sinc`` so that it
    is exact and smooth through ``omega = 0``. The no-slip constraint
    ``x' sin(theta) - y' cos(theta) = 0`` (eq. 2) holds along the whole arc.

    Parameters
    ----------
    pose : (N, 3) [x, y units; theta rad, world frame]
    v : (N,) forward speed [units/s]
    omega : (N,) turn rate [rad/s]
    dt : duration [s]

    Returns
    -------
    (N, 3) new pose, theta wrapped to [-pi, pi)

    Examples
    --------
    >>> p = arc_step(np.zeros((1, 3)), np.array([1.0]), np.array([0.0]), 2.0)
    >>> p.round(12).tolist()
    [[2.0, 0.0, 0.0]]
    """
    dtheta = omega * dt
    # np.sinc(x) = sin(pi x) / (pi x); chord = v dt sin(dtheta/2) / (dtheta/2)
    chord = v * dt * fm.sinc(dtheta / (2.0 * np.pi))
    mid = pose[:, 2] + 0.5 * dtheta
    out = np.empty_like(pose)
    out[:, 0] = pose[:, 0] + chord * fm.np_cos(mid)
    out[:, 1] = pose[:, 1] + chord * fm.np_sin(mid)
    out[:, 2] = wrap_rad(pose[:, 2] + dtheta)
    return out


def limit_wheels(
    current: FloatArray, command: FloatArray, v_max: float, accel_max: float, dt: float
) -> FloatArray:
    """Apply the speed and acceleration limits to commanded wheel speeds.

    Parameters
    ----------
    current : (N, 2) wheel speeds applied over the previous period [units/s]
    command : (N, 2) requested wheel speeds [units/s]
    v_max : speed limit per wheel [units/s]
    accel_max : acceleration limit per wheel [units/s^2] (``inf`` = none)
    dt : period [s]

    Returns
    -------
    (N, 2) wheel speeds to apply over the next period [units/s]
    """
    target = np.clip(command, -v_max, v_max)
    if np.isinf(accel_max):
        return target
    step = accel_max * dt
    return current + np.clip(target - current, -step, step)


def body_center(pose: FloatArray, axle_offset: float) -> FloatArray:
    """Body centre P_R = P_W + d (cos theta, sin theta) [units, world frame], shape (N, 2).

    (The paper's eq. 3 subtracts a length from a velocity; this is the rigid-body
    relation it stands for, SPEC §2.)
    """
    if axle_offset == 0.0:
        return pose[:, :2].copy()
    heading = pose[:, 2]
    return pose[:, :2] + axle_offset * np.stack([fm.np_cos(heading), fm.np_sin(heading)], axis=1)


# -- the compiled tick ----------------------------------------------------------------------


@njit(cache=True, inline="always")
def _wrap_rad(x: float) -> float:
    """Scalar :func:`fuzzynav.geometry.wrap_rad` (same operations)."""
    if -math.pi <= x < math.pi:
        return x
    w = (x + math.pi) % (2.0 * math.pi) - math.pi
    if w >= math.pi:
        w = w - 2.0 * math.pi
    return w


@njit(cache=True, inline="always")
def _arc(x: float, y: float, th: float, v: float, omega: float, dt: float, out, i: int) -> None:
    """Scalar :func:`arc_step` (``np.sinc`` written out as numpy does it)."""
    dtheta = omega * dt
    s = math.pi * (dtheta / (2.0 * math.pi))
    if s == 0.0:
        s = _EPS
    chord = v * dt * (fm.sin(s) / s)
    mid = th + 0.5 * dtheta
    sin_mid, cos_mid = fm.sincos(mid)
    out[i, 0] = x + chord * cos_mid
    out[i, 1] = y + chord * sin_mid
    out[i, 2] = _wrap_rad(th + dtheta)


@njit(cache=True)
def advance(
    pose: FloatArray,
    odom: FloatArray,
    wheels: FloatArray,
    command: FloatArray,
    active: NDArray[np.bool_],
    encoder_error: FloatArray,
    v_max: float,
    accel_max: float,
    wheel_base: float,
    encoder_noise: float,
    dt: float,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """One tick of the drive for all robots, compiled; bit-identical to the numpy steps.

    Equivalent to: ``command`` zeroed for inactive robots; :func:`limit_wheels` on
    ``command * v_max``; inactive wheels zeroed; :func:`arc_step` of the true pose with
    the applied wheels and of the odometry with the measured wheels ``wheels * (1 +
    encoder_noise * encoder_error)`` (``encoder_error`` (N, 2) standard normals, or an
    empty array when there is no encoder noise).

    Returns ``(pose, odom, wheels, command)`` after the tick [units, rad, units/s;
    world frame].
    """
    n = pose.shape[0]
    new_pose = np.empty_like(pose)
    new_odom = np.empty_like(odom)
    new_wheels = np.empty_like(wheels)
    applied = np.empty_like(command)
    noisy = encoder_error.shape[0] > 0
    step = accel_max * dt
    for i in range(n):
        for j in range(2):
            c = command[i, j] if active[i] else 0.0
            applied[i, j] = c
            target = min(max(c * v_max, -v_max), v_max)
            if not math.isinf(accel_max):
                cur = wheels[i, j]
                target = cur + min(max(target - cur, -step), step)
            new_wheels[i, j] = target if active[i] else 0.0
        wl = new_wheels[i, 0]
        wr = new_wheels[i, 1]
        _arc(
            pose[i, 0],
            pose[i, 1],
            pose[i, 2],
            0.5 * (wl + wr),
            (wr - wl) / wheel_base,
            dt,
            new_pose,
            i,
        )
        if noisy:
            wl = wl * (1.0 + encoder_noise * encoder_error[i, 0])
            wr = wr * (1.0 + encoder_noise * encoder_error[i, 1])
        _arc(
            odom[i, 0],
            odom[i, 1],
            odom[i, 2],
            0.5 * (wl + wr),
            (wr - wl) / wheel_base,
            dt,
            new_odom,
            i,
        )
    return new_pose, new_odom, new_wheels, applied
