"""Many independent worlds stepped as one simulation: :class:`BatchSimulator`, :func:`run_batch`.

The robots of W worlds are concatenated into one set of arrays (world ``w``'s robots are
rows ``robot_offsets[w]:robot_offsets[w + 1]``), so that a controller steps all robots of
all worlds with one call, and the drive (:func:`fuzzynav.kinematics.advance`), which
treats every robot on its own, moves them all with one call too. What depends on a
world's bodies -- the collision check (:func:`fuzzynav.spatial.check_bodies`) and the
sensors (:func:`fuzzynav.spatial.noiseless_readings`, which build a spatial grid of the
world's disks) -- is called once per world, with that world's arrays only, from a
compiled loop over the worlds (``_check_worlds``, ``_read_worlds``) that takes
CSR-style offsets into the concatenated robot, disk and wall arrays. Every world therefore
gets exactly the numbers it gets alone: same kernels, same arguments, same operations.

The random streams of world ``w`` are those of its own seed (:mod:`fuzzynav.sim.streams`),
drawn in the same order as a :class:`~fuzzynav.sim.Simulator` draws them. A world that
is done (all its robots arrived or collided, or its time limit reached) stops: its
robots are inactive in the observation, its clock and its log stop at its final tick,
while the others go on. Each world's :class:`~fuzzynav.trajectory.Trajectory` equals,
field by field (``==``), the one :func:`fuzzynav.simulate.run` gives for that world alone,
provided the controller is *batchable* (:func:`fuzzynav.controllers.base.is_batchable`):
its output for a robot depends only on that robot's observations, never on the others'.

Frames and units as in :mod:`fuzzynav.sim.simulator`: world frame, lengths in units,
angles in radians, time in seconds. No plotting, no file I/O.
"""

from __future__ import annotations

import time as _time
from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from fuzzynav import fpmath as fm
from fuzzynav.config import Config
from fuzzynav.controllers.base import (
    Controller,
    Decision,
    Observation,
    is_batchable,
    make_controller,
)
from fuzzynav.kinematics import advance
from fuzzynav.record import ARRIVED, COLLIDED, Event, SnapshotSeries
from fuzzynav.scenario import Scenario
from fuzzynav.sensor_layout import N_SENSORS, SENSOR_BEARINGS_RAD
from fuzzynav.sensors import RANGE_MARGIN, beam_cos_sin
from fuzzynav.sim.log import (
    MAX_LOG_BYTES,
    log_rows,
    new_log_arrays,
    plain_decision,
    run_size_problem,
)
from fuzzynav.sim.streams import fix_streams, noise_streams
from fuzzynav.spatial import check_bodies, noiseless_readings
from fuzzynav.trajectory import Trajectory
from fuzzynav.world import Layout

