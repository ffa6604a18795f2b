"""End-to-end runs: outcomes, determinism, odometry, collisions (SPEC §7, §10)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from fuzzynav.config import Config
from fuzzynav.controllers.base import Decision, Observation
from fuzzynav.io import config_from_dict, load_config, load_scenario
from fuzzynav.scenario import Scenario
from fuzzynav.simulate import run
from fuzzynav.trajectory import ARRIVED, COLLIDED, OA, TO


def scenario(robots, static=(), moving=(), walls=(), time_limit=80.0, arena=None):
    return Scenario(
        name="test",
        robots=list(robots),
        static_obstacles=list(static),
        moving_obstacles=list(moving),
        walls=list(walls),
        time_limit=time_limit,
        **({"arena": arena} if arena else {}),
    )


def robot(name, start, target, **kw):
    return {"name": name, "start": start, "target": target, **kw}


def assert_success(traj):
    m = traj.metrics()
    assert m["success"], m["robots"]
    assert not [e for e in traj.events if e.kind == "collision"]
    assert traj.clearance.min() > 0
    return m


@pytest.mark.parametrize("heading", range(-180, 180, 30))
def test_to_flc_reaches_a_target_from_any_initial_heading(heading):
    traj = run(scenario([robot("R1", (0, 0), (40, 10), heading=heading)]))
    m = assert_success(traj)
    r = m["robots"][0]
    # never hugely longer than the straight line: it turns on the spot or on a tight arc
    assert r["path_ratio"] < 1.3
    assert np.all(traj.branch[:-1, 0] == TO)  # nothing to avoid
    final = traj.pose[-1, 0, :2]
    assert np.hypot(*(final - (40, 10))) <= Config().navigator.goal_tolerance


def test_head_on_robots_pass_each_other():
    traj = run(scenario([robot("R1", (0, 0), (80, 0)), robot("R2", (80, 0), (0, 0))]))
    assert_success(traj)
    assert (traj.branch == OA).any()  # they did have to avoid each other
    # each passed on some side: at the meeting moment they were laterally apart
    assert np.abs(traj.pose[:, :, 1]).max() > 4.0


@pytest.mark.parametrize("stagger", [-12, -6, 6, 12])
def test_robots_crossing_at_right_angles_pass(stagger):
    # R2 starts `stagger` units behind/ahead of the exactly simultaneous crossing. (The
    # exactly simultaneous one is mirror-symmetric about y = x: two identical deterministic
    # controllers can only break that tie by rounding, see docs/deviations.md.)
    traj = run(scenario([robot("R1", (0, 40), (80, 40)), robot("R2", (40, stagger), (40, 80))]))
    assert_success(traj)
    assert (traj.branch == OA).any()


class Blind:
    """The paper's navigator with every reading replaced by "no echo"."""

    def __init__(self):
        from fuzzynav.controllers.base import make_controller

        self.inner = make_controller("fuzzy", Config())

    def reset(self, n):
        self.inner.reset(n)

    def step(self, obs):
        blind = Observation(
            np.full_like(obs.readings, 30.0), obs.odom, obs.target, obs.radius, obs.active
        )
        return self.inner.step(blind)


def test_a_moving_obstacle_crossing_the_path_is_avoided():
    me = robot("R1", (0, 0), (80, 0))
    # when does the robot, driving blind, reach x = 40?
    free = run(scenario([me]), controller=Blind())
    t40 = free.t[np.argmax(free.pose[:, 0, 0] >= 40.0)]
    # an obstacle sweeping x = 40 at 0.3 v_max that is at y = 0 exactly then. (Not every
    # timing is won: docs/results.md measures a grid of crossing speeds and timings.)
    y0 = 0.3 * Config().robot.v_max * t40
    mov = {"name": "M1", "radius": 4, "vertices": [(40, -y0), (40, y0)], "speeds": [0.3]}
    blind = run(scenario([me], moving=[mov]), controller=Blind())
    assert [e.other for e in blind.events if e.kind == "collision"] == ["M1"]
    # the navigator that sees it avoids it
    traj = run(scenario([me], moving=[mov]))
    assert_success(traj)
    assert (traj.branch[:, 0] != TO).any()


class Straight:
    """Drives every robot straight ahead at half speed (to test collisions)."""

    def reset(self, n):
        self.n = n

    def step(self, obs: Observation) -> Decision:
        n = obs.readings.shape[0]
        z = np.zeros(n)
        return Decision(
            np.full((n, 2), 0.5), np.zeros(n, np.int8), z, z, z, z, z, np.zeros(n, np.int8)
        )


