"""Batched worlds (fuzzynav.sim.batch): every world of a batch gets, bit for bit, the run
it gets alone.

The oracle is the single-world path itself: ``fuzzynav.simulate.run`` (and the steppable
``fuzzynav.sim.Simulator``) on each world separately, compared with ``Trajectory ==`` and
with the SHA-256 of the log's bytes (which also tells -0.0 from +0.0).
"""

from __future__ import annotations

import numpy as np
import pytest

from fuzzynav.config import Config
from fuzzynav.controllers.base import (
    batchable_names,
    controller_names,
    is_batchable,
    make_controller,
)
from fuzzynav.families import generate
from fuzzynav.io import load_config
from fuzzynav.reproducibility import log_digest
from fuzzynav.scenario import Scenario
from fuzzynav.sim import BatchSimulator, Simulator, run_batch
from fuzzynav.simulate import run

FAMILIES = ["moving", "random", "polygons", "corridor", "crossing", "circle", "random-walk"]


def _short(scenario: Scenario, seconds: float) -> Scenario:
    return scenario.model_copy(update={"time_limit": seconds})


def _mix(families: list[str], first_seed: int, base: float, step: float) -> list[Scenario]:
    """One world per family, of different sizes (4 or 8 robots, disks, polygons, walls,
    moving obstacles) and different time limits [s]."""
    return [_short(generate(f, first_seed + i), base + step * i) for i, f in enumerate(families)]


def _near_targets(scenario: Scenario, ahead: float) -> Scenario:
    """``scenario`` with every robot's target ``ahead`` units straight ahead of its start
    (heading towards it), so that its robots arrive early."""
    robots = [
        r.model_copy(update={"target": (r.start[0] + ahead, r.start[1]), "heading": None})
        for r in scenario.robots
    ]
    return scenario.model_copy(update={"robots": robots})


def _assert_same(batch: list, singles: list) -> None:
    assert len(batch) == len(singles)
    for w, (b, a) in enumerate(zip(batch, singles, strict=True)):
        assert b == a, f"world {w} ({a.scenario.name}) differs from its single run"
        assert log_digest(b) == log_digest(a), f"world {w}: the log's bytes differ"
        assert b.extras.keys() == a.extras.keys()
        assert b.snapshots.keys() == a.snapshots.keys()


@pytest.mark.parametrize("first_seed", [3, 17])
def test_a_batch_of_every_family_is_each_world_run_alone(first_seed: int):
    scenarios = _mix(FAMILIES, first_seed, 3.0, 1.3)
    seeds = [first_seed + 7 * i for i in range(len(scenarios))]
    batch = run_batch(scenarios, seeds=seeds)
    singles = [run(s, seed=sd) for s, sd in zip(scenarios, seeds, strict=True)]
    _assert_same(batch, singles)
    # the worlds really differ: sizes, time limits, and so the logs' lengths
    assert len({t.pose.shape for t in singles}) > 3
    assert len({t.t.shape[0] for t in singles}) == len(singles)


@pytest.mark.parametrize("config_name", ["default", "noisy"])
@pytest.mark.parametrize("log_every", [1, 0, 4])
def test_configs_and_log_levels(config_name: str, log_every: int):
    cfg = load_config(config_name)
    scenarios = _mix(["random", "moving", "polygons", "random-walk"], 11, 2.05, 0.9)
    scenarios.append(_near_targets(_short(generate("circle", 2), 4.0), 6.0))
    seeds = [5, 6, 7, 8, 9]
    batch = run_batch(scenarios, cfg, seeds=seeds, log_every=log_every)
    singles = [
        run(s, cfg, seed=sd, log_every=log_every) for s, sd in zip(scenarios, seeds, strict=True)
    ]
    _assert_same(batch, singles)


def test_position_fix_and_encoder_noise():
    cfg = load_config("noisy-fix")
    assert cfg.sensors.position_fix.enabled and cfg.robot.encoder_noise > 0
    scenarios = _mix(["random", "corridor", "moving"], 21, 2.5, 0.7)
    batch = run_batch(scenarios, cfg, seeds=[1, 2, 3])
    _assert_same(batch, [run(s, cfg, seed=sd) for s, sd in zip(scenarios, [1, 2, 3], strict=True)])


