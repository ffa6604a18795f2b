"""Baseline local planners (issue 4): goal, apf, vfh, dwa, orca, orca-oracle.

Outcomes are checked on headless runs with fixed seeds; the planners' pure parts are
checked against independent oracles (finite-difference gradients, brute-force
sampling of arcs, loop implementations of VFH+'s valley rules, grid search).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from fuzzynav.cli import main
from fuzzynav.config import Config, SensorParams
from fuzzynav.controllers import controller_names, make_controller
from fuzzynav.controllers import dwa as dwa_mod
from fuzzynav.controllers import orca as orca_mod
from fuzzynav.controllers.baselines import (
    ApfParams,
    OdometryVelocity,
    VfhParams,
    apf_force,
    sensed_points,
    unicycle_to_command,
    vfh_histogram,
    vfh_select,
)
from fuzzynav.kinematics import arc_step, body_velocity
from fuzzynav.scenario import Scenario
from fuzzynav.sensors import read_sensors
from fuzzynav.simulate import run
from fuzzynav.trajectory import OA, TO

BASELINES = ["goal", "apf", "vfh", "dwa", "orca", "orca-oracle"]
AVOIDERS = [b for b in BASELINES if b != "goal"]


def scenario(robots, static=(), time_limit=80.0):
    return Scenario(
        name="test", robots=list(robots), static_obstacles=list(static), time_limit=time_limit
    )


def robot(name, start, target, **kw):
    return {"name": name, "start": start, "target": target, **kw}


def assert_arrived_without_collision(traj):
    m = traj.metrics()
    assert not [e for e in traj.events if e.kind == "collision"], traj.events
    assert m["success"], m["robots"]
    assert np.nanmin(traj.clearance, initial=np.inf) > 0
    tol = traj.config.navigator.goal_tolerance
    final = traj.pose[-1, :, :2]
    target = np.array([r.target for r in traj.scenario.robots])
    assert np.all(np.hypot(*(final - target).T) <= tol + 1e-9)
    return m


def test_every_baseline_is_registered_and_only_the_oracle_sees_truth():
    assert set(BASELINES) <= set(controller_names())
    cfg = Config()
    for name in BASELINES:
        ctrl = make_controller(name, cfg)
        assert bool(getattr(ctrl, "needs_truth", False)) == (name == "orca-oracle")
        doc = type(ctrl).__doc__ or ""
        assert any(year in doc for year in ("1986", "1997", "1998", "2009")) or name == "goal"
    assert "oracle" in (type(make_controller("orca-oracle", cfg)).__doc__ or "").lower()


# -- outcomes -----------------------------------------------------------------------------


@pytest.mark.parametrize("name", BASELINES)
@pytest.mark.parametrize("heading", [None, 180.0])
def test_reaches_its_goal_in_an_empty_world(name, heading):
    extra = {} if heading is None else {"heading": heading}
    traj = run(scenario([robot("R1", (0, 0), (60, 20), **extra)]), controller=name)
    m = assert_arrived_without_collision(traj)
    assert m["robots"][0]["path_ratio"] < 1.3
    # nothing to avoid: the branch is TO on every active tick
    assert np.all(traj.branch[:-1, 0] == TO)
    # the fuzzy diagnostics that do not exist for a baseline are neutral
    assert np.all(np.isinf(traj.R[:-1])) and np.all(traj.Phi[:-1] == 0)
    assert np.all(np.isnan(traj.phi[:-1])) and np.all(traj.special == 0)


@pytest.mark.parametrize("name", BASELINES)
def test_diagnostics_D_and_Psi_follow_the_odometry_pose(name):
    traj = run(scenario([robot("R1", (0, 0), (60, 20), heading=90.0)]), controller=name)
    k = np.arange(len(traj.t) - 1)
    odom = traj.odom[k, 0]
    dx, dy = 60 - odom[:, 0], 20 - odom[:, 1]
    np.testing.assert_allclose(traj.D[k, 0], np.hypot(dx, dy) / 4.0, rtol=1e-12)
    psi = np.degrees(odom[:, 2] - np.arctan2(dy, dx))
    np.testing.assert_allclose(np.mod(traj.Psi[k, 0] - psi + 180, 360) - 180, 0, atol=1e-9)


DISK = {"name": "O1", "center": (40, 0), "radius": 6}


def test_the_disk_really_blocks_the_straight_line():
    # the floor drives straight into it: the avoidance tests below are not vacuous
    traj = run(scenario([robot("R1", (0, 0), (80, 0))], [DISK]), controller="goal")
    assert [e.other for e in traj.events if e.kind == "collision"] == ["O1"]


@pytest.mark.parametrize("name", AVOIDERS)
def test_avoids_a_single_static_disk_on_its_straight_line(name):
    traj = run(scenario([robot("R1", (0, 0), (80, 0))], [DISK]), controller=name)
    assert_arrived_without_collision(traj)
    # it went round: at the disk's x it was off the line by more than both radii
    near = np.abs(traj.pose[:, 0, 0] - 40) < 1.0
    assert np.abs(traj.pose[near, 0, 1]).min() > 9.0
    assert (traj.branch[:, 0] == OA).any()


def test_orca_oracle_eight_agents_on_a_circle_swap_without_collision():
    robots = []
    for i in range(8):
        a = 2 * math.pi * i / 8
        start = (50 + 40 * math.cos(a), 50 + 40 * math.sin(a))
        robots.append(robot(f"R{i}", start, (100 - start[0], 100 - start[1])))
    traj = run(scenario(robots, time_limit=120.0), controller="orca-oracle")
    assert_arrived_without_collision(traj)
    # they really met: at some tick every pair of robots was closer than 16 units apart
    centre_dist = np.hypot(*(traj.pose[:, :, :2] - 50).transpose(2, 0, 1))
    assert centre_dist.min(axis=0).max() < 16


def test_orca_sensed_two_robots_head_on_pass_without_collision():
    traj = run(
        scenario([robot("R1", (0, 0), (80, 0)), robot("R2", (80, 0), (0, 0))]), controller="orca"
    )
    assert_arrived_without_collision(traj)
    assert np.abs(traj.pose[:, :, 1]).max() > 4.0  # someone stepped aside
    assert (traj.branch == OA).any()


@pytest.mark.parametrize("name", ["orca", "dwa"])
def test_same_seed_gives_bit_identical_runs(name):
    s = scenario([robot("R1", (0, 0), (80, 0)), robot("R2", (80, 0), (0, 0))], [])
    a, b = run(s, controller=name, seed=3), run(s, controller=name, seed=3)
    for field in ("pose", "odom", "command", "readings"):
        assert np.array_equal(getattr(a, field), getattr(b, field))


def test_orca_oracle_refuses_to_run_without_truth():
    from fuzzynav.controllers.base import Observation

    ctrl = make_controller("orca-oracle", Config())
    ctrl.reset(1)
    obs = Observation(
        readings=np.full((1, 16), 30.0),
        odom=np.zeros((1, 3)),
        target=np.array([[10.0, 0.0]]),
        radius=np.array([4.0]),
        active=np.array([True]),
    )
    with pytest.raises(ValueError, match="truth"):
        ctrl.step(obs)


def test_cli_runs_a_baseline_and_refuses_an_unknown_one(tmp_path, capsys):
    assert main(["run", "paper-no-obstacles", "--controller", "apf", "-o", str(tmp_path / "r"),
                 "--no-figures", "-q"]) == 0  # fmt: skip
    assert main(["run", "paper-no-obstacles", "--controller", "nosuch", "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [err[0]] and err[0].startswith("fuzzynav: error: --controller: unknown")


# -- shared pieces ------------------------------------------------------------------------

speeds = st.floats(-4.0, 4.0, allow_nan=False)


@given(v=speeds, w=st.floats(-1.0, 1.0))
def test_unicycle_to_command_inverts_body_velocity_within_the_limits(v, w):
    cmd = unicycle_to_command(np.array([v]), np.array([w]), 4.0, 8.0)
    assert np.all(np.abs(cmd) <= 1.0 + 1e-12)
    v2, w2 = body_velocity(cmd * 4.0, 8.0)
    if abs(v) + abs(w) * 4.0 <= 4.0:  # reachable: exact
        assert v2[0] == pytest.approx(v, abs=1e-12) and w2[0] == pytest.approx(w, abs=1e-12)
    else:  # scaled down along the same path (same curvature)
        assert v2[0] * w == pytest.approx(w2[0] * v, abs=1e-9)


@given(wheels=st.tuples(speeds, speeds), theta=st.floats(-3.1, 3.1))
def test_odometry_velocity_recovers_the_wheel_speeds_of_an_exact_arc(wheels, theta):
    w = np.array([wheels])
    pose = np.array([[3.0, -2.0, theta]])
    v, omega = body_velocity(w, 8.0)
    est = OdometryVelocity()
    est.reset(1)
    assert est.update(pose, 0.1) == (pytest.approx([0.0]), pytest.approx([0.0]))
    v_est, w_est = est.update(arc_step(pose, v, omega, 0.1), 0.1)
    assert v_est[0] == pytest.approx(v[0], abs=1e-9)
    assert w_est[0] == pytest.approx(omega[0], abs=1e-9)


# -- APF ----------------------------------------------------------------------------------


def _numeric_gradient(f, c, h=1e-6):
    return np.array([(f(c + e) - f(c - e)) / (2 * h) for e in np.eye(2) * h])


@given(
    gap=st.floats(0.5, 17.5),
    bearing=st.floats(-math.pi, math.pi),
    goal=st.tuples(st.floats(-60, 60), st.floats(-60, 60)),
)
def test_apf_force_is_the_negative_gradient_of_khatibs_potential_for_one_point(gap, bearing, goal):
    p = ApfParams(vortex=0.0)
    r = 4.0
    c = np.array([1.0, 2.0])
    point = c + (r + gap) * np.array([math.cos(bearing), math.sin(bearing)])
    g = np.array(goal)

    def u_rep(x):  # Khatib (1986): eta/2 (1/rho - 1/rho_0)^2, rho the gap to the point
        rho = np.hypot(*(point - x)) - r
        return 0.5 * p.repulsion_gain * (1 / rho - 1 / p.influence) ** 2 if rho < p.influence else 0

    def u_att(x):  # quadratic within d*, conic beyond
        d = np.hypot(*(g - x))
        ds = p.conic_distance
        return 0.5 * d * d / ds if d <= ds else d - 0.5 * ds

    att, rep, near, _ = apf_force(
        c[None], g[None], point[None, None], np.array([[gap]]), np.array([[True]]), p
    )
    np.testing.assert_allclose(rep[0], -_numeric_gradient(u_rep, c), rtol=1e-5, atol=1e-7)
    if np.hypot(*(g - c)) > 1e-3:
        np.testing.assert_allclose(att[0], -_numeric_gradient(u_att, c), rtol=1e-5, atol=1e-7)
    assert near[0]
    # the repulsion points from the point to the robot
    away = (c - point) / np.hypot(*(c - point))
    assert np.dot(rep[0], away) == pytest.approx(np.hypot(*rep[0]))


def test_apf_vortex_adds_a_perpendicular_push_of_the_set_size_toward_the_target():
    c, g = np.array([[0.0, 0.0]]), np.array([[50.0, 10.0]])
    point = np.array([[[9.0, 0.0]]])  # 5 units ahead of the surface
    gaps, echo = np.array([[5.0]]), np.array([[True]])
    _, plain, _, _ = apf_force(c, g, point, gaps, echo, ApfParams(vortex=0.0))
    _, swirl, _, _ = apf_force(c, g, point, gaps, echo, ApfParams(vortex=0.7))
    tangent = swirl[0] - plain[0]
    assert np.dot(tangent, plain[0]) == pytest.approx(0.0, abs=1e-12)
    assert np.hypot(*tangent) == pytest.approx(0.7 * np.hypot(*plain[0]))
    assert tangent[1] > 0  # the target is up and to the left of the line: turn that way


def test_apf_points_beyond_the_influence_distance_exert_nothing():
    p = ApfParams()
    _, rep, near, _ = apf_force(
        np.zeros((1, 2)),
        np.array([[30.0, 0.0]]),
        np.array([[[4 + p.influence + 0.1, 0.0]]]),
        np.array([[p.influence + 0.1]]),
        np.array([[True]]),
        p,
    )
    assert np.all(rep == 0) and not near[0]


# -- VFH+ ---------------------------------------------------------------------------------


@given(
    gaps=st.lists(st.floats(0.0, 30.0), min_size=16, max_size=16),
    heading=st.floats(-3.1, 3.1),
)
def test_vfh_primary_histogram_matches_a_loop_over_points_and_sectors(gaps, heading):
    p = VfhParams(beam_spread=True)
    r = np.array([4.0])
    c = np.array([[5.0, -3.0]])
    readings = np.array([gaps])
    points, echo = sensed_points(c, np.array([heading]), r, readings, 30.0)
    hist = vfh_histogram(c, r, points, echo, p, 11.25)[0]
    expected = np.zeros(p.n_sectors)
    for i in range(16):
        if not echo[0, i]:
            continue
        d = np.hypot(*(points[0, i] - c[0]))
        if d >= 4 + p.window:
            continue
        m = 1 - (d / (4 + p.window)) ** 2
        gamma = math.degrees(math.asin(min(1.0, (4 + p.safety) / d))) + 11.25
        beta = math.degrees(math.atan2(*(points[0, i] - c[0])[::-1]))
        for k in range(p.n_sectors):
            if abs((k * p.sector_deg - beta + 180) % 360 - 180) <= gamma:
                expected[k] += m
    np.testing.assert_allclose(hist, expected, atol=1e-9)


def _vfh_select_by_loops(binary, kt, kh, kp, p):
    """VFH+'s candidate rules written out over explicit valleys (the oracle)."""
    n = len(binary)
    if not binary.any():
        return kt, True
    b0 = int(np.flatnonzero(binary)[0])
    runs, cur = [], []
    for j in range(1, n + 1):
        k = (b0 + j) % n
        if binary[k]:
            if cur:
                runs.append(cur)
            cur = []
        else:
            cur.append(k)
    if cur:
        runs.append(cur)
    if not runs:
        return -1, False
    half = p.wide_valley // 2
    cands = set()
    for valley in runs:  # listed clockwise-most (right) border first
        w = len(valley)
        if w <= p.wide_valley:
            cands.add(valley[w // 2])
        else:
            cands.update({valley[half], valley[w - 1 - half]})
            if kt in valley[half : w - half]:
                cands.add(kt)

    def dist(a, b):
        return min(abs(a - b), n - abs(a - b))

    def key(c):
        cost = p.mu_target * dist(c, kt) + p.mu_heading * dist(c, kh)
        return (cost + p.mu_previous * dist(c, kp), (kt - c) % n)

    return min(cands, key=key), True


@given(
    blocked=st.lists(st.booleans(), min_size=72, max_size=72),
    runs=st.integers(0, 3),
    kt=st.integers(0, 71),
    kh=st.integers(0, 71),
    kp=st.integers(0, 71),
)
def test_vfh_candidate_selection_matches_the_valley_rules_written_as_loops(
    blocked, runs, kt, kh, kp
):
    p = VfhParams()
    binary = np.array(blocked)
    for _ in range(runs):  # also long free runs (wide valleys), which random bits rarely make
        binary[(kt + 7 * _) % 72 : (kt + 7 * _) % 72 + 20] = False
    chosen, found = vfh_select(binary[None], np.array([kt]), np.array([kh]), np.array([kp]), p)
    want, ok = _vfh_select_by_loops(binary, kt, kh, kp, p)
    assert bool(found[0]) == ok
    if ok:
        assert int(chosen[0]) == want
        assert not binary[chosen[0]]


# -- DWA ----------------------------------------------------------------------------------


def _first_contact_by_sampling(pose, v, w, point, reach, t_end, steps=20000):
    """Times and body-centre distances to ``point`` along the exact arc (kinematics.arc_step)."""
    t = np.linspace(0.0, t_end, steps + 1)
    poses = arc_step(np.repeat(pose, t.size, 0), np.full(t.size, v), np.full(t.size, w), t)
    return t, np.hypot(*(poses[:, :2] - point).T)


@given(
    v=speeds,
    w=st.one_of(st.just(0.0), st.floats(-1.0, 1.0)),
    px=st.floats(-20, 20),
    py=st.floats(-20, 20),
    reach=st.floats(0.5, 8.0),
    theta=st.floats(-3.1, 3.1),
)
@example(  # a point just beyond reach ahead of a wide arc (of the DWA example below)
    v=0.199969482421875, w=-7.62939453125e-06, px=6.0, py=2.0, reach=5.0 * (1 - 1e-9), theta=0.0
)
def test_arc_contact_time_agrees_with_brute_force_sampling_of_the_arc(v, w, px, py, reach, theta):
    pose = np.array([[1.0, 2.0, theta]])
    point = np.array([px, py])
    tc = float(
        dwa_mod.arc_contact_time(
            pose[:, :2], pose[:, 2], np.array([v]), np.array([w]), point[None], reach
        )[0]
    )
    t_end = 10.0
    t, dist = _first_contact_by_sampling(pose, v, w, point, reach, t_end)
    tol = 1e-6 * (1 + reach)
    if dist[0] <= reach:
        assert tc == 0.0
        return
    before = t < min(tc, t_end)
    assert dist[before].min(initial=np.inf) >= reach - tol  # no contact before the reported time
    if tc <= t_end:  # and at that time the body is exactly at the contact distance
        at = arc_step(pose, np.array([v]), np.array([w]), tc)[0, :2]
        assert np.hypot(*(at - point)) == pytest.approx(reach, abs=1e-6 * (1 + abs(v) * tc))


@pytest.mark.parametrize("omega", [-7.62939453125e-06, 7.62939453125e-06, -1e-4, 1e-3, -1e-2])
@pytest.mark.parametrize("bearing", [0.0, 0.4, -1.2])
def test_arc_contact_time_of_a_point_just_beyond_reach_on_a_wide_arc_is_now(omega, bearing):
    # a point at exactly the contact distance, reach shrunk by _NO_NEARER as for a point
    # already at the margin, the robot driving toward it along a wide arc: the sweep to
    # contact is ~1e-12 rad, which rounding once made -1e-13 and np.mod a full turn
    pose = np.array([[0.0, 0.0, 0.0]])
    point = 5.0 * np.array([math.cos(bearing), math.sin(bearing)])
    reach = 5.0 * dwa_mod._NO_NEARER
    v = 0.199969482421875  # the wheels (0.2, 0.2 - 2**-14) of the failing DWA example
    tc = float(
        dwa_mod.arc_contact_time(
            pose[:, :2], pose[:, 2], np.array([v]), np.array([omega]), point[None], reach
        )[0]
    )
    t, dist = _first_contact_by_sampling(pose, v, omega, point, reach, 2.0)
    inside = np.flatnonzero(dist < reach)
    assert inside.size  # the arc does come nearer, so contact is within the horizon ...
    assert 0.0 <= tc <= t[inside[0]]  # ... and no later than brute force sees it
    assert dist[t < tc].min(initial=np.inf) >= reach - 1e-9  # and none before tc


@given(
    gaps=st.lists(st.floats(0.3, 30.0), min_size=16, max_size=16),
    heading=st.floats(-3.1, 3.1),
    wheels=st.tuples(speeds, speeds),
    target=st.tuples(st.floats(-50, 50), st.floats(-50, 50)),
)
@example(  # points at exactly r + gap = 5 and a wide arc (found by hypothesis)
    gaps=[1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 1.0, 2.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
    heading=0.0,
    wheels=(0.0, -6.103515625e-05),
    target=(0.0, 0.0),
)
def test_dwa_chosen_arc_never_predicts_a_collision_with_the_sensed_points(
    gaps, heading, wheels, target
):
    cfg, p = Config(), dwa_mod.DwaParams()
    rob = cfg.robot
    c = np.array([[0.0, 0.0]])
    r = np.array([4.0])
    h = np.array([heading])
    readings = np.array([gaps])
    points, echo = sensed_points(c, h, r, readings, 30.0)
    w0 = np.array([wheels])
    chosen, ok, _ = dwa_mod.dwa_select(c, h, w0, np.array([target]), r, points, echo, cfg, p)
    # the choice lies in the dynamic window
    assert np.all(np.abs(chosen - w0) <= rob.accel_max * cfg.dt + 1e-9)
    assert np.all(np.abs(chosen) <= rob.v_max + 1e-12)
    if not ok[0]:  # no admissible arc: it brakes as hard as it can
        assert np.all(np.abs(chosen) <= np.maximum(np.abs(w0) - rob.accel_max * cfg.dt, 0) + 1e-9)
        return
    v, w = body_velocity(chosen, rob.wheel_base)
    pose = np.array([[0.0, 0.0, heading]])
    for i in np.flatnonzero(echo[0]):
        _, dist = _first_contact_by_sampling(pose, v[0], w[0], points[0, i], 0, p.horizon, 4000)
        allowed = min(4.0 + p.margin, readings[0, i] + 4.0)
        assert dist.min() >= allowed - 2e-3


@given(
    gaps=st.lists(st.floats(0.3, 12.0), min_size=16, max_size=16),
    echo_bits=st.integers(0, 2**16 - 1),
    heading=st.floats(-3.1, 3.1),
    wheels=st.tuples(speeds, speeds),
)
def test_dwa_admissibility_of_every_sample_agrees_with_brute_force(
    gaps, echo_bits, heading, wheels
):
    cfg, p = Config(), dwa_mod.DwaParams()
    L = cfg.robot.wheel_base
    c, r, h = np.zeros((1, 2)), np.array([4.0]), np.array([heading])
    readings = np.where([(echo_bits >> i) & 1 for i in range(16)], gaps, 30.0)[None]
    points, echo = sensed_points(c, h, r, readings, 30.0)
    left, right = dwa_mod.dynamic_window(np.array([wheels]), cfg, p)
    admissible, allowed, _ = dwa_mod.admissible_samples(c, h, left, right, r, points, echo, cfg, p)
    # brute force: every sample's arc through kinematics.arc_step at 1000 instants
    v, w = body_velocity(np.stack([left[0], right[0]], 1), L)
    t = np.linspace(0.0, p.horizon, 1001)
    poses = arc_step(
        np.tile([0.0, 0.0, heading], (v.size * t.size, 1)),
        np.repeat(v, t.size),
        np.repeat(w, t.size),
        np.tile(t, v.size),
    ).reshape(v.size, t.size, 3)
    pts = points[0, echo[0]]
    dist = np.hypot(*(poses[:, :, None, :2] - pts[None, None]).transpose(3, 0, 1, 2))
    limit = np.minimum(4.0 + p.margin, readings[0, echo[0]] + 4.0)  # or nearer than now
    slack = (dist - limit[None, None]).min(axis=(1, 2), initial=np.inf)  # (S,)
    clear = slack > 2e-3
    touch = slack < -2e-3
    assert np.array_equal(allowed[0], v >= 0)
    assert np.all(admissible[0][clear] == allowed[0][clear])
    assert not np.any(admissible[0][touch])


@given(
    gaps=st.lists(st.floats(0.05, 30.0), min_size=16, max_size=16),
    heading=st.floats(-3.1, 3.1),
)
def test_dwa_always_has_an_admissible_arc_from_a_standstill(gaps, heading):
    # standing still (or turning on the spot) never brings the robot nearer a point
    cfg = Config()
    c, r, h = np.zeros((1, 2)), np.array([4.0]), np.array([heading])
    points, echo = sensed_points(c, h, r, np.array([gaps]), 30.0)
    _, ok, _ = dwa_mod.dwa_select(
        c, h, np.zeros((1, 2)), np.array([[50.0, 0.0]]), r, points, echo, cfg, dwa_mod.DwaParams()
    )
    assert ok[0]


# -- ORCA ---------------------------------------------------------------------------------


def test_cluster_readings_turns_one_disk_into_one_disk_near_it():
    p = orca_mod.OrcaParams()
    c, h, r = np.array([[0.0, 0.0]]), np.array([0.3]), np.array([4.0])
    for dist, bearing, radius in [(20, 10, 4), (15, 0, 4), (10, 100, 3)]:
        a = math.radians(bearing) + 0.3
        centre = np.array([[dist * math.cos(a), dist * math.sin(a)]])
        readings, _ = read_sensors(
            c, h, r, centre, np.array([radius]), np.array([-1]),
            np.zeros((0, 2)), np.zeros((0, 2)), SensorParams(),
        )  # fmt: skip
        points, echo = sensed_points(c, h, r, readings, 30.0)
        dc, dr, sa, _ = orca_mod.cluster_readings(c[0], readings[0], points[0], echo[0], p)
        assert dc.shape == (1, 2) and sa.shape == (0, 2)
        assert np.hypot(*(dc[0] - centre[0])) < radius
        assert dr[0] >= p.neighbor_radius


def test_cluster_readings_turns_a_long_wall_into_segments():
    p = orca_mod.OrcaParams()
    c, r = np.zeros((1, 2)), np.array([4.0])
    readings, _ = read_sensors(
        c, np.zeros(1), r, np.zeros((0, 2)), np.zeros(0), np.array([-1]),
        np.array([[-50.0, 10.0]]), np.array([[50.0, 10.0]]), SensorParams(),
    )  # fmt: skip
    points, echo = sensed_points(c, np.zeros(1), r, readings, 30.0)
    _, _, sa, sb = orca_mod.cluster_readings(c[0], readings[0], points[0], echo[0], p)
    assert sa.shape[0] >= 3
    # each reading is the nearest wall point in its cone, put on the beam's axis: the
    # segments lie between the robot and the wall, never behind it (conservative)
    for ends in (sa, sb):
        assert np.all((ends[:, 1] > 4.0) & (ends[:, 1] <= 10.0 + 1e-9))


def test_disk_polygon_contains_the_disk():
    verts = np.array(orca_mod.disk_polygon(np.array([3.0, -1.0]), 5.0, 12))
    edges_mid = 0.5 * (verts + np.roll(verts, -1, axis=0))
    np.testing.assert_allclose(np.hypot(*(edges_mid - [3.0, -1.0]).T), 5.0)  # apothem
    a, b = verts - [3.0, -1.0], np.roll(verts, -1, axis=0) - verts
    signed = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    assert np.all(signed > 0)  # counter-clockwise, as RVO2 needs


@given(
    lines=st.lists(
        st.tuples(st.floats(-4, 4), st.floats(-4, 4), st.floats(-math.pi, math.pi)),
        min_size=1,
        max_size=5,
    ),
    pref=st.tuples(st.floats(-5, 5), st.floats(-5, 5)),
)
def test_closest_feasible_velocity_matches_a_grid_search(lines, pref):
    point = np.array([[x, y] for x, y, _ in lines])
    direction = np.array([[math.cos(a), math.sin(a)] for *_, a in lines])
    best = orca_mod.closest_feasible_velocity(point, direction, np.array(pref), 4.0)
    g = np.linspace(-4, 4, 401)
    gx, gy = np.meshgrid(g, g)
    cand = np.stack([gx.ravel(), gy.ravel()], 1)
    rel = point[None] - cand[:, None]
    det = direction[None, :, 0] * rel[..., 1] - direction[None, :, 1] * rel[..., 0]
    ok = (np.hypot(*cand.T) <= 4.0) & (det <= 0).all(axis=1)
    if best is None:
        assert not ok.any()
        return
    assert np.hypot(*best) <= 4.0 + 1e-9
    rel = point - best
    assert np.all(direction[:, 0] * rel[:, 1] - direction[:, 1] * rel[:, 0] <= 1e-5)
    if ok.any():
        grid_best = np.hypot(*(cand[ok] - pref).T).min()
        assert np.hypot(*(best - pref)) <= grid_best + 1e-9


# -- APF: the vortex goes round bodies, never into the gap between two ---------------------


def _two_points(bearing_deg: float, gap: float) -> tuple[np.ndarray, ...]:
    """A robot at the origin heading to (60, 0), echoes at +-bearing, ``gap`` off its surface."""
    a = math.radians(bearing_deg)
    reach = 4.0 + gap
    pts = np.array([[[reach * math.cos(a), reach * math.sin(a)],
                     [reach * math.cos(a), -reach * math.sin(a)]]])  # fmt: skip
    return np.zeros((1, 2)), np.array([[60.0, 0.0]]), pts, np.array([[gap, gap]])


def test_apf_vortex_does_not_pull_forward_between_two_bodies_at_67_5_degrees():
    """The issue's numbers: two bodies at +-67.5°, 1.2 units off the surface. Khatib's
    field pushes back (-62.0); the old per-point vortex pushed forward (+87.7). The gain
    is the old default, 150, at which the issue measured them."""
    c, g, pts, gaps = _two_points(67.5, 1.2)
    echo = np.ones((1, 2), dtype=bool)
    _, plain, _, _ = apf_force(c, g, pts, gaps, echo, ApfParams(repulsion_gain=150, vortex=0))
    assert plain[0, 0] == pytest.approx(-62.0089, abs=1e-3)
    for vortex in (0.5, 1.0, 4.0):
        p = ApfParams(repulsion_gain=150, vortex=vortex)
        _, swirl, _, _ = apf_force(c, g, pts, gaps, echo, p)
        assert swirl[0, 0] <= 0.0  # was +87.7 with vortex 1
        assert swirl[0, 0] == pytest.approx(plain[0, 0])  # the vortex is sideways here


@given(
    bearing=st.floats(5.0, 175.0),
    gap=st.floats(0.3, 17.0),
    vortex=st.floats(0.1, 5.0),
)
def test_apf_vortex_never_adds_a_push_toward_a_symmetric_pair(bearing, gap, vortex):
    """Two bodies symmetric about the line to the target: whatever their bearing, the
    vortex adds nothing along that line (so nothing into the gap), only sideways."""
    c, g, pts, gaps = _two_points(bearing, gap)
    echo = np.ones((1, 2), dtype=bool)
    _, plain, _, _ = apf_force(c, g, pts, gaps, echo, ApfParams(vortex=0.0))
    _, swirl, _, side = apf_force(c, g, pts, gaps, echo, ApfParams(vortex=vortex))
    assert swirl[0, 0] == pytest.approx(plain[0, 0], rel=1e-9, abs=1e-9)
    assert abs(side[0]) == 1.0


@given(
    gaps=st.lists(st.floats(0.0, 30.0), min_size=16, max_size=16),
    heading=st.floats(-3.1, 3.1),
    goal=st.tuples(st.floats(-60, 60), st.floats(-60, 60)),
    side=st.sampled_from([-1.0, 0.0, 1.0]),
)
def test_apf_vortex_is_perpendicular_to_the_total_repulsion(gaps, heading, goal, side):
    """De Luca & Oriolo's vortex: the gradient of the (total) repulsive potential turned
    by 90°, so it neither pushes toward nor away from the bodies on the whole."""
    centre, radius = np.array([[3.0, -2.0]]), np.array([4.0])
    readings = np.array([gaps])
    points, echo = sensed_points(centre, np.array([heading]), radius, readings, 30.0)
    args = (centre, np.array([goal]), points, readings, echo)
    _, plain, near, s0 = apf_force(*args, ApfParams(vortex=0.0), np.array([side]))
    _, swirl, _, s1 = apf_force(*args, ApfParams(vortex=0.8), np.array([side]))
    extra = swirl[0] - plain[0]
    scale = max(1.0, float(np.hypot(*plain[0])))
    assert np.dot(extra, plain[0]) == pytest.approx(0.0, abs=1e-9 * scale * scale)
    assert np.hypot(*extra) == pytest.approx(0.8 * np.hypot(*plain[0]) * abs(s1[0]), rel=1e-9)
    # the sense exists exactly while something is within the influence distance
    assert (s1[0] != 0) == near[0] == (s0[0] != 0)
    if near[0] and side != 0:
        assert s1[0] in (side, -side)


POSTS = [
    {"name": "P1", "center": (30, 6.5), "radius": 3.0},
    {"name": "P2", "center": (30, -6.5), "radius": 3.0},
]


def test_apf_goes_round_two_posts_instead_of_into_the_gap_between_them():
    """Two posts whose gap (7 units) is narrower than the robot (8): the floor drives
    into it and hits a post; APF goes round the pair. Before the fix APF stalled in the
    gap's mouth (vortex 1) or was driven into it and hit P1 (posts 7 units off the axis)."""
    s = scenario([robot("R1", (0, 0), (60, 0))], POSTS, time_limit=60.0)
    hit = run(s, controller="goal")
    assert [e.other for e in hit.events if e.kind == "collision"] == ["P1"]
    traj = run(s, controller="apf")
    assert_arrived_without_collision(traj)
    x, y = traj.pose[:, 0, 0], traj.pose[:, 0, 1]
    between = (np.abs(x - 30) < 3.0 + 4.0) & (np.abs(y) < 6.5)
    assert not between.any()  # never entered the gap
    assert np.abs(y[np.abs(x - 30) < 1.0]).min() > 6.5 + 3.0 + 4.0  # passed outside a post


def _circle_swap(seed: int) -> Scenario:
    from fuzzynav.families import generate

    return generate("circle", seed, n=8)


@pytest.mark.parametrize("seed", [1000, 1001, 1002])
def test_apf_in_an_eight_robot_circle_swap_does_not_collide_like_goal(seed):
    """Training seeds (the standard suite uses 0-29). ``goal`` loses all 8 robots to
    collisions; before the fix APF lost all 8 too on each of these seeds (its vortex
    pulled each robot between its two converging neighbours at +-67.5°); now none."""
    s = _circle_swap(seed)

    def collided(name: str) -> int:
        m = run(s, controller=name, log_every=0).metrics()
        return sum(r["outcome"] == "collided" for r in m["robots"])

    assert collided("goal") == 8
    assert collided("apf") <= 1


# -- orca-oracle: the simulator and its obstacle tree are kept between ticks ---------------


def _oracle_world() -> Scenario:
    """Three robots, four static disks and a moving obstacle; R3 arrives early, so the
    static obstacles change during the run (a stopped robot becomes one)."""
    return Scenario(
        name="oracle-world",
        robots=[
            robot("R1", (0, 0), (80, 10)),
            robot("R2", (80, 0), (0, 5)),
            robot("R3", (40, 40), (40, 25)),
        ],
        static_obstacles=[
            {"name": f"O{i}", "center": c, "radius": 3.0}
            for i, c in enumerate([(30, 2), (50, -4), (20, 20), (60, 22)], 1)
        ],
        moving_obstacles=[
            {"name": "M1", "radius": 2.5, "vertices": [(40, -20), (40, 30)], "speeds": [0.5]}
        ],
        time_limit=60.0,
    )


def test_orca_oracle_reusing_its_simulator_gives_the_trajectory_of_a_new_one_per_tick():
    """The old code built a new RVO2 simulator (and obstacle tree) every tick; that is
    ``reuse_obstacles=False``. Keeping it must not change a single bit of the run."""
    cfg = Config()
    s = _oracle_world()
    fresh = orca_mod.OrcaOracle(cfg, reuse_obstacles=False)
    kept = orca_mod.OrcaOracle(cfg)
    a, b = run(s, cfg, controller=fresh), run(s, cfg, controller=kept)
    for field in ("pose", "odom", "command", "branch"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert [(e.time, e.robot, e.kind) for e in a.events] == [
        (e.time, e.robot, e.kind) for e in b.events
    ]
    arrivals = [e for e in b.events if e.kind == "arrived"]
    assert len(arrivals) >= 1 and len(a.t) > 100
    # and it really was kept: rebuilt only when the static bodies changed (at the start
    # and once per robot that stopped), not on every tick as before
    assert kept.world.builds <= 1 + len(s.robots)
    assert fresh.world.builds == 0


def test_orca_oracle_builds_one_simulator_in_a_static_clutter():
    """One robot among 100 static disks: one obstacle tree for the whole run."""
    obstacles = [
        {"name": f"O{i}", "center": (15.0 + 10 * (i % 10), -45.0 + 10 * (i // 10)), "radius": 1.5}
        for i in range(100)
    ]
    s = scenario([robot("R1", (0, 0), (120, 0))], obstacles, time_limit=5.0)
    ctrl = orca_mod.OrcaOracle(Config())
    traj = run(s, controller=ctrl)
    assert len(traj.t) > 40
    assert ctrl.world.builds == 1
