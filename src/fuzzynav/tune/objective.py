"""The objective of ``fuzzynav tune`` and the evaluation of one candidate on a set of worlds.

Objective (lower is better): success first, collisions penalised, time to goal after.
Each robot of a world scores

- ``t_arrive / time_limit``, in [0, 1], if it arrived (``time_limit``: the world's);
- ``1 + min(1, remaining / start_distance)``, in [1, 2], if it neither arrived nor
  collided by the time limit (``remaining``: its final axle centre's distance to its
  target; ``start_distance``: its start's) -- the nearer, the better;
- :data:`COLLISION_SCORE` (3) if it collided (its first event is a collision).

A world's score is the mean over its robots, and an evaluation's objective the mean
over its worlds (each world weighs the same, whatever its number of robots). So any
candidate that brings one more robot home beats any that only makes the others faster,
and a collision costs more than never arriving.

An evaluation also gives, as means over its worlds: ``success_rate`` (the fraction of
robots that arrived), ``collision_rate`` (that collided), ``timeout_rate`` (neither);
and ``mean_time`` [s], the mean time to goal over every robot that arrived (NaN if
none did).

Running: ``fuzzy`` (batchable) steps all worlds of an evaluation as one
:class:`~fuzzynav.sim.batch.BatchSimulator` with one
:class:`~fuzzynav.controllers.paper.PaperNavigator` built from the candidate's systems;
``fuzzy-plus`` runs each world with :func:`fuzzynav.simulate.run` and a new
:class:`~fuzzynav.controllers.plus.PlusNavigator`. Both log outcomes only
(``log_every=0``): arrivals, collisions and their times are exact at that level. The
numbers are those of ``fuzzynav run`` of the same world, config, seed and systems.

No plotting, no file I/O.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from fuzzynav.scenario import Scenario
from fuzzynav.tune.space import Candidate

if TYPE_CHECKING:
    from fuzzynav.controllers.base import Controller
    from fuzzynav.trajectory import Trajectory

__all__ = [
    "COLLISION_SCORE",
    "Evaluation",
    "World",
    "WorldOutcome",
    "build_controller",
    "evaluate",
    "robot_scores",
    "summarize",
    "world_outcome",
]

#: The score of a robot that collided.
COLLISION_SCORE = 3.0


@dataclass(frozen=True)
class World:
    """One world of a training or held-out set.

    Attributes
    ----------
    family : the scenario family (``scenario`` for a fixed scenario)
    params : canonical JSON of the family's parameters
    seed : the scenario's and the run's seed
    scenario : the generated scenario
    """

    family: str
    params: str
    seed: int
    scenario: Scenario


@dataclass(frozen=True)
class WorldOutcome:
    """What one run of one world gave.

    Attributes
    ----------
    score : the world's score (mean of its robots' scores, module docstring)
    n_robots : robots in the world
    arrived, collided : robots that arrived, that collided
    time_sum : sum of the arrived robots' times to goal [s]
    """

    score: float
    n_robots: int
    arrived: int
    collided: int
    time_sum: float

    @property
    def success_rate(self) -> float:
        """Fraction of the robots that arrived."""
        return self.arrived / self.n_robots

    @property
    def collision_rate(self) -> float:
        """Fraction of the robots that collided."""
        return self.collided / self.n_robots

    @property
    def mean_time(self) -> float:
        """Mean time to goal of the robots that arrived [s]; NaN if none did."""
        return self.time_sum / self.arrived if self.arrived else math.nan


@dataclass(frozen=True)
class Evaluation:
    """One candidate on every world of a set (module docstring).

    Attributes
    ----------
    objective : mean world score (lower is better)
    success_rate, collision_rate, timeout_rate : means over the worlds of the fractions
        of robots that arrived, collided, did neither
    mean_time : mean time to goal over all robots that arrived [s] (NaN if none)
    n_worlds, n_robots : worlds, robots of all worlds
    """

    objective: float
    success_rate: float
    collision_rate: float
    timeout_rate: float
    mean_time: float
    n_worlds: int
    n_robots: int


def robot_scores(traj: Trajectory) -> tuple[list[float], list[str], list[float]]:
    """Each robot's score, outcome and time to goal in a run (module docstring).

    Returns
    -------
    (scores, outcomes, times)
        Per robot, in the scenario's order: the score; ``"arrived"``, ``"collided"`` or
        ``"timeout"``; the time to goal [s] (NaN unless arrived).
    """
    scenario = traj.scenario
    first: dict[str, Any] = {}
    for e in traj.events:
        first.setdefault(e.robot, e)
    limit = float(scenario.time_limit)
    final = np.asarray(traj.pose[-1])
    scores, outcomes, times = [], [], []
    for i, spec in enumerate(scenario.robots):
        event = first.get(spec.name)
        if event is not None and event.kind == "arrived":
            scores.append(min(1.0, float(event.time) / limit))
            outcomes.append("arrived")
            times.append(float(event.time))
        elif event is not None:
            scores.append(COLLISION_SCORE)
            outcomes.append("collided")
            times.append(math.nan)
        else:
            tx, ty = float(spec.target[0]), float(spec.target[1])
            start = math.hypot(tx - float(spec.start[0]), ty - float(spec.start[1]))
            left = math.hypot(tx - float(final[i, 0]), ty - float(final[i, 1]))
            scores.append(1.0 + min(1.0, left / max(start, 1e-9)))
            outcomes.append("timeout")
            times.append(math.nan)
    return scores, outcomes, times


def world_outcome(traj: Trajectory) -> WorldOutcome:
    """The :class:`WorldOutcome` of one run."""
    scores, outcomes, times = robot_scores(traj)
    arrived = [t for t, o in zip(times, outcomes, strict=True) if o == "arrived"]
    return WorldOutcome(
        score=float(sum(scores) / len(scores)),
        n_robots=len(scores),
        arrived=len(arrived),
        collided=outcomes.count("collided"),
        time_sum=float(sum(arrived)),
    )


def summarize(outcomes: Sequence[WorldOutcome]) -> Evaluation:
    """The :class:`Evaluation` of a candidate from its worlds' outcomes (in order)."""
    n = len(outcomes)
    if n == 0:
        raise ValueError("an evaluation needs at least one world")
    arrived = sum(o.arrived for o in outcomes)
    return Evaluation(
        objective=sum(o.score for o in outcomes) / n,
        success_rate=sum(o.success_rate for o in outcomes) / n,
        collision_rate=sum(o.collision_rate for o in outcomes) / n,
        timeout_rate=sum(1.0 - o.success_rate - o.collision_rate for o in outcomes) / n,
        mean_time=sum(o.time_sum for o in outcomes) / arrived if arrived else math.nan,
        n_worlds=n,
        n_robots=sum(o.n_robots for o in outcomes),
    )


