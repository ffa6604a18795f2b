"""Benchmark metrics (fuzzynav.metrics.robot_metrics / run_metrics) against closed forms.

Most runs here are real simulations (``simulate.run``) of tiny scenarios driven by a
scripted controller, a real :class:`~fuzzynav.controllers.base.Controller` that applies
a fixed wheel command per tick. With infinite wheel acceleration each robot then
moves along a straight line at a known speed (or along known arcs), so arrival ticks,
path lengths, collision ticks, clearances and smoothness have closed forms, computed
here with exact rational arithmetic (``fractions.Fraction``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from fuzzynav.config import Config
from fuzzynav.controllers.base import Decision, Observation
from fuzzynav.metrics import (
    DANGER_DISTANCE,
    ROBOT_METRICS,
    RUN_METRICS,
    decision_time_us,
    decisions_made,
    robot_metrics,
    row_ticks,
    run_metrics,
    smoothness,
    summarize,
    time_limit_for,
)
from fuzzynav.scenario import Scenario
from fuzzynav.simulate import run
from fuzzynav.trajectory import ARRIVED, OA, OA_SPECIAL, TO, Event, Trajectory

DT = Fraction(1, 10)
V_MAX = Fraction(4)
UNLIMITED = Config.model_validate({"robot": {"accel_max": float("inf")}})


class Scripted:
    """A controller whose wheel commands [fractions of v_max] are a function of the tick."""

    def __init__(self, command: Callable[[int, int], np.ndarray]) -> None:
        self.command = command
        self.tick = 0

    def reset(self, n_robots: int) -> None:
        self.n = n_robots
        self.tick = 0

    def step(self, obs: Observation) -> Decision:
        n = self.n
        cmd = np.asarray(self.command(self.tick, n), dtype=float).reshape(n, 2)
        self.tick += 1
        zeros = np.zeros(n)
        return Decision(
            command=cmd,
            branch=np.zeros(n, np.int8),
            R=np.full(n, np.inf),
            Phi=zeros,
            phi=np.full(n, np.nan),
            Psi=zeros,
            D=zeros,
            special=np.zeros(n, np.int8),
        )


def constant(*per_robot: tuple[float, float]) -> Scripted:
    return Scripted(lambda k, n: np.array(per_robot))


def scenario(robots, time_limit=150.0, **bodies) -> Scenario:
    return Scenario(name="t", time_limit=time_limit, robots=robots, **bodies)


def ceil_ticks(distance: Fraction, per_tick: Fraction) -> int:
    """Smallest k with k * per_tick >= distance (exact)."""
    return math.ceil(distance / per_tick)


# --------------------------------------------------------------------------- straight lines


@given(
    d=st.decimals(min_value="5.0", max_value="60.0", places=2),
    angle=st.sampled_from([0.0, 30.0, 90.0, -135.0]),
)
def test_straight_line_at_full_speed_closed_form(d, angle):
    """Full speed from the first tick: arrival tick, path, SPL and extra time exactly."""
    dist = Fraction(d)
    step = V_MAX * DT  # 0.4 units per tick
    shortest = dist - 1  # goal tolerance 1
    assume(abs(float(shortest / step) - round(float(shortest / step))) > 1e-6)
    k = ceil_ticks(shortest, step)
    a = math.radians(angle)
    start = (50.0, 50.0)
    target = (50.0 + float(dist) * math.cos(a), 50.0 + float(dist) * math.sin(a))
    traj = run(
        scenario([{"name": "R1", "start": start, "target": target}]),
        UNLIMITED,
        controller=constant((1.0, 1.0)),
    )
    (m,) = robot_metrics(traj)
    path = float(k * step)
    assert m["success"] == 1 and m["collision"] == 0 and m["timeout"] == 0
    assert m["time_to_goal"] == pytest.approx(float(k * DT), abs=1e-9)
    assert m["straight_line"] == pytest.approx(float(dist), abs=1e-9)
    assert m["shortest_path"] == pytest.approx(float(shortest), abs=1e-9)
    assert m["path_length"] == pytest.approx(path, abs=1e-9)
    assert m["path_ratio"] == pytest.approx(path / float(shortest), rel=1e-9)
    assert m["path_ratio"] == pytest.approx(1.0, abs=float(step / shortest))
    assert m["spl"] == pytest.approx(float(shortest) / path, rel=1e-9)
    assert m["straight_time"] == pytest.approx(float(shortest / V_MAX), abs=1e-12)
    extra = float(k * DT - shortest / V_MAX)
    assert m["extra_time"] == pytest.approx(extra, abs=1e-9)
    assert 0.0 <= m["extra_time"] < float(DT) + 1e-9
    assert m["time_limit"] == pytest.approx(max(30.0, 3 * float(dist) / 4.0))
    assert m["mean_abs_accel"] == pytest.approx(0.0, abs=1e-9)
    assert m["mean_abs_angular_accel"] == pytest.approx(0.0, abs=1e-9)
    assert m["min_clearance"] is None  # alone in an empty, unwalled world
    assert m["danger_fraction"] == 0.0
    assert m["collision_with"] is None and m["collision_time"] is None


def test_acceleration_ramp_smoothness_and_extra_time():
    """With a_max = 8 units/s^2 the wheels ramp 0.8, 1.6, ... 4.0 units/s over 5 ticks."""
    dist = Fraction(3013, 100)  # 30.13 units
    shortest = dist - 1
    speeds = [min(Fraction(8, 10) * (j + 1), V_MAX) for j in range(1000)]
    covered, k = Fraction(0), 0
    while covered < shortest:
        covered += speeds[k] * DT
        k += 1
    traj = run(
        scenario([{"name": "R1", "start": (10, 10), "target": (10 + float(dist), 10)}]),
        Config(),
        controller=constant((1.0, 1.0)),
    )
    (m,) = robot_metrics(traj)
    assert m["success"] == 1
    assert m["time_to_goal"] == pytest.approx(float(k * DT), abs=1e-9)
    assert m["path_length"] == pytest.approx(float(covered), abs=1e-9)
    # k active ticks, k - 1 changes, four of them +0.8 units/s in 0.1 s = 8 units/s^2.
    assert m["mean_abs_accel"] == pytest.approx(4 * 8.0 / (k - 1), rel=1e-9)
    assert m["mean_abs_angular_accel"] == pytest.approx(0.0, abs=1e-12)
    assert m["extra_time"] == pytest.approx(float(k * DT - shortest / V_MAX), abs=1e-9)


def test_chattering_turns_give_the_angular_smoothness_and_a_timeout():
    """Alternating left and right arcs: |d omega| = 2 * 0.25 rad/s every tick; no arrival."""
    chatter = Scripted(lambda k, n: [[0.5, 1.0]] if k % 2 == 0 else [[1.0, 0.5]])
    s = scenario([{"name": "R1", "start": (0, 0), "target": (200, 0)}], time_limit=5.0)
    traj = run(s, UNLIMITED, controller=chatter)
    (m,) = robot_metrics(traj)
    # omega = (v_R - v_L) / L = +-(2 units/s) / 8 = +-0.25 rad/s; v = 3 units/s.
    assert m["mean_abs_angular_accel"] == pytest.approx(0.5 / 0.1, rel=1e-9)
    assert m["mean_abs_accel"] == pytest.approx(0.0, abs=1e-9)
    assert (m["success"], m["collision"], m["timeout"]) == (0, 0, 1)
    assert m["time_to_goal"] is None and m["extra_time"] is None and m["path_ratio"] is None
    assert m["spl"] == 0.0
    # 50 arcs of radius v/omega = 12, each of chord 2 * 12 * sin(omega dt / 2).
    assert m["path_length"] == pytest.approx(50 * 24 * math.sin(0.0125), rel=1e-12)


# --------------------------------------------------------------------------- collisions


def _one_robot_into(bodies: dict) -> dict:
    """R1 drives from (0, 50) along +x at 4 units/s into a body; returns its metrics."""
    s = scenario([{"name": "R1", "start": (0, 50), "target": (90, 50)}], **bodies)
    traj = run(s, UNLIMITED, controller=constant((1.0, 1.0)))
    (m,) = robot_metrics(traj)
    return m


def test_collision_with_a_static_disk_closed_form():
    m = _one_robot_into({"static_obstacles": [{"name": "O1", "center": (20.25, 50), "radius": 4}]})
    # gap_k = 20.25 - 0.4 k - 4 - 4 < 0 first at k = 31, where it is -0.15.
    assert (m["success"], m["collision"], m["timeout"]) == (0, 1, 0)
    assert (m["collision_robot"], m["collision_static"], m["collision_moving"]) == (0, 1, 0)
    assert m["collision_with"] == "O1"
    assert m["collision_time"] == pytest.approx(3.1)
    assert m["min_clearance"] == pytest.approx(-0.15, abs=1e-9)
    assert m["path_length"] == pytest.approx(31 * 0.4, abs=1e-9)
    assert m["time_to_goal"] is None and m["spl"] == 0.0
    # active ticks 0..30; clearance 12.25 - 0.4 k < 5 for k >= 19: 12 of 31.
    assert m["danger_fraction"] == pytest.approx(12 / 31)


def test_a_wall_counts_as_static():
    wall = {"walls": [{"name": "W1", "a": (20.2, 30), "b": (20.2, 70)}]}
    m = _one_robot_into(wall)
    # gap_k = 20.2 - 0.4 k - 4 < 0 first at k = 41.
    assert (m["collision"], m["collision_static"], m["collision_with"]) == (1, 1, "W1")
    assert m["collision_time"] == pytest.approx(4.1)


def test_collision_with_a_moving_obstacle_closed_form():
    # M1 starts at x = 40 and moves towards the robot at 0.25 v_max = 1 unit/s.
    moving = {
        "moving_obstacles": [
            {"name": "M1", "radius": 3.3, "vertices": [(40, 50), (30, 50)], "speeds": [0.25]}
        ]
    }
    m = _one_robot_into(moving)
    # gap_k = (40 - 0.1 k) - 0.4 k - 3.3 - 4 = 32.7 - 0.5 k < 0 first at k = 66.
    assert (m["collision_robot"], m["collision_static"], m["collision_moving"]) == (0, 0, 1)
    assert m["collision_with"] == "M1"
    assert m["collision_time"] == pytest.approx(6.6)
    assert m["min_clearance"] == pytest.approx(32.7 - 33.0, abs=1e-9)


def test_head_on_robots_both_collide_with_a_robot_and_run_rates():
    s = scenario(
        [
            {"name": "R1", "start": (10, 50), "target": (90, 50)},
            {"name": "R2", "start": (90.2, 50), "target": (10, 50)},
            {"name": "R3", "start": (10, 10), "target": (30.5, 10)},
        ]
    )
    traj = run(s, UNLIMITED, controller=constant((1, 1), (1, 1), (1, 1)))
    m1, m2, m3 = robot_metrics(traj)
    # gap_k = 80.2 - 0.8 k - 8 < 0 first at k = 91.
    for m, other in ((m1, "R2"), (m2, "R1")):
        assert (m["collision"], m["collision_robot"], m["collision_with"]) == (1, 1, other)
        assert m["collision_time"] == pytest.approx(9.1)
    assert m3["success"] == 1
    r = run_metrics(traj)
    assert r["n_robots"] == 3 and r["success"] == 0
    assert r["success_rate"] == pytest.approx(1 / 3)
    assert r["collision_rate"] == pytest.approx(2 / 3)
    assert r["collision_robot_rate"] == pytest.approx(2 / 3)
    assert r["collision_static_rate"] == r["collision_moving_rate"] == r["timeout_rate"] == 0
    assert r["mean_time_to_goal"] == m3["time_to_goal"]
    assert r["mean_spl"] == pytest.approx(m3["spl"] / 3)
    assert r["min_clearance"] == min(m1["min_clearance"], m2["min_clearance"])
    assert r["sim_time"] == pytest.approx(traj.t[-1]) and r["ticks"] == traj.t.size - 1


@pytest.mark.parametrize(
    ("kind", "expected"),
    [
        ("robot", (1, 0, 0)),
        ("static", (0, 1, 0)),
        ("wall", (0, 1, 0)),
        ("polygon", (0, 1, 0)),
        ("moving", (0, 0, 1)),
    ],
)
def test_every_body_kind_falls_in_one_collision_class(kind, expected):
    s = scenario(
        [{"name": "R1", "start": (0, 50), "target": (90, 50)}],
        static_obstacles=[{"name": "O1", "center": (20.2, 50), "radius": 4}],
    )
    traj = run(s, UNLIMITED, controller=constant((1.0, 1.0)))
    (event,) = traj.events
    relabelled = dataclasses.replace(traj, events=(dataclasses.replace(event, other_kind=kind),))
    (m,) = robot_metrics(relabelled)
    assert (m["collision_robot"], m["collision_static"], m["collision_moving"]) == expected
    assert m["collision"] == 1


# --------------------------------------------------------------------------- timeouts


def test_arrival_after_the_robots_own_limit_is_a_timeout():
    """R1 (0.4 units/s) arrives at 32.6 s, after its 30 s limit; R2 never moves."""
    s = scenario(
        [
            {"name": "R1", "start": (0, 0), "target": (14.02, 0)},
            {"name": "R2", "start": (0, 50), "target": (60, 50)},
        ],
        time_limit=40.0,
    )
    traj = run(s, UNLIMITED, controller=constant((0.1, 0.1), (0.0, 0.0)))
    assert [e.kind for e in traj.events] == ["arrived"]
    assert traj.events[0].time == pytest.approx(32.6)  # ceil(13.02 / 0.04) = 326 ticks
    assert summarize(traj)["robots"][0]["outcome"] == "arrived"  # SPEC §10 view: whole run
    m1, m2 = robot_metrics(traj)
    assert m1["time_limit"] == pytest.approx(30.0)
    assert (m1["success"], m1["collision"], m1["timeout"]) == (0, 0, 1)
    assert m1["time_to_goal"] is None and m1["spl"] == 0.0
    assert m1["path_length"] == pytest.approx(300 * 0.04, abs=1e-9)  # up to its deadline
    # R2's limit is 3 * 60 / 4 = 45 s > the run's 40 s: judged up to the end of the run.
    assert m2["time_limit"] == pytest.approx(45.0)
    assert (m2["success"], m2["timeout"], m2["path_length"]) == (0, 1, 0.0)
    assert m2["mean_abs_accel"] == 0.0
    assert run_metrics(traj)["timeout_rate"] == 1.0

    # decisions: R1 was active at rows 0..325, R2 at every row but the last (400).
    assert decisions_made(traj) == 326 + 400
    timed = dataclasses.replace(traj, controller_seconds=0.726)
    assert robot_metrics(timed)[0]["decision_time_us"] == pytest.approx(1000.0)
    assert run_metrics(timed)["decision_time_us"] == pytest.approx(1000.0)
    untimed = dataclasses.replace(traj, controller_seconds=float("nan"))
    assert run_metrics(untimed)["decision_time_us"] is None


def test_time_limit_rule():
    assert time_limit_for(10.0, 4.0) == 30.0
    assert time_limit_for(80.0, 4.0) == pytest.approx(60.0)


# --------------------------------------------------------------------------- danger fraction


@pytest.fixture(scope="module")
def straight_run():
    s = scenario([{"name": "R1", "start": (0, 0), "target": (25.2, 0)}])
    return run(s, UNLIMITED, controller=constant((1.0, 1.0)))  # arrives at row 61


@given(st.lists(st.floats(min_value=-1.0, max_value=40.0), min_size=62, max_size=62))
def test_danger_fraction_on_a_constructed_clearance_series(straight_run, series):
    traj = straight_run
    assert traj.t.size == 62 and traj.events[0].time == pytest.approx(6.1)
    c = np.array(series)[:, None]
    (m,) = robot_metrics(dataclasses.replace(traj, clearance=c))
    # brute force: the 61 active ticks 0..60, clearance at the start of each tick
    in_danger = 0
    for k in range(61):
        if series[k] < DANGER_DISTANCE:
            in_danger += 1
    assert m["danger_fraction"] == pytest.approx(in_danger / 61)
    assert m["min_clearance"] == min(series)  # rows 0..61 (the arrival state included)


# --------------------------------------------------------------------------- real planners


@pytest.fixture(scope="module")
def planner_runs():
    from fuzzynav.families import generate

    out = []
    for planner in ("fuzzy", "goal"):
        for seed in (0, 1):
            s = generate("circle", seed, n=3, radius=20.0)
            out.append(run(s, Config(), seed=seed, controller=planner))
    return out


def test_metrics_are_consistent_with_the_log_and_summarize(planner_runs):
    for traj in planner_runs:
        summary = {r["name"]: r for r in summarize(traj)["robots"]}
        rows = robot_metrics(traj)
        assert [r["robot"] for r in rows] == list(traj.robot_names)
        for r in rows:
            assert set(r) == {"robot", *ROBOT_METRICS}
            assert r["success"] + r["collision"] + r["timeout"] == 1
            assert (
                r["collision"]
                == r["collision_robot"] + r["collision_static"] + r["collision_moving"]
            )
            old = summary[r["robot"]]
            assert r["path_length"] <= old["path_length"] + 1e-9
            if r["success"]:
                assert old["outcome"] == "arrived"
                assert r["time_to_goal"] == old["time_to_goal"]
                assert r["time_to_goal"] <= r["time_limit"]
                assert r["path_ratio"] >= 1.0 - 1e-12  # no arriving path is shorter than ell
                assert 0.0 < r["spl"] <= 1.0
                assert r["spl"] == pytest.approx(1.0 / r["path_ratio"])
            if r["collision"]:
                assert old["outcome"] == "collided"
                assert r["collision_with"] == old["collision"]["with"]
                assert r["min_clearance"] < 0.0
            assert 0.0 <= r["danger_fraction"] <= 1.0
        run_row = run_metrics(traj)
        assert set(run_row) == set(RUN_METRICS)
        assert run_row["success"] == int(all(r["success"] for r in rows))


def test_goal_seeker_collides_on_the_circle_and_fuzzy_does_not(planner_runs):
    fuzzy, goal = planner_runs[:2], planner_runs[2:]
    for traj in goal:
        rows = robot_metrics(traj)
        assert all(r["collision_robot"] == 1 for r in rows)
    for traj in fuzzy:
        assert run_metrics(traj)["collision_rate"] == 0.0


def test_values_have_their_sqlite_types(planner_runs):
    kinds = {"INTEGER": (int,), "REAL": (float,), "TEXT": (str,)}
    for traj in planner_runs:
        for row, spec in [
            *((r, ROBOT_METRICS) for r in robot_metrics(traj)),
            (run_metrics(traj), RUN_METRICS),
        ]:
            for key, sql in spec.items():
                v = row[key]
                assert v is None or (type(v) in kinds[sql]), (key, v)


def test_same_seed_same_metrics_except_timing():
    from fuzzynav.families import generate

    s = generate("circle", 2, n=3, radius=20.0)
    a, b = (run(s, Config(), seed=2) for _ in range(2))
    strip = [{k: v for k, v in r.items() if k != "decision_time_us"} for r in robot_metrics(a)]
    assert strip == [
        {k: v for k, v in r.items() if k != "decision_time_us"} for r in robot_metrics(b)
    ]


def test_event_helper_only_counts_the_first_stop():
    """A later event of a robot (it cannot happen in the simulator) does not change it."""
    s = scenario([{"name": "R1", "start": (0, 0), "target": (25.2, 0)}])
    traj = run(s, UNLIMITED, controller=constant((1.0, 1.0)))
    later = Event(7.0, "R1", "collision", "X", "static")
    (m,) = robot_metrics(dataclasses.replace(traj, events=(*traj.events, later)))
    assert m["success"] == 1 and m["collision"] == 0


# --------------------------------------------------------------------------- subsampled logs
#
# A hand-made log whose rows are the ticks 0, 4, 10, 15 and 17 (uneven on purpose, as
# log_every = k gives 0, k, 2k, ... and the final tick): every metric has a closed form
# in which row j stands for the ticks from its own up to the next row's.

HAND_TICKS = [0, 4, 10, 15, 17]


def hand_log() -> Trajectory:
    """R1 (start (0, 0), target (6, 0)) arrives at tick 13 (t = 1.3 s), after the row at
    tick 10 and before the row at tick 15; R2 stands still and times out at the end."""
    cfg = Config()
    s = scenario(
        [
            {"name": "R1", "start": (0, 0), "target": (6, 0)},
            {"name": "R2", "start": (0, 50), "target": (50, 50)},
        ],
        time_limit=1.7,
    )
    t_rows = len(HAND_TICKS)
    pose = np.zeros((t_rows, 2, 3))
    pose[:, 0, 0] = [0.0, 1.6, 4.0, 5.2, 5.2]  # R1 stops at its arrival (x = 5.2)
    pose[:, 1, :2] = (0.0, 50.0)
    wheels = np.zeros((t_rows, 2, 2))
    wheels[:, 0] = [[0, 0], [1, 3], [4, 4], [0, 0], [0, 0]]  # v = 0, 2, 4; omega = 0, 1/4, 0
    clearance = np.array([[10.0, 20.0], [4.0, 20.0], [6.0, 20.0], [3.0, 2.0], [3.0, 20.0]])
    branch = np.array([[OA, TO], [TO, OA], [OA_SPECIAL, TO], [ARRIVED, TO], [ARRIVED, TO]])
    zeros = np.zeros((t_rows, 2))
    return Trajectory(
        scenario=s,
        config=cfg,
        seed=0,
        robot_names=("R1", "R2"),
        obstacle_names=(),
        t=np.array(HAND_TICKS) * cfg.dt,
        pose=pose,
        odom=pose.copy(),
        wheels=wheels,
        command=wheels / cfg.robot.v_max,
        readings=np.full((t_rows, 2, 16), cfg.sensors.range),
        R=np.full((t_rows, 2), np.inf),
        Phi=zeros,
        phi=np.full((t_rows, 2), np.nan),
        Psi=zeros,
        D=zeros,
        branch=branch.astype(np.int8),
        special=np.zeros((t_rows, 2), np.int8),
        obstacles=np.zeros((t_rows, 0, 2)),
        clearance=clearance,
        events=(Event(round(13 * cfg.dt, 9), "R1", "arrived"),),
        controller_seconds=0.003,
    )


def test_row_ticks_of_a_hand_made_log():
    np.testing.assert_array_equal(row_ticks(hand_log()), HAND_TICKS)


def test_decisions_made_counts_ticks_not_rows():
    # R1 active at ticks 0..12, R2 at 0..16 (not the final tick 17): 13 + 17. Counting
    # rows as ticks gave min(13, 4) + 4 = 8.
    assert decisions_made(hand_log()) == 13 + 17
    assert decision_time_us(hand_log()) == pytest.approx(0.003 / 30 * 1e6)


def test_smoothness_uses_the_real_time_between_rows():
    wheels = np.array([[0.0, 0.0], [1.0, 3.0], [4.0, 4.0]])  # v = 0, 2, 4; omega = 0, 1/4, 0
    # ticks 0, 4, 10: |dv| = 2 over 0.4 s and 2 over 0.6 s; total variation 4 over 1.0 s
    accel, angular = smoothness(wheels, 8.0, 0.1, ticks=[0, 4, 10])
    assert accel == pytest.approx(4.0 / 1.0, rel=1e-12)
    assert angular == pytest.approx(0.5 / 1.0, rel=1e-12)
    # consecutive ticks (the default): the same changes over 0.1 s each
    assert smoothness(wheels, 8.0, 0.1) == pytest.approx((20.0, 2.5), rel=1e-12)
    assert smoothness(wheels[:1], 8.0, 0.1, ticks=[3]) == (None, None)
    with pytest.raises(ValueError, match="ticks"):
        smoothness(wheels, 8.0, 0.1, ticks=[0, 4, 4])


def test_robot_metrics_of_a_hand_made_subsampled_log():
    r1, r2 = robot_metrics(hand_log())
    assert (r1["success"], r1["collision"], r1["timeout"]) == (1, 0, 0)
    assert r1["time_to_goal"] == pytest.approx(1.3)
    assert r1["extra_time"] == pytest.approx(1.3 - 5.0 / 4.0)
    # path: chords up to the first row at or after the arrival (tick 15), where R1 stands
    assert r1["path_length"] == pytest.approx(5.2)
    assert r1["spl"] == pytest.approx(5.0 / 5.2)
    # window ticks 0..13: rows at ticks 0, 4, 10 (clearances 10, 4, 6), not the 3 at 15
    assert r1["min_clearance"] == pytest.approx(4.0)
    # active ticks 0..12: row 4 (clearance 4 < 5) stands for ticks 4..9: 6 of 13
    assert r1["danger_fraction"] == pytest.approx(6 / 13)
    # rows at ticks 0, 4, 10 (< 13): v 0 -> 2 -> 4 over 1.0 s, omega 0 -> 1/4 -> 0
    assert r1["mean_abs_accel"] == pytest.approx(4.0)
    assert r1["mean_abs_angular_accel"] == pytest.approx(0.5)
    assert r1["decision_time_us"] == pytest.approx(100.0)

    assert (r2["success"], r2["timeout"], r2["path_length"]) == (0, 1, 0.0)
    assert r2["time_limit"] == pytest.approx(37.5)  # judged up to the end, tick 17
    assert r2["min_clearance"] == pytest.approx(2.0)
    assert r2["danger_fraction"] == pytest.approx(2 / 17)  # row 15 stands for ticks 15, 16
    assert r2["mean_abs_accel"] == 0.0

    run_row = run_metrics(hand_log())
    assert run_row["ticks"] == 17 and run_row["sim_time"] == pytest.approx(1.7)
    assert run_row["decision_time_us"] == pytest.approx(100.0)


def test_summarize_oa_fractions_weigh_rows_by_their_ticks():
    r1, r2 = summarize(hand_log())["robots"]
    # R1 active ticks 0..12: OA row 0 (ticks 0..3), TO row 4 (4..9), OA+special row 10
    # (10..12): OA or OA+special 4 + 3 of 13, OA+special 3 of 13
    assert r1["oa_fraction"] == pytest.approx(7 / 13)
    assert r1["special_fraction"] == pytest.approx(3 / 13)
    # R2 active ticks 0..16: OA row 4 stands for ticks 4..9
    assert r2["oa_fraction"] == pytest.approx(6 / 17)
    assert r1["outcome"] == "arrived" and r2["outcome"] == "timed_out"