def test_a_world_that_ends_early_stops_while_the_others_go_on():
    early = _near_targets(_short(generate("random", 4), 6.0), 5.0)
    late = _short(generate("moving", 4), 3.0)
    sim = BatchSimulator([early, late], Config())
    ref = [run(early, seed=0, controller="goal"), run(late, seed=1, controller="goal")]
    ctrl = make_controller("goal", Config())
    obs = sim.reset([0, 1])
    ctrl.reset(sim.n_robots)
    lo, hi = int(sim.robot_offsets[1]), int(sim.robot_offsets[2])
    ended_at = None
    while not sim.all_done:
        obs = sim.step(ctrl.step(obs))
        if sim.done[0] and not sim.done[1]:
            assert not obs.active[:lo].any()  # the finished world's robots are inactive
            ended_at = sim.tick if ended_at is None else ended_at
            assert sim.ticks[0] == ended_at  # its clock stopped
    assert ended_at is not None and ended_at < sim.tick, "the early world should finish first"
    end = ref[0].t[-1]
    assert end < early.time_limit and ref[0].outcome() == f"{len(early.robots)} arrived"
    assert sim.ticks[0] == round(end / Config().dt)
    assert sim.ticks[1] == sim.tick == 30
    assert hi == sim.n_robots
    _assert_same(sim.trajectories(controller="goal"), ref)


def test_a_world_done_at_reset():
    done = _near_targets(_short(generate("random", 5), 2.0), 0.5)  # within the tolerance
    other = _short(generate("random", 6), 1.0)
    sim = BatchSimulator([done, other])
    obs = sim.reset([3, 4])
    assert sim.done.tolist() == [True, False]
    assert not obs.active[: len(done.robots)].any()
    batch = run_batch([done, other], seeds=[3, 4])
    _assert_same(batch, [run(done, seed=3), run(other, seed=4)])
    assert batch[0].t.tolist() == [0.0]


@pytest.mark.parametrize("name", ["goal", "apf", "vfh", "dwa", "fuzzy", "fuzzy-tuned"])
def test_every_batchable_controller(name: str):
    assert is_batchable(name)
    scenarios = _mix(["random", "polygons", "circle"], 30, 1.5, 0.6)
    batch = run_batch(scenarios, seeds=[1, 2, 3], controller=name)
    singles = [run(s, seed=sd, controller=name) for s, sd in zip(scenarios, [1, 2, 3], strict=True)]
    _assert_same(batch, singles)


def test_the_batchable_set_is_what_the_controllers_declare():
    names = batchable_names()
    assert set(names) <= set(controller_names())
    assert {"fuzzy", "goal", "apf", "vfh", "dwa"} <= set(names)
    for name in ("orca", "orca-oracle", "fuzzy-plus"):
        assert name in controller_names() and not is_batchable(name)


@pytest.mark.parametrize("name", ["orca", "orca-oracle", "fuzzy-plus"])
def test_a_controller_that_is_not_batchable_is_refused(name: str):
    with pytest.raises(ValueError, match=f"controller '{name}' cannot be batched"):
        run_batch([_short(generate("random", 1), 1.0)], controller=name)


def test_an_unknown_controller_is_refused():
    with pytest.raises(ValueError, match="unknown controller 'nope'"):
        run_batch([_short(generate("random", 1), 1.0)], controller="nope")


