"""The tick loop: sense, decide, move, check. No plotting, no file I/O.

Each tick of ``dt`` (SPEC §7), for all robots at once:

1. every robot reads its 16 sensors (true geometry, optional noise/dropout);
2. the controller turns readings + odometry + target into wheel commands;
3. the wheel limits (speed, acceleration) give the applied wheel speeds;
4. the true pose moves along the exact arc; odometry integrates the encoders;
5. moving obstacles move; collisions and arrivals are checked on the new state.

Randomness: a run builds ``numpy.random.SeedSequence(seed)`` and spawns one child
per robot, which spawns one stream for its sensors and one for its encoders, so
adding a robot does not shift the other robots' streams.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable

import numpy as np

from fuzzynav.config import Config
from fuzzynav.controllers.base import Controller, Observation, Truth, make_controller
from fuzzynav.kinematics import arc_step, body_center, body_velocity, limit_wheels
from fuzzynav.scenario import Scenario
from fuzzynav.sensors import N_SENSORS, read_sensors
from fuzzynav.trajectory import ARRIVED, COLLIDED, Event, Trajectory
from fuzzynav.world import Layout, WorldState, clearances

#: Called as ``progress(sim_time, time_limit)`` after every tick.
ProgressCallback = Callable[[float, float], None]


def _streams(seed: int, n: int) -> tuple[list[np.random.Generator], list[np.random.Generator]]:
    children = np.random.SeedSequence(seed).spawn(n)
    pairs = [c.spawn(2) for c in children]
    sensors = [np.random.default_rng(p[0]) for p in pairs]
    encoders = [np.random.default_rng(p[1]) for p in pairs]
    return sensors, encoders


def run(
    scenario: Scenario,
    config: Config | None = None,
    *,
    seed: int | None = None,
    controller: Controller | str = "fuzzy",
    progress: ProgressCallback | None = None,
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
    sensor_rngs, encoder_rngs = _streams(seed, n)
    noisy_sensors = cfg.sensors.noise > 0 or cfg.sensors.dropout > 0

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
    rows = n_ticks + 1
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
    events: list[Event] = []
    centers, disk_c, disk_r, clear = _check(state, layout, scenario, cfg, events)
    needs_truth = bool(getattr(ctrl, "needs_truth", False))
    prev_centers, prev_moving = centers, state.moving
    controller_seconds = 0.0

    k = 0
    while True:
        readings, _ = read_sensors(
            centers,
            state.pose[:, 2],
            layout.robot_radius,
            disk_c,
            disk_r,
            np.arange(n),
            layout.walls_a,
            layout.walls_b,
            cfg.sensors,
            rngs=sensor_rngs if noisy_sensors else None,
        )
        active = state.active
        log["pose"][k] = state.pose
        log["odom"][k] = state.odom
        log["readings"][k] = readings
        log["obstacles"][k] = state.moving
        log["clearance"][k] = clear
        if k == n_ticks or not active.any():
            log["branch"][k] = np.where(state.collided, COLLIDED, ARRIVED) * ~active
            log["D"][k] = np.hypot(*(layout.target - state.odom[:, :2]).T) / layout.robot_radius
            break

        truth = None
        if needs_truth:
            truth = _truth(layout, centers, prev_centers, state.moving, prev_moving, dt)
        t0 = _time.perf_counter()
        decision = ctrl.step(
            Observation(
                readings=readings,
                odom=state.odom,
                target=layout.target,
                radius=layout.robot_radius,
                active=active,
                truth=truth,
            )
        )
        controller_seconds += _time.perf_counter() - t0
        command = np.where(active[:, None], decision.command, 0.0)
        wheels = limit_wheels(state.wheels, command * rob.v_max, rob.v_max, rob.accel_max, dt)
        wheels[~active] = 0.0
        v, omega = body_velocity(wheels, rob.wheel_base)
        state.pose = arc_step(state.pose, v, omega, dt)
        measured = wheels
        if rob.encoder_noise > 0:
            err = np.array([g.standard_normal(2) for g in encoder_rngs])
            measured = wheels * (1.0 + rob.encoder_noise * err)
        vm, om = body_velocity(measured, rob.wheel_base)
        state.odom = arc_step(state.odom, vm, om, dt)
        state.wheels = wheels

        branch = np.where(active, decision.branch, np.where(state.collided, COLLIDED, ARRIVED))
        log["wheels"][k] = wheels
        log["command"][k] = command
        log["R"][k] = decision.R
        log["Phi"][k] = decision.Phi
        log["phi"][k] = decision.phi
        log["Psi"][k] = decision.Psi
        log["D"][k] = decision.D
        log["branch"][k] = branch
        log["special"][k] = np.where(active, decision.special, 0)

        k += 1
        prev_centers, prev_moving = centers, state.moving
        state.time = round(k * dt, 9)
        state.moving = layout.motion.positions(state.time)
        centers, disk_c, disk_r, clear = _check(state, layout, scenario, cfg, events)
        if progress is not None:
            progress(state.time, scenario.time_limit)

    rows_used = k + 1
    arrays = {key: val[:rows_used].copy() for key, val in log.items()}
    clearance = arrays.pop("clearance")
    return Trajectory(
        scenario=scenario,
        config=cfg,
        seed=seed,
        robot_names=tuple(r.name for r in scenario.robots),
        obstacle_names=tuple(o.name for o in scenario.moving_obstacles),
        t=np.arange(rows_used) * dt,
        clearance=clearance,
        events=tuple(events),
        controller_seconds=controller_seconds,
        **arrays,
    )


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
    centers = body_center(state.pose, cfg.robot.axle_offset)
    disk_c, disk_r = layout.disks(centers, state.moving)
    gap, nearest = clearances(centers, layout, disk_c, disk_r)
    names = layout.body_names + layout.wall_names
    kinds = layout.body_kinds + ("wall",) * len(layout.wall_names)
    for i in np.flatnonzero((gap < 0) & ~state.collided):
        j = int(nearest[i])
        events.append(Event(state.time, scenario.robots[i].name, "collision", names[j], kinds[j]))
        state.collided[i] = True
    dist = np.hypot(*(layout.target - centers).T)
    for i in np.flatnonzero((dist <= cfg.navigator.goal_tolerance) & state.active):
        events.append(Event(state.time, scenario.robots[i].name, "arrived"))
        state.arrived[i] = True
    return centers, disk_c, disk_r, gap
