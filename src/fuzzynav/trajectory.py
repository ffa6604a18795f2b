"""The result of a run: stacked per-tick, per-robot arrays and the run's events.

Row ``j`` of every per-tick array describes one tick, at time ``t[j]`` [s]: the state
at that instant, what the robot sensed then, and the command it applied over
``[t[j], t[j] + dt)``. The last row is the final state (its command is zero). By
default every tick is logged, so ``t[j] = j * dt``; a run logged with
``log_every = k > 1`` (:func:`fuzzynav.simulate.run`) holds the ticks ``0, k, 2k, ...``
and the final one, and an outcomes-only log (``log_every = 0``) the first and the final
tick. Row ``j`` is therefore tick ``round(t[j] / dt)``, not tick ``j``: look rows up
by time (:func:`fuzzynav.metrics.row_ticks`). Events are detected at every tick whatever
the log level.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from fuzzynav.record import (  # re-exported: the records of a run live one layer down
    ARRAY_FIELDS,
    ARRIVED,
    BRANCHES,
    COLLIDED,
    OA,
    OA_SPECIAL,
    SPECIAL_SITUATIONS,
    TO,
    Event,
    SnapshotSeries,
    odometry_to_world,
    odometry_vectors_to_world,
)

if TYPE_CHECKING:
    import pandas as pd

    from fuzzynav.config import Config
    from fuzzynav.scenario import Scenario


__all__ = [
    "ARRAY_FIELDS",
    "ARRIVED",
    "BRANCHES",
    "COLLIDED",
    "OA",
    "OA_SPECIAL",
    "SPECIAL_SITUATIONS",
    "TO",
    "Event",
    "SnapshotSeries",
    "Trajectory",
    "odometry_to_world",
    "odometry_vectors_to_world",
]


@dataclass(frozen=True, eq=False, repr=False)
class Trajectory:
    """Everything a run produced.

    Shapes use T = number of logged rows, N = robots, M = moving obstacles.

    Two trajectories are equal (``==``) when every field is: the scenario, config,
    seed, names and events, and every array exactly, element for element, with the
    same shape and dtype (NaN equals NaN, so a log equals a bit-identical copy of
    itself), the controller's diagnostics (``extras``, ``snapshots``) included.
    ``controller_seconds``, a measurement, is not compared. A trajectory is not
    hashable (it holds arrays). Its repr is a one-line summary.

    Attributes
    ----------
    t : (T,) time of each logged row [s]; tick ``round(t[j] / dt)`` (see the module
        docstring: not ``j * dt`` when the log is subsampled)
    pose : (T, N, 3) true axle-centre pose [x, y units; theta rad, world frame]
    odom : (T, N, 3) the robot's dead-reckoning estimate of ``pose``
    wheels : (T, N, 2) applied wheel speeds [v_L, v_R, units/s]
    command : (T, N, 2) controller outputs [v_L, v_R, fractions of v_max in [-1, 1]]
    readings : (T, N, 16) sensor readings [units, from the robot's surface; range = no echo]
    R : (T, N) danger coefficient [s]; inf when nothing approaches
    Phi : (T, N) the Phi given to OA-FLC [deg, robot frame, + left]: the bearing of the
        sensor attaining R, or its replacement in a special situation (SPEC §6)
    phi : (T, N) estimated direction of the coming risk [deg, robot frame] (nan when unused)
    Psi : (T, N) heading error theta_hat - psi_t [deg, wrapped to [-180, 180)]
    D : (T, N) odometry distance to target [robot radii]
    branch : (T, N) int8 codes into :data:`~fuzzynav.record.BRANCHES`
    special : (T, N) int8 codes into :data:`~fuzzynav.record.SPECIAL_SITUATIONS`
    obstacles : (T, M, 2) moving-obstacle centres [units, world frame]
    clearance : (T, N) true surface distance to the nearest other body [units]
        (negative = overlap)
    controller : the registered name of the controller that drove the robots
        (``fuzzy``, ``apf``, ...; a controller passed as an object: its class name)
    controller_seconds : wall time spent in the controller's ``step`` over the run [s]
        (a measurement, not part of the deterministic log)
    extras : the controller's per-tick diagnostics (``Decision.extra``): name -> (T, N,
        ...) array, row ``j`` what the controller gave at the tick of row ``j``; rows
        where it gave none (the final row, always) are NaN, or zero for integer and
        bool arrays. Empty for a controller that gives none (all built-in ones but
        ``fuzzy-plus``). Frames and units are the controller's (``docs/controllers.md``)
    snapshots : the controller's occasional diagnostics (``Decision.snapshot``): name ->
        :class:`SnapshotSeries` ``(t (S,), values (S, N, ...))``, every snapshot given
        (at every tick, logged or not; none in an outcomes-only log, ``log_every = 0``).
        Empty for a controller that gives none
    pedestrians : (T, P, 2) pedestrian centres [units, world frame], NaN while a
        pedestrian is absent (gone, or waiting to respawn); (T, 0, 2) without
        pedestrians (the default)
    pedestrian_names : (P,) their names, in scenario order
    """

    scenario: Scenario
    config: Config
    seed: int
    robot_names: tuple[str, ...]
    obstacle_names: tuple[str, ...]
    t: NDArray[np.float64]
    pose: NDArray[np.float64]
    odom: NDArray[np.float64]
    wheels: NDArray[np.float64]
    command: NDArray[np.float64]
    readings: NDArray[np.float64]
    R: NDArray[np.float64]
    Phi: NDArray[np.float64]
    phi: NDArray[np.float64]
    Psi: NDArray[np.float64]
    D: NDArray[np.float64]
    branch: NDArray[np.int8]
    special: NDArray[np.int8]
    obstacles: NDArray[np.float64]
    clearance: NDArray[np.float64]
    events: tuple[Event, ...] = field(default=())
    controller: str = "fuzzy"
    controller_seconds: float = field(default=float("nan"), compare=False)
    extras: dict[str, NDArray[Any]] = field(default_factory=dict)
    snapshots: dict[str, SnapshotSeries] = field(default_factory=dict)
    pedestrians: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 0, 2)))
    pedestrian_names: tuple[str, ...] = ()

    __hash__ = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.pedestrians.shape[:2] != (self.t.shape[0], len(self.pedestrian_names)):
            if self.pedestrians.size or self.pedestrian_names:
                raise ValueError(
                    f"pedestrians must have shape ({self.t.shape[0]}, "
                    f"{len(self.pedestrian_names)}, 2), got {self.pedestrians.shape}"
                )
            object.__setattr__(self, "pedestrians", np.zeros((self.t.shape[0], 0, 2)))

    def __eq__(self, other: object) -> bool:
        if other is self:
            return True
        if not isinstance(other, Trajectory):
            return NotImplemented
        if (
            self.scenario != other.scenario
            or self.config != other.config
            or self.seed != other.seed
            or self.robot_names != other.robot_names
            or self.obstacle_names != other.obstacle_names
            or self.pedestrian_names != other.pedestrian_names
            or self.events != other.events
        ):
            return False
        pairs = [(getattr(self, name), getattr(other, name)) for name in ARRAY_FIELDS]
        pairs.append((self.pedestrians, other.pedestrians))
        if self.extras.keys() != other.extras.keys():
            return False
        pairs += [(a, other.extras[key]) for key, a in self.extras.items()]
        if self.snapshots.keys() != other.snapshots.keys():
            return False
        for key, (t, values) in self.snapshots.items():
            pairs += [(t, other.snapshots[key].t), (values, other.snapshots[key].values)]
        for a_, b_ in pairs:
            a, b = np.asarray(a_), np.asarray(b_)
            if a.dtype != b.dtype or not np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"):
                return False
        return True

    def __repr__(self) -> str:
        """One line: scenario name, robots, rows, duration, seed and outcome (and the
        names of the controller's diagnostics, if it gave any)."""
        duration = float(self.t[-1]) if len(self.t) else 0.0
        diag = ""
        if self.extras:
            diag += f", extras={','.join(self.extras)}"
        if self.snapshots:
            diag += f", snapshots={','.join(self.snapshots)}"
        return (
            f"Trajectory(scenario={self.scenario.name!r}, robots={self.n_robots}, "
            f"rows={len(self.t)}, duration={duration:g} s, seed={self.seed}, "
            f"outcome={self.outcome()!r}{diag})"
        )

    def snapshot_index(self, name: str, time: float) -> int:
        """Index into ``snapshots[name]`` of the latest snapshot at or before ``time``
        [s]; -1 when there is none yet (or no snapshot of that name at all)."""
        series = self.snapshots.get(name)
        if series is None:
            return -1
        return int(np.searchsorted(series.t, time + 1e-9, side="right")) - 1

    def outcome(self) -> str:
        """How the robots ended, e.g. ``"2 arrived, 1 collided"`` (SPEC §10 outcomes).

        A robot with a collision event ``collided``; else one with an arrival
        ``arrived``; else it ``timed out``. Counts in that order, zero counts left out.
        """
        collided = {e.robot for e in self.events if e.kind == "collision"}
        arrived = {e.robot for e in self.events if e.kind == "arrived"} - collided
        counts = (
            (len(arrived), "arrived"),
            (len(collided), "collided"),
            (self.n_robots - len(arrived) - len(collided), "timed out"),
        )
        return ", ".join(f"{n} {what}" for n, what in counts if n) or "no robots"

    @property
    def n_robots(self) -> int:
        return len(self.robot_names)

    @property
    def dt(self) -> float:
        return self.config.dt

    def metrics(self) -> dict[str, Any]:
        """Per-robot outcomes and metrics (SPEC §10); see :func:`fuzzynav.metrics.summarize`."""
        from fuzzynav.metrics import summarize

        return summarize(self)

    def to_frame(self) -> pd.DataFrame:
        """The per-tick log as a long pandas DataFrame (one row per tick and robot)."""
        from fuzzynav.logtable import trajectory_table

        return trajectory_table(self).to_pandas()

    def _repr_html_(self) -> str:
        """Jupyter's view: the summary table and the inline replay (fuzzynav.notebook)."""
        from fuzzynav.notebook import trajectory_html

        return trajectory_html(self)

    def plot(self, **kwargs: Any) -> Any:
        """Draw the path graph (Figs. 7/9/11); see :func:`fuzzynav.plot.run.path_graph`."""
        from fuzzynav.plot.run import path_graph

        return path_graph(self, **kwargs)
