"""Pose estimation: an extended Kalman filter fusing odometry with a position fix.

One filter per robot, all robots at once, on the state ``(x, y, theta)`` of the axle
centre P_W in the odometry frame (= the world frame at the start). Each tick:

1. **prediction** from the change of the odometry pose since the last tick, taken as an
   arc of length ``ds`` (forward, along the robot's heading) and a turn ``dtheta``
   (counter-clockwise) -- exactly what :func:`fuzzynav.kinematics.advance` integrated;
2. **update** with the position fix (:attr:`fuzzynav.controllers.base.Observation.fix`)
   when its row is not NaN.

Without fixes and noise the estimate is the odometry itself (up to rounding).

The process noise, from ``kinematics.advance``
------------------------------------------------
Over one tick ``dt``, ``advance`` moves the odometry with the *measured* wheel speeds
``w_m = w (1 + sigma e)`` (``sigma = robot.encoder_noise``, ``e`` a standard normal,
independent per wheel and per tick), where ``w`` is the speed the wheel really had. Given
the measurement, the true wheel travel ``s = w dt`` is ``s_m / (1 + sigma e)``, so to
first order in ``sigma`` it is ``s_m (1 - sigma e)``: the error of each wheel's travel is
Gaussian with mean 0 and variance ``sigma**2 s_m**2`` (the next terms are
``sigma**2 s_m`` in the mean and a factor ``1 + 3 sigma**2`` on the variance: 4e-4 and
1.2e-3 relative at 2 %), independent between the wheels and between ticks. The two
travels are

    s_L = ds - L dtheta / 2,   s_R = ds + L dtheta / 2,

and ``ds = (s_L + s_R) / 2``, ``dtheta = (s_R - s_L) / L``, so the covariance of the
increment ``u = (ds, dtheta)`` is, with ``q_L = sigma**2 s_L**2`` and
``q_R = sigma**2 s_R**2``,

    M = [[ (q_L + q_R) / 4,     (q_R - q_L) / (2 L) ],
         [ (q_R - q_L) / (2 L), (q_L + q_R) / L**2  ]].

The motion model is the exact arc of ``advance``: with ``h = dtheta / 2`` and
``f(h) = sin(h) / h``, the chord ``c = ds f(h)`` is laid along the mean heading
``m = theta + h``,

    x' = x + c cos(m),   y' = y + c sin(m),   theta' = theta + dtheta.

Its Jacobians are ``F = d(x', y', theta') / d(x, y, theta)``, the identity plus
``-c sin(m)`` and ``c cos(m)`` in the third column, and ``G = d(x', y', theta') /
d(ds, dtheta)`` with columns ``(f cos m, f sin m, 0)`` and ``(ds f' cos m - c sin(m) / 2,
ds f' sin m + c cos(m) / 2, 1)``, ``f' = df/d(dtheta) = (h cos h - sin h) / (2 h**2)``.
The prediction is ``P' = F P F^T + G M G^T``. A robot that stands still has no process
noise (the encoder error is relative to the wheel speed).

The update is the linear Kalman update with ``H = [I_2 0]`` and ``R = fix_noise**2 I_2``,
the covariance in Joseph form ``(I - K H) P (I - K H)^T + K R K^T``.

Assumption: the odometry turns less than pi per tick (at the defaults at most
``2 v_max dt / L = 0.1`` rad), so the wrapped change of heading is the turn.

Angles through :mod:`fuzzynav.fpmath` only (docs/reproducibility.md).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from fuzzynav import fpmath as fm
from fuzzynav.config import Config
from fuzzynav.kinematics import _wrap_rad

__all__ = ["PoseFilter", "filter_step"]

FloatArray = NDArray[np.float64]

#: Below this |h| [rad], f'(h) is taken from its series (-h/3 + h^3/30 ...)/2.
_SERIES_H = 1e-4


@njit(cache=True)
def filter_step(
    pose: FloatArray,
    covariance: FloatArray,
    prev_odom: FloatArray,
    odom: FloatArray,
    fix: FloatArray,
    encoder_noise: float,
    fix_variance: float,
    wheel_base: float,
) -> None:  # pragma: no cover - compiled
    """One tick of the filter for all robots, in place (see the module's docstring).

    Parameters
    ----------
    pose : (N, 3) estimate of P_W [x, y units; theta rad, odometry frame]; updated
    covariance : (N, 3, 3) its covariance [units^2, units rad, rad^2]; updated
    prev_odom : (N, 3) odometry pose at the previous tick; set to ``odom``
    odom : (N, 3) odometry pose now [x, y units; theta rad, odometry frame]
    fix : (N, 2) position fix of P_W [units, odometry = world frame], NaN rows where there
        is none; or an empty (0, 2) array for no fix at all
    encoder_noise : relative std of each wheel's speed error per tick (``robot.encoder_noise``)
    fix_variance : variance of the fix on each axis [units^2]
    wheel_base : wheel separation L [units]
    """
    n = pose.shape[0]
    has_fix = fix.shape[0] > 0
    var = encoder_noise * encoder_noise
    a = np.empty((3, 3))  # F, then I - K H
    b = np.empty((3, 3))
    k0 = np.empty(3)  # the gain K = P H^T S^-1, by columns
    k1 = np.empty(3)
    for i in range(n):
        # -- the odometry increment as (ds, dtheta) ------------------------------------
        dx = odom[i, 0] - prev_odom[i, 0]
        dy = odom[i, 1] - prev_odom[i, 1]
        dth = _wrap_rad(odom[i, 2] - prev_odom[i, 2])
        h = 0.5 * dth
        s_o, c_o = fm.sincos(prev_odom[i, 2] + h)  # the odometry's mean heading
        chord = dx * c_o + dy * s_o  # along the mean heading (signed)
        lateral = dy * c_o - dx * s_o  # rounding only
        if h == 0.0:
            f = 1.0
            fp = 0.0
        else:
            sh, ch = fm.sincos(h)
            f = sh / h
            if abs(h) < _SERIES_H:
                fp = 0.5 * (-h / 3.0 + h * h * h / 30.0)
            else:
                fp = 0.5 * (h * ch - sh) / (h * h)
        ds = chord / f
        prev_odom[i, 0] = odom[i, 0]
        prev_odom[i, 1] = odom[i, 1]
        prev_odom[i, 2] = odom[i, 2]

        # -- prediction ----------------------------------------------------------------
        s_m, c_m = fm.sincos(pose[i, 2] + h)  # the estimate's mean heading
        step_x = chord * c_m - lateral * s_m
        step_y = chord * s_m + lateral * c_m
        pose[i, 0] += step_x
        pose[i, 1] += step_y
        pose[i, 2] = _wrap_rad(pose[i, 2] + dth)
        # F P F^T, F = I + (-step_y, step_x, 0) in the third column
        for r in range(3):
            for c in range(3):
                a[r, c] = covariance[i, r, c]
        for c in range(3):  # b = F P
            b[0, c] = a[0, c] - step_y * a[2, c]
            b[1, c] = a[1, c] + step_x * a[2, c]
            b[2, c] = a[2, c]
        for r in range(3):  # F P F^T
            a[r, 0] = b[r, 0] - step_y * b[r, 2]
            a[r, 1] = b[r, 1] + step_x * b[r, 2]
            a[r, 2] = b[r, 2]
        # + G M G^T, from the wheels' travels
        s_l = ds - 0.5 * wheel_base * dth
        s_r = ds + 0.5 * wheel_base * dth
        q_l = var * s_l * s_l
        q_r = var * s_r * s_r
        m_ss = 0.25 * (q_l + q_r)
        m_tt = (q_l + q_r) / (wheel_base * wheel_base)
        m_st = (q_r - q_l) / (2.0 * wheel_base)
        g_s0 = f * c_m
        g_s1 = f * s_m
        g_t0 = ds * fp * c_m - 0.5 * chord * s_m
        g_t1 = ds * fp * s_m + 0.5 * chord * c_m
        # columns of G: g_s = (g_s0, g_s1, 0), g_t = (g_t0, g_t1, 1)
        gs = (g_s0, g_s1, 0.0)
        gt = (g_t0, g_t1, 1.0)
        for r in range(3):
            for c in range(3):
                q = (
                    m_ss * gs[r] * gs[c]
                    + m_tt * gt[r] * gt[c]
                    + m_st * (gs[r] * gt[c] + gt[r] * gs[c])
                )
                covariance[i, r, c] = a[r, c] + q

        # -- update with the fix -------------------------------------------------------
        if not has_fix:
            continue
        zx = fix[i, 0]
        zy = fix[i, 1]
        if math.isnan(zx) or math.isnan(zy):
            continue
        p = covariance[i]
        s00 = p[0, 0] + fix_variance
        s01 = 0.5 * (p[0, 1] + p[1, 0])
        s11 = p[1, 1] + fix_variance
        det = s00 * s11 - s01 * s01
        if not det > 0.0:  # an exact estimate and an exact fix: nothing to learn
            continue
        i00 = s11 / det
        i01 = -s01 / det
        i11 = s00 / det
        for r in range(3):
            k0[r] = p[r, 0] * i00 + p[r, 1] * i01
            k1[r] = p[r, 0] * i01 + p[r, 1] * i11
        nu_x = zx - pose[i, 0]
        nu_y = zy - pose[i, 1]
        pose[i, 0] += k0[0] * nu_x + k1[0] * nu_y
        pose[i, 1] += k0[1] * nu_x + k1[1] * nu_y
        pose[i, 2] = _wrap_rad(pose[i, 2] + k0[2] * nu_x + k1[2] * nu_y)
        for r in range(3):  # a = I - K H
            a[r, 0] = -k0[r]
            a[r, 1] = -k1[r]
            a[r, 2] = 0.0
        a[0, 0] += 1.0
        a[1, 1] += 1.0
        a[2, 2] = 1.0
        for r in range(3):  # b = (I - K H) P
            for c in range(3):
                b[r, c] = a[r, 0] * p[0, c] + a[r, 1] * p[1, c] + a[r, 2] * p[2, c]
        for r in range(3):  # (I - K H) P (I - K H)^T + K R K^T
            for c in range(r, 3):
                v = b[r, 0] * a[c, 0] + b[r, 1] * a[c, 1] + b[r, 2] * a[c, 2]
                v += fix_variance * (k0[r] * k0[c] + k1[r] * k1[c])
                covariance[i, r, c] = v
                covariance[i, c, r] = v


_NO_FIX = np.zeros((0, 2))


class PoseFilter:
    """Extended Kalman filters of N robots' poses from odometry and a position fix.

    Parameters
    ----------
    n : number of robots
    encoder_noise : relative std of each wheel's speed error per tick, as
        ``config.robot.encoder_noise`` (0.02 = 2 %)
    fix_noise : std of the position fix on each axis [units], as
        ``config.sensors.position_fix.noise``
    wheel_base : wheel separation L [units]

    Examples
    --------
    >>> f = PoseFilter(1, encoder_noise=0.02, fix_noise=0.5, wheel_base=8.0)
    >>> f.reset(np.zeros((1, 3)))
    >>> f.update(np.array([[0.4, 0.0, 0.0]])).tolist()  # no fix: the odometry
    [[0.4, 0.0, 0.0]]
    >>> bool(f.covariance[0, 0, 0] > 0)
    True
    """

    def __init__(self, n: int, encoder_noise: float, fix_noise: float, wheel_base: float) -> None:
        if n < 0:
            raise ValueError(f"n must be >= 0, got {n}")
        if not (encoder_noise >= 0 and fix_noise >= 0 and wheel_base > 0):
            raise ValueError(
                "need encoder_noise >= 0, fix_noise >= 0 and wheel_base > 0, got "
                f"{encoder_noise}, {fix_noise}, {wheel_base}"
            )
        self.n = int(n)
        self.encoder_noise = float(encoder_noise)
        self.fix_noise = float(fix_noise)
        self.wheel_base = float(wheel_base)
        self._pose = np.zeros((self.n, 3))
        self._cov = np.zeros((self.n, 3, 3))
        self._prev = np.zeros((self.n, 3))
        self._started = False

    @classmethod
    def from_config(cls, n: int, config: Config) -> PoseFilter:
        """The filter for ``n`` robots with the noise and wheel base of ``config``."""
        return cls(
            n,
            config.robot.encoder_noise,
            config.sensors.position_fix.noise,
            config.robot.wheel_base,
        )

    def reset(self, start_odom: ArrayLike, covariance: ArrayLike | None = None) -> None:
        """Start from the odometry pose ``start_odom`` (N, 3) [x, y units; theta rad].

        ``covariance`` (N, 3, 3) or (3, 3) is the start's uncertainty; default zero (the
        odometry frame is the world frame at the start, so the start is known exactly).
        """
        start = np.array(start_odom, dtype=np.float64).reshape(self.n, 3)
        self._started = True
        self._pose = start.copy()
        self._prev = start.copy()
        if covariance is None:
            self._cov = np.zeros((self.n, 3, 3))
        else:
            cov = np.asarray(covariance, dtype=np.float64)
            self._cov = np.ascontiguousarray(np.broadcast_to(cov, (self.n, 3, 3))).copy()

    def update(self, odom: ArrayLike, fix: ArrayLike | None = None) -> FloatArray:
        """Predict with the odometry's change since the last call, then fuse ``fix``.

        Parameters
        ----------
        odom : (N, 3) odometry pose now (``Observation.odom``) [x, y units; theta rad,
            odometry frame]. The first call after :meth:`reset` normally passes the start
            itself (no motion).
        fix : (N, 2) position fix of P_W (``Observation.fix``) [units, world frame], NaN
            rows where there is none; None = no fix this tick

        Returns
        -------
        (N, 3) the estimate of P_W [x, y units; theta rad in [-pi, pi), odometry frame]
        (a copy)
        """
        if not self._started:
            raise RuntimeError("call reset(start_odom) before the first update")
        o = np.ascontiguousarray(odom, dtype=np.float64).reshape(self.n, 3)
        z = _NO_FIX if fix is None else np.ascontiguousarray(fix, dtype=np.float64)
        if z.shape[0] and z.shape != (self.n, 2):
            raise ValueError(f"fix must have shape ({self.n}, 2), got {z.shape}")
        filter_step(
            self._pose,
            self._cov,
            self._prev,
            o,
            z,
            self.encoder_noise,
            self.fix_noise * self.fix_noise,
            self.wheel_base,
        )
        return self._pose.copy()

    @property
    def pose(self) -> FloatArray:
        """(N, 3) the current estimate of P_W [x, y units; theta rad, odometry frame] (a copy)."""
        return self._pose.copy()

    @property
    def covariance(self) -> FloatArray:
        """(N, 3, 3) covariance of :attr:`pose` [units^2, units rad, rad^2] (a copy)."""
        return self._cov.copy()
