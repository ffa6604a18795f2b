"""One world, stepped from outside: ``reset(seed)``, ``observe()``, ``step(commands)``.

Each tick of ``dt`` (SPEC §7), for all robots at once:

1. **sense**: every robot reads its 16 sensors (true geometry, optional noise and
   dropout), and gets a position fix on the ticks that have one;
2. **decide**: the caller turns the :class:`~fuzzynav.controllers.base.Observation`
   into wheel commands (a controller's ``step``, a policy, a bridge);
3. **move**: the wheel limits (speed, acceleration) give the applied wheel speeds, the
   true pose moves along the exact arc, odometry integrates the encoders;
4. **world**: moving obstacles and moving polygons move (they depend on time only);
   pedestrians (:mod:`fuzzynav.crowd`) take their step of the social-force model,
   computed from the state at the start of the tick (robots, obstacles, polygons and
   pedestrians of tick k: the state the robots decided on), so both sides react to the
   same instant;
5. **events**: collisions and arrivals are checked on the new state (with
   ``config.collisions.continuous``, also over the tick's swept motion:
   :mod:`fuzzynav.sim.sweep`; pedestrians only at the new state, tick k + 1, where they
   are also sensed).

:meth:`Simulator.step` does 3-5 and then 1 of the next tick, so that after
:meth:`~Simulator.reset` and after every step the next observation is ready in
:meth:`~Simulator.observe`. The run is :attr:`~Simulator.done` when every robot has
arrived or collided (:attr:`~Simulator.terminated`) or the time limit is reached
(:attr:`~Simulator.truncated`). Stepping after that is an error.

Randomness: see :mod:`fuzzynav.sim.streams`. The streams are built only when something
draws from them; their seeds do not depend on whether they are built. The same
scenario, config, seed and commands give bit-identical logs, and
:func:`fuzzynav.simulate.run` is a loop over this class.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzynav.config import Config
from fuzzynav.controllers.base import Decision, Observation, Truth
from fuzzynav.crowd import CrowdState
from fuzzynav.kinematics import advance, body_center
from fuzzynav.polygon_motion import inside_rings
from fuzzynav.record import Event
from fuzzynav.scenario import Scenario
from fuzzynav.sensors import bind_reader
from fuzzynav.sim.events import detect_events
from fuzzynav.sim.log import RunLog, plain_decision, run_size_problem
from fuzzynav.sim.streams import encoder_errors, fix_streams, noise_streams, position_fix
from fuzzynav.sim.sweep import obstacle_speed_bound, swept_contacts
from fuzzynav.world import Layout, WorldState

if TYPE_CHECKING:
    from fuzzynav.trajectory import Trajectory

FloatArray = NDArray[np.float64]

_NO_ERROR = np.zeros((0, 2))


class Simulator:
    """A steppable world of one scenario: sensing, kinematics, moving obstacles, events
    and the log inside; the commands come from outside.

    Parameters
    ----------
    scenario : a validated scenario
    config : parameters; default :class:`~fuzzynav.config.Config` ()
    log_every : log level, as for :func:`fuzzynav.simulate.run`: ``1`` every tick, ``k > 1``
        every k-th tick plus the final state, ``0`` the first and the final state
    truth : give every observation the privileged ground truth
        (:class:`~fuzzynav.controllers.base.Truth`), for oracle controllers

    Raises
    ------
    ValueError
        ``log_every < 0``, or a run too large for memory
        (:func:`~fuzzynav.sim.log.run_size_problem`: the message starts with
        ``time_limit:``).

    Examples
    --------
    >>> from fuzzynav.io import load_scenario
    >>> from fuzzynav.controllers.base import make_controller
    >>> from fuzzynav.config import Config
    >>> sim = Simulator(load_scenario("paper-static"))
    >>> ctrl = make_controller("fuzzy", Config())
    >>> obs = sim.reset()
    >>> ctrl.reset(sim.n_robots)
    >>> while not sim.done:
    ...     obs = sim.step(ctrl.step(obs))
    >>> sim.trajectory(controller="fuzzy").outcome()
    '3 arrived'
    """

    def __init__(
        self,
        scenario: Scenario,
        config: Config | None = None,
        *,
        log_every: int = 1,
        truth: bool = False,
    ) -> None:
        cfg = config if config is not None else Config()
        self.scenario = scenario
        self.config = cfg
        self.layout = Layout.from_scenario(scenario, cfg.robot.v_max)
        self.dt = cfg.dt
        #: the tick budget: the run ends at tick ``n_ticks`` at the latest
        self.n_ticks = int(np.floor(scenario.time_limit / cfg.dt + 1e-9))
        if log_every < 0:
            raise ValueError(f"log_every must be >= 0 (0 = outcomes only), got {log_every}")
        problem = run_size_problem(scenario, cfg, log_every)
        if problem is not None:
            raise ValueError(f"time_limit: {problem}")
        self.log_every = log_every
        self.with_truth = truth
        # moving obstacles depend on time only: all their positions at once
        times = np.array([round(j * cfg.dt, 9) for j in range(self.n_ticks + 1)])
        self._moving_at = self.layout.motion.positions_at(times)
        self._obstacle_speed = (
            obstacle_speed_bound(self.layout) if cfg.collisions.continuous else 0.0
        )
        self._seed: int | None = None

    # -- the run's state ------------------------------------------------------------

    @property
    def n_robots(self) -> int:
        return self.layout.n_robots

    @property
    def seed(self) -> int:
        """The seed of the current run (after :meth:`reset`)."""
        self._require_reset()
        assert self._seed is not None
        return self._seed

    @property
    def tick(self) -> int:
        """Ticks stepped since :meth:`reset`."""
        self._require_reset()
        return self._tick

    @property
    def time(self) -> float:
        """Simulated time [s]: ``round(tick * dt, 9)``."""
        self._require_reset()
        return self.state.time

    @property
    def active(self) -> NDArray[np.bool_]:
        """(N,) robots that have neither arrived nor collided (a copy)."""
        self._require_reset()
        return self.state.active

    @property
    def arrived(self) -> NDArray[np.bool_]:
        """(N,) robots that have arrived (a copy)."""
        self._require_reset()
        return self.state.arrived.copy()

    @property
    def collided(self) -> NDArray[np.bool_]:
        """(N,) robots that have collided (a copy)."""
        self._require_reset()
        return self.state.collided.copy()

    @property
    def events(self) -> tuple[Event, ...]:
        """Arrivals and collisions so far, in order."""
        self._require_reset()
        return tuple(self._events)

    @property
    def terminated(self) -> bool:
        """Every robot has arrived or collided (False for a scenario without robots)."""
        self._require_reset()
        return self._n_active == 0 and self.n_robots > 0

    @property
    def truncated(self) -> bool:
        """The time limit is reached with some robot still on its way."""
        self._require_reset()
        return self._tick == self.n_ticks and not self.terminated

    @property
    def done(self) -> bool:
        """The run is over: :attr:`terminated` or :attr:`truncated`."""
        self._require_reset()
        return self._final

    @property
    def clearance(self) -> FloatArray:
        """(N,) true surface distance of each robot to the nearest other body [units]."""
        self._require_reset()
        return self._clear.copy()

    @property
    def body_centers(self) -> FloatArray:
        """(N, 2) true body centres of the robots [units, world frame]."""
        self._require_reset()
        return self._centers.copy()

    # -- stepping ---------------------------------------------------------------------

    def reset(self, seed: int | None = None) -> Observation:
        """Start the run over, at tick 0; returns the first observation.

        ``seed`` (default ``scenario.seed``) seeds every random stream of the run.
        """
        cfg, layout, scenario = self.config, self.layout, self.scenario
        rob = cfg.robot
        seed = scenario.seed if seed is None else seed
        self._seed = seed
        n = layout.n_robots
        noisy_sensors = cfg.sensors.noise > 0 or cfg.sensors.dropout > 0
        # the streams are only built when something draws from them (2 N generators cost
        # ~50 us per robot); their seeds do not depend on whether they are built
        sensor_rngs, self._encoder_rngs = (
            noise_streams(seed, n) if noisy_sensors or rob.encoder_noise > 0 else ([], [])
        )
        fix = cfg.sensors.position_fix
        self._fix_every = fix.every(cfg.dt) if fix.enabled else 0
        self._fix_rngs = fix_streams(seed, n) if fix.enabled else []
        self._no_fix = np.full((n, 2), np.nan)

        start = np.array(
            [[*r.start, r.initial_heading_rad] for r in scenario.robots], dtype=float
        ).reshape(n, 3)
        self.state = WorldState(
            time=0.0,
            pose=start,
            odom=start.copy(),
            wheels=np.zeros((n, 2)),
            moving=self._moving_at[0],
            arrived=np.zeros(n, dtype=bool),
            collided=np.zeros(n, dtype=bool),
            crowd=layout.crowd.initial_state() if layout.crowd.n else None,
        )
        self._log = RunLog(
            n,
            self.state.moving.shape[0],
            self.n_ticks,
            self.log_every,
            n_pedestrians=layout.crowd.n,
        )
        self._events: list[Event] = []
        self._tick = 0
        self._sensor_rngs = sensor_rngs if noisy_sensors else None
        self._here = layout.at(0.0)  # the layout with the moving polygons at this tick
        self._read = bind_reader(
            layout.robot_radius,
            self._here.walls_a,
            self._here.walls_b,
            cfg.sensors,
            self._sensor_rngs,
        )
        self._centers, self._disk_c, self._disk_r, self._clear = self._detect()
        self._prev_centers, self._prev_moving = self._centers, self.state.moving
        self._sense()
        return self._obs

    def observe(self) -> Observation:
        """The robots' observation at the current tick (what :meth:`reset` or the last
        :meth:`step` returned)."""
        self._require_reset()
        return self._obs

    def step(self, commands: Decision | ArrayLike) -> Observation:
        """Apply one tick of wheel commands and advance the world by ``dt``.

        Parameters
        ----------
        commands : (N, 2) wheel commands [v_L, v_R as fractions of v_max, in [-1, 1]]
            for every robot (those of ended robots are ignored), or a controller's
            :class:`~fuzzynav.controllers.base.Decision`, whose diagnostics are logged
            too. For a plain array the log's diagnostics are those of no controller:
            ``R = inf``, ``Phi = Psi = 0``, ``phi = NaN``, branch ``TO``, and ``D`` the
            odometry distance to the target [robot radii].

        Returns
        -------
        Observation
            The observation at the new tick (readings sensed on the new state).

        Raises
        ------
        RuntimeError
            The run is over (:attr:`done`), or :meth:`reset` was never called.
        ValueError
            ``commands`` is not (N, 2) finite numbers.
        """
        self._require_reset()
        if self._final:
            raise RuntimeError("the run is over (done); call reset() to start again")
        if isinstance(commands, Decision):
            decision = commands
        else:
            decision = self._plain_decision(commands)
        cfg, rob = self.config, self.config.robot
        state = self.state
        active = self._active
        k = self._tick
        err = _NO_ERROR
        if rob.encoder_noise > 0:
            err = encoder_errors(self._encoder_rngs)
        if state.crowd is not None:  # from the state of tick k, before anything moves
            self._step_crowd(state.crowd)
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
            cfg.dt,
        )
        state.wheels = wheels
        if self._keep:
            self._log.decided(self._row, k, decision, wheels, command, active, state.collided)
        if decision.snapshot:  # the time of row k, exactly
            self._log.diagnostics.log_snapshot(k * cfg.dt, decision.snapshot, k)

        k += 1
        self._tick = k
        self._prev_centers, self._prev_moving = self._centers, state.moving
        t0 = state.time
        state.time = round(k * cfg.dt, 9)
        state.moving = self._moving_at[k]
        if self.layout.polygons is not None:
            self._here = self.layout.at(state.time)
            self._read = bind_reader(
                self.layout.robot_radius,
                self._here.walls_a,
                self._here.walls_b,
                cfg.sensors,
                self._sensor_rngs,
            )
        self._centers, self._disk_c, self._disk_r, self._clear = self._detect(t0)
        self._sense()
        return self._obs

    def trajectory(
        self, *, controller: str = "external", controller_seconds: float = float("nan")
    ) -> Trajectory:
        """The log so far as a :class:`~fuzzynav.trajectory.Trajectory` (arrays copied).

        Its last row is the current state, as a run's final row is: when the run is not
        over, the trajectory ends here as if the time limit had come now, and stepping
        on is still possible (the simulator's own log is not changed).

        Parameters
        ----------
        controller : the name recorded as the run's controller
        controller_seconds : the time spent deciding, if measured [s]
        """
        self._require_reset()
        log = self._log
        if self._final:
            rows = None
        else:  # close a copy of the log at the current state
            row = self._row if self._keep else len(log.ticks)
            saved = {key: log.arrays[key][row].copy() for key in ("branch", "D")}
            ticks = list(log.ticks)
            if not self._keep:
                log.sensed(row, self._tick, self.state, self._obs.readings, self._clear)
            log.ended(row, self.state, self.layout)
            rows = row + 1
        traj = log.trajectory(
            self.scenario,
            self.config,
            self.seed,
            self.dt,
            self._events,
            controller,
            controller_seconds,
            rows,
        )
        if rows is not None:  # the rows past the last logged tick are rewritten later
            log.ticks[:] = ticks
            for key, value in saved.items():
                log.arrays[key][row] = value
        return traj

    # -- internals ----------------------------------------------------------------------

    def _require_reset(self) -> None:
        if self._seed is None:
            raise RuntimeError("call reset() before using the simulator")

    def _detect(self, t0: float | None = None) -> tuple[FloatArray, ...]:
        """Events at the current state: the swept check over the tick from ``t0`` when
        ``config.collisions.continuous`` (None at reset: no tick), containment in the
        moving polygons, then :func:`~fuzzynav.sim.events.detect_events`."""
        state, here, cfg = self.state, self._here, self.config
        inside = None
        if t0 is not None and cfg.collisions.continuous:
            centers1 = body_center(state.pose, cfg.robot.axle_offset)
            hits = swept_contacts(
                self.layout,
                t0,
                state.time,
                self._prev_centers,
                centers1,
                self._clear,
                ~state.collided,
                self._obstacle_speed,
            )
            self._record(hits, here)
        if here.polygons is not None:
            centers = body_center(state.pose, cfg.robot.axle_offset)
            w = self.layout.walls_a.shape[0]  # the tick's polygon edges follow the walls
            edges = (here.walls_a[w:], here.walls_b[w:])
            inside = inside_rings(centers, edges, here.polygons.offsets)
            # a polygon's first edge, in body order (disks, then the tick's walls)
            first = len(here.body_names) + self.layout.walls_a.shape[0]
            first = first + here.polygons.offsets[:-1]
            hits = [
                (int(i), state.time, int(first[np.argmax(inside[i])]))
                for i in np.flatnonzero(inside.any(axis=1) & ~state.collided)
            ]
            self._record(hits, here)
        centers, disk_c, disk_r, clear = detect_events(
            state, here, self.scenario, cfg, self._events
        )
        if inside is not None and inside.any():  # inside a polygon: a negative clearance
            rows = inside.any(axis=1)
            clear = clear.copy()
            clear[rows] = np.minimum(clear[rows], -here.robot_radius[rows])
        return centers, disk_c, disk_r, clear

    def _record(self, hits: list[tuple[int, float, int]], here: Layout) -> None:
        """Record collisions ``(robot, time, body)`` at the current tick."""
        state = self.state
        names = here.body_names + here.wall_names
        kinds = here.body_kinds + here.wall_kinds
        for i, _, j in hits:
            if state.collided[i]:
                continue
            robot = self.scenario.robots[i].name
            self._events.append(Event(state.time, robot, "collision", names[j], kinds[j]))
            state.collided[i] = True

    def _sense(self) -> None:
        """Sense the current tick, build its observation and log its state part."""
        state, layout = self.state, self.layout
        k = self._tick
        readings = self._read(self._centers, state.pose[:, 2], self._disk_c, self._disk_r)
        active = state.active
        self._active = active
        self._n_active = int(active.sum())
        all_active = self._n_active == active.shape[0]
        final = k == self.n_ticks or (not all_active and self._n_active == 0)
        self._final = final
        self._keep = keep = self._log.keeps(k, final)
        if keep:
            self._row = len(self._log.ticks)
            self._log.sensed(self._row, k, state, readings, self._clear)
            if final:
                self._log.ended(self._row, state, layout)
        truth = None
        if self.with_truth:
            truth = self._truth()
        fix = None
        if self._fix_every and not final:
            fix = (
                position_fix(state.pose, self._fix_rngs, self.config.sensors.position_fix.noise)
                if k % self._fix_every == 0
                else self._no_fix
            )
        self._obs = Observation(
            readings=readings,
            odom=state.odom,
            target=layout.target,
            radius=layout.robot_radius,
            active=active,
            truth=truth,
            fix=fix,
        )

    def _step_crowd(self, crowd: CrowdState) -> None:
        """The pedestrians' tick: they see the robots' bodies (velocities over the last
        tick), the obstacle disks and every wall and polygon edge, all at tick k."""
        layout, state = self.layout, self.state
        layout.crowd.step(
            crowd,
            self.dt,
            self._centers,
            layout.robot_radius,
            (self._centers - self._prev_centers) / self.dt,
            np.concatenate([layout.static_centers, state.moving]),
            np.concatenate([layout.static_radii, layout.moving_radii]),
            self._here.walls_a,  # walls, polygon edges and the moving polygons' of tick k
            self._here.walls_b,
        )

    def _truth(self) -> Truth:
        """Ground truth; velocities are differences over the last tick (zero at tick 0)."""
        layout, dt = self.layout, self.dt
        n_static = layout.static_centers.shape[0]
        moving = self.state.moving
        centers = [layout.static_centers, moving]
        radii = [layout.static_radii, layout.moving_radii]
        velocities = [np.zeros((n_static, 2)), (moving - self._prev_moving) / dt]
        crowd = self.state.crowd
        if crowd is not None:  # the pedestrians present, with their model velocities
            here = np.flatnonzero(crowd.present)
            centers.append(crowd.position[here])
            radii.append(layout.crowd.radius[here])
            velocities.append(crowd.velocity[here])
        return Truth(
            centers=self._centers,
            velocities=(self._centers - self._prev_centers) / dt,
            obstacle_centers=np.concatenate(centers),
            obstacle_radii=np.concatenate(radii),
            obstacle_velocities=np.concatenate(velocities),
            walls_a=self._here.walls_a,
            walls_b=self._here.walls_b,
        )

    def _plain_decision(self, commands: ArrayLike) -> Decision:
        layout = self.layout
        return plain_decision(commands, self.state.odom, layout.target, layout.robot_radius)
