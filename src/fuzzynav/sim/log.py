"""The log of a run as it is made: preallocated per-tick rows, and the controller's
diagnostics; :meth:`RunLog.trajectory` turns it into a :class:`~fuzzynav.trajectory.Trajectory`.

Row ``j`` holds one logged tick: the state at that instant and what was sensed then
(written when the tick is sensed: :meth:`RunLog.sensed`), and the decision applied over
the tick (written when it is stepped: :meth:`RunLog.decided`). The final row is the
final state, with the robots' outcomes as their branch codes.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzynav import fpmath as fm
from fuzzynav.config import Config
from fuzzynav.controllers.base import Decision
from fuzzynav.record import ARRIVED, COLLIDED, TO, Event, SnapshotSeries
from fuzzynav.scenario import Scenario
from fuzzynav.sensor_layout import N_SENSORS
from fuzzynav.trajectory import Trajectory
from fuzzynav.world import Layout, WorldState

FloatArray = NDArray[np.float64]


#: Most ticks one run may have, and most bytes its log may take: beyond, a run would not
#: fit a machine's memory (the log is allocated up front) or finish in reasonable time.
MAX_TICKS = 10_000_000
MAX_LOG_BYTES = 4 * 1024**3


def run_size_problem(scenario: Scenario, config: Config, log_every: int = 1) -> str | None:
    """Why a run of ``scenario`` would be too large (ticks or log memory), or None.

    The reason names ``time_limit`` and what to change; :class:`~fuzzynav.sim.Simulator`
    (and so :func:`fuzzynav.simulate.run`) raises it as a ``ValueError``, the CLI as a
    one-line error naming the scenario file.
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
    rows = log_rows(n_ticks, log_every)
    per_row = 8 * (n * (3 + 3 + 2 + 2 + N_SENSORS + 6) + 2 * m) + 2 * n
    size = rows * per_row + (n_ticks + 1) * m * 16  # the log, and the obstacles' path
    if size > MAX_LOG_BYTES:
        return (
            f"the log of {rows} rows of {n} robots would take {size / 1024**3:.1f} GiB, more "
            f"than {MAX_LOG_BYTES / 1024**3:.0f}; use a shorter time_limit, or log every "
            "k-th tick (--log-every)"
        )
    return None


