"""The paper's navigator: OA-FLC, TO-FLC, special situations, Table 3 (SPEC §4, §6, §7).

Everything here is a pure function of explicit arrays, vectorised over robots,
except :class:`PaperNavigator`, which keeps each robot's memory of the previous
tick (readings and sensed points) between calls.

:class:`PaperNavigator` has two engines. ``"numpy"`` runs the readable functions
below, the reference. ``"numba"`` (the default) runs the same arithmetic in compiled
kernels -- ``_sense_kernel``, ``_decide_kernel``, the fuzzy engine's
:func:`~fuzzynav.fuzzy.fast.infer_rows` for each controller, ``_finish_kernel``
-- some 20 microseconds per tick instead of some 300. The two give bit-identical
decisions: the kernels repeat numpy's operations in the same order, with numpy's
semantics (see :mod:`fuzzynav.fuzzy.fast`), and both engines take their ``sin``,
``cos``, ``hypot`` and ``arctan2`` from :mod:`fuzzynav.fpmath`, whose bits do not depend
on the CPU (numpy's ``arctan2`` does: it uses SVML on AVX-512 machines). The calls of
``infer_rows`` stay in Python between the kernels, since numba's disk cache of a kernel
is invalidated only by changes to its own file (a kernel here calling one of
``fast.py`` could go stale).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fuzzynav import fpmath as fm
from fuzzynav.config import Config
from fuzzynav.controllers.base import Decision, Observation, register_controller
from fuzzynav.fuzzy import FuzzySystem, compile_system, evaluate
from fuzzynav.fuzzy.fast import JIT, infer_rows
from fuzzynav.geometry import wrap_deg
from fuzzynav.record import OA, OA_SPECIAL, TO
from fuzzynav.sensors import N_SENSORS, SENSOR_BEARINGS_DEG, SENSOR_BEARINGS_RAD

FloatArray = NDArray[np.float64]

#: Special-situation codes (index into trajectory.SPECIAL_SITUATIONS).
NONE, AHEAD, RIGHT, LEFT, ASTERN = range(5)

#: Half-width of a sensor sector [deg] (SPEC §6: ±11.25° around the listed bearings).
_SECTOR = 11.25
#: Sector bounds of the special situations [deg]: ahead |phi| <= _AHEAD, right / left
#: _SIDE_LO <= |phi| <= _SIDE_HI, astern |phi| >= _ASTERN (SPEC §6) ...
_AHEAD = 22.5 + _SECTOR
_SIDE_LO, _SIDE_HI = 67.5 - _SECTOR, 112.5 + _SECTOR
_ASTERN = 157.5 - _SECTOR
#: ... and with the remedy ``full_sectors``: 45 and 135 deg.
_FULL_AHEAD, _FULL_ASTERN = 45.0, 135.0
#: Remedy ``stop_distance`` watches the sensors with |bearing| <= this [deg].
_FRONT = 67.5
#: States of the stop's escape (config.Remedies): the controllers drive (the stop may cut
#: their forward motion); turning in place away from the body; the straight leg after it.
STOP_FREE, STOP_TURN, STOP_GO = range(3)
#: The escape turns towards the freer of these two sides (left, right) of the front half.
_LEFT_FRONT, _RIGHT_FRONT = (1, 3, 5), (2, 4, 6)


def danger_coefficients(
    d_prev: FloatArray,
    d_now: FloatArray,
    dt: float,
    sensor_range: float,
    eps: float,
    closing_cap: float = 0.0,
) -> FloatArray:
    """Per-sensor danger coefficient R_i (eqs. 4-5, SPEC §4).

    Parameters
    ----------
    d_prev, d_now : (N, 16) readings at the previous and the current tick [units];
        a reading ``>= sensor_range`` is "no echo". ``d_prev`` may be all-NaN on
        the first tick.
    dt : tick [s]
    sensor_range : rho [units]
    eps : closing speeds ``<= eps`` count as not approaching [units/s]
    closing_cap : if > 0, closing speeds are capped at this [units/s] (remedy
        ``closing_speed_cap``; 0 = the paper's eq. 4)

    Returns
    -------
    (N, 16) expected time to collision [s]; +inf when not approaching, when either
    reading is no echo, and on the first tick.

    Examples
    --------
    >>> danger_coefficients(np.array([[10.0]]), np.array([[9.0]]), 0.1, 30.0, 1e-6)
    array([[0.9]])
    """
    closing = (d_prev - d_now) / dt  # eq. 4 (NaN on the first tick)
    if closing_cap > 0:
        closing = np.minimum(closing, closing_cap)
    echo = (d_prev < sensor_range) & (d_now < sensor_range)
    ok = echo & (closing > eps)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ok, d_now / np.where(ok, closing, 1.0), np.inf)  # eq. 5


def danger_input(r_i: FloatArray) -> tuple[FloatArray, NDArray[np.intp]]:
    """``R = min_i R_i`` and the index of the sensor attaining it (eqs. 6-8).

    Ties go to the lower sensor index (``argmin`` returns the first).
    Returns R (N,) [s] and the sensor index (N,).
    """
    idx = np.argmin(r_i, axis=1)
    return r_i[np.arange(r_i.shape[0]), idx], idx


def sensed_points(odom: FloatArray, radius: FloatArray, readings: FloatArray) -> FloatArray:
    """Points on the sensed bodies, in odometry coordinates (SPEC §6).

    ``p_i = p_hat + (r + d_i) (cos(theta_hat + a_i), sin(theta_hat + a_i))``.

    Parameters
    ----------
    odom : (N, 3) odometry pose [units, rad]
    radius : (N,) body radii [units]
    readings : (N, 16) [units]

    Returns
    -------
    (N, 16, 2) [units, odometry frame]
    """
    ang = odom[:, 2:3] + SENSOR_BEARINGS_RAD[None, :]
    reach = radius[:, None] + readings
    return np.stack(
        [odom[:, 0:1] + reach * fm.np_cos(ang), odom[:, 1:2] + reach * fm.np_sin(ang)], axis=-1
    )


def risk_direction(
    p_prev: FloatArray,
    p_now: FloatArray,
    heading: FloatArray,
    Phi: FloatArray,
    dt: float,
    static_speed: float,
) -> FloatArray:
    """Direction the risk comes from, phi = angle(-v_o), in the robot frame (SPEC §6).

    Parameters
    ----------
    p_prev, p_now : (N, 2) the point sensed by the risk sensor at the previous and
        the current tick [units, odometry frame]
    heading : (N,) odometry heading [rad]
    Phi : (N,) bearing of the risk sensor [deg]; returned where the body is static
    dt : tick [s]
    static_speed : estimated speeds below this count as a static body [units/s]

    Returns
    -------
    (N,) phi [deg, robot frame, + left, wrapped to [-180, 180)]
    """
    v_o = (p_now - p_prev) / dt
    speed = fm.np_hypot(v_o[:, 0], v_o[:, 1])
    away = np.degrees(fm.np_arctan2(-v_o[:, 1], -v_o[:, 0]) - heading)
    moving = np.isfinite(speed) & (speed >= static_speed)
    return np.where(moving, wrap_deg(away), Phi)


def classify_situation(phi: FloatArray, full: bool = False) -> NDArray[np.int8]:
    """Which special situation a risk direction ``phi`` [deg] falls in (SPEC §6).

    Sectors: ahead = within 11.25° of s0, s1, s2 (``|phi| <= 33.75``); right = s6, s8,
    s10 (phi in [-123.75, -56.25]); left = s5, s7, s9; astern = s13, s14, s15
    (``|phi| >= 146.25``). Anything else is ``NONE``. With ``full`` (remedy
    ``full_sectors``) the four sectors are 90° wide and leave no gap: ahead
    ``|phi| <= 45``, right/left 45..135, astern ``|phi| >= 135``.
    """
    a = np.abs(phi)
    if full:
        out = np.full(phi.shape, ASTERN, dtype=np.int8)
        out[phi < -_FULL_AHEAD] = RIGHT
        out[phi > _FULL_AHEAD] = LEFT
        out[a <= _FULL_AHEAD] = AHEAD
        out[a >= _FULL_ASTERN] = ASTERN
        return out
    lo, hi = _SIDE_LO, _SIDE_HI
    out = np.full(phi.shape, NONE, dtype=np.int8)
    out[a <= _AHEAD] = AHEAD
    out[(phi <= -lo) & (phi >= -hi)] = RIGHT
    out[(phi >= lo) & (phi <= hi)] = LEFT
    out[a >= _ASTERN] = ASTERN
    return out


def special_phi(situation: NDArray[np.int8], s: FloatArray) -> FloatArray:
    """The replacement Phi [deg] for each robot's special situation (SPEC §6, eqs. 9-10).

    Parameters
    ----------
    situation : (N,) codes from :func:`classify_situation`
    s : (N, 16) readings [units]

    Returns
    -------
    (N,) Phi to use; NaN where ``situation`` is NONE.
    """
    d1 = (s[:, 1] + s[:, 3]) / 2 - (s[:, 2] + s[:, 4]) / 2  # eq. 9
    d2 = (s[:, 4] + s[:, 6]) / 2 - (s[:, 10] + s[:, 12]) / 2  # eq. 10
    d3 = (s[:, 3] + s[:, 5]) / 2 - (s[:, 9] + s[:, 11]) / 2  # mirror of eq. 10
    d4 = (s[:, 11] + s[:, 13]) / 2 - (s[:, 12] + s[:, 14]) / 2  # astern (project's choice)
    out = np.full(s.shape[0], np.nan)
    out = np.where(situation == AHEAD, np.where(d1 > 0, -45.0, 45.0), out)
    out = np.where(situation == RIGHT, np.where(d2 > 0, -135.0, 0.0), out)
    out = np.where(situation == LEFT, np.where(d3 > 0, 135.0, 0.0), out)
    out = np.where(situation == ASTERN, np.where(d4 > 0, -180.0, -135.0), out)
    return out


def target_inputs(
    odom: FloatArray, target: FloatArray, radius: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """TO-FLC inputs from the odometry pose (SPEC §5, Table 3 lines 16 and 21).

    Returns D (N,) [robot radii] and Psi = theta_hat - psi_t (N,) [deg, wrapped to
    [-180, 180)], psi_t the bearing of the line from the robot to its target.
    """
    dx = target[:, 0] - odom[:, 0]
    dy = target[:, 1] - odom[:, 1]
    D = fm.np_hypot(dx, dy) / radius
    Psi = wrap_deg(np.degrees(odom[:, 2] - fm.np_arctan2(dy, dx)))
    return D, Psi


class _Work:
    """Scratch arrays of the compiled step for ``n`` robots (not part of any result)."""

    def __init__(self, n: int) -> None:
        self.idx = np.zeros(n, dtype=np.int64)  # risk sensor
        self.speed = np.zeros(n)  # estimated speed of the risk body [units/s]
        self.points = np.zeros((n, N_SENSORS, 2))  # sensed points [units, odometry]
        self.num = np.zeros(2 * n)  # arctan2 arguments: -v_o (risk), then the target
        self.den = np.zeros(2 * n)
        self.angle = np.zeros(2 * n)  # [rad]
        self.oa_in = np.zeros((n, 2))  # (R, Phi) of OA-FLC
        self.to_in = np.zeros((n, 2))  # (D, Psi) of TO-FLC
        self.oa_mask = np.zeros(n, dtype=np.bool_)  # robots commanded by OA-FLC / TO-FLC
        self.to_mask = np.zeros(n, dtype=np.bool_)


class PaperNavigator:
    """The navigation loop of Table 3 for all robots at once (SPEC §7).

    Parameters
    ----------
    config : the run's configuration (thresholds, remedies)
    oa_flc, to_flc : the two fuzzy controllers (inputs (R, Phi) and (D, Psi);
        outputs (v_L, v_R) in [-1, 1])
    engine : ``"numba"`` (default): the compiled kernels; ``"numpy"``: the reference
        functions of this module. Both give bit-identical decisions.
    """

    def __init__(
        self,
        config: Config,
        oa_flc: FuzzySystem,
        to_flc: FuzzySystem,
        engine: Literal["numba", "numpy"] = "numba",
    ) -> None:
        if engine not in ("numba", "numpy"):
            raise ValueError(f"unknown engine {engine!r}; expected 'numba' or 'numpy'")
        self.config = config
        self.oa_flc = oa_flc
        self.to_flc = to_flc
        self.engine = engine
        nav = config.navigator
        rem = nav.remedies
        oa, to = compile_system(oa_flc).fast, compile_system(to_flc).fast
        self._oa_tables = (oa.real, oa.index)
        self._to_tables = (to.real, to.index)
        # scalars of the decide kernel, in the order it reads them
        self._params = np.array(
            [
                config.dt,
                nav.D_safe,
                nav.T_safe,
                nav.R_medium,
                nav.static_speed,
                rem.oa_hold,
                rem.output_gain,
                rem.stop_distance,
                float(rem.full_sectors),
                # the stop's escape, read by _finish_kernel
                float(max(1, _ticks(rem.stop_patience, config.dt)) if rem.stop_patience else 0),
                rem.stop_clear,
                float(max(1, _ticks(rem.stop_turn_max, config.dt))),
                rem.stop_go,
                rem.stop_speed,
            ]
        )
        self._codes = np.array([TO, OA, OA_SPECIAL], dtype=np.int64)
        self._front = np.abs(SENSOR_BEARINGS_DEG) <= _FRONT
        self.reset(0)

    def reset(self, n_robots: int) -> None:
        """Forget everything: the next tick is every robot's first."""
        nav = self.config.navigator
        # readings and sensed points of the last `lag` ticks (a ring; lag = 1 is eq. 4)
        self._lag = max(1, round(nav.remedies.closing_window / self.config.dt))
        self._past_readings = np.full((self._lag, n_robots, N_SENSORS), np.nan)
        self._past_points = np.full((self._lag, n_robots, N_SENSORS, 2), np.nan)
        self._tick = 0
        self._hold_left = np.zeros(n_robots)
        self._hold_R = np.full(n_robots, np.inf)
        self._hold_Phi = np.zeros(n_robots)
        # the stop's escape: state (STOP_*), ticks in it (FREE: ticks cut in a row), the
        # side of the turn (+1 left), odometry position where the GO leg began [units]
        self._stop_state = np.full(n_robots, STOP_FREE, dtype=np.int64)
        self._stop_ticks = np.zeros(n_robots, dtype=np.int64)
        self._stop_side = np.zeros(n_robots)
        self._stop_from = np.zeros((n_robots, 2))
        self._n = n_robots
        self._work = _Work(n_robots)

    def step(self, obs: Observation) -> Decision:
        """One tick of Table 3 for every robot.

        See :class:`~fuzzynav.controllers.base.Observation`.
        """
        if self.engine == "numpy":
            return self._step_numpy(obs)
        cfg = self.config
        nav = cfg.navigator
        n = self._n
        s = np.asarray(obs.readings, dtype=np.float64)
        odom = np.asarray(obs.odom, dtype=np.float64)
        radius = np.asarray(obs.radius, dtype=np.float64)
        target = np.asarray(obs.target, dtype=np.float64)
        active = np.asarray(obs.active, dtype=np.bool_)
        if (
            s.shape != (n, N_SENSORS)
            or odom.shape != (n, 3)
            or target.shape != (n, 2)
            or radius.shape != (n,)
            or active.shape != (n,)
        ):
            raise ValueError(
                f"observation shapes {s.shape}, {odom.shape}, {target.shape}, "
                f"{radius.shape}, {active.shape} do not fit the {n} robots of reset()"
            )
        slot = self._tick % self._lag
        w = self._work
        R, D = np.empty(n), np.empty(n)
        _sense_kernel(
            s,
            odom,
            radius,
            target,
            self._past_readings[slot],
            self._past_points[slot],
            self._lag * cfg.dt,
            cfg.sensors.range,
            nav.closing_speed_eps,
            nav.remedies.closing_speed_cap,
            SENSOR_BEARINGS_RAD,
            R,
            D,
            w.idx,
            w.speed,
            w.points,
            w.num,
            w.den,
        )
        fm.np_arctan2(w.num, w.den, out=w.angle)  # the portable arctan2 (risk, target)
        branch = np.empty(n, dtype=np.int8)
        special = np.empty(n, dtype=np.int8)
        Phi, phi, Psi = np.empty(n), np.empty(n), np.empty(n)
        _decide_kernel(
            s,
            odom,
            active,
            R,
            D,
            w.idx,
            w.speed,
            w.angle,
            self._hold_left,
            self._hold_R,
            self._hold_Phi,
            self._params,
            self._codes,
            SENSOR_BEARINGS_DEG,
            w.oa_in,
            w.to_in,
            w.oa_mask,
            w.to_mask,
            branch,
            Phi,
            phi,
            Psi,
            special,
        )
        # each robot's command from the controller in charge (0 where inactive)
        command = np.zeros((n, 2))
        if (
            infer_rows(w.oa_in, *self._oa_tables, w.oa_mask, command) >= 0
            or infer_rows(w.to_in, *self._to_tables, w.to_mask, command) >= 0
        ):  # a NaN (or infinite periodic) fuzzy input: raise the reference's error
            evaluate(self.oa_flc, w.oa_in, engine="numpy")
            evaluate(self.to_flc, w.to_in, engine="numpy")
            raise AssertionError("unreachable: the numpy engine accepted the inputs")
        _finish_kernel(
            command,
            s,
            odom,
            active,
            self._params,
            self._front,
            self._stop_state,
            self._stop_ticks,
            self._stop_side,
            self._stop_from,
        )
        self._past_readings[slot] = s
        self._past_points[slot] = w.points
        self._tick += 1
        return Decision(
            command=command, branch=branch, R=R, Phi=Phi, phi=phi, Psi=Psi, D=D, special=special
        )

    def _step_numpy(self, obs: Observation) -> Decision:
        """:meth:`step` with the numpy reference functions of this module."""
        cfg = self.config
        nav = cfg.navigator
        rem = nav.remedies
        dt = cfg.dt
        s = obs.readings
        n = s.shape[0]

        slot = self._tick % self._lag
        lag_dt = self._lag * dt  # remedy closing_window; one tick (eq. 4) by default
        r_i = danger_coefficients(
            self._past_readings[slot],
            s,
            lag_dt,
            cfg.sensors.range,
            nav.closing_speed_eps,
            rem.closing_speed_cap,
        )
        R, idx = danger_input(r_i)
        Phi = SENSOR_BEARINGS_DEG[idx]

        points = sensed_points(obs.odom, obs.radius, s)
        rows = np.arange(n)
        phi = risk_direction(
            self._past_points[slot][rows, idx],
            points[rows, idx],
            obs.odom[:, 2],
            Phi,
            lag_dt,
            nav.static_speed,
        )
        danger = (s.min(axis=1) < nav.D_safe) & (R < nav.T_safe)  # Table 3 lines 7-8
        situation = classify_situation(phi, rem.full_sectors)
        situation[~(danger & (R < nav.R_medium))] = NONE  # lines 9-11
        special = situation != NONE
        Phi_used = np.where(special, special_phi(situation, s), Phi)

        R_used = R
        if rem.oa_hold > 0:
            # remedy: keep avoiding for `oa_hold` s with the last danger input
            self._hold_left = np.where(danger, rem.oa_hold, self._hold_left - dt)
            self._hold_R = np.where(danger, R, self._hold_R)
            self._hold_Phi = np.where(danger, Phi_used, self._hold_Phi)
            held = ~danger & (self._hold_left > 1e-9)
            R_used = np.where(held, self._hold_R, R)
            Phi_used = np.where(held, self._hold_Phi, Phi_used)
            oa_mask = danger | held
        else:
            oa_mask = danger

        D, Psi = target_inputs(obs.odom, obs.target, obs.radius)
        oa_out = evaluate(self.oa_flc, np.stack([R_used, Phi_used], axis=1), engine="numpy")
        to_out = evaluate(self.to_flc, np.stack([D, Psi], axis=1), engine="numpy")
        command = np.where(oa_mask[:, None], oa_out, to_out)
        if rem.output_gain != 1.0:
            command = np.clip(rem.output_gain * command, -1.0, 1.0)

        if rem.stop_distance > 0:
            # remedy: never drive forward into a body closer than stop_distance ahead,
            # and escape a stop that lasts (config.Remedies: FREE -> TURN -> GO -> FREE)
            command = self._stop_numpy(command, s, obs.odom, obs.active)

        branch = np.where(oa_mask, np.where(special, OA_SPECIAL, OA), TO).astype(np.int8)
        self._past_readings[slot] = s
        self._past_points[slot] = points
        self._tick += 1
        return Decision(
            command=np.where(obs.active[:, None], command, 0.0),
            branch=branch,
            R=R,
            Phi=Phi_used,
            phi=np.where(danger & (R < nav.R_medium), phi, np.nan),
            Psi=Psi,
            D=D,
            special=situation,
        )

    def _stop_numpy(
        self, command: FloatArray, s: FloatArray, odom: FloatArray, active: NDArray[np.bool_]
    ) -> FloatArray:
        """Remedy ``stop_distance`` and its escape on the commands (N, 2) [fractions of
        v_max] (numpy reference of :func:`_finish_kernel`); updates the escape's state."""
        rem = self.config.navigator.remedies
        patience, clear, turn_max, go, speed = self._params[9:14]
        state, ticks = self._stop_state, self._stop_ticks
        fmin = s[:, self._front].min(axis=1)
        near = fmin < rem.stop_distance
        forward = command.mean(axis=1)
        # FREE: count the ticks cut in a row; a stop that lasts starts a TURN
        free = (state == STOP_FREE) & active
        ticks[:] = np.where(free, np.where(near & (forward > 0), ticks + 1, 0), ticks)
        turn = free & (patience > 0) & (ticks >= patience)
        # GO: a body ahead starts a new TURN; the end of the leg frees the robot
        leg = (state == STOP_GO) & active
        dx = odom[:, 0] - self._stop_from[:, 0]
        dy = odom[:, 1] - self._stop_from[:, 1]
        done = leg & ~near & (dx * dx + dy * dy >= go * go)
        state[done] = STOP_FREE
        ticks[done] = 0
        turn |= leg & near
        # entering TURN: towards the side whose nearest front reading is farther, on a
        # tie the side with the larger sum of readings, then the right
        left = s[:, _LEFT_FRONT].min(axis=1)
        right = s[:, _RIGHT_FRONT].min(axis=1)
        sum_l = (s[:, 1] + s[:, 3]) + s[:, 5]
        sum_r = (s[:, 2] + s[:, 4]) + s[:, 6]
        side = np.where(left > right, 1.0, np.where(left < right, -1.0, 0.0))
        side = np.where(side == 0.0, np.where(sum_l > sum_r, 1.0, -1.0), side)
        self._stop_side[:] = np.where(turn, side, self._stop_side)
        state[turn] = STOP_TURN
        ticks[turn] = 0
        # TURN: until the front half is clear, or for at most stop_turn_max
        turning = (state == STOP_TURN) & active
        over = turning & ((fmin >= rem.stop_distance + clear) | (ticks >= turn_max))
        self._stop_from[over] = odom[over, :2]
        state[over] = STOP_GO if go > 0 else STOP_FREE
        ticks[over] = 0
        ticks[turning & (state == STOP_TURN)] += 1
        # the commands of the states, then the stop on every one of them
        u = self._stop_side * speed
        command = np.where((state == STOP_TURN)[:, None], np.stack([-u, u], axis=1), command)
        command = np.where((state == STOP_GO)[:, None], speed, command)
        forward = command.mean(axis=1)
        cut = near & (forward > 0)
        command = np.where(cut[:, None], command - forward[:, None], command)
        state[~active] = STOP_FREE
        ticks[~active] = 0
        return command


def _ticks(seconds: float, dt: float) -> int:
    """A duration [s] as a whole number of ticks of ``dt`` [s] (nearest)."""
    return round(seconds / dt)


# -- the compiled step -----------------------------------------------------------------------
#
# The two kernels below are PaperNavigator.step (engine "numba"): the functions above, for
# one robot at a time, with the same floating-point operations in the same order.
# np.degrees(x) is x * (180 / pi); np.minimum / np.maximum / np.clip: fuzzy.fast.

_RAD2DEG = 180.0 / np.pi


@njit(**JIT)
def _wrap_deg(x: float) -> float:  # pragma: no cover - compiled
    """:func:`fuzzynav.geometry.wrap_deg` of one angle [deg]."""
    w = np.fmod(x + 180.0, 360.0)  # np.mod: fmod moved to the sign of the divisor (the
    if w < 0.0:  # sign of a zero remainder, which np.mod sets to +, is lost in - 180)
        w += 360.0
    w -= 180.0
    if w >= 180.0:
        w -= 360.0
    if x >= -180.0 and x < 180.0:
        w = x
    return w


@njit(**JIT)
def _sense_kernel(
    s: FloatArray,
    odom: FloatArray,
    radius: FloatArray,
    target: FloatArray,
    d_prev: FloatArray,
    p_prev: FloatArray,
    lag_dt: float,
    sensor_range: float,
    eps: float,
    closing_cap: float,
    bearings_rad: FloatArray,
    R: FloatArray,
    D: FloatArray,
    idx: NDArray[np.int64],
    speed: FloatArray,
    points: FloatArray,
    num: FloatArray,
    den: FloatArray,
) -> None:  # pragma: no cover - compiled
    """First half of a tick: danger input, sensed points, the two arctan2 arguments.

    :func:`danger_coefficients`, :func:`danger_input`, :func:`sensed_points`, the
    speed of :func:`risk_direction` and D of :func:`target_inputs`, for every robot.

    Parameters
    ----------
    s : (N, 16) readings [units]; odom : (N, 3) [units, rad]; radius : (N,) [units];
    target : (N, 2) [units]
    d_prev, p_prev : (N, 16), (N, 16, 2) readings and sensed points ``lag_dt`` ago
    lag_dt : [s]; sensor_range, eps, closing_cap : as for :func:`danger_coefficients`
    bearings_rad : (16,) sensor bearings [rad]

    Outputs (written): R (N,) [s]; D (N,) [robot radii]; idx (N,) risk sensor; speed
    (N,) estimated speed of the risk body [units/s]; points (N, 16, 2) [units, odometry
    frame]; num, den (2N,): ``arctan2(num, den)`` is the direction of ``-v_o`` (rows
    0..N-1) and the bearing of the target (rows N..2N-1) [rad, odometry frame].
    """
    n, m = s.shape
    for r in range(n):
        best = np.inf
        best_i = 0
        for i in range(m):
            before = d_prev[r, i]
            now = s[r, i]
            closing = (before - now) / lag_dt  # eq. 4
            if closing_cap > 0 and not (closing != closing or closing < closing_cap):
                closing = closing_cap  # np.minimum, NaN kept
            if before < sensor_range and now < sensor_range and closing > eps:
                r_i = now / closing  # eq. 5
            else:
                r_i = np.inf
            if i == 0 or r_i < best:  # argmin: the first minimum
                best = r_i
                best_i = i
        R[r] = best
        idx[r] = best_i

        theta = odom[r, 2]
        for i in range(m):
            ang = theta + bearings_rad[i]
            reach = radius[r] + s[r, i]
            sin_a, cos_a = fm.sincos(ang)
            points[r, i, 0] = odom[r, 0] + reach * cos_a
            points[r, i, 1] = odom[r, 1] + reach * sin_a
        vx = (points[r, best_i, 0] - p_prev[r, best_i, 0]) / lag_dt
        vy = (points[r, best_i, 1] - p_prev[r, best_i, 1]) / lag_dt
        speed[r] = fm.hypot(vx, vy)
        num[r] = -vy
        den[r] = -vx

        dx = target[r, 0] - odom[r, 0]
        dy = target[r, 1] - odom[r, 1]
        D[r] = fm.hypot(dx, dy) / radius[r]
        num[n + r] = dy
        den[n + r] = dx


@njit(**JIT)
def _classify(phi: float, full: bool) -> int:  # pragma: no cover - compiled
    """:func:`classify_situation` of one angle [deg]."""
    a = abs(phi)
    if full:
        out = ASTERN
        if phi < -_FULL_AHEAD:
            out = RIGHT
        if phi > _FULL_AHEAD:
            out = LEFT
        if a <= _FULL_AHEAD:
            out = AHEAD
        if a >= _FULL_ASTERN:
            out = ASTERN
        return out
    out = NONE
    if a <= _AHEAD:
        out = AHEAD
    if phi <= -_SIDE_LO and phi >= -_SIDE_HI:
        out = RIGHT
    if phi >= _SIDE_LO and phi <= _SIDE_HI:
        out = LEFT
    if a >= _ASTERN:
        out = ASTERN
    return out


@njit(**JIT)
def _special_phi(situation: int, s: FloatArray) -> float:  # pragma: no cover - compiled
    """:func:`special_phi` for one robot's readings ``s (16,)`` [deg]."""
    if situation == AHEAD:
        d1 = (s[1] + s[3]) / 2 - (s[2] + s[4]) / 2  # eq. 9
        return -45.0 if d1 > 0 else 45.0
    if situation == RIGHT:
        d2 = (s[4] + s[6]) / 2 - (s[10] + s[12]) / 2  # eq. 10
        return -135.0 if d2 > 0 else 0.0
    if situation == LEFT:
        d3 = (s[3] + s[5]) / 2 - (s[9] + s[11]) / 2  # mirror of eq. 10
        return 135.0 if d3 > 0 else 0.0
    if situation == ASTERN:
        d4 = (s[11] + s[13]) / 2 - (s[12] + s[14]) / 2  # astern (project's choice)
        return -180.0 if d4 > 0 else -135.0
    return np.nan


@njit(**JIT)
def _decide_kernel(
    s: FloatArray,
    odom: FloatArray,
    active: NDArray[np.bool_],
    R: FloatArray,
    D: FloatArray,
    idx: NDArray[np.int64],
    speed: FloatArray,
    angle: FloatArray,
    hold_left: FloatArray,
    hold_R: FloatArray,
    hold_Phi: FloatArray,
    params: FloatArray,
    codes: NDArray[np.int64],
    bearings_deg: FloatArray,
    oa_in: FloatArray,
    to_in: FloatArray,
    oa_mask: NDArray[np.bool_],
    to_mask: NDArray[np.bool_],
    branch: NDArray[np.int8],
    Phi_out: FloatArray,
    phi_out: FloatArray,
    Psi_out: FloatArray,
    special: NDArray[np.int8],
) -> None:  # pragma: no cover - compiled
    """Second half of a tick, up to the fuzzy controllers: phi, Table 3's branch, the
    special situations and remedy ``oa_hold``, for every robot.

    Parameters
    ----------
    s, odom : as for :func:`_sense_kernel`; active : (N,) robots whose command counts
    R, D, idx, speed : outputs of :func:`_sense_kernel`
    angle : (2N,) ``numpy.arctan2(num, den)`` of its outputs [rad]
    hold_left, hold_R, hold_Phi : (N,) the navigator's state of remedy ``oa_hold``;
        updated in place when the remedy is on
    params : (dt, D_safe, T_safe, R_medium, static_speed, oa_hold, output_gain,
        stop_distance, full_sectors)
    codes : (TO, OA, OA_SPECIAL) branch codes
    bearings_deg : (16,) sensor bearings [deg]

    Outputs (written): oa_in, to_in (N, 2) the inputs of OA-FLC and TO-FLC; oa_mask,
    to_mask (N,) the active robots each one commands; branch (N,) int8; Phi (N,) [deg];
    phi (N,) [deg], NaN where no danger or R >= R_medium; Psi (N,) [deg]; special (N,)
    int8.
    """
    dt, D_safe, T_safe, R_medium = params[0], params[1], params[2], params[3]
    static_speed, oa_hold, full = params[4], params[5], params[8] != 0.0
    n, m = s.shape
    for r in range(n):
        heading = odom[r, 2]
        Phi = bearings_deg[idx[r]]
        # risk_direction
        sp = speed[r]
        moving = sp == sp and sp != np.inf and sp >= static_speed
        phi = _wrap_deg((angle[r] - heading) * _RAD2DEG) if moving else Phi
        # Table 3 lines 7-11
        smin = s[r, 0]
        for i in range(1, m):
            v = s[r, i]
            if v < smin or v != v:
                smin = v
                if v != v:
                    break
        danger = smin < D_safe and R[r] < T_safe
        near = danger and R[r] < R_medium
        situation = _classify(phi, full) if near else NONE
        Phi_used = _special_phi(situation, s[r]) if situation != NONE else Phi
        R_used = R[r]
        oa = danger
        if oa_hold > 0:  # remedy: keep avoiding with the last danger input
            if danger:
                hold_left[r] = oa_hold
                hold_R[r] = R[r]
                hold_Phi[r] = Phi_used
            else:
                hold_left[r] = hold_left[r] - dt
            if not danger and hold_left[r] > 1e-9:
                R_used = hold_R[r]
                Phi_used = hold_Phi[r]
                oa = True
        Psi = _wrap_deg((heading - angle[n + r]) * _RAD2DEG)  # target_inputs
        oa_in[r, 0] = R_used
        oa_in[r, 1] = Phi_used
        to_in[r, 0] = D[r]
        to_in[r, 1] = Psi
        oa_mask[r] = oa and active[r]
        to_mask[r] = not oa and active[r]
        if oa:
            branch[r] = codes[2] if situation != NONE else codes[1]
        else:
            branch[r] = codes[0]
        Phi_out[r] = Phi_used
        phi_out[r] = phi if near else np.nan
        Psi_out[r] = Psi
        special[r] = situation


@njit(**JIT)
def _min3(a: float, b: float, c: float) -> float:  # pragma: no cover - compiled
    """``numpy.min`` of three numbers, NaN if any is NaN (the sign of a zero may differ)."""
    if a != a or b != b or c != c:
        return np.nan
    out = a
    if b < out:
        out = b
    if c < out:
        out = c
    return out


@njit(**JIT)
def _finish_kernel(
    command: FloatArray,
    s: FloatArray,
    odom: FloatArray,
    active: NDArray[np.bool_],
    params: FloatArray,
    front: NDArray[np.bool_],
    stop_state: NDArray[np.int64],
    stop_ticks: NDArray[np.int64],
    stop_side: FloatArray,
    stop_from: FloatArray,
) -> None:  # pragma: no cover - compiled
    """The remedies ``output_gain`` and ``stop_distance`` (with its escape) on the fuzzy
    commands; :meth:`PaperNavigator._stop_numpy` is the reference of the escape.

    Parameters
    ----------
    command : (N, 2) the commands of the controllers in charge, 0 for inactive robots;
        updated in place
    s, odom, active : as for :func:`_decide_kernel`
    params : as for :func:`_decide_kernel`, then the escape's (stop_patience [ticks],
        stop_clear [units], stop_turn_max [ticks], stop_go [units], stop_speed)
    front : (16,) the sensors the remedy ``stop_distance`` watches
    stop_state, stop_ticks, stop_side, stop_from : (N,), (N,), (N,), (N, 2) the
        navigator's state of the escape (see :meth:`PaperNavigator.reset`); updated in
        place when the remedy is on
    """
    gain, stop_distance = params[6], params[7]
    patience, clear, turn_max, go, speed = params[9], params[10], params[11], params[12], params[13]
    n, m = s.shape
    for r in range(n):
        if not active[r]:
            stop_state[r] = STOP_FREE
            stop_ticks[r] = 0
            continue  # command stays 0
        c0 = command[r, 0]
        c1 = command[r, 1]
        if gain != 1.0:  # np.clip with scalar bounds
            c0 = gain * c0
            c0 = -1.0 if c0 < -1.0 else (1.0 if c0 > 1.0 else c0)
            c1 = gain * c1
            c1 = -1.0 if c1 < -1.0 else (1.0 if c1 > 1.0 else c1)
        if stop_distance > 0:  # remedy: no forward drive into a body ahead, and the escape
            fmin = np.inf
            first = True
            for i in range(m):
                if front[i]:
                    v = s[r, i]
                    if first or v < fmin or v != v:
                        fmin = v
                        first = False
            near = fmin < stop_distance
            forward = (c0 + c1) / 2.0
            state = stop_state[r]
            turn = False
            if state == STOP_FREE:
                stop_ticks[r] = stop_ticks[r] + 1 if near and forward > 0 else 0
                turn = patience > 0 and stop_ticks[r] >= patience
            elif state == STOP_GO:
                dx = odom[r, 0] - stop_from[r, 0]
                dy = odom[r, 1] - stop_from[r, 1]
                if near:
                    turn = True
                elif dx * dx + dy * dy >= go * go:
                    state = STOP_FREE
                    stop_ticks[r] = 0
            if turn:
                left = _min3(s[r, 1], s[r, 3], s[r, 5])  # _LEFT_FRONT
                right = _min3(s[r, 2], s[r, 4], s[r, 6])  # _RIGHT_FRONT
                if left > right:
                    stop_side[r] = 1.0
                elif left < right:
                    stop_side[r] = -1.0
                elif (s[r, 1] + s[r, 3]) + s[r, 5] > (s[r, 2] + s[r, 4]) + s[r, 6]:
                    stop_side[r] = 1.0
                else:
                    stop_side[r] = -1.0
                state = STOP_TURN
                stop_ticks[r] = 0
            if state == STOP_TURN:
                if fmin >= stop_distance + clear or stop_ticks[r] >= turn_max:
                    stop_from[r, 0] = odom[r, 0]
                    stop_from[r, 1] = odom[r, 1]
                    state = STOP_GO if go > 0 else STOP_FREE
                    stop_ticks[r] = 0
                else:
                    stop_ticks[r] += 1
            stop_state[r] = state
            if state == STOP_TURN:
                u = stop_side[r] * speed
                c0 = -u
                c1 = u
            elif state == STOP_GO:
                c0 = speed
                c1 = speed
            forward = (c0 + c1) / 2.0
            if near and forward > 0:
                c0 = c0 - forward
                c1 = c1 - forward
        command[r, 0] = c0
        command[r, 1] = c1


@register_controller("fuzzy", batchable=True)
def _make_paper_navigator(config: Config) -> PaperNavigator:
    from fuzzynav.controllers.base import configured_system

    oa, to = (configured_system(config, field) for field in ("oa_flc", "to_flc"))
    return PaperNavigator(config, oa, to)


#: The packaged systems of ``fuzzy-tuned``: the paper's rule tables with the membership
#: functions that ``fuzzynav tune`` found (docs/tuning.md), by navigator field.
TUNED_SYSTEMS = {"oa_flc": "oa_flc_tuned", "to_flc": "to_flc_tuned"}


@register_controller("fuzzy-tuned", batchable=True)
def _make_tuned_navigator(config: Config) -> PaperNavigator:
    """The paper's navigator with the tuned membership functions (``oa_flc_tuned``,
    ``to_flc_tuned``); the configuration's own ``navigator.oa_flc``/``to_flc`` are not
    used (``fuzzy`` with ``--config`` naming files is the way to run other systems)."""
    from fuzzynav.controllers.base import configured_system

    nav = config.navigator.model_copy(update=TUNED_SYSTEMS)
    tuned = config.model_copy(update={"navigator": nav})
    oa, to = (configured_system(tuned, field) for field in ("oa_flc", "to_flc"))
    return PaperNavigator(tuned, oa, to)
