"""The paper's navigator: OA-FLC, TO-FLC, special situations, Table 3 (SPEC §4, §6, §7).

Everything here is a pure function of explicit arrays, vectorised over robots,
except :class:`PaperNavigator`, which keeps each robot's memory of the previous
tick (readings and sensed points) between calls.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fuzzynav.config import Config
from fuzzynav.controllers.base import Decision, Observation, register_controller
from fuzzynav.fuzzy import FuzzySystem, evaluate
from fuzzynav.geometry import wrap_deg
from fuzzynav.sensors import N_SENSORS, SENSOR_BEARINGS_DEG, SENSOR_BEARINGS_RAD
from fuzzynav.trajectory import OA, OA_SPECIAL, TO

FloatArray = NDArray[np.float64]

#: Special-situation codes (index into trajectory.SPECIAL_SITUATIONS).
NONE, AHEAD, RIGHT, LEFT, ASTERN = range(5)

#: Half-width of a sensor sector [deg] (SPEC §6: ±11.25° around the listed bearings).
_SECTOR = 11.25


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
        [odom[:, 0:1] + reach * np.cos(ang), odom[:, 1:2] + reach * np.sin(ang)], axis=-1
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
    speed = np.hypot(v_o[:, 0], v_o[:, 1])
    away = np.degrees(np.arctan2(-v_o[:, 1], -v_o[:, 0]) - heading)
    moving = np.isfinite(speed) & (speed >= static_speed)
    return np.where(moving, wrap_deg(away), Phi)


def classify_situation(phi: FloatArray, full: bool = False) -> NDArray[np.int8]:
    """Which special situation a risk direction ``phi`` [deg] falls in (SPEC §6).

    Sectors: ahead = within 11.25° of s0, s1, s2 (|phi| <= 33.75); right = s6, s8,
    s10 (phi in [-123.75, -56.25]); left = s5, s7, s9; astern = s13, s14, s15
    (|phi| >= 146.25). Anything else is ``NONE``. With ``full`` (remedy
    ``full_sectors``) the four sectors are 90° wide and leave no gap: ahead
    |phi| <= 45, right/left 45..135, astern |phi| >= 135.
    """
    a = np.abs(phi)
    if full:
        out = np.full(phi.shape, ASTERN, dtype=np.int8)
        out[phi < -45.0] = RIGHT
        out[phi > 45.0] = LEFT
        out[a <= 45.0] = AHEAD
        out[a >= 135.0] = ASTERN
        return out
    lo, hi = 67.5 - _SECTOR, 112.5 + _SECTOR
    out = np.full(phi.shape, NONE, dtype=np.int8)
    out[a <= 22.5 + _SECTOR] = AHEAD
    out[(phi <= -lo) & (phi >= -hi)] = RIGHT
    out[(phi >= lo) & (phi <= hi)] = LEFT
    out[a >= 157.5 - _SECTOR] = ASTERN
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
    D = np.hypot(dx, dy) / radius
    Psi = wrap_deg(np.degrees(odom[:, 2] - np.arctan2(dy, dx)))
    return D, Psi


class PaperNavigator:
    """The navigation loop of Table 3 for all robots at once (SPEC §7).

    Parameters
    ----------
    config : the run's configuration (thresholds, remedies)
    oa_flc, to_flc : the two fuzzy controllers (inputs (R, Phi) and (D, Psi);
        outputs (v_L, v_R) in [-1, 1])
    """

    def __init__(self, config: Config, oa_flc: FuzzySystem, to_flc: FuzzySystem) -> None:
        self.config = config
        self.oa_flc = oa_flc
        self.to_flc = to_flc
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

    def step(self, obs: Observation) -> Decision:
        """One tick of Table 3 for every robot (see :class:`Observation`)."""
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
        oa_out = evaluate(self.oa_flc, np.stack([R_used, Phi_used], axis=1))
        to_out = evaluate(self.to_flc, np.stack([D, Psi], axis=1))
        command = np.where(oa_mask[:, None], oa_out, to_out)
        if rem.output_gain != 1.0:
            command = np.clip(rem.output_gain * command, -1.0, 1.0)

        if rem.stop_distance > 0:
            # remedy: never drive forward into a body closer than stop_distance ahead
            front = np.abs(SENSOR_BEARINGS_DEG) <= 67.5
            near = s[:, front].min(axis=1) < rem.stop_distance
            forward = command.mean(axis=1)
            cut = near & (forward > 0)
            command = np.where(cut[:, None], command - forward[:, None], command)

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


@register_controller("fuzzy")
def _make_paper_navigator(config: Config) -> PaperNavigator:
    from fuzzynav.errors import InputError
    from fuzzynav.fuzzy.yaml_io import load_system

    systems = []
    for field in ("oa_flc", "to_flc"):
        source = getattr(config.navigator, field)
        try:
            systems.append(load_system(source))
        except OSError as exc:
            raise InputError(source, f"navigator.{field}", exc.strerror or str(exc)) from None
        except ValueError as exc:
            reason = str(exc).removeprefix(f"{source}: ")
            raise InputError(source, f"navigator.{field}", reason) from None
    return PaperNavigator(config, *systems)