__all__ = ["BatchSimulator", "run_batch", "unbatchable_reason"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


# -- the compiled loops over worlds ---------------------------------------------------------


@njit(cache=True)
def _check_worlds(
    pose: FloatArray,
    axle_offset: float,
    robot_radius: FloatArray,
    r_off: IntArray,
    static_c: FloatArray,
    static_r: FloatArray,
    s_off: IntArray,
    moving_c: FloatArray,
    moving_r: FloatArray,
    m_off: IntArray,
    walls_a: FloatArray,
    walls_b: FloatArray,
    w_off: IntArray,
    target: FloatArray,
    collided: BoolArray,
    active: BoolArray,
    goal_tolerance: float,
    running: BoolArray,
    d_off: IntArray,
    centers: FloatArray,
    disk_c: FloatArray,
    disk_r: FloatArray,
    gap: FloatArray,
    nearest: IntArray,
    dist: FloatArray,
    pending: BoolArray,
) -> None:
    """:func:`fuzzynav.spatial.check_bodies` for every running world, on its own arrays.

    World ``w`` owns robots ``r_off[w]:r_off[w+1]``, static disks ``s_off[w]:..``,
    moving disks ``m_off[w]:..``, walls ``w_off[w]:..`` and, in the outputs, disks
    ``d_off[w]:d_off[w+1]`` (its robots, static, moving: the body order of one world).
    ``nearest`` indexes the world's own bodies. Worlds not ``running`` are left as they
    were in the outputs.
    """
    n_worlds = r_off.shape[0] - 1
    for w in range(n_worlds):
        if not running[w]:
            continue
        r0, r1 = r_off[w], r_off[w + 1]
        c, dc, dr, g, nb, ds, p = check_bodies(
            pose[r0:r1],
            axle_offset,
            robot_radius[r0:r1],
            static_c[s_off[w] : s_off[w + 1]],
            static_r[s_off[w] : s_off[w + 1]],
            moving_c[m_off[w] : m_off[w + 1]],
            moving_r[m_off[w] : m_off[w + 1]],
            walls_a[w_off[w] : w_off[w + 1]],
            walls_b[w_off[w] : w_off[w + 1]],
            target[r0:r1],
            collided[r0:r1],
            active[r0:r1],
            goal_tolerance,
        )
        centers[r0:r1] = c
        d0, d1 = d_off[w], d_off[w + 1]
        disk_c[d0:d1] = dc
        disk_r[d0:d1] = dr
        gap[r0:r1] = g
        nearest[r0:r1] = nb
        dist[r0:r1] = ds
        pending[w] = p


@njit(cache=True)
def _read_worlds(
    centers: FloatArray,
    headings: FloatArray,
    bearings: FloatArray,
    robot_radius: FloatArray,
    r_off: IntArray,
    beta_cos: float,
    beta_sin: float,
    rho: float,
    margin: float,
    disk_c: FloatArray,
    disk_r: FloatArray,
    d_off: IntArray,
    walls_a: FloatArray,
    walls_b: FloatArray,
    w_off: IntArray,
    running: BoolArray,
    out: FloatArray,
) -> None:
    """:func:`fuzzynav.spatial.noiseless_readings` of every running world into ``out``
    (N, 16) [units], each on its own disks and walls (robot ``i`` of a world is its disk
    ``i``); the rows of other worlds are left as they were."""
    n_worlds = r_off.shape[0] - 1
    for w in range(n_worlds):
        if not running[w]:
            continue
        r0, r1 = r_off[w], r_off[w + 1]
        out[r0:r1] = noiseless_readings(
            centers[r0:r1],
            headings[r0:r1],
            bearings,
            robot_radius[r0:r1],
            np.arange(r1 - r0),
            beta_cos,
            beta_sin,
            rho,
            margin,
            disk_c[d_off[w] : d_off[w + 1]],
            disk_r[d_off[w] : d_off[w + 1]],
            walls_a[w_off[w] : w_off[w + 1]],
            walls_b[w_off[w] : w_off[w + 1]],
        )


def _offsets(counts: Sequence[int]) -> IntArray:
    out = np.zeros(len(counts) + 1, dtype=np.int64)
    out[1:] = np.cumsum(np.asarray(counts, dtype=np.int64))
    return out


def _cat(parts: Sequence[np.ndarray], shape: tuple[int, ...]) -> FloatArray:
    """Concatenation of float arrays, C-contiguous, of trailing shape ``shape``."""
    if not parts:
        return np.zeros((0, *shape))
    return np.ascontiguousarray(np.concatenate([p.reshape(-1, *shape) for p in parts]))


def unbatchable_reason(scenario: Scenario, config: Config | None = None) -> str | None:
    """Why ``scenario`` cannot be a world of a :class:`BatchSimulator` under ``config``,
    or None if it can: the message (starting with the field) that the batch raises.

    A batch steps disks on fixed paths and checks collisions at the ticks; it leaves
    to :class:`~fuzzynav.sim.Simulator` (one world at a time) continuous collision
    checking (``config.collisions.continuous``), pedestrians (their social force depends
    on the world's state) and moving polygons. ``fuzzynav bench --batch`` and
    ``fuzzynav tune`` run such worlds one by one.
    """
    cfg = config if config is not None else Config()
    if cfg.collisions.continuous:
        return (
            "config.collisions.continuous: the batched worlds check collisions at the "
            "ticks only; run continuous checking with fuzzynav.sim.Simulator (run())"
        )
    if scenario.pedestrians:
        return (
            "pedestrians: a batch does not step pedestrians (their social force depends "
            "on the world's state); run this world alone (fuzzynav.simulate.run or "
            "sim.Simulator)"
        )
    if scenario.moving_polygons:
        return (
            "moving_polygons: the batched worlds do not move polygons; run this scenario "
            "with fuzzynav.sim.Simulator (run())"
        )
    return None


class BatchSimulator:
    """W independent worlds stepped together: one observation and one command array over
    the robots of all worlds.

    Parameters
    ----------
    scenarios : the W worlds (they may differ in robots, obstacles, walls, time limits)
    config : parameters shared by every world; default :class:`~fuzzynav.config.Config` ()
    log_every : log level of every world, as for :func:`fuzzynav.simulate.run`

    Attributes
    ----------
    robot_offsets : (W + 1,) int; world ``w``'s robots are rows
        ``robot_offsets[w]:robot_offsets[w + 1]`` of every per-robot array
    obstacle_offsets : (W + 1,) int; likewise for the moving obstacles
    n_ticks : (W,) int; each world's tick budget (``time_limit / dt``)

    Raises
    ------
    ValueError
        ``log_every < 0``, a world too large for memory (the message names it and
        starts with ``scenarios[w]: time_limit:``), or a world with pedestrians
        (``scenarios[w]: pedestrians:``; :class:`~fuzzynav.sim.Simulator` runs those).

    Notes
    -----
    The log of every world is allocated up front for the longest world (``rows x all
    robots``), so W long worlds logged every tick take W times the memory of one
    (:func:`fuzzynav.sim.log.run_size_problem` is applied to the batch as a whole
    too); ``log_every = 0`` keeps two rows per world.
    """

    def __init__(
        self,
        scenarios: Sequence[Scenario],
        config: Config | None = None,
        *,
        log_every: int = 1,
    ) -> None:
        cfg = config if config is not None else Config()
        if log_every < 0:
            raise ValueError(f"log_every must be >= 0 (0 = outcomes only), got {log_every}")
        self.scenarios = tuple(scenarios)
        self.config = cfg
        self.dt = cfg.dt
        self.log_every = log_every
        for w, sc in enumerate(self.scenarios):
            reason = unbatchable_reason(sc, cfg)
            if reason is not None:
                raise ValueError(
                    reason if reason.startswith("config") else f"scenarios[{w}]: {reason}"
                )
            problem = run_size_problem(sc, cfg, log_every)
            if problem is not None:
                raise ValueError(f"scenarios[{w}]: time_limit: {problem}")
        self.layouts = [Layout.from_scenario(sc, cfg.robot.v_max) for sc in self.scenarios]
        lays = self.layouts
        self.n_worlds = len(lays)
        self.n_ticks = np.array(
            [int(np.floor(sc.time_limit / cfg.dt + 1e-9)) for sc in self.scenarios], dtype=np.int64
        )
        self.robot_offsets = _offsets([la.n_robots for la in lays])
        self.obstacle_offsets = _offsets([la.moving_radii.shape[0] for la in lays])
        self._s_off = _offsets([la.static_radii.shape[0] for la in lays])
        self._w_off = _offsets([la.walls_a.shape[0] for la in lays])
        self._d_off = _offsets(
            [la.n_robots + la.static_radii.shape[0] + la.moving_radii.shape[0] for la in lays]
        )
        self._radius = _cat([la.robot_radius for la in lays], ())
        self._target = _cat([la.target for la in lays], (2,))
        self._static_c = _cat([la.static_centers for la in lays], (2,))
        self._static_r = _cat([la.static_radii for la in lays], ())
        self._moving_r = _cat([la.moving_radii for la in lays], ())
        self._walls_a = _cat([la.walls_a for la in lays], (2,))
        self._walls_b = _cat([la.walls_b for la in lays], (2,))
        n, m = self.n_robots, int(self.obstacle_offsets[-1])
        self._world_of_robot = np.repeat(
            np.arange(self.n_worlds), np.diff(self.robot_offsets)
        ).astype(np.int64)
        self._world_of_obstacle = np.repeat(
            np.arange(self.n_worlds), np.diff(self.obstacle_offsets)
        ).astype(np.int64)
        self._max_ticks = int(self.n_ticks.max()) if self.n_worlds else 0
        rows = log_rows(self._max_ticks, log_every)
        per_row = 8 * (n * (3 + 3 + 2 + 2 + N_SENSORS + 6) + 2 * m) + 2 * n
        size = rows * per_row + (self._max_ticks + 1) * m * 16
        if size > MAX_LOG_BYTES:
            raise ValueError(
                f"time_limit: the logs of the {self.n_worlds} worlds would take "
                f"{size / 1024**3:.1f} GiB, more than {MAX_LOG_BYTES / 1024**3:.0f}; run "
                "fewer worlds at once, or log every k-th tick (log_every)"
            )
        # moving obstacles depend on time only: every world's positions at every tick,
        # computed as a Simulator does for that world; past a world's end, its last one
        self._moving_at = np.zeros((self._max_ticks + 1, m, 2))
        for w, la in enumerate(lays):
            m0, m1 = self.obstacle_offsets[w], self.obstacle_offsets[w + 1]
            if m1 == m0:
                continue
            k_w = int(self.n_ticks[w])
            times = np.array([round(j * cfg.dt, 9) for j in range(k_w + 1)])
            at = la.motion.positions_at(times)
            self._moving_at[: k_w + 1, m0:m1] = at
            self._moving_at[k_w + 1 :, m0:m1] = at[-1]
        self._seeds: list[int] | None = None

    # -- the batch's state -----------------------------------------------------------

    @property
    def n_robots(self) -> int:
        """Robots of all worlds together."""
        return int(self.robot_offsets[-1])

    @property
    def seeds(self) -> list[int]:
        """The seed of each world's current run (after :meth:`reset`)."""
        self._require_reset()
        assert self._seeds is not None
        return list(self._seeds)

    @property
    def tick(self) -> int:
        """Ticks stepped since :meth:`reset` (the clock of the worlds still running)."""
        self._require_reset()
        return self._tick

    @property
    def ticks(self) -> IntArray:
        """(W,) each world's own clock: its final tick once it is done [ticks]."""
        self._require_reset()
        return np.where(self._final_tick >= 0, self._final_tick, self._tick)

    @property
    def done(self) -> BoolArray:
        """(W,) bool: the worlds whose run is over (a copy)."""
        self._require_reset()
        return ~self._running

    @property
    def all_done(self) -> bool:
        """Every world's run is over."""
        self._require_reset()
        return not self._running.any()

    @property
    def active(self) -> BoolArray:
        """(N,) robots still on their way in a world still running (a copy)."""
        self._require_reset()
        return self._live.copy()

    @property
    def events(self) -> list[tuple[Event, ...]]:
        """Each world's arrivals and collisions so far, in order."""
        self._require_reset()
        return [tuple(e) for e in self._events]

    # -- stepping ---------------------------------------------------------------------

    def reset(self, seeds: Sequence[int] | None = None) -> Observation:
        """Start every world over at tick 0; returns the first observation of all robots.

        ``seeds`` (W,) seeds each world's random streams; default each scenario's seed.
        """
        cfg, rob = self.config, self.config.robot
        if seeds is None:
            seeds = [sc.seed for sc in self.scenarios]
        seeds = [int(s) for s in seeds]
        if len(seeds) != self.n_worlds:
            raise ValueError(
                f"seeds must give one seed per world ({self.n_worlds}), got {len(seeds)}"
            )
        self._seeds = seeds
        n, m, n_w = self.n_robots, int(self.obstacle_offsets[-1]), self.n_worlds
        self._noisy = cfg.sensors.noise > 0 or cfg.sensors.dropout > 0
        self._sensor_rngs: list[np.random.Generator] = []
        self._encoder_rngs: list[np.random.Generator] = []
        if self._noisy or rob.encoder_noise > 0:
            for w, seed in enumerate(seeds):
                s, e = noise_streams(seed, self.layouts[w].n_robots)
                self._sensor_rngs += s
                self._encoder_rngs += e
        fix = cfg.sensors.position_fix
        self._fix_every = fix.every(cfg.dt) if fix.enabled else 0
        self._fix_rngs: list[np.random.Generator] = []
        if fix.enabled:
            for w, seed in enumerate(seeds):
                self._fix_rngs += fix_streams(seed, self.layouts[w].n_robots)

        starts = [
            np.array([[*r.start, r.initial_heading_rad] for r in sc.robots], dtype=float)
            for sc in self.scenarios
        ]
        self._pose = _cat(starts, (3,))
        self._odom = self._pose.copy()
        self._wheels = np.zeros((n, 2))
        self._arrived = np.zeros(n, dtype=bool)
        self._collided = np.zeros(n, dtype=bool)
        self._tick = 0
        self._time = 0.0
        self._moving = self._moving_at[0]
        self._running = np.ones(n_w, dtype=bool)
        self._final_tick = np.full(n_w, -1, dtype=np.int64)
        self._rows_used = np.zeros(n_w, dtype=np.int64)
        self._events: list[list[Event]] = [[] for _ in range(n_w)]
        self._centers = np.zeros((n, 2))
        self._disk_c = np.zeros((int(self._d_off[-1]), 2))
        self._disk_r = np.zeros(int(self._d_off[-1]))
        self._clear = np.zeros(n)
        self._nearest = np.zeros(n, dtype=np.int64)
        self._dist = np.zeros(n)
        self._pending = np.zeros(n_w, dtype=bool)
        self._readings = np.zeros((n, N_SENSORS))
        self._cb, self._sb = beam_cos_sin(cfg.sensors)
        # the log of all worlds: row j of world w is its j-th logged tick, which is the
        # same tick for every world (see _row); each world writes only its own robots
        rows = log_rows(self._max_ticks, self.log_every)
        self._log = new_log_arrays(rows, n, m)
        self._extras: dict[str, np.ndarray] = {}
        self._extra_from: dict[str, int] = {}  # the tick an extra first appeared
        self._snapshots: list[dict[str, tuple[list[float], list[np.ndarray]]]] = [
            {} for _ in range(n_w)
        ]
        self._check()
        self._sense()
        return self._obs

    def observe(self) -> Observation:
        """The observation of all robots at the current tick (what :meth:`reset` or the
        last :meth:`step` returned); the robots of finished worlds are inactive."""
        self._require_reset()
        return self._obs

    def step(self, commands: Decision | ArrayLike) -> Observation:
        """Apply one tick of commands to every running world and advance it by ``dt``.

        Parameters
        ----------
        commands : (N, 2) wheel commands [fractions of v_max, in [-1, 1]] for all robots
            of all worlds (those of ended robots and finished worlds are ignored), or a
            controller's :class:`~fuzzynav.controllers.base.Decision` over them, as for
            :meth:`fuzzynav.sim.Simulator.step`

        Returns
        -------
        Observation
            The observation of all robots at the new tick.

        Raises
        ------
        RuntimeError
            Every world is done, or :meth:`reset` was never called.
        ValueError
            ``commands`` is not (N, 2) finite numbers.
        """
        self._require_reset()
        if not self._running.any():
            raise RuntimeError("every world is done; call reset() to start again")
        decision = commands if isinstance(commands, Decision) else self._plain_decision(commands)
        cfg, rob = self.config, self.config.robot
        live = self._live
        k = self._tick
        err = np.zeros((0, 2))
        if rob.encoder_noise > 0:
            u = np.full((self.n_robots, 2), 0.5)
            for i in np.flatnonzero(self._running[self._world_of_robot]):
                u[i] = self._encoder_rngs[i].random(2)
            err = fm.box_muller(u)
        self._pose, self._odom, wheels, command = advance(
            self._pose,
            self._odom,
            self._wheels,
            np.ascontiguousarray(decision.command, dtype=np.float64),
            live,
            err,
            rob.v_max,
            rob.accel_max,
            rob.wheel_base,
            rob.encoder_noise,
            cfg.dt,
        )
        self._wheels = wheels
        stepped_kept = self._keep & self._running  # worlds final at tick k are not stepped
        if stepped_kept.any():
            self._decided(decision, wheels, command, stepped_kept[self._world_of_robot])
        if decision.snapshot and self.log_every > 0:
            self._log_snapshot(k, decision.snapshot)

        k += 1
        self._tick = k
        self._time = round(k * cfg.dt, 9)
        self._moving = self._moving_at[min(k, self._max_ticks)]
        self._check()
        self._sense()
        return self._obs

    def trajectories(
        self, *, controller: str = "external", controller_seconds: float = float("nan")
    ) -> list[Trajectory]:
        """Each world's log as a :class:`~fuzzynav.trajectory.Trajectory` (arrays copied).

        A world that is done ends at its final tick; one still running ends at the
        current tick, as :meth:`fuzzynav.sim.Simulator.trajectory` does.

        Parameters
        ----------
        controller : the name recorded as every run's controller
        controller_seconds : time spent deciding for the whole batch [s]; each world
            gets the share of its robots
        """
        self._require_reset()
        return [self._trajectory(w, controller, controller_seconds) for w in range(self.n_worlds)]

    # -- internals ----------------------------------------------------------------------

    def _require_reset(self) -> None:
        if self._seeds is None:
            raise RuntimeError("call reset() before using the simulator")

    def _row(self, k: int) -> int:
        """The log row of tick ``k`` (of every world that logs tick ``k``)."""
        every = self.log_every
        if every == 0:
            return 0 if k == 0 else 1
        return k // every + (1 if k % every else 0)

    def _check(self) -> None:
        """Collisions and arrivals of every running world (as sim.events.detect_events)."""
        cfg = self.config
        active = ~(self._arrived | self._collided)
        self._pending[:] = False
        _check_worlds(
            self._pose,
            cfg.robot.axle_offset,
            self._radius,
            self.robot_offsets,
            self._static_c,
            self._static_r,
            self._s_off,
            np.ascontiguousarray(self._moving),
            self._moving_r,
            self.obstacle_offsets,
            self._walls_a,
            self._walls_b,
            self._w_off,
            self._target,
            self._collided,
            active,
            cfg.navigator.goal_tolerance,
            self._running,
            self._d_off,
            self._centers,
            self._disk_c,
            self._disk_r,
            self._clear,
            self._nearest,
            self._dist,
            self._pending,
        )
        tol = cfg.navigator.goal_tolerance
        for w in np.flatnonzero(self._pending):
            r0, r1 = int(self.robot_offsets[w]), int(self.robot_offsets[w + 1])
            layout, sc, events = self.layouts[w], self.scenarios[w], self._events[w]
            gap, coll = self._clear[r0:r1], self._collided[r0:r1]
            names = layout.body_names + layout.wall_names
            kinds = layout.body_kinds + layout.wall_kinds
            for i in np.flatnonzero((gap < 0) & ~coll):
                j = int(self._nearest[r0 + i])
                events.append(Event(self._time, sc.robots[i].name, "collision", names[j], kinds[j]))
                coll[i] = True
            act = ~(self._arrived[r0:r1] | coll)
            for i in np.flatnonzero((self._dist[r0:r1] <= tol) & act):
                events.append(Event(self._time, sc.robots[i].name, "arrived"))
                self._arrived[r0 + i] = True

    def _sense(self) -> None:
        """Sense the current tick in every running world, log it, build the observation."""
        cfg = self.config
        k = self._tick
        running = self._running
        _read_worlds(
            self._centers,
            np.ascontiguousarray(self._pose[:, 2]),
            SENSOR_BEARINGS_RAD,
            self._radius,
            self.robot_offsets,
            self._cb,
            self._sb,
            float(cfg.sensors.range),
            RANGE_MARGIN,
            self._disk_c,
            self._disk_r,
            self._d_off,
            self._walls_a,
            self._walls_b,
            self._w_off,
            running,
            self._readings,
        )
        robot_running = running[self._world_of_robot]
        if self._noisy:
            self._add_noise(robot_running)
        active = ~(self._arrived | self._collided)
        n_per = np.diff(self.robot_offsets)
        n_active = np.bincount(self._world_of_robot, weights=active, minlength=self.n_worlds)
        final = running & ((k == self.n_ticks) | ((n_active < n_per) & (n_active == 0)))
        every = self.log_every
        regular = (every > 0 and k % every == 0) or (every == 0 and k == 0)
        keep = running & (final | regular)
        self._keep = keep
        self._active = active
        row = self._row(k)
        if keep.any():
            log = self._log
            self._rows_used[keep] = row + 1
            rmask = keep[self._world_of_robot]
            mmask = keep[self._world_of_obstacle]
            every_robot = bool(rmask.all())
            for key, value in (
                ("pose", self._pose),
                ("odom", self._odom),
                ("readings", self._readings),
                ("clearance", self._clear),
            ):
                if every_robot:
                    log[key][row] = value
                else:
                    log[key][row, rmask] = value[rmask]
            log["obstacles"][row, mmask] = self._moving[mmask]
            if final.any():
                fmask = final[self._world_of_robot]
                code = np.where(self._collided, COLLIDED, ARRIVED) * ~active
                log["branch"][row, fmask] = code[fmask]
                to_go = self._target - self._odom[:, :2]
                d = fm.np_hypot(to_go[:, 0], to_go[:, 1]) / self._radius
                log["D"][row, fmask] = d[fmask]
        self._final_tick[final] = k
        self._running = running & ~final
        live = active & self._running[self._world_of_robot]
        self._live = live
        fix = None
        if self._fix_every:
            fix = np.full((self.n_robots, 2), np.nan)
            if k % self._fix_every == 0:
                noise = cfg.sensors.position_fix.noise
                idx = np.flatnonzero(self._running[self._world_of_robot])
                if idx.size:
                    u = np.array([self._fix_rngs[i].random(2) for i in idx]).reshape(-1, 2)
                    fix[idx] = self._pose[idx, :2] + noise * fm.box_muller(u)
        self._obs = Observation(
            readings=self._readings.copy(),
            odom=self._odom,
            target=self._target,
            radius=self._radius,
            active=live,
            fix=fix,
        )

    def _add_noise(self, robot_running: BoolArray) -> None:
        """Sensor noise and dropout on the readings of the running worlds, drawn from
        each robot's own stream in the order of :func:`fuzzynav.sensors.read_sensors`."""
        params = self.config.sensors
        rho = float(params.range)
        noisy, dropping = params.noise > 0.0, params.dropout > 0.0
        idx = np.flatnonzero(robot_running)
        readings = self._readings[idx]
        echo = readings < rho
        z = np.zeros((idx.size, N_SENSORS))
        u = np.ones((idx.size, N_SENSORS))
        for j, i in enumerate(idx):
            rng = self._sensor_rngs[i]
            if noisy:
                z[j] = rng.random(N_SENSORS)
            if dropping:
                u[j] = rng.random(N_SENSORS)
        if noisy:
            z = fm.box_muller(z)
            readings = np.where(echo, np.clip(readings + params.noise * z, 0.0, rho), readings)
            echo &= readings < rho
        if dropping:
            echo &= u >= params.dropout
        self._readings[idx] = np.where(echo, readings, rho)

    def _decided(
        self, decision: Decision, wheels: FloatArray, command: FloatArray, rmask: BoolArray
    ) -> None:
        """Write the decision part of the current row for the robots ``rmask`` (N,) of the
        worlds stepped that log this tick."""
        k = self._tick
        row = self._row(k)
        active = self._active
        ended = np.where(self._collided, COLLIDED, ARRIVED)
        values = {
            "wheels": wheels,
            "command": command,
            "R": decision.R,
            "Phi": decision.Phi,
            "phi": decision.phi,
            "Psi": decision.Psi,
            "D": decision.D,
            "branch": np.where(active, decision.branch, ended),
            "special": np.where(active, decision.special, 0),
        }
        log = self._log
        every_robot = bool(rmask.all())
        for key, value in values.items():
            if every_robot:
                log[key][row] = value
            else:
                log[key][row, rmask] = np.asarray(value)[rmask]
        if decision.extra:
            self._log_extra(row, k, rmask, decision.extra)

    def _log_extra(self, row: int, k: int, rmask: BoolArray, extra: Any) -> None:
        n = self.n_robots
        rows = self._log["R"].shape[0]
        for name, value in extra.items():
            a = np.asarray(value)
            if a.ndim == 0 or a.shape[0] != n:
                raise ValueError(
                    f"Decision.extra[{name!r}] has shape {a.shape} at tick {k}; its leading "
                    f"dimension must be the number of robots, {n}"
                )
            log = self._extras.get(name)
            if log is None:
                fill = np.nan if a.dtype.kind in "fc" else 0
                log = self._extras[name] = np.full((rows, *a.shape), fill, dtype=a.dtype)
                self._extra_from[name] = k
            elif log.shape[1:] != a.shape:
                raise ValueError(
                    f"Decision.extra[{name!r}] has shape {a.shape} at tick {k}, "
                    f"{log.shape[1:]} before; an extra keeps its shape over the run"
                )
            log[row, rmask] = a[rmask]

    def _log_snapshot(self, k: int, snapshot: Any) -> None:
        """Keep each stepped world's share of the snapshot, at the time of tick ``k``."""
        for w in np.flatnonzero(self._running):  # the worlds stepped at tick k
            r0, r1 = int(self.robot_offsets[w]), int(self.robot_offsets[w + 1])
            series = self._snapshots[w]
            for name, value in snapshot.items():
                a = np.asarray(value)[r0:r1]
                t, values = series.setdefault(name, ([], []))
                values.append(np.array(a, dtype=values[0].dtype if values else a.dtype))
                t.append(k * self.dt)

    def _trajectory(self, w: int, controller: str, seconds: float) -> Trajectory:
        r0, r1 = int(self.robot_offsets[w]), int(self.robot_offsets[w + 1])
        m0, m1 = int(self.obstacle_offsets[w]), int(self.obstacle_offsets[w + 1])
        sc = self.scenarios[w]
        end = int(self._final_tick[w])
        used = int(self._rows_used[w])
        if end >= 0:
            arrays = {key: val[:used, r0:r1].copy() for key, val in self._log.items()}
            arrays["obstacles"] = self._log["obstacles"][:used, m0:m1].copy()
            ticks = self._logged_ticks(end)
            stepped = end
        else:  # still running: close a copy of its log at the current tick
            k = self._tick
            stepped = k
            kept = bool(self._keep[w])
            n_rows = used if kept else used + 1
            arrays = {}
            for key, val in self._log.items():
                lo, hi = (m0, m1) if key == "obstacles" else (r0, r1)
                a = val[:n_rows, lo:hi].copy()
                if not kept:
                    a[-1] = _FILL[key]
                arrays[key] = a
            last = n_rows - 1
            arrays["pose"][last] = self._pose[r0:r1]
            arrays["odom"][last] = self._odom[r0:r1]
            arrays["readings"][last] = self._readings[r0:r1]
            arrays["clearance"][last] = self._clear[r0:r1]
            arrays["obstacles"][last] = self._moving[m0:m1]
            act = self._active[r0:r1]
            arrays["branch"][last] = np.where(self._collided[r0:r1], COLLIDED, ARRIVED) * ~act
            to_go = self._target[r0:r1] - self._odom[r0:r1, :2]
            arrays["D"][last] = fm.np_hypot(to_go[:, 0], to_go[:, 1]) / self._radius[r0:r1]
            ticks = self._logged_ticks(k)
            used = n_rows
        clearance = arrays.pop("clearance")
        extras = {
            name: log[:used, r0:r1].copy()
            for name, log in self._extras.items()
            if self._extra_from[name] < stepped
        }
        snapshots = {
            name: SnapshotSeries(np.asarray(t, dtype=float), np.stack(values))
            for name, (t, values) in self._snapshots[w].items()
        }
        share = seconds * (r1 - r0) / self.n_robots if self.n_robots else seconds
        return Trajectory(
            scenario=sc,
            config=self.config,
            seed=self.seeds[w],
            robot_names=tuple(r.name for r in sc.robots),
            obstacle_names=tuple(o.name for o in sc.moving_obstacles),
            t=np.asarray(ticks) * self.dt,
            clearance=clearance,
            events=tuple(self._events[w]),
            controller=controller,
            controller_seconds=share,
            extras=extras,
            snapshots=snapshots,
            pedestrian_names=(),  # a batch has no pedestrians (refused in __init__)
            **arrays,
        )

    def _logged_ticks(self, end: int) -> list[int]:
        """The ticks a run ending at tick ``end`` logs (RunLog.keeps)."""
        every = self.log_every
        if every == 0:
            return [0] if end == 0 else [0, end]
        ticks = list(range(0, end + 1, every))
        if ticks[-1] != end:
            ticks.append(end)
        return ticks

    def _plain_decision(self, commands: ArrayLike) -> Decision:
        return plain_decision(commands, self._odom, self._target, self._radius)


#: The value each log array holds before a row is written (new_log_arrays' fills).
_FILL = {key: a.flat[0] for key, a in new_log_arrays(1, 1, 1).items()}


def run_batch(
    scenarios: Sequence[Scenario],
    config: Config | None = None,
    *,
    seeds: Sequence[int] | None = None,
    controller: str = "fuzzy",
    log_every: int = 1,
) -> list[Trajectory]:
    """Run every scenario to its end, all as one :class:`BatchSimulator` stepped by one
    controller instance over all their robots.

    Parameters
    ----------
    scenarios : the W worlds
    config : parameters shared by all; default :class:`~fuzzynav.config.Config` ()
    seeds : (W,) one seed per world; default each scenario's seed
    controller : the name of a registered *batchable* controller
        (:func:`fuzzynav.controllers.base.batchable_names`)
    log_every : log level, as for :func:`fuzzynav.simulate.run`

    Returns
    -------
    list of Trajectory
        One per world; world ``w``'s equals ``fuzzynav.simulate.run(scenarios[w], config,
        seed=seeds[w], controller=controller, log_every=log_every)``.

    Raises
    ------
    ValueError
        The controller is unknown or not batchable (its decisions for a robot depend
        on other robots, e.g. ORCA's shared simulator, or it needs the ground truth):
        run such worlds one by one with :func:`fuzzynav.simulate.run`.
    """
    cfg = config if config is not None else Config()
    if not isinstance(controller, str):
        raise TypeError(
            f"controller must be the name of a registered controller, got {controller!r}"
        )
    if not is_batchable(controller):
        from fuzzynav.controllers.base import batchable_names, controller_names

        if controller not in controller_names():
            raise ValueError(f"unknown controller {controller!r}; known: {controller_names()}")
        raise ValueError(
            f"controller {controller!r} cannot be batched: its decision for one robot "
            "depends on the other robots of the observation (or on the ground truth), "
            "so worlds stepped together would interact; batchable controllers: "
            f"{batchable_names()}; run the worlds one by one with fuzzynav.simulate.run"
        )
    ctrl: Controller = make_controller(controller, cfg)
    sim = BatchSimulator(scenarios, cfg, log_every=log_every)
    obs = sim.reset(seeds)
    ctrl.reset(sim.n_robots)
    seconds = 0.0
    clock = _time.perf_counter
    while not sim.all_done:
        t0 = clock()
        decision = ctrl.step(obs)
        seconds += clock() - t0
        obs = sim.step(decision)
    return sim.trajectories(controller=controller, controller_seconds=seconds)