def build_controller(candidate: Candidate) -> Controller:
    """A new controller instance that drives with the candidate's systems and config."""
    cfg, s = candidate.config, candidate.systems
    if candidate.controller == "fuzzy":
        from fuzzynav.controllers.paper import PaperNavigator

        return PaperNavigator(cfg, s["oa_flc"], s["to_flc"])
    if candidate.controller == "fuzzy-plus":
        from fuzzynav.controllers.plus import PlusNavigator

        return PlusNavigator(cfg, s["plus_heading"], s["plus_risk"], s["plus_speed"])
    raise ValueError(f"cannot build controller {candidate.controller!r}")


def run_worlds(candidate: Candidate, worlds: Sequence[World]) -> list[Trajectory]:
    """Outcome-only trajectories (``log_every=0``) of the candidate on every world, in
    order: one batch for ``fuzzy``, one run per world otherwise (module docstring), and
    also for ``fuzzy`` when a world cannot be batched (pedestrians, moving polygons,
    continuous collision checking: :func:`fuzzynav.sim.batch.unbatchable_reason`)."""
    from fuzzynav.sim.batch import BatchSimulator, unbatchable_reason

    batchable = all(unbatchable_reason(w.scenario, candidate.config) is None for w in worlds)
    if candidate.controller == "fuzzy" and len(worlds) > 1 and batchable:
        sim = BatchSimulator([w.scenario for w in worlds], candidate.config, log_every=0)
        obs = sim.reset([w.seed for w in worlds])
        ctrl = build_controller(candidate)
        ctrl.reset(sim.n_robots)
        while not sim.all_done:
            obs = sim.step(ctrl.step(obs))
        return sim.trajectories(controller=candidate.controller)
    from fuzzynav.simulate import run

    return [
        run(
            w.scenario,
            candidate.config,
            seed=w.seed,
            controller=build_controller(candidate),
            log_every=0,
        )
        for w in worlds
    ]


def evaluate(candidate: Candidate, worlds: Sequence[World]) -> list[WorldOutcome]:
    """Run the candidate on every world; the outcome of each, in order.

    A pure, picklable function of its arguments (what a worker process runs): the same
    candidate and worlds give the same outcomes on any process of this machine.
    """
    return [world_outcome(t) for t in run_worlds(candidate, worlds)]
