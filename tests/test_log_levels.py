"""Log levels: every tick, every k-th tick, outcomes only (simulate.run(log_every=...))."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fuzzynav.io import load_scenario
from fuzzynav.metrics import (
    DANGER_DISTANCE,
    decision_time_us,
    decisions_made,
    robot_metrics,
    run_metrics,
    summarize,
)
from fuzzynav.runlog import load_run, save_run
from fuzzynav.simulate import run
from fuzzynav.trajectory import ARRAY_FIELDS, OA, OA_SPECIAL


@pytest.fixture(scope="module")
def full():
    return run(load_scenario("paper-dynamic"))


@pytest.mark.parametrize("every", [2, 7, 10, 1000])
def test_every_k_logs_exactly_the_k_th_rows_of_the_full_log_plus_the_end(full, every):
    sub = run(load_scenario("paper-dynamic"), log_every=every)
    n_rows = len(full.t)
    rows = sorted(set(range(0, n_rows, every)) | {n_rows - 1})
    for name in ARRAY_FIELDS:
        np.testing.assert_array_equal(getattr(sub, name), getattr(full, name)[rows], err_msg=name)
    assert sub.events == full.events


def test_outcomes_only_keeps_first_and_final_state_and_every_event(full):
    out = run(load_scenario("paper-dynamic"), log_every=0)
    for name in ARRAY_FIELDS:
        np.testing.assert_array_equal(getattr(out, name), getattr(full, name)[[0, -1]])
    assert out.events == full.events
    m_out, m_full = out.metrics(), full.metrics()
    for a, b in zip(m_out["robots"], m_full["robots"], strict=True):
        assert a["outcome"] == b["outcome"]
        assert a["time_to_goal"] == b["time_to_goal"]


def test_subsampled_log_round_trips_through_the_run_directory(tmp_path):
    sub = run(load_scenario("paper-static"), log_every=25)
    save_run(sub, tmp_path)
    back = load_run(tmp_path)
    for name in ARRAY_FIELDS:
        np.testing.assert_array_equal(getattr(back, name), getattr(sub, name), err_msg=name)


def test_negative_log_every_is_refused():
    with pytest.raises(ValueError, match="log_every"):
        run(load_scenario("paper-static"), log_every=-1)


# --------------------------------------------------------------------------- metrics
#
# The metrics of one run logged at every tick (k = 1), every 5th tick and outcomes only
# (k = 0). Outcomes, times, limits and decision counts come from the events: exact at
# every level. What is computed from rows is an approximation, bounded below with the
# tolerance each bound needs; the bounds are derived in the comments from the motion
# limits (wheel speeds |v_L|, |v_R| <= v_max, so a robot moves <= v_max dt and turns
# <= 2 v_max dt / L per tick) and from the full log itself.

EXACT_ROBOT = (
    "success",
    "collision",
    "collision_robot",
    "collision_static",
    "collision_moving",
    "collision_with",
    "collision_time",
    "timeout",
    "time_limit",
    "time_to_goal",
    "straight_line",
    "shortest_path",
    "straight_time",
    "extra_time",
)
EXACT_RUN = (
    "n_robots",
    "success",
    "success_rate",
    "collision_rate",
    "timeout_rate",
    "mean_time_to_goal",
    "sim_time",
    "ticks",
)
K = 5


@pytest.fixture(scope="module")
def every5():
    return run(load_scenario("paper-dynamic"), log_every=K)


@pytest.fixture(scope="module")
def outcomes_only():
    return run(load_scenario("paper-dynamic"), log_every=0)


@pytest.mark.parametrize("level", ["every5", "outcomes_only"])
def test_exact_metrics_agree_at_every_log_level(full, level, request):
    sub = request.getfixturevalue(level)
    assert (
        decisions_made(sub)
        == decisions_made(full)
        == sum(int(np.sum(full.branch[:-1, i] <= OA_SPECIAL)) for i in range(full.n_robots))
    )  # and the full count is the number of active rows of the full log
    for a, b in zip(robot_metrics(sub), robot_metrics(full), strict=True):
        assert {key: a[key] for key in EXACT_ROBOT} == {key: b[key] for key in EXACT_ROBOT}
    ra, rb = run_metrics(sub), run_metrics(full)
    assert {key: ra[key] for key in EXACT_RUN} == {key: rb[key] for key in EXACT_RUN}
    # the controller's time per decision: the same count divides it (was ~5x off at k = 5)
    timed = [dataclasses.replace(x, controller_seconds=1.5) for x in (sub, full)]
    assert decision_time_us(timed[0]) == decision_time_us(timed[1]) is not None
    for a, b in zip(summarize(sub)["robots"], summarize(full)["robots"], strict=True):
        assert (a["outcome"], a["time_to_goal"]) == (b["outcome"], b["time_to_goal"])


def _window(full, i):
    """Robot i's window in the full log: its stop tick (all of paper-dynamic's arrive)."""
    (event,) = [e for e in full.events if e.robot == full.robot_names[i]]
    assert event.kind == "arrived"
    return round(event.time / full.dt)


def test_row_metrics_of_every_kth_tick_are_bounded_approximations(full, every5):
    cfg = full.config
    v_max, dt, wheel_base = cfg.robot.v_max, cfg.dt, cfg.robot.wheel_base
    fastest_other = max(
        [v_max, *(max(o.segment_speeds()) * v_max for o in full.scenario.moving_obstacles)]
    )
    sub_rows, full_rows = robot_metrics(every5), robot_metrics(full)
    for i, (a, b) in enumerate(zip(sub_rows, full_rows, strict=True)):
        end = _window(full, i)
        # Path: chords are no longer than the path (triangle inequality). Over K ticks the
        # heading turns by at most w = K dt 2 v_max / L, so every tangent lies within w/2
        # of the mean direction and the chord is >= cos(w / 2) times the path.
        w = K * dt * 2 * v_max / wheel_base
        assert b["path_length"] * math.cos(w / 2) <= a["path_length"] <= b["path_length"] + 1e-9
        # Minimum clearance: over a subset of the rows, so >= the full one. The full
        # minimum is at some tick j <= end; the row at tick K floor(j / K) is logged, at most
        # K - 1 ticks earlier, and clearance changes by at most (v_max + fastest other
        # body) dt per tick.
        slack = (K - 1) * dt * (v_max + fastest_other)
        assert b["min_clearance"] <= a["min_clearance"] <= b["min_clearance"] + slack
        # Danger fraction: a tick is misjudged only if the danger state changed between
        # the row standing for it and the tick, so each change of state in the full log
        # misjudges at most K - 1 ticks.
        danger = full.clearance[: end + 1, i] < DANGER_DISTANCE
        changes = int(np.count_nonzero(danger[1:] != danger[:-1]))
        bound = (K - 1) * changes / end
        assert abs(a["danger_fraction"] - b["danger_fraction"]) <= bound + 1e-12
        # Smoothness: the change between two rows is the sum of the per-tick changes
        # between them, so (triangle inequality) the summed |dv| of the K-tick rows is at
        # most that of the full log over the same ticks: a lower bound, not an estimate
        # (oscillations within K ticks cancel).
        last_row_tick = K * ((end - 1) // K)  # last row of the subsampled log before end
        v_full = full.wheels[: last_row_tick + 1, i].mean(axis=1)
        tv_full = float(np.abs(np.diff(v_full)).sum())
        assert 0.0 < a["mean_abs_accel"] <= tv_full / (last_row_tick * dt) + 1e-9
    # summarize's OA fraction: the same argument as the danger fraction, per OA change
    for i, (a, b) in enumerate(
        zip(summarize(every5)["robots"], summarize(full)["robots"], strict=True)
    ):
        end = _window(full, i)
        in_oa = np.isin(full.branch[:end, i], (OA, OA_SPECIAL))
        changes = int(np.count_nonzero(in_oa[1:] != in_oa[:-1]))
        assert abs(a["oa_fraction"] - b["oa_fraction"]) <= (K - 1) * changes / end + 1e-12


def test_outcomes_only_row_metrics_are_bounds(full, outcomes_only):
    for a, b in zip(robot_metrics(outcomes_only), robot_metrics(full), strict=True):
        assert a["path_length"] <= b["path_length"]  # the chord from start to stop
        assert a["min_clearance"] >= b["min_clearance"]  # the first row only
        assert a["mean_abs_accel"] is None  # one row of wheel speeds: no change to see