def log_rows(n_ticks: int, log_every: int) -> int:
    """Rows a log of ``n_ticks`` ticks holds: every ``log_every``-th tick plus the final
    state (outcomes only, ``log_every = 0``: the first and the final)."""
    return (n_ticks // log_every + 2) if log_every > 0 else 2


def new_log_arrays(rows: int, n: int, m: int) -> dict[str, np.ndarray]:
    """The per-tick arrays of a log of ``rows`` rows, ``n`` robots and ``m`` moving
    obstacles, filled with what an unwritten row holds (``R = inf``, ``phi = NaN``, else
    zero)."""
    return {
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


def plain_decision(
    commands: ArrayLike, odom: FloatArray, target: FloatArray, radius: FloatArray
) -> Decision:
    """The Decision logged for plain wheel commands (N, 2) [fractions of v_max]: no
    controller's diagnostics (``R = inf``, ``Phi = Psi = 0``, ``phi = NaN``, branch
    ``TO``), and ``D`` the odometry distance to the target [robot radii].

    Raises ``ValueError`` unless ``commands`` is (N, 2) finite numbers.
    """
    n = odom.shape[0]
    command = np.asarray(commands, dtype=np.float64)
    if command.shape != (n, 2):
        raise ValueError(f"commands must have shape ({n}, 2), got {command.shape}")
    if not np.isfinite(command).all():
        raise ValueError("commands must be finite numbers")
    to_go = target - odom[:, :2]
    return Decision(
        command=command,
        branch=np.full(n, TO, dtype=np.int8),
        R=np.full(n, np.inf),
        Phi=np.zeros(n),
        phi=np.full(n, np.nan),
        Psi=np.zeros(n),
        D=fm.np_hypot(to_go[:, 0], to_go[:, 1]) / radius,
        special=np.zeros(n, dtype=np.int8),
    )


class RunLog:
    """The per-tick rows of one run, allocated up front (see
    :func:`~fuzzynav.sim.log.run_size_problem`).

    Parameters
    ----------
    n_robots, n_obstacles : N robots, M moving obstacles
    n_ticks : the run's tick budget (``time_limit / dt``)
    log_every : ``1`` every tick; ``k > 1`` ticks 0, k, 2k, ... and the final one;
        ``0`` the first and the final tick only
    """

    def __init__(
        self,
        n_robots: int,
        n_obstacles: int,
        n_ticks: int,
        log_every: int,
        *,
        n_pedestrians: int = 0,
    ) -> None:
        n, m = n_robots, n_obstacles
        rows = log_rows(n_ticks, log_every)
        self.log_every = log_every
        self.n_ticks = n_ticks
        self.arrays = new_log_arrays(rows, n, m)
        #: (rows, P, 2) pedestrian centres [units, world frame]; NaN while absent
        self.pedestrians = np.full((rows, n_pedestrians, 2), np.nan)
        self.ticks: list[int] = []  # tick index of each logged row
        self.diagnostics = Diagnostics(n, rows, keep_snapshots=log_every > 0)

    def keeps(self, tick: int, final: bool) -> bool:
        """Whether tick ``tick`` gets a row (``final``: it is the run's last)."""
        every = self.log_every
        return final or (every > 0 and tick % every == 0) or (every == 0 and tick == 0)

    def sensed(
        self, row: int, tick: int, state: WorldState, readings: FloatArray, clearance: FloatArray
    ) -> None:
        """Write the state part of row ``row`` (tick ``tick``): pose, odometry, readings,
        moving obstacles, clearance."""
        log = self.arrays
        self.ticks.append(tick)
        log["pose"][row] = state.pose
        log["odom"][row] = state.odom
        log["readings"][row] = readings
        log["obstacles"][row] = state.moving
        log["clearance"][row] = clearance
        if state.crowd is not None:
            self.pedestrians[row] = state.crowd.position

    def ended(self, row: int, state: WorldState, layout: Layout) -> None:
        """Write the final row's outcome codes and odometry distance to target [radii]."""
        log = self.arrays
        log["branch"][row] = np.where(state.collided, COLLIDED, ARRIVED) * ~state.active
        to_go = layout.target - state.odom[:, :2]
        log["D"][row] = fm.np_hypot(to_go[:, 0], to_go[:, 1]) / layout.robot_radius

    def decided(
        self,
        row: int,
        tick: int,
        decision: Decision,
        wheels: FloatArray,
        command: FloatArray,
        active: NDArray[np.bool_],
        collided: NDArray[np.bool_],
    ) -> None:
        """Write the decision part of row ``row``: applied wheels and command, the
        controller's diagnostics; ended robots get their outcome as branch code."""
        log = self.arrays
        if active.all():  # the common case: no masking needed
            branch, special = decision.branch, decision.special
        else:
            ended = np.where(collided, COLLIDED, ARRIVED)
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
            self.diagnostics.log_extra(row, decision.extra, tick)

    def trajectory(
        self,
        scenario: Scenario,
        config: Config,
        seed: int,
        dt: float,
        events: list[Event],
        controller: str,
        controller_seconds: float,
        rows_used: int | None = None,
    ) -> Trajectory:
        """The logged rows (the first ``rows_used``, default all logged) as a Trajectory
        (arrays copied)."""
        used = len(self.ticks) if rows_used is None else rows_used
        arrays = {key: val[:used].copy() for key, val in self.arrays.items()}
        clearance = arrays.pop("clearance")
        return Trajectory(
            scenario=scenario,
            config=config,
            seed=seed,
            robot_names=tuple(r.name for r in scenario.robots),
            obstacle_names=tuple(o.name for o in scenario.moving_obstacles),
            t=np.asarray(self.ticks[:used]) * dt,
            clearance=clearance,
            events=tuple(events),
            controller=controller,
            controller_seconds=controller_seconds,
            extras=self.diagnostics.extras(used),
            snapshots=self.diagnostics.snapshots(),
            pedestrians=self.pedestrians[:used].copy(),
            pedestrian_names=tuple(p.name for p in scenario.pedestrians),
            **arrays,
        )


class Diagnostics:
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
