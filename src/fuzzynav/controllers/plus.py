"""``fuzzy-plus``: the paper's fuzzy control with tracking, memory and manners (issue 10).

A navigator beside the paper's (``fuzzy``, unchanged), sensing only what the paper's
robot senses: the 16 proximity readings and the wheel encoders (and, optionally, a
noisy low-rate position fix, ``sensors.position_fix``). Each tick, for every robot:

1. **Localisation** (part ``localisation``): the pose estimate is the odometry, or,
   when the run gives position fixes, the EKF of :mod:`fuzzynav.localisation`.
2. **Perception** (part ``tracking``): the readings are segmented into bodies and
   tracked in the odometry frame (:mod:`fuzzynav.perception`): position, velocity and
   size of each body, the robot's own motion removed.
3. **Memory** (part ``mapping``): a log-odds occupancy grid in the odometry frame
   (:mod:`fuzzynav.mapping`), with the echoes of tracked moving bodies left out; when
   the straight line to the target is blocked on the map, an A* path gives a sub-goal.
4. **Decision**: ``M`` candidate headings around the robot. For each, crisp features --
   the free distance its disk can travel along it (from the 16 sensed points), its
   deviation from the sub-goal's bearing and, for every tracked moving body, the time
   to closest approach and the miss distance of the relative motion (part ``cpa``;
   without it, the radial closing time of eq. 4 and a miss of 0) -- go through three
   fuzzy controllers, data in YAML like the paper's:

   - Heading-FLC ``(free, deviation) -> preference``;
   - Risk-FLC ``(t_cpa, miss) -> risk``, the largest over the bodies;
   - Speed-FLC ``(free ahead, risk) -> speed``.

   The heading with the largest ``preference * (1 - risk)`` (plus a small bonus for
   keeping the last choice) is followed with a proportional turn.
5. **Manners** (part ``manners``): a body that would pass on the robot's right needs a
   larger miss distance (every robot keeps oncoming bodies on its left, as COLREGs rule
   14 has ships do), and equal scores go to the rightmost heading, so mirror-symmetric
   encounters are broken the same way by every robot.

Each part is a named option of :class:`PlusParams` that can be switched off; the
ablation controllers ``fuzzy-plus-no-<part>`` are registered beside ``fuzzy-plus``.

Frames and units: positions in the odometry frame (= world frame at the start)
[units]; headings [rad] counter-clockwise from +x, except the fuzzy inputs, which are
in degrees as in the paper's controllers.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from dataclasses import replace as _replace
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fuzzynav import fpmath as fm
from fuzzynav.config import Config
from fuzzynav.controllers.base import Decision, Observation, register_controller
from fuzzynav.controllers.baselines import body_pose, goal_speed, make_decision, unicycle_to_command
from fuzzynav.fuzzy import FuzzySystem, compile_system
from fuzzynav.fuzzy.fast import JIT, infer_rows
from fuzzynav.sensors import N_SENSORS, SENSOR_BEARINGS_RAD

if TYPE_CHECKING:  # the parts are imported when a run uses them
    from fuzzynav.localisation import PoseFilter
    from fuzzynav.mapping import OccupancyMap
    from fuzzynav.perception import Tracker

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = ["PARTS", "PlusNavigator", "PlusParams"]

#: The separable parts of fuzzy-plus, each a switch of :class:`PlusParams`.
PARTS = ("tracking", "cpa", "mapping", "manners", "localisation")


@dataclass(frozen=True)
class PlusParams:
    """Parameters of :class:`PlusNavigator`.

    Attributes
    ----------
    tracking, cpa, mapping, manners, localisation : the parts (module docstring); each
        True by default. ``localisation`` only acts when the run gives position fixes.
    candidates : number of candidate headings, evenly spaced round the robot (36: 10 deg)
    margin : the robot's disk is enlarged by this when the free distance of a heading
        is computed [units]
    horizon : the time to closest approach is clamped to [0, horizon] [s]
    moving_speed : tracked bodies slower than this are static: they are avoided through
        the readings and the map, not by prediction [units/s]
    moving_gate : ... and whose speed is significant: ``v' P_vv^-1 v`` above this
        (:class:`fuzzynav.perception.TrackerParams`)
    manners_margin : extra miss distance asked of a body that would pass on the
        robot's right [units]
    tie_bonus : the rightmost of near-equal headings wins by this score [fraction]
    keep_bonus : score bonus of the headings next to the last choice [fraction]
    turn_gain : turn rate = turn_gain * heading error [1/s], at most the wheels' limit
    turn_in_place : beyond this heading error the robot turns without driving [deg]
    approach_gain : preferred speed ``min(v_max, approach_gain * distance)`` [1/s]
    replan_period : with the map, the sub-goal is replanned at least this often [s]
    subgoal_reached : a sub-goal closer than this is replanned [units]
    stuck_time, progress, release : with the map, the planner's sub-goals take over from
        a robot that has not come ``progress`` [units] closer to its target than ever
        before for ``stuck_time`` [s], until it is ``release`` [units] closer than where
        the planner took over (then the target again)
    reverse_angle, reverse_speed : a chosen heading more than ``reverse_angle`` [deg]
        from the robot's is driven backwards, at most ``reverse_speed`` x v_max
    tie_bonus_alone : the right-of-goal bonus while no moving body is tracked
    speed_margin : the miss distance is reduced by this times the body's speed [s]:
        a fast body may turn or reverse (the moving obstacles bounce at the ends of
        their paths), so more room is kept from it
    turn_delay : the closest approach of a heading counts the time the robot needs to
        turn to it on the spot (at the wheels' largest turn rate) before it drives
    diagnostics : report the sub-goal and the tracks every tick (``Decision.extra``:
        ``subgoal`` (N, 2), ``tracks`` (N, K, 5) = x, y, vx, vy, radius, odometry
        frame) and the map every ``map_every`` [s] (``Decision.snapshot``: ``map``
        (N, H, W) uint8, 0 free, 128 unknown, 255 occupied; ``map_origin``, ``map_cell``);
        what the replay and ``fuzzynav animate --map`` draw. ``map_every = 0``: no map
    map_robots : map snapshots only in runs of at most this many robots (a snapshot
        of N maps is N x 16 KiB)
    free_min : a heading with less free distance is blocked; it is chosen only when all
        are, and then the freest [units]
    brake_time : the robot never drives faster than it would cover the free distance
        ahead in this time, so it stops before a body it would touch [s]
    """

    tracking: bool = True
    cpa: bool = True
    mapping: bool = True
    manners: bool = True
    localisation: bool = True
    candidates: int = 36
    margin: float = 1.0
    horizon: float = 6.0
    moving_speed: float = 0.3
    moving_gate: float = 4.0
    manners_margin: float = 3.0
    tie_bonus: float = 0.1
    keep_bonus: float = 0.04
    turn_gain: float = 2.5
    turn_in_place: float = 75.0
    approach_gain: float = 1.0
    replan_period: float = 1.0
    subgoal_reached: float = 3.0
    free_min: float = 0.5
    reverse_angle: float = 110.0
    reverse_speed: float = 0.5
    tie_bonus_alone: float = 0.02
    turn_delay: bool = False
    speed_margin: float = 0.0
    diagnostics: bool = True
    map_every: float = 2.0
    map_robots: int = 100
    stuck_time: float = 10.0
    progress: float = 1.0
    release: float = 10.0
    brake_time: float = 1.0

    def without(self, part: str) -> PlusParams:
        """These parameters with ``part`` (one of :data:`PARTS`) switched off."""
        if part not in PARTS:
            raise ValueError(f"unknown part {part!r}; parts: {', '.join(PARTS)}")
        return _replace(self, **{part: False})


# -- kernels ------------------------------------------------------------------------------


@njit(**JIT)
def _wrap(x: float) -> float:  # pragma: no cover - compiled
    """``x`` wrapped to [-pi, pi) [rad]."""
    two_pi = 2.0 * np.pi
    y = x - two_pi * np.floor((x + np.pi) / two_pi)
    if y >= np.pi:
        y -= two_pi
    return y


@njit(**JIT)
def _features_kernel(
    centre: FloatArray,
    heading: FloatArray,
    radius: FloatArray,
    readings: FloatArray,
    goal: FloatArray,
    target_dist: FloatArray,
    active: NDArray[np.bool_],
    cand_angle: FloatArray,
    cand_cos: FloatArray,
    cand_sin: FloatArray,
    beam_cos: FloatArray,
    beam_sin: FloatArray,
    track_pos: FloatArray,
    track_vel: FloatArray,
    track_r: FloatArray,
    track_use: NDArray[np.bool_],
    params: FloatArray,
    heading_in: FloatArray,
    risk_in: FloatArray,
    risk_mask: NDArray[np.bool_],
    free_out: FloatArray,
    cand_dir: FloatArray,
    signed_dev: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Crisp inputs of the Heading-FLC and Risk-FLC for every robot and candidate.

    Writes ``heading_in (N*M, 2)`` = (free [units], deviation [deg]),
    ``risk_in (N*M*K, 2)`` = (t_cpa [s], miss [units]) with ``risk_mask`` True for the
    pairs to evaluate, ``free_out (N, M)`` [units], ``cand_dir (N, M, 2)`` (unit
    vectors, odometry frame) and ``signed_dev (N, M)``, the candidate's direction minus
    the sub-goal's bearing [rad, wrapped; negative = to the right].
    """
    rho, margin, horizon, use_cpa, manners, manners_margin, v_max, approach = (
        params[0], params[1], params[2], params[3], params[4], params[5], params[6],
        params[7],
    )  # fmt: skip
    omega_max, reverse_angle, reverse_v, turn_delay = params[8], params[9], params[10], params[11]
    speed_margin = params[12]
    n, m = centre.shape[0], cand_cos.shape[0]
    k_max = track_pos.shape[1]
    n_arc = beam_cos.shape[0]  # beams x points across each beam's cone
    px = np.empty(n_arc)
    py = np.empty(n_arc)
    for i in range(n):
        for row in range(i * m * k_max, (i + 1) * m * k_max):
            risk_mask[row] = False
        if not active[i]:
            for k in range(m):
                heading_in[i * m + k, 0] = 0.0
                heading_in[i * m + k, 1] = 180.0
                free_out[i, k] = 0.0
                cand_dir[i, k, 0] = 1.0
                cand_dir[i, k, 1] = 0.0
                signed_dev[i, k] = 0.0
            continue
        cx, cy = centre[i, 0], centre[i, 1]
        s_th, c_th = fm.sincos(heading[i])
        r = radius[i]
        reach = r + margin
        n_pts = 0
        for j in range(n_arc):
            d = readings[i, j % N_SENSORS]
            if d < rho:
                bc = c_th * beam_cos[j] - s_th * beam_sin[j]
                bs = s_th * beam_cos[j] + c_th * beam_sin[j]
                px[n_pts] = cx + (r + d) * bc
                py[n_pts] = cy + (r + d) * bs
                n_pts += 1
        gx, gy = goal[i, 0] - cx, goal[i, 1] - cy
        g_dist = fm.hypot(gx, gy)
        g_bearing = fm.atan2(gy, gx)
        v_pref = min(v_max, approach * target_dist[i])
        for k in range(m):
            ux = c_th * cand_cos[k] - s_th * cand_sin[k]
            uy = s_th * cand_cos[k] + c_th * cand_sin[k]
            cand_dir[i, k, 0] = ux
            cand_dir[i, k, 1] = uy
            # free distance: the first sensed point the enlarged disk would touch
            free = rho
            for j in range(n_pts):
                ex, ey = px[j] - cx, py[j] - cy
                along = ex * ux + ey * uy
                lateral = ex * uy - ey * ux
                if lateral < 0.0:
                    lateral = -lateral
                if lateral < reach and along > 0.0:  # behind or beside: moving away
                    hit = along - np.sqrt(reach * reach - lateral * lateral)
                    if hit < 0.0:
                        hit = 0.0
                    if hit < free:
                        free = hit
            if free >= g_dist:  # clear all the way to the sub-goal
                free = rho
            free_out[i, k] = free
            dev = _wrap(fm.atan2(uy, ux) - g_bearing)
            signed_dev[i, k] = dev
            heading_in[i * m + k, 0] = free
            heading_in[i * m + k, 1] = abs(dev) * (180.0 / np.pi)
            # closest approach of every tracked moving body. The robot first turns to
            # face u (forwards, or backwards beyond reverse_angle) at omega_max, standing
            # (with turn_delay on), then drives along u at its preferred speed
            alpha = abs(cand_angle[k])
            back = alpha > reverse_angle
            turn = np.pi - alpha if back else alpha
            t1 = turn / omega_max if turn_delay > 0.0 else 0.0
            if t1 > horizon:
                t1 = horizon
            v_k = min(v_pref, reverse_v) if back else v_pref
            for t in range(k_max):
                if not track_use[i, t]:
                    continue
                row = (i * m + k) * k_max + t
                qx, qy = track_pos[i, t, 0] - cx, track_pos[i, t, 1] - cy
                vx, vy = track_vel[i, t, 0], track_vel[i, t, 1]
                wx = vx - v_k * ux
                wy = vy - v_k * uy
                w2 = wx * wx + wy * wy
                gap0 = fm.hypot(qx, qy) - r - track_r[i, t]
                if use_cpa > 0.0:
                    # phase 1, turning on the spot: relative velocity = the body's
                    v2 = vx * vx + vy * vy
                    s1 = 0.0 if v2 < 1e-12 else -(qx * vx + qy * vy) / v2
                    s1 = min(max(s1, 0.0), t1)
                    ax, ay = qx + vx * s1, qy + vy * s1
                    d1 = ax * ax + ay * ay
                    # phase 2, driving: from where phase 1 ends
                    ex, ey = qx + vx * t1, qy + vy * t1
                    s2 = 0.0 if w2 < 1e-12 else -(ex * wx + ey * wy) / w2
                    s2 = min(max(s2, 0.0), horizon - t1)
                    bx, by = ex + wx * s2, ey + wy * s2
                    if bx * bx + by * by < d1:
                        t_star, dx, dy = t1 + s2, bx, by
                    else:
                        t_star, dx, dy = s1, ax, ay
                    # a body may turn or reverse: keep `speed_margin` seconds of its
                    # motion in hand (measured against the closest approach)
                    miss = fm.hypot(dx, dy) - r - track_r[i, t] - speed_margin * np.sqrt(v2)
                    if manners > 0.0 and t_star > 0.0 and ux * dy - uy * dx < 0.0:
                        miss -= manners_margin  # it would pass on our right
                else:
                    # eq. 4's view: the radial closing speed only, no miss distance
                    dist = fm.hypot(qx, qy)
                    closing = 0.0 if dist <= 0.0 else -(qx * wx + qy * wy) / dist
                    t_star = horizon if closing <= 1e-9 else gap0 / closing
                    if t_star < 0.0:
                        t_star = 0.0
                    if t_star > horizon:
                        t_star = horizon
                    miss = 0.0 if closing > 1e-9 else gap0
                if miss < 0.0:
                    miss = 0.0
                risk_in[row, 0] = t_star
                risk_in[row, 1] = miss
                risk_mask[row] = t_star < horizon and miss < 12.0


@njit(**JIT)
def _choose_kernel(
    active: NDArray[np.bool_],
    preference: FloatArray,
    risk: FloatArray,
    risk_mask: NDArray[np.bool_],
    free: FloatArray,
    cand_angle: FloatArray,
    cand_dir: FloatArray,
    signed_dev: FloatArray,
    prev_dir: FloatArray,
    encounter: NDArray[np.bool_],
    params: FloatArray,
    choice: NDArray[np.int64],
    speed_in: FloatArray,
    chosen_risk: FloatArray,
) -> None:  # pragma: no cover - compiled
    """The best candidate of every robot; the Speed-FLC's inputs (free ahead, risk).

    ``prev_dir (N, 2)`` is the direction chosen at the last tick [odometry frame], NaN
    for none: headings within 1.5 candidate steps of it get ``keep_bonus`` (hysteresis
    against chattering between near-equal headings).
    """
    keep_bonus, tie_bonus, manners, free_min = params[0], params[1], params[2], params[3]
    reverse_angle, tie_bonus_alone = params[4], params[5]
    n, m = free.shape
    k_max = risk.shape[0] // max(1, n * m)
    ahead = m // 2  # candidate angles run from -180 deg: index m/2 is straight ahead
    near = fm.cos(1.5 * 2.0 * np.pi / m)
    for i in range(n):
        if not active[i]:
            choice[i] = ahead
            speed_in[i, 0] = 0.0
            speed_in[i, 1] = 1.0
            chosen_risk[i] = 0.0
            continue
        best, best_score, best_risk = ahead, -1e300, 0.0
        for k in range(m):
            worst = 0.0
            base = (i * m + k) * k_max
            for t in range(k_max):
                if risk_mask[base + t] and risk[base + t, 0] > worst:
                    worst = risk[base + t, 0]
            if free[i, k] >= free_min:
                score = preference[i * m + k, 0] * (1.0 - worst)
            else:  # blocked: only if every heading is, then the freest
                score = -2.0 + free[i, k]
            if prev_dir[i, 0] == prev_dir[i, 0]:  # not NaN
                if cand_dir[i, k, 0] * prev_dir[i, 0] + cand_dir[i, k, 1] * prev_dir[i, 1] >= near:
                    score += keep_bonus
            if manners > 0.0 and signed_dev[i, k] < 0.0:
                # right of the sub-goal wins near-ties; more so among moving bodies
                score += tie_bonus if encounter[i] else tie_bonus_alone
            if score > best_score:
                best, best_score, best_risk = k, score, worst
        choice[i] = best
        chosen_risk[i] = best_risk
        # driving backwards (a heading beyond reverse_angle): the free distance behind
        back = abs(cand_angle[best]) > reverse_angle
        speed_in[i, 0] = free[i, 0] if back else free[i, ahead]
        speed_in[i, 1] = best_risk


# -- the controller -----------------------------------------------------------------------


class PlusNavigator:
    """``fuzzy-plus`` for all robots at once (module docstring).

    Parameters
    ----------
    config : the run's configuration (robot, sensors, goal tolerance)
    heading_flc, risk_flc, speed_flc : the three fuzzy controllers (``plus_heading``,
        ``plus_risk``, ``plus_speed``)
    params : the parts and their parameters
    """

    def __init__(
        self,
        config: Config,
        heading_flc: FuzzySystem,
        risk_flc: FuzzySystem,
        speed_flc: FuzzySystem,
        params: PlusParams | None = None,
    ) -> None:
        self.config = config
        self.params = params if params is not None else PlusParams()
        p = self.params
        self._heading = compile_system(heading_flc).fast
        self._risk = compile_system(risk_flc).fast
        self._speed = compile_system(speed_flc).fast
        m = p.candidates
        self._cand_angle = -np.pi + (2.0 * np.pi / m) * np.arange(m)
        self._cand_cos = fm.np_cos(self._cand_angle)
        self._cand_sin = fm.np_sin(self._cand_angle)
        # each echo stands for the arc of its cone at the reading's range (the nearest
        # surface point may be anywhere in the cone): points at the axis and both edges
        half = np.radians(config.sensors.beam_half_angle)
        arc = np.concatenate(
            [SENSOR_BEARINGS_RAD, SENSOR_BEARINGS_RAD - half, SENSOR_BEARINGS_RAD + half]
        )
        self._beam_cos = fm.np_cos(arc)
        self._beam_sin = fm.np_sin(arc)
        rob = config.robot
        self._feature_params = np.array(
            [
                config.sensors.range,
                p.margin,
                p.horizon,
                float(p.cpa),
                float(p.manners),
                p.manners_margin,
                rob.v_max,
                p.approach_gain,
                2.0 * rob.v_max / rob.wheel_base,
                np.radians(p.reverse_angle),
                p.reverse_speed * rob.v_max,
                float(p.turn_delay),
                p.speed_margin,
            ]
        )
        self._choose_params = np.array(
            [p.keep_bonus, p.tie_bonus, float(p.manners), p.free_min,
             np.radians(p.reverse_angle), p.tie_bonus_alone]
        )  # fmt: skip
        self.reset(0)

    @classmethod
    def builtin(cls, config: Config, params: PlusParams | None = None) -> PlusNavigator:
        """The navigator with the fuzzy controllers the configuration names
        (``navigator.plus_heading``, ``plus_risk``, ``plus_speed``; by default the
        packaged ones), as ``fuzzy-plus`` builds it, for ``params``.

        Raises
        ------
        fuzzynav.errors.InputError
            A missing or invalid controller file (naming the file and the field).
        """
        from fuzzynav.controllers.base import configured_system

        heading, risk, speed = (
            configured_system(config, field)
            for field in ("plus_heading", "plus_risk", "plus_speed")
        )
        return cls(config, heading, risk, speed, params)

    def reset(self, n_robots: int) -> None:
        """Forget everything: the next tick is every robot's first."""
        p = self.params
        self._n = n_robots
        self._tick = 0
        self._prev_dir = np.full((n_robots, 2), np.nan)
        self._prev_centre: FloatArray | None = None
        self._subgoal = np.full((n_robots, 2), np.nan)
        self._shown_subgoal = np.full((n_robots, 2), np.nan)
        self._best = np.full(n_robots, np.inf)
        self._since = np.zeros(n_robots, dtype=np.int64)
        self._planning = np.zeros(n_robots, dtype=bool)
        self._plan_from = np.full(n_robots, np.inf)
        self._tracker: Tracker | None = None
        self._map: OccupancyMap | None = None
        self._filter: PoseFilter | None = None
        self._k = 8
        if p.tracking and n_robots:
            from fuzzynav.perception import Tracker, TrackerParams

            sensors = self.config.sensors
            self._tracker = Tracker(
                n_robots,
                TrackerParams(
                    beam_half_angle=sensors.beam_half_angle,
                    range_sigma=sensors.noise,
                    moving_speed=p.moving_speed,
                    moving_gate=p.moving_gate,
                ),
            )
            self._k = self._tracker.params.max_tracks
            self._moved = np.zeros((n_robots, self._k), dtype=bool)
            self._moved_id = np.full((n_robots, self._k), -1, dtype=np.int64)
        if p.mapping and n_robots:
            from fuzzynav.mapping import OccupancyMap

            self._map = OccupancyMap(n_robots, beam_half_angle=self.config.sensors.beam_half_angle)
        m = p.candidates
        self._heading_in = np.zeros((n_robots * m, 2))
        self._heading_out = np.zeros((n_robots * m, 1))
        self._risk_in = np.zeros((n_robots * m * self._k, 2))
        self._risk_out = np.zeros((n_robots * m * self._k, 1))
        self._risk_mask = np.zeros(n_robots * m * self._k, dtype=bool)
        self._free = np.zeros((n_robots, m))
        self._dir = np.zeros((n_robots, m, 2))
        self._signed_dev = np.zeros((n_robots, m))
        self._choice = np.zeros(n_robots, dtype=np.int64)
        self._speed_in = np.zeros((n_robots, 2))
        self._speed_out = np.zeros((n_robots, 1))
        self._chosen_risk = np.zeros(n_robots)
        self._no_tracks = (
            np.zeros((n_robots, self._k, 2)),
            np.zeros((n_robots, self._k, 2)),
            np.zeros((n_robots, self._k)),
            np.zeros((n_robots, self._k), dtype=bool),
        )

    # -- the pieces ----------------------------------------------------------------------

    def _pose(self, obs: Observation) -> FloatArray:
        """The pose estimate of P_W (N, 3) [units, rad, odometry frame]."""
        fix = getattr(obs, "fix", None)
        if not (self.params.localisation and fix is not None):
            return obs.odom
        if self._filter is None:
            from fuzzynav.localisation import PoseFilter

            self._filter = PoseFilter.from_config(self._n, self.config)
            self._filter.reset(obs.odom)
        return self._filter.update(obs.odom, fix)

    def _tracks(
        self, centre: FloatArray, heading: FloatArray, obs: Observation
    ) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray]:
        if self._tracker is None:
            return self._no_tracks
        tr = self._tracker
        tr.update(
            centre, heading, obs.radius, obs.readings, self.config.sensors.range,
            self.config.dt, obs.active,
        )  # fmt: skip
        return tr.pos, tr.vel, tr.radius, tr.moving()

    def _diagnostics(self) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray] | None]:
        """What the robot believes, for the replay and the animation (PlusParams)."""
        n, k = self._n, self._k
        tracks = np.full((n, k, 5), np.nan)
        tr = self._tracker
        if tr is not None:
            shown = tr.valid & tr.confirmed
            tracks[..., :4] = np.where(shown[..., None], tr.x, np.nan)
            tracks[..., 4] = np.where(shown, tr.radius, np.nan)
        extra = {"subgoal": self._shown_subgoal.copy(), "tracks": tracks}
        snapshot: dict[str, np.ndarray] | None = None
        every = round(self.params.map_every / self.config.dt) if self.params.map_every else 0
        mp = self._map
        if (
            mp is not None
            and every
            and n <= self.params.map_robots
            and (self._tick - 1) % every == 0
        ):
            lo = mp.logodds
            grid = np.where(lo >= mp.params.occ_threshold, 255, np.where(lo < 0, 0, 128)).astype(
                np.uint8
            )
            cell = mp.params.cell_size
            snapshot = {
                "map": grid,
                "map_origin": mp.origin.astype(float) * cell,
                "map_cell": np.full(n, cell),
            }
        return extra, snapshot

    def _unmapped_beams(self, moving: BoolArray) -> BoolArray:
        """(N, 16) bool: echoes the map must not mark occupied.

        Only bodies known to stand still go on the map: echoes of structure (walls,
        polygon edges) and of confirmed tracks that have never been seen to move. An
        echo of a moving track, of one that moved before (a robot waiting for another
        one is no wall), of a track not yet confirmed (its speed is not known), or of no
        track is left out, so that other robots and moving obstacles leave no trail of
        occupied cells behind them.
        """
        tr = self._tracker
        assert tr is not None
        # "has moved", per track: forgotten when the slot holds a new track
        new = tr.track_id != self._moved_id
        self._moved &= ~new
        self._moved_id = tr.track_id.copy()
        self._moved |= moving
        slot = tr.beam_track
        n = slot.shape[0]
        rows = np.arange(n)[:, None]
        safe = np.maximum(slot, 0)
        still = tr.confirmed[rows, safe] & ~self._moved[rows, safe]
        static = tr.structure[rows, safe] | still
        return (slot < 0) | ~static

    def _goal(
        self,
        centre: FloatArray,
        heading: FloatArray,
        obs: Observation,
        moving: BoolArray | None,
        to_go: FloatArray,
    ) -> FloatArray:
        """The point each robot steers for: its target, or the map's sub-goal.

        ``to_go`` (N,) is each robot's distance to its target [units].
        """
        if self._map is None:
            return obs.target
        mp = self._map
        if self._tick == 0:
            mp.reset(centre, obs.radius)
        mp.update(
            centre, heading, obs.radius, obs.readings, self.config.sensors.range, moving,
            obs.active,
        )  # fmt: skip
        # progress monitor: the planner takes over from a robot that has not come
        # closer to its target for `stuck_time`, until it is `release` closer than ever
        p = self.params
        better = to_go < self._best - p.progress
        self._best = np.where(better, to_go, self._best)
        self._since = np.where(better, 0, self._since + 1)
        stuck_ticks = max(1, round(p.stuck_time / self.config.dt))
        start = obs.active & ~self._planning & (self._since >= stuck_ticks)
        self._plan_from = np.where(start, to_go, self._plan_from)
        self._planning |= start
        done = self._planning & (to_go < self._plan_from - p.release)
        self._planning &= ~done
        self._plan_from = np.where(self._planning, self._plan_from, np.inf)
        goal = obs.target.copy()
        if not self._planning.any():
            self._subgoal[:] = np.nan
            self._shown_subgoal = self._subgoal.copy()
            return goal
        idx = np.flatnonzero(self._planning)
        clear = mp.path_free(idx, centre[idx], obs.target[idx])
        period = max(1, round(p.replan_period / self.config.dt))
        sub = self._subgoal[idx]
        stale = np.isnan(sub[:, 0])
        near = ~stale & (
            fm.np_hypot(sub[:, 0] - centre[idx, 0], sub[:, 1] - centre[idx, 1]) < p.subgoal_reached
        )
        due = ~clear & (stale | near | (self._tick % period == 0))
        if due.any():
            planned = idx[due]
            plan = mp.plan(planned, centre[planned], obs.target[planned])
            self._subgoal[planned] = plan.subgoal
        self._subgoal[idx[clear]] = np.nan
        use = np.zeros(self._n, dtype=bool)
        use[idx] = ~clear
        use &= ~np.isnan(self._subgoal[:, 0])
        goal[use] = self._subgoal[use]
        self._shown_subgoal = np.where(use[:, None], self._subgoal, np.nan)
        return goal

    def step(self, obs: Observation) -> Decision:
        """One tick for every robot (see :class:`~fuzzynav.controllers.base.Observation`)."""
        p, cfg = self.params, self.config
        rob = cfg.robot
        centre, heading = body_pose(self._pose(obs), rob.axle_offset)
        pos, vel, rad, use = self._tracks(centre, heading, obs)
        skip = None
        if self._tracker is not None:
            skip = self._unmapped_beams(use)
        to_target = obs.target - centre
        target_dist = fm.np_hypot(to_target[:, 0], to_target[:, 1])
        goal = self._goal(centre, heading, obs, skip, target_dist)

        _features_kernel(
            centre, heading, obs.radius, obs.readings, goal, target_dist, obs.active,
            self._cand_angle, self._cand_cos, self._cand_sin, self._beam_cos, self._beam_sin,
            pos, vel, rad, use, self._feature_params,
            self._heading_in, self._risk_in, self._risk_mask, self._free, self._dir,
            self._signed_dev,
        )  # fmt: skip
        infer_rows(self._heading_in, self._heading.real, self._heading.index,
                   np.ones(0, dtype=bool), self._heading_out)  # fmt: skip
        if self._risk_mask.any():
            infer_rows(self._risk_in, self._risk.real, self._risk.index, self._risk_mask,
                       self._risk_out)  # fmt: skip
        _choose_kernel(
            obs.active, self._heading_out, self._risk_out, self._risk_mask, self._free,
            self._cand_angle, self._dir, self._signed_dev, self._prev_dir, use.any(axis=1),
            self._choose_params,
            self._choice, self._speed_in, self._chosen_risk,
        )  # fmt: skip
        infer_rows(self._speed_in, self._speed.real, self._speed.index,
                   np.ones(0, dtype=bool), self._speed_out)  # fmt: skip
        # follow the chosen heading: turn in proportion, drive when roughly aligned
        idx = np.arange(self._n)
        direction = self._dir[idx, self._choice]
        self._prev_dir = np.where(obs.active[:, None], direction, np.nan)
        want = fm.np_arctan2(direction[:, 1], direction[:, 0])
        err = (want - heading + np.pi) % (2.0 * np.pi) - np.pi
        v_pref = goal_speed(target_dist, rob.v_max, p.approach_gain)
        speed = np.minimum(self._speed_out[:, 0], 1.0)
        v = np.minimum(v_pref * speed, self._speed_in[:, 0] / p.brake_time)
        # a heading far behind is driven backwards (the speed's inputs were then taken
        # behind the robot): turning round on the spot takes up to pi / omega_max = 3 s
        reverse = np.abs(err) > np.radians(p.reverse_angle)
        err = np.where(reverse, (err + np.pi) % (2.0 * np.pi) - np.pi, err)
        aligned = np.abs(err) <= np.radians(p.turn_in_place)
        v = np.where(aligned, v * np.maximum(0.0, fm.np_cos(err)), 0.0)
        v = np.where(reverse, -np.minimum(v, p.reverse_speed * rob.v_max), v)
        omega_max = 2.0 * rob.v_max / rob.wheel_base
        omega = np.clip(p.turn_gain * err, -omega_max, omega_max)
        command = unicycle_to_command(v, omega, rob.v_max, rob.wheel_base)

        self._tick += 1
        decision = make_decision(
            command, obs.active, self._chosen_risk > 0.0, target_dist / obs.radius,
            np.degrees(-err),
        )  # fmt: skip
        if not p.diagnostics:
            return decision
        extra, snapshot = self._diagnostics()
        return _replace(decision, extra=extra, snapshot=snapshot)


def _factory(params: PlusParams) -> Callable[[Config], PlusNavigator]:
    def make(config: Config) -> PlusNavigator:
        return PlusNavigator.builtin(config, params)

    return make


# Not batchable (fuzzynav.sim.batch): the map snapshots are given only when the whole
# observation has at most `map_robots` robots, so many worlds stepped together would lose
# the snapshots each world has alone (everything else is per robot).
register_controller("fuzzy-plus")(_factory(PlusParams()))
for _part in PARTS:
    register_controller(f"fuzzy-plus-no-{_part}")(_factory(PlusParams().without(_part)))