def test_collisions_are_recorded_and_the_robot_stops():
    s = scenario(
        [robot("R1", (0, 0), (50, 0)), robot("R2", (0, 30), (50, 30))],
        static=[{"name": "O1", "center": (20, 0), "radius": 5}],
        walls=[{"name": "W", "a": (30, 20), "b": (30, 40)}],
    )
    traj = run(s, controller=Straight())
    hits = {e.robot: (e.other, e.other_kind) for e in traj.events if e.kind == "collision"}
    assert hits == {"R1": ("O1", "static"), "R2": ("W", "wall")}
    m = traj.metrics()
    assert [r["outcome"] for r in m["robots"]] == ["collided", "collided"]
    assert not m["success"]
    # R1 hits when its centre is 9 from O1's: x = 11, after 11 / 2 units/s (plus spin-up)
    t_hit = next(e.time for e in traj.events if e.robot == "R1")
    assert 5.5 <= t_hit <= 6.0
    k = round(t_hit / traj.dt)
    assert np.all(traj.pose[k:, 0] == traj.pose[k, 0])  # stopped for good
    assert np.all(traj.branch[k:, 0] == COLLIDED)


def test_arrived_robot_stays_as_an_obstacle():
    s = scenario([robot("R1", (0, 0), (20, 0))], time_limit=30)
    traj = run(s)
    k = int(np.argmax(traj.branch[:, 0] == ARRIVED))
    assert k > 0 and np.all(traj.branch[k:, 0] == ARRIVED)
    assert np.all(traj.wheels[k:] == 0)


def test_identical_seeds_give_bit_identical_logs_and_different_seeds_differ():
    s = load_scenario("paper-dynamic")
    cfg = load_config("noisy")
    a, b, c = run(s, cfg, seed=7), run(s, cfg, seed=7), run(s, cfg, seed=8)
    for name in ("pose", "odom", "wheels", "readings", "R", "Phi", "branch", "obstacles"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name
    assert a.t.shape != c.t.shape or not np.array_equal(a.readings, c.readings)


def test_adding_a_robot_does_not_shift_the_other_robots_noise_streams():
    from fuzzynav.simulate import _streams

    two, _ = _streams(3, 2)
    three, _ = _streams(3, 3)
    assert np.array_equal(two[1].standard_normal(5), three[1].standard_normal(5))


def test_odometry_is_exact_without_noise_and_drifts_with_it():
    s = load_scenario("paper-static")
    clean = run(s)
    assert np.array_equal(clean.pose, clean.odom)
    noisy = run(s, config_from_dict({"robot": {"encoder_noise": 0.02}}), seed=1)
    err = np.hypot(*(noisy.pose[..., :2] - noisy.odom[..., :2]).transpose(2, 0, 1))
    assert err[0].max() == 0.0
    assert err[-1].max() > 0.05
    # the drift grows: larger late in the run than early
    assert err[len(err) // 2 :].mean() > err[: len(err) // 10].mean()


@pytest.mark.parametrize("name", ["paper-no-obstacles", "paper-static"])
def test_paper_scenarios_succeed_on_defaults(name):
    traj = run(load_scenario(name))
    m = assert_success(traj)
    assert all(r["oa_fraction"] > 0 for r in m["robots"])  # they met and avoided


def test_importing_and_running_the_simulator_does_not_import_matplotlib():
    code = (
        "import sys\n"
        "from fuzzynav.io import load_scenario\n"
        "from fuzzynav.simulate import run\n"
        "t = run(load_scenario('paper-no-obstacles'))\n"
        "t.metrics()\n"
        "assert 'matplotlib' not in sys.modules, 'matplotlib was imported'\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_paper_dynamic_on_defaults_succeeds_and_robots_slow_down_for_moving_obstacles():
    traj = run(load_scenario("paper-dynamic"))
    assert_success(traj)
    speed = traj.wheels.mean(axis=2)  # (T, N) forward speed of each robot [units/s]
    in_oa = np.isin(traj.branch, (OA, 2))
    slow = in_oa & (np.abs(speed) < 0.25 * traj.config.robot.v_max)
    assert slow.any()
    # at some of those moments the nearest body is a moving obstacle (Fig. 11's frames)
    k, i = np.nonzero(slow)
    xy = traj.pose[k, i, :2]
    d_moving = np.linalg.norm(traj.obstacles[k] - xy[:, None, :], axis=2).min(axis=1)
    s = traj.scenario
    static = np.array([o.center for o in s.static_obstacles])
    d_static = np.linalg.norm(static[None, :, :] - xy[:, None, :], axis=2).min(axis=1)
    others = np.array(
        [np.delete(traj.pose[kk, :, :2], ii, axis=0) for kk, ii in zip(k, i, strict=True)]
    )
    d_robot = np.linalg.norm(others - xy[:, None, :], axis=2).min(axis=1)
    assert ((d_moving < d_static) & (d_moving < d_robot) & (d_moving < 20)).any()


def test_paper_literal_config_turns_every_remedy_off():
    literal = load_config("paper-literal")
    rem = literal.navigator.remedies
    assert rem.output_gain == 1.0 and rem.closing_speed_cap == 0.0
    assert rem.stop_distance == 0.0 and rem.oa_hold == 0.0 and rem.closing_window == 0.0
    assert rem.full_sectors is False
    assert literal.robot.accel_max == np.inf
