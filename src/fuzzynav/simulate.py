"""The tick loop: sense, decide, move, check. No plotting, no file I/O.

Each tick of ``dt`` (SPEC §7), for all robots at once:

1. every robot reads its 16 sensors (true geometry, optional noise/dropout);
2. the controller turns readings + odometry + target into wheel commands;
3. the wheel limits (speed, acceleration) give the applied wheel speeds;
4. the true pose moves along the exact arc; odometry integrates the encoders;
5. moving obstacles move; collisions and arrivals are checked on the new state.

Randomness: a run builds ``numpy.random.SeedSequence(seed)`` and spawns one child
per robot, which spawns one stream for its sensors and one for its encoders, so
adding a robot does not shift the other robots' streams. The optional position fix
(``config.sensors.position_fix``) draws from a third stream of each robot's child
(:func:`_fix_streams`), which leaves the first two as they were.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzynav import fpmath as fm
from fuzzynav.config import Config
from fuzzynav.controllers.base import Controller, Observation, Truth, make_controller
from fuzzynav.geometry import _half_angle_cos_sin
from fuzzynav.kinematics import advance
from fuzzynav.scenario import Scenario
from fuzzynav.sensors import _RANGE_MARGIN, N_SENSORS, SENSOR_BEARINGS_RAD, read_sensors
from fuzzynav.spatial import check_bodies, noiseless_readings
from fuzzynav.trajectory import ARRIVED, COLLIDED, Event, SnapshotSeries, Trajectory
from fuzzynav.world import Layout, WorldState

FloatArray = NDArray[np.float64]

_NO_ERROR = np.zeros((0, 2))

#: Called as ``progress(sim_time, time_limit)`` after every tick.
ProgressCallback = Callable[[float, float], None]


def _streams(seed: int, n: int) -> tuple[list[np.random.Generator], list[np.random.Generator]]:
    children = np.random.SeedSequence(seed).spawn(n)
    pairs = [c.spawn(2) for c in children]
    sensors = [np.random.default_rng(p[0]) for p in pairs]
    encoders = [np.random.default_rng(p[1]) for p in pairs]
    return sensors, encoders


def _fix_streams(seed: int, n: int) -> list[np.random.Generator]:
    """One stream per robot for the position fix's noise.

    Robot i's stream is the third child of its ``SeedSequence`` (spawn key ``(i, 2)``),
    after the sensor and encoder streams of :func:`_streams` (keys ``(i, 0)``, ``(i, 1)``);
    building it does not change those.
    """
    return [np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i, 2))) for i in range(n)]


def position_fix(pose: FloatArray, rngs: list[np.random.Generator], noise: float) -> FloatArray:
    """One fix of every robot: the true axle centre plus Gaussian noise.

    Parameters
    ----------
    pose : (N, 3) true poses of P_W [x, y units; theta rad, world frame]
    rngs : N generators (:func:`_fix_streams`); each draws two uniforms per call
    noise : std of the error on each axis [units]

    Returns
    -------
    (N, 2) measured positions of P_W [units, world frame]
    """
    u = np.array([g.random(2) for g in rngs]).reshape(len(rngs), 2)
    return pose[:, :2] + noise * fm.box_muller(u)


#: Most ticks one run may have, and most bytes its log may take: beyond, a run would not
#: fit a machine's memory (the log is allocated up front) or finish in reasonable time.
MAX_TICKS = 10_000_000
MAX_LOG_BYTES = 4 * 1024**3


def run_size_problem(scenario: Scenario, config: Config, log_every: int = 1) -> str | None:
    """Why a run of ``scenario`` would be too large (ticks or log memory), or None.

    The reason names ``time_limit`` and what to change; :func:`run` raises it as a
    ``ValueError``, the CLI as a one-line error naming the scenario file.
    """
    dt = config.dt
    n_ticks = int(np.floor(scenario.time_limit / dt + 1e-9))
    if n_ticks > MAX_TICKS:
        return (
            f"{scenario.time_limit:g} s at dt {dt:g} s is {n_ticks} ticks, more than "
            f"{MAX_TICKS}; use a shorter time_limit or a larger dt"
        )
    n = len(scenario.robots)
    m = len(scenario.moving_obstacles)
    rows = (n_ticks // log_every + 2) if log_every > 0 else 2
    per_row = 8 * (n * (3 + 3 + 2 + 2 + N_SENSORS + 6) + 2 * m) + 2 * n
    size = rows * per_row + (n_ticks + 1) * m * 16  # the log, and the obstacles' path
    if size > MAX_LOG_BYTES:
        return (
            f"the log of {rows} rows of {n} robots would take {size / 1024**3:.1f} GiB, more "
            f"than {MAX_LOG_BYTES / 1024**3:.0f}; use a shorter time_limit, or log every "
            "k-th tick (--log-every)"
        )
    return None


def run(
    scenario: Scenario,
    config: Config | None = None,
    *,
    seed: int | None = None,
    controller: Controller | str = "fuzzy",
    progress: ProgressCallback | None = None,
    log_every: int = 1,
) -> Trajectory:
    """Simulate ``scenario`` until every robot has arrived or collided, or the time limit.

    Parameters
    ----------
    scenario : a validated scenario
    config : parameters; default :class:`~fuzzynav.config.Config` ()
    seed : seed of all random streams; default ``scenario.seed``
    controller : a :class:`~fuzzynav.controllers.base.Controller`, or the name of a
        registered one (``"fuzzy"``: the paper's navigator)
    progress : optional callback ``(sim_time, time_limit)`` after every tick
    log_every : log level. ``1`` (default): every tick. ``k > 1``: every k-th tick
        (ticks 0, k, 2k, ...) plus the final state. ``0``: outcomes only -- the first and
        the final state. Events (arrivals, collisions) are detected every tick whatever
        the level, so outcomes and times to goal are exact; metrics computed from the
        logged rows (path length, clearance fractions) are then approximations.

    Returns
    -------
    Trajectory
        The full log; same scenario, config and seed give bit-identical arrays.
    """
    cfg = config if config is not None else Config()
    seed = scenario.seed if seed is None else seed
    ctrl = make_controller(controller, cfg) if isinstance(controller, str) else controller
    rob = cfg.robot
    dt = cfg.dt
    layout = Layout.from_scenario(scenario, rob.v_max)
    n = layout.n_robots
    noisy_sensors = cfg.sensors.noise > 0 or cfg.sensors.dropout > 0
    # the streams are only built when something draws from them (2 N generators cost
    # ~50 us per robot); their seeds do not depend on whether they are built
    sensor_rngs, encoder_rngs = (
        _streams(seed, n) if noisy_sensors or rob.encoder_noise > 0 else ([], [])
    )

    fix_params = cfg.sensors.position_fix
    fix_every = fix_params.every(dt) if fix_params.enabled else 0
    fix_rngs = _fix_streams(seed, n) if fix_params.enabled else []
    no_fix = np.full((n, 2), np.nan)

    start = np.array(
        [[*r.start, r.initial_heading_rad] for r in scenario.robots], dtype=float
    ).reshape(n, 3)
    state = WorldState(
        time=0.0,
        pose=start,
        odom=start.copy(),
        wheels=np.zeros((n, 2)),
        moving=layout.motion.positions(0.0),
        arrived=np.zeros(n, dtype=bool),
        collided=np.zeros(n, dtype=bool),
    )
    ctrl.reset(n)

    n_ticks = int(np.floor(scenario.time_limit / dt + 1e-9))
    if log_every < 0:
        raise ValueError(f"log_every must be >= 0 (0 = outcomes only), got {log_every}")
    problem = run_size_problem(scenario, cfg, log_every)
    if problem is not None:
        raise ValueError(f"time_limit: {problem}")
    # rows: every `log_every`-th tick, plus the final state (outcomes only: first + final)
    rows = (n_ticks // log_every + 2) if log_every > 0 else 2
    m = state.moving.shape[0]
    log = {
        "pose": np.zeros((rows, n, 3)),
        "odom": np.zeros((rows, n, 3)),
        "wheels": np.zeros((rows, n, 2)),
        "command": np.zeros((rows, n, 2)),
        "readings": np.zeros((rows, n, N_SENSORS)),
        "R": np.full((rows, n), np.inf),
        "Phi": np.zeros((rows, n)),
        "phi": np.full((rows, n), np.nan),
        "Psi": np.zeros((rows, n)),
        "D": np.zeros((rows, n)),
        "branch": np.zeros((rows, n), dtype=np.int8),
        "special": np.zeros((rows, n), dtype=np.int8),
        "clearance": np.zeros((rows, n)),
        "obstacles": np.zeros((rows, m, 2)),
    }
    logged: list[int] = []  # tick index of each logged row
    diag = _Diagnostics(n, rows, keep_snapshots=log_every > 0)
    # moving obstacles depend on time only: all their positions at once
    moving_at = layout.motion.positions_at(np.array([round(j * dt, 9) for j in range(n_ticks + 1)]))
    events: list[Event] = []
    centers, disk_c, disk_r, clear = _check(state, layout, scenario, cfg, events)
    needs_truth = bool(getattr(ctrl, "needs_truth", False))
    prev_centers, prev_moving = centers, state.moving
    controller_seconds = 0.0
    sense = _sensing(layout, cfg, sensor_rngs if noisy_sensors else None)

    k = 0
    while True:
        readings = sense(centers, state.pose[:, 2], disk_c, disk_r)
        active = state.active
        all_active = bool(active.all())
        final = k == n_ticks or (not all_active and not active.any())
        row = len(logged)
        keep = final or (log_every > 0 and k % log_every == 0) or (log_every == 0 and k == 0)
        if keep:
            logged.append(k)
            log["pose"][row] = state.pose
            log["odom"][row] = state.odom
            log["readings"][row] = readings
            log["obstacles"][row] = state.moving
            log["clearance"][row] = clear
        if final:
            log["branch"][row] = np.where(state.collided, COLLIDED, ARRIVED) * ~active
            to_go = layout.target - state.odom[:, :2]
            log["D"][row] = fm.np_hypot(to_go[:, 0], to_go[:, 1]) / layout.robot_radius
            break

        truth = None
        if needs_truth:
            truth = _truth(layout, centers, prev_centers, state.moving, prev_moving, dt)
        fix = None
        if fix_every:
            fix = (
                position_fix(state.pose, fix_rngs, fix_params.noise)
                if k % fix_every == 0
                else no_fix
            )
        t0 = _time.perf_counter()
        decision = ctrl.step(
            Observation(
                readings=readings,
                odom=state.odom,
                target=layout.target,
                radius=layout.robot_radius,
                active=active,
                truth=truth,
                fix=fix,
            )
        )
        controller_seconds += _time.perf_counter() - t0
        err = _NO_ERROR
        if rob.encoder_noise > 0:
            err = fm.box_muller(np.array([g.random(2) for g in encoder_rngs]))
        state.pose, state.odom, wheels, command = advance(
            state.pose,
            state.odom,
            state.wheels,
            np.ascontiguousarray(decision.command, dtype=np.float64),
            active,
            err,
            rob.v_max,
            rob.accel_max,
            rob.wheel_base,
            rob.encoder_noise,
            dt,
        )
        state.wheels = wheels

        if keep:
            if all_active:  # the common case: no masking needed
                branch, special = decision.branch, decision.special
            else:
                ended = np.where(state.collided, COLLIDED, ARRIVED)
                branch = np.where(active, decision.branch, ended)
                special = np.where(active, decision.special, 0)
            log["wheels"][row] = wheels
            log["command"][row] = command
            log["R"][row] = decision.R
            log["Phi"][row] = decision.Phi
            log["phi"][row] = decision.phi
            log["Psi"][row] = decision.Psi
            log["D"][row] = decision.D
            log["branch"][row] = branch
            log["special"][row] = special
            if decision.extra:
                diag.log_extra(row, decision.extra, k)
        if decision.snapshot:
            diag.log_snapshot(k * dt, decision.snapshot, k)  # the time of row k, exactly

        k += 1
        prev_centers, prev_moving = centers, state.moving
        state.time = round(k * dt, 9)
        state.moving = moving_at[k]
        centers, disk_c, disk_r, clear = _check(state, layout, scenario, cfg, events)
        if progress is not None:
            progress(state.time, scenario.time_limit)

    rows_used = len(logged)
    arrays = {key: val[:rows_used].copy() for key, val in log.items()}
    clearance = arrays.pop("clearance")
    return Trajectory(
        scenario=scenario,
        config=cfg,
        seed=seed,
        robot_names=tuple(r.name for r in scenario.robots),
        obstacle_names=tuple(o.name for o in scenario.moving_obstacles),
        t=np.asarray(logged) * dt,
        clearance=clearance,
        events=tuple(events),
        controller=controller if isinstance(controller, str) else type(controller).__name__,
        controller_seconds=controller_seconds,
        extras=diag.extras(rows_used),
        snapshots=diag.snapshots(),
        **arrays,
    )


class _Diagnostics:
    """The controller's ``Decision.extra`` and ``Decision.snapshot`` arrays, collected.

    An extra's log (rows, N, ...) is allocated at its first appearance with the dtype
    and shape given then, filled with NaN (zero for integer and bool dtypes) where a
    tick gives none. Every later tick must give the same shape (values are cast to the
    first dtype); a snapshot likewise keeps the shape of its first appearance.
    """

    def __init__(self, n_robots: int, rows: int, *, keep_snapshots: bool) -> None:
        self.n = n_robots
        self.rows = rows
        self.keep_snapshots = keep_snapshots
        self._extras: dict[str, np.ndarray] = {}
        self._snap_t: dict[str, list[float]] = {}
        self._snap_v: dict[str, list[np.ndarray]] = {}

    def _checked(self, what: str, name: object, value: object, tick: int) -> np.ndarray:
        if not isinstance(name, str):
            raise TypeError(f"Decision.{what} keys must be str, got {name!r} at tick {tick}")
        a = np.asarray(value)
        if a.ndim == 0 or a.shape[0] != self.n:
            raise ValueError(
                f"Decision.{what}[{name!r}] has shape {a.shape} at tick {tick}; its leading "
                f"dimension must be the number of robots, {self.n}"
            )
        return a

    def log_extra(self, row: int, extra: Mapping[str, Any], tick: int) -> None:
        for name, value in extra.items():
            a = self._checked("extra", name, value, tick)
            log = self._extras.get(name)
            if log is None:
                if self.rows * a.nbytes > MAX_LOG_BYTES:
                    raise ValueError(
                        f"Decision.extra[{name!r}] of {a.nbytes} bytes a tick would take "
                        f"{self.rows * a.nbytes / 1024**3:.1f} GiB over {self.rows} rows, more "
                        f"than {MAX_LOG_BYTES / 1024**3:.0f}; log every k-th tick "
                        "(--log-every) or give it as a snapshot"
                    )
                fill = np.nan if a.dtype.kind in "fc" else 0
                log = self._extras[name] = np.full((self.rows, *a.shape), fill, dtype=a.dtype)
            elif log.shape[1:] != a.shape:
                raise ValueError(
                    f"Decision.extra[{name!r}] has shape {a.shape} at tick {tick}, "
                    f"{log.shape[1:]} before; an extra keeps its shape over the run"
                )
            log[row] = a

    def log_snapshot(self, time: float, snapshot: Mapping[str, Any], tick: int) -> None:
        if not self.keep_snapshots:
            return
        for name, value in snapshot.items():
            a = self._checked("snapshot", name, value, tick)
            values = self._snap_v.setdefault(name, [])
            if values and values[0].shape != a.shape:
                raise ValueError(
                    f"Decision.snapshot[{name!r}] has shape {a.shape} at tick {tick}, "
                    f"{values[0].shape} before; a snapshot keeps its shape over the run"
                )
            values.append(np.array(a, dtype=values[0].dtype if values else a.dtype))
            self._snap_t.setdefault(name, []).append(time)

    def extras(self, rows_used: int) -> dict[str, np.ndarray]:
        return {name: log[:rows_used].copy() for name, log in self._extras.items()}

    def snapshots(self) -> dict[str, SnapshotSeries]:
        return {
            name: SnapshotSeries(np.asarray(self._snap_t[name], dtype=float), np.stack(values))
            for name, values in self._snap_v.items()
        }


def _sensing(
    layout: Layout, cfg: Config, rngs: list[np.random.Generator] | None
) -> Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
    """``sense(centers, headings, disk_centers, disk_radii) -> readings (N, 16)``.

    Binds what is fixed for the run (radii, walls, sensor parameters, streams) once, so
    the per-tick call does no validation; the result is that of
    :func:`fuzzynav.sensors.read_sensors` (noise and dropout included).
    """
    n = layout.n_robots
    self_index = np.arange(n)
    if rngs is not None:  # noise and dropout: the general path
        return lambda c, h, dc, dr: read_sensors(
            c,
            h,
            layout.robot_radius,
            dc,
            dr,
            self_index,
            layout.walls_a,
            layout.walls_b,
            cfg.sensors,
            rngs=rngs,
        )[0]
    rho = float(cfg.sensors.range)
    cb, sb = _half_angle_cos_sin(float(np.radians(cfg.sensors.beam_half_angle)))
    r_body = np.ascontiguousarray(layout.robot_radius)
    self_index = self_index.astype(np.int64)
    wa = np.ascontiguousarray(layout.walls_a)
    wb = np.ascontiguousarray(layout.walls_b)

    def sense(c: np.ndarray, h: np.ndarray, dc: np.ndarray, dr: np.ndarray) -> np.ndarray:
        return noiseless_readings(
            c,
            h,
            SENSOR_BEARINGS_RAD,
            r_body,
            self_index,
            cb,
            sb,
            rho,
            _RANGE_MARGIN,
            dc,
            dr,
            wa,
            wb,
        )

    return sense


def _truth(
    layout: Layout,
    centers: np.ndarray,
    prev_centers: np.ndarray,
    moving: np.ndarray,
    prev_moving: np.ndarray,
    dt: float,
) -> Truth:
    """Ground truth for oracle controllers; velocities are differences over the last tick."""
    n_static = layout.static_centers.shape[0]
    return Truth(
        centers=centers,
        velocities=(centers - prev_centers) / dt,
        obstacle_centers=np.concatenate([layout.static_centers, moving]),
        obstacle_radii=np.concatenate([layout.static_radii, layout.moving_radii]),
        obstacle_velocities=np.concatenate([np.zeros((n_static, 2)), (moving - prev_moving) / dt]),
        walls_a=layout.walls_a,
        walls_b=layout.walls_b,
    )


def _check(
    state: WorldState, layout: Layout, scenario: Scenario, cfg: Config, events: list[Event]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Record new collisions and arrivals at the current state (mutates ``state``).

    Returns the robots' body centres (N, 2), all disks (centres (B, 2), radii (B,)) and
    the clearances (N,) at this state, which the next tick senses and logs.
    """
    centers, disk_c, disk_r, gap, nearest, dist, pending = check_bodies(
        state.pose,
        cfg.robot.axle_offset,
        layout.robot_radius,
        layout.static_centers,
        layout.static_radii,
        state.moving,
        layout.moving_radii,
        layout.walls_a,
        layout.walls_b,
        layout.target,
        state.collided,
        state.active,
        cfg.navigator.goal_tolerance,
    )
    if not pending:
        return centers, disk_c, disk_r, gap
    names = layout.body_names + layout.wall_names
    kinds = layout.body_kinds + layout.wall_kinds
    for i in np.flatnonzero((gap < 0) & ~state.collided):
        j = int(nearest[i])
        events.append(Event(state.time, scenario.robots[i].name, "collision", names[j], kinds[j]))
        state.collided[i] = True
    for i in np.flatnonzero((dist <= cfg.navigator.goal_tolerance) & state.active):
        events.append(Event(state.time, scenario.robots[i].name, "arrived"))
        state.arrived[i] = True
    return centers, disk_c, disk_r, gap