def test_stepped_from_outside_with_plain_commands_like_simulators():
    scenarios = _mix(["moving", "corridor", "random-walk"], 40, 1.2, 0.5)
    seeds = [7, 8, 9]
    batch = BatchSimulator(scenarios, log_every=2)
    sims = [Simulator(s, log_every=2) for s in scenarios]
    obs = batch.reset(seeds)
    alone = [sim.reset(sd) for sim, sd in zip(sims, seeds, strict=True)]
    off = batch.robot_offsets
    rng = np.random.default_rng(0)
    tick = 0
    while not batch.all_done:
        for w, (sim, o) in enumerate(zip(sims, alone, strict=True)):
            sl = slice(off[w], off[w + 1])
            assert batch.done[w] == sim.done
            if not sim.done:
                np.testing.assert_array_equal(obs.readings[sl], o.readings)
                np.testing.assert_array_equal(obs.odom[sl], o.odom)
                np.testing.assert_array_equal(obs.active[sl], o.active)
        commands = rng.uniform(-1, 1, (batch.n_robots, 2))
        obs = batch.step(commands)
        alone = [
            sim.step(commands[off[w] : off[w + 1]]) if not sim.done else a
            for w, (sim, a) in enumerate(zip(sims, alone, strict=True))
        ]
        tick += 1
        if tick == 5:  # mid-run: each log closed at the current tick, as a Simulator does
            _assert_same(batch.trajectories(), [sim.trajectory() for sim in sims])
    _assert_same(batch.trajectories(), [sim.trajectory() for sim in sims])
    with pytest.raises(RuntimeError, match="every world is done"):
        batch.step(np.zeros((batch.n_robots, 2)))


def test_bad_arguments():
    scenarios = [_short(generate("random", 1), 1.0)]
    with pytest.raises(ValueError, match="log_every must be >= 0"):
        BatchSimulator(scenarios, log_every=-1)
    sim = BatchSimulator(scenarios)
    with pytest.raises(RuntimeError, match="call reset"):
        sim.observe()
    with pytest.raises(ValueError, match="one seed per world"):
        sim.reset([1, 2])
    sim.reset()
    with pytest.raises(ValueError, match="shape"):
        sim.step(np.zeros((1, 2)))
    with pytest.raises(ValueError, match="finite"):
        sim.step(np.full((sim.n_robots, 2), np.nan))


def test_why_fuzzy_plus_is_not_batchable():
    # its map snapshots depend on how many robots the observation holds (map_robots):
    # stepped together, 104 robots of 26 worlds lose the maps each world has alone
    scenarios = [_short(generate("random", 50 + i), 0.3) for i in range(26)]
    cfg = Config()
    sim = BatchSimulator(scenarios, cfg)
    ctrl = make_controller("fuzzy-plus", cfg)
    obs = sim.reset()
    ctrl.reset(sim.n_robots)
    assert sim.n_robots > 100
    while not sim.all_done:
        obs = sim.step(ctrl.step(obs))
    batch = sim.trajectories(controller="fuzzy-plus")
    alone = run(scenarios[0], cfg, controller="fuzzy-plus")
    assert "map" in alone.snapshots and "map" not in batch[0].snapshots
    assert batch[0] != alone
    # everything but the snapshots is per robot
    assert batch[0].extras.keys() == alone.extras.keys()
    np.testing.assert_array_equal(batch[0].pose, alone.pose)
    np.testing.assert_array_equal(batch[0].extras["tracks"], alone.extras["tracks"])


def test_unbatchable_reason_names_what_a_batch_cannot_step():
    from fuzzynav.io import load_config
    from fuzzynav.sim.batch import BatchSimulator, unbatchable_reason

    plain = generate("random", 3)
    assert unbatchable_reason(plain) is None
    crowd, polys = generate("crowd", 3, n=2, k=4), generate("moving-polygons", 3, n=2, k=1)
    assert unbatchable_reason(crowd).startswith("pedestrians:")
    assert unbatchable_reason(polys).startswith("moving_polygons:")
    cont = load_config("continuous")
    assert unbatchable_reason(plain, cont).startswith("config.collisions.continuous:")
    # the batch raises exactly that, naming the world
    with pytest.raises(ValueError, match=r"^scenarios\[1\]: pedestrians:"):
        BatchSimulator([plain, crowd])
    with pytest.raises(ValueError, match=r"^config\.collisions\.continuous:"):
        BatchSimulator([plain], cont)
