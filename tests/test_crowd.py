"""The social-force pedestrians (fuzzynav.crowd): forces against hand computation with
the published constants, the integration against its closed form, goals and respawns,
and the pedestrians in a simulation (sensed, collided with, logged, saved)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzynav.config import Config
from fuzzynav.crowd import CrowdModel, ForceConstants, social_force
from fuzzynav.errors import InputError
from fuzzynav.io import scenario_from_dict
from fuzzynav.scenario import Scenario, SocialForceSpec

# Helbing, Farkas & Vicsek (2000): m = 80 kg, tau = 0.5 s, A = 2000 N, B = 0.08 m,
# k = 1.2e5 kg/s^2, kappa = 2.4e5 kg/(m s); one unit = 0.075 m
M, TAU, A_N, B_M, K_SI, KAPPA_SI, L = 80.0, 0.5, 2000.0, 0.08, 1.2e5, 2.4e5, 0.075
A_U = A_N / (M * L)  # [units/s^2]
B_U = B_M / L  # [units]

NONE2 = np.zeros((0, 2))
NONE1 = np.zeros(0)
CONST = ForceConstants.from_spec(SocialForceSpec())


def _force(pos, vel, goal, radius, v0=2.0, sees=True, robots=None, disks=None, walls=None, c=CONST):
    pos = np.asarray(pos, dtype=float)
    p = pos.shape[0]
    rc, rr, rv = robots if robots is not None else (NONE2, NONE1, NONE2)
    dc, dr = disks if disks is not None else (NONE2, NONE1)
    wa, wb = walls if walls is not None else (NONE2, NONE2)
    return social_force(
        pos,
        np.asarray(vel, dtype=float),
        np.asarray(goal, dtype=float),
        np.ones(p, dtype=bool),
        np.full(p, radius),
        np.full(p, v0),
        np.full(p, sees),
        np.asarray(rc, dtype=float),
        np.asarray(rr, dtype=float),
        np.asarray(rv, dtype=float),
        np.asarray(dc, dtype=float),
        np.asarray(dr, dtype=float),
        np.asarray(wa, dtype=float),
        np.asarray(wb, dtype=float),
        c,
    )


def test_the_constants_are_the_papers_in_units():
    c = CONST
    assert c.tau == TAU
    assert c.a == pytest.approx(2000 / 80 / 0.075) and c.a_wall == c.a
    assert c.b == pytest.approx(0.08 / 0.075) and c.b_wall == c.b
    assert c.k == pytest.approx(1.2e5 / 80)
    assert c.kappa == pytest.approx(2.4e5 * 0.075 / 80)
    assert c.anisotropy == 1.0 and c.substeps == 10


def test_one_agent_alone_feels_the_driving_term_only():
    v = np.array([[0.3, -1.2]])
    got = _force([[10.0, 20.0]], v, [[40.0, 60.0]], 4.0, v0=2.5)
    e = np.array([30.0, 40.0]) / 50.0
    assert got[0] == pytest.approx((2.5 * e - v[0]) / TAU, rel=1e-14)


def test_two_agents_face_to_face_push_each_other_apart_symmetrically():
    d, r, v0 = 11.0, 4.0, 2.0
    pos = [[0.0, 0.0], [d, 0.0]]
    got = _force(pos, np.zeros((2, 2)), [[50.0, 0.0], [-50.0, 0.0]], r, v0=v0)
    # each sees the other straight ahead: cos phi = 1, w = 1
    push = A_U * math.exp((2 * r - d) / B_U)
    assert got[0] == pytest.approx([v0 / TAU - push, 0.0], rel=1e-13, abs=1e-13)
    assert got[1] == pytest.approx(-got[0], rel=1e-13, abs=1e-13)


def test_overlapping_agents_add_body_and_sliding_friction_forces():
    r, d = 4.0, 7.0  # overlap 1 unit
    pos = [[0.0, 0.0], [0.0, d]]  # agent 1 above agent 0
    vel = [[1.0, 0.0], [-1.0, 0.0]]
    goal = [[0.0, 0.0], [0.0, d]]  # at their goals: driving term -v / tau
    got = _force(pos, vel, goal, r)
    g = 2 * r - d
    k, kappa = K_SI / M, KAPPA_SI * L / M
    n = np.array([0.0, -1.0])  # from agent 1 to agent 0
    t = np.array([-n[1], n[0]])
    dv_t = (np.array(vel[1]) - np.array(vel[0])) @ t
    # e = 0 at the goal: cos phi = 0, w = lambda + (1 - lambda) / 2 = 1 when isotropic
    want0 = -np.array(vel[0]) / TAU + (A_U * math.exp(g / B_U) + k * g) * n + kappa * g * dv_t * t
    assert got[0] == pytest.approx(want0, rel=1e-13)
    assert got[1] == pytest.approx(-want0, rel=1e-13)


def test_an_agent_near_a_wall_is_pushed_along_its_normal():
    r, y = 4.0, 6.5
    walls = ([[-50.0, 0.0]], [[50.0, 0.0]])
    got = _force([[3.0, y]], [[0.0, 0.0]], [[3.0, y]], r, walls=walls)
    assert got[0, 0] == 0.0
    assert got[0, 1] == pytest.approx(A_U * math.exp((r - y) / B_U), rel=1e-13)
    # beyond the wall's end, the force points from its end point
    got = _force([[53.0, 4.0]], [[0.0, 0.0]], [[53.0, 4.0]], r, walls=walls)
    dist = 5.0
    assert got[0] == pytest.approx(A_U * math.exp((r - dist) / B_U) * np.array([0.6, 0.8]))


def test_an_obstacle_disk_repels_from_its_surface():
    got = _force([[0.0, 0.0]], [[0.0, 0.0]], [[0.0, 0.0]], 4.0, disks=([[0.0, -12.0]], [5.0]))
    assert got[0] == pytest.approx([0.0, A_U * math.exp((4.0 - 7.0) / B_U)])


def test_a_blind_agent_ignores_the_robot_a_seeing_one_does_not():
    robots = ([[9.0, 0.0]], [4.0], [[0.0, 0.0]])
    goal = [[-50.0, 0.0]]  # walking away: the robot is behind it
    blind = _force([[0.0, 0.0]], [[0.0, 0.0]], goal, 4.0, sees=False, robots=robots)
    seeing = _force([[0.0, 0.0]], [[0.0, 0.0]], goal, 4.0, sees=True, robots=robots)
    assert blind[0] == pytest.approx([-2.0 / TAU, 0.0])
    assert seeing[0] - blind[0] == pytest.approx([-A_U * math.exp((8.0 - 9.0) / B_U), 0.0])
    # anisotropy: from straight behind (cos phi = -1) the weight is lambda
    c = ForceConstants.from_spec(SocialForceSpec(anisotropy=0.3))
    weighted = _force([[0.0, 0.0]], [[0.0, 0.0]], goal, 4.0, robots=robots, c=c)
    assert weighted[0] - blind[0] == pytest.approx(0.3 * (seeing[0] - blind[0]))


def test_terms_beyond_the_cutoff_are_skipped_and_those_within_are_not():
    reach = 8.0 + 20.0 * B_U  # r_ij + cutoff b
    goal = [[0.0, 0.0], [0.0, 0.0]]  # at rest at their goals: only the repulsion acts
    inside = _force([[0.0, 0.0], [reach * 0.999, 0.0]], np.zeros((2, 2)), goal, 4.0)
    beyond = _force([[0.0, 0.0], [reach * 1.001, 0.0]], np.zeros((2, 2)), goal, 4.0)
    assert inside[0, 0] == pytest.approx(-A_U * math.exp((8.0 - reach * 0.999) / B_U))
    assert inside[0, 0] < 0 and beyond[0, 0] == 0.0


def _lone(speed0: float, v0: float, substeps: int, **kw) -> tuple[CrowdModel, object]:
    sc = Scenario(
        name="lone",
        robots=[{"name": "R1", "start": (0, -100), "target": (10, -100)}],
        pedestrians=[{"name": "P1", "start": (0, 0), "goal": (1e5, 0), "preferred_speed": v0}],
        social_force=SocialForceSpec(substeps=substeps),
        **kw,
    )
    model = CrowdModel.from_scenario(sc)
    state = model.initial_state()
    state.velocity[0] = [speed0, 0.0]
    return model, state


@given(
    frac=st.floats(0.0, 1.0),
    v0=st.floats(0.5, 1.5),
    substeps=st.integers(1, 20),
    ticks=st.integers(1, 30),
)
def test_alone_the_speed_relaxes_exponentially_to_the_preferred_speed(frac, v0, substeps, ticks):
    speed0 = frac * 1.3 * v0  # up to max_speed: the clipping never acts
    model, state = _lone(speed0, v0, substeps)
    dt = 0.1
    for _ in range(ticks):
        model.step(state, dt, NONE2, NONE1, NONE2, NONE2, NONE1, NONE2, NONE2)
    h = dt / substeps
    n = ticks * substeps
    # semi-implicit Euler of dv/dt = (v0 - v) / tau, exactly: a geometric decay
    want = v0 + (speed0 - v0) * (1 - h / TAU) ** n
    assert state.velocity[0, 0] == pytest.approx(want, rel=1e-12, abs=1e-12)
    assert state.velocity[0, 1] == 0.0
    # and the continuous solution v0 + (v(0) - v0) exp(-t / tau), to first order in h
    cont = v0 + (speed0 - v0) * math.exp(-n * h / TAU)
    assert abs(state.velocity[0, 0] - cont) <= abs(speed0 - v0) * (h / TAU) + 1e-12


def test_the_speed_is_clipped_to_max_speed():
    sc = Scenario(
        name="fast",
        robots=[{"name": "R1", "start": (0, -100), "target": (10, -100)}],
        pedestrians=[
            {"name": "P1", "start": (0, 0), "goal": (500, 0), "preferred_speed": 3, "max_speed": 3}
        ],
        social_force=SocialForceSpec(substeps=1),
    )
    model = CrowdModel.from_scenario(sc)
    state = model.initial_state()
    state.velocity[0] = [0.0, 10.0]
    model.step(state, 0.1, NONE2, NONE1, NONE2, NONE2, NONE1, NONE2, NONE2)
    # v + h (v0 e - v) / tau = (0.6, 8), scaled to |v| = 3; x moved by h v
    free = np.array([0.0, 10.0]) + 0.1 * (np.array([3.0, 0.0]) - [0.0, 10.0]) / TAU
    assert state.velocity[0] == pytest.approx(free * 3.0 / np.hypot(*free), rel=1e-15)
    assert state.position[0] == pytest.approx(0.1 * state.velocity[0], rel=1e-15)


def test_goals_in_order_then_leave_or_respawn_when_the_start_is_free():
    sc = Scenario(
        name="legs",
        robots=[{"name": "R1", "start": (0, -100), "target": (10, -100)}],
        pedestrians=[
            {"name": "P1", "start": (0, 0), "goal": [(20, 0), (20, 20)], "preferred_speed": 4},
            {
                "name": "P2",
                "start": (0, 60),
                "goal": (20, 60),
                "preferred_speed": 4,
                "respawn": True,
            },
        ],
    )
    model = CrowdModel.from_scenario(sc)
    state = model.initial_state()
    far = np.array([[0.0, -100.0]])
    notes = []
    legs = []
    for _ in range(200):
        notes += model.step(state, 0.1, far, np.array([4.0]), NONE2, NONE2, NONE1, NONE2, NONE2)
        legs.append(int(state.leg[0]))
    assert legs == sorted(legs) and legs[-1] == 2  # both goals of P1, in order
    assert not state.present[0] and np.isnan(state.position[0]).all()
    assert "P1 left" in notes and notes.count("P1 left") == 1
    # P2 left its goal and came back at its start every time
    assert notes.count("P2 left") >= 2 and notes.count("P2 respawned") == notes.count("P2 left")
    # a robot on the start keeps it from respawning
    state = model.initial_state()
    on_start = np.array([[0.0, 66.0]])  # 6 units from P2's start: within 2 r + r_robot
    for _ in range(100):
        notes = model.step(state, 0.1, on_start, np.array([4.0]), NONE2, NONE2, NONE1, NONE2, NONE2)
        assert "P2 respawned" not in notes
    assert not state.present[1]


# -- validation ---------------------------------------------------------------------------


def _scenario(**ped):
    base = {"name": "P1", "start": [50, 20], "goal": [50, 80]}
    return {
        "name": "v",
        "robots": [{"name": "R1", "start": [10, 50], "target": [90, 50]}],
        "static_obstacles": [{"name": "S1", "center": [80, 80], "radius": 5}],
        "pedestrians": [base | ped],
    }


@pytest.mark.parametrize(
    ("ped", "field", "phrase"),
    [
        ({"start": [12, 50]}, "pedestrians[0].start", "overlapping robot 'R1'"),
        ({"goal": [80, 82]}, "pedestrians[0].goal", "static obstacle 'S1'"),
        ({"goal": [[50, 80], [50, 81]]}, "pedestrians[0].goal[1]", "within the radius"),
        ({"max_speed": 1.0}, "pedestrians[0].max_speed", "below preferred_speed"),
        ({"preferred_speed": 0}, "pedestrians[0].preferred_speed", "greater than 0"),
        ({"radius": -1}, "pedestrians[0].radius", "at least 0.001"),
        ({"sees_robot": True}, "pedestrians[0].sees_robot", "sees_robots"),
        ({"name": "S1"}, "pedestrians[0].name", "duplicate name 'S1'"),
        ({"goal": [1, 2, 3]}, "pedestrians[0].goal", ""),
    ],
)
def test_bad_pedestrians_get_one_line_naming_the_field(ped, field, phrase):
    with pytest.raises(InputError) as err:
        scenario_from_dict(_scenario(**ped))
    message = str(err.value)
    assert "\n" not in message and message.startswith(field) and phrase in message


def test_a_pedestrian_may_not_start_in_a_moving_polygon():
    data = _scenario(start=[30, 20])
    data["moving_polygons"] = [
        {"name": "Q1", "vertices": [[-5, -5], [5, -5], [5, 5], [-5, 5]],
         "path": [[30, 20], [30, 60]], "speeds": [0.5]}
    ]  # fmt: skip
    with pytest.raises(InputError, match=r"^pedestrians\[0\]\.start: .*moving polygon 'Q1'"):
        scenario_from_dict(data)
    data["pedestrians"][0]["start"] = [60, 20]
    assert scenario_from_dict(data).pedestrians[0].start == (60.0, 20.0)


def test_a_goal_is_one_point_or_a_list():
    one = scenario_from_dict(_scenario())
    two = scenario_from_dict(_scenario(goal=[[50, 80], [20, 80]]))
    assert one.pedestrians[0].goal == [(50.0, 80.0)]
    assert two.pedestrians[0].goal == [(50.0, 80.0), (20.0, 80.0)]
    assert one.pedestrians[0].max_speed_or_default == pytest.approx(2.6)


# -- in a simulation ----------------------------------------------------------------------


def _world(sees: bool, **extra) -> Scenario:
    return Scenario(
        name="crossing",
        time_limit=30,
        robots=[{"name": "R1", "start": (50, 50), "target": (50, 95), "heading": -90}],
        pedestrians=[
            {"name": "P1", "start": (50, 25), "goal": (50, 90), "sees_robots": sees} | extra
        ],
    )


def _standing(scenario: Scenario, ticks: int | None = None):
    """Run with the robot standing still (zero wheel commands)."""
    from fuzzynav.sim import Simulator

    sim = Simulator(scenario)
    sim.reset()
    k = 0
    while not sim.done and (ticks is None or k < ticks):
        sim.step(np.zeros((1, 2)))
        k += 1
    return sim


def test_a_blind_pedestrian_walks_into_the_robot_a_seeing_one_stops_short():
    blind = _standing(_world(sees=False)).trajectory()
    hits = [e for e in blind.events if e.kind == "collision"]
    assert [(e.robot, e.other, e.other_kind) for e in hits] == [("R1", "P1", "pedestrian")]
    from fuzzynav.metrics import robot_metrics

    (robot,) = robot_metrics(blind)  # the benchmark's classes: a pedestrian is moving
    assert robot["collision_moving"] == 1 and robot["collision_static"] == 0
    assert robot["collision_with"] == "P1"
    seeing = _standing(_world(sees=True)).trajectory()
    assert not [e for e in seeing.events if e.kind == "collision"]
    assert seeing.clearance.min() > 0
    # head on, the robot in its way: it stops at the balance of the driving term and
    # the repulsion, a v0 / tau = a exp((r_ij - d) / b), d = r_ij + b log(a tau / v0)
    y_stop = 50 - (8.0 + B_U * math.log(A_U * TAU / 2.0))
    assert seeing.pedestrians[-1, 0] == pytest.approx([50.0, y_stop], abs=0.05)


def test_the_robot_senses_a_pedestrian_as_the_disk_it_is():
    from fuzzynav.sim import Simulator

    ped = _world(sees=True)
    disk = Scenario(
        name="disk",
        robots=ped.robots,
        static_obstacles=[{"name": "S1", "center": (50, 25), "radius": 4}],
    )
    got = Simulator(ped).reset().readings
    want = Simulator(disk).reset().readings
    assert got.tobytes() == want.tobytes()
    assert got[0, 0] < Config().sensors.range  # s0 (straight ahead, -y) sees it


def test_a_pedestrian_that_left_is_no_longer_sensed_or_logged():
    sc = Scenario(
        name="leave",
        time_limit=20,
        robots=[{"name": "R1", "start": (50, 50), "target": (95, 50), "heading": 0}],
        pedestrians=[{"name": "P1", "start": (70, 50), "goal": (70, 75), "preferred_speed": 4}],
    )
    traj = _standing(sc).trajectory()
    gone = np.isnan(traj.pedestrians[:, 0, 0])
    assert not gone[0] and gone[-1] and (np.diff(gone.astype(int)) >= 0).all()
    rho = Config().sensors.range
    assert (traj.readings[0, 0] < rho).any() and (traj.readings[gone][:, 0] >= rho).all()


def test_a_crowd_run_is_deterministic_saved_and_loaded_equal(tmp_path):
    from fuzzynav.reproducibility import log_digest
    from fuzzynav.runlog import load_run, save_run
    from fuzzynav.simulate import run

    one = _world(sees=True, respawn=True)
    two = {"name": "P2", "start": (90, 30), "goal": [(10, 30), (10, 70)], "respawn": False}
    sc = Scenario(name="two", time_limit=30, robots=one.robots, pedestrians=[*one.pedestrians, two])
    a, b = run(sc, seed=1), run(sc, seed=1)
    assert a == b and log_digest(a) == log_digest(b)
    assert a.pedestrians.shape == (a.t.shape[0], 2, 2) and a.pedestrian_names == ("P1", "P2")
    folder = tmp_path / "run"
    save_run(a, folder)
    assert load_run(folder) == a
    moved = a.pedestrians.copy()
    moved[-1, 0, 0] += 1e-9
    assert log_digest(a) != log_digest(type(a)(**{**a.__dict__, "pedestrians": moved}))


def test_batches_refuse_pedestrians():
    from fuzzynav.io import load_scenario
    from fuzzynav.sim import BatchSimulator

    with pytest.raises(ValueError, match=r"^scenarios\[1\]: pedestrians: "):
        BatchSimulator([load_scenario("paper-static"), _world(sees=True)])


# -- drawn and replayed -------------------------------------------------------------------


@pytest.fixture(scope="module")
def crowd_run():
    from fuzzynav.simulate import run

    sc = Scenario(
        name="drawn",
        time_limit=12,
        robots=[{"name": "R1", "start": (10, 50), "target": (90, 50)}],
        pedestrians=[
            {"name": "H1", "start": (50, 10), "goal": (50, 40), "preferred_speed": 4},
            {"name": "H2", "start": (70, 90), "goal": (70, 20), "sees_robots": False},
        ],
    )
    traj = run(sc)
    assert np.isnan(traj.pedestrians[-1, 0]).all()  # H1 has left by the end
    assert np.isfinite(traj.pedestrians[:, 1]).all()  # H2 is there all along
    return traj


def test_the_path_graph_draws_the_pedestrians_paths_and_the_animation_their_disks(crowd_run):
    from fuzzynav.plot.animate import Animator
    from fuzzynav.plot.run import path_graph

    traj = crowd_run
    art = path_graph(traj)
    assert len(art.pedestrian_paths) == 2
    for j, line in enumerate(art.pedestrian_paths):
        xy = np.column_stack(line.get_data())
        assert np.array_equal(xy, traj.pedestrians[:, j], equal_nan=True)
    # only H2 is still there at the end
    assert [d.center for d in art.pedestrian_end] == [tuple(traj.pedestrians[-1, 1])]
    anim = Animator(traj)
    gone = int(np.flatnonzero(np.isnan(traj.pedestrians[:, 0, 0]))[0])
    for k in (0, gone):
        anim.update(float(traj.t[k]))
        disks = anim.artists.pedestrians
        assert [d.get_visible() for d in disks] == [k < gone, True]
        assert disks[1].center == tuple(traj.pedestrians[k, 1])
    anim.update(0.0)
    assert anim.artists.pedestrians[0].center == tuple(traj.pedestrians[0, 0])


def test_the_replay_embeds_the_pedestrians_and_a_page_without_them_is_unchanged(crowd_run):
    from fuzzynav.io import load_scenario
    from fuzzynav.replay import decode_replay, replay_html
    from fuzzynav.simulate import run

    data = decode_replay(replay_html(crowd_run))
    assert data.pedestrians is not None
    want = np.rint(crowd_run.pedestrians * 100) / 100
    assert np.array_equal(data.pedestrians, want, equal_nan=True)
    names = [p["name"] for p in data.meta["scene"]["pedestrians"]]
    assert names == ["H1", "H2"]
    assert [p["sees_robots"] for p in data.meta["scene"]["pedestrians"]] == [True, False]
    plain = decode_replay(replay_html(run(load_scenario("paper-no-obstacles"))))
    assert plain.pedestrians is None and "pedestrians" not in plain.meta["scene"]
    assert "pedestrians" not in plain.meta["payload"]["fields"]


def test_the_cli_checks_runs_plots_and_replays_a_crowd(tmp_path):
    import subprocess
    import sys

    def fuzzynav(*args):
        return subprocess.run(
            [sys.executable, "-m", "fuzzynav.cli", *args], capture_output=True, text=True
        )

    yaml_file = tmp_path / "crowd.yaml"
    res = fuzzynav("scenarios", "generate", "crowd", "-p", "n=2", "-p", "k=6", "-o", str(yaml_file))
    assert res.returncode == 0, res.stderr
    text = yaml_file.read_text().replace("time_limit: ", "time_limit: 8.0 #", 1)
    yaml_file.write_text(text)
    res = fuzzynav("check", str(yaml_file))
    assert res.returncode == 0 and "6 pedestrians" in res.stdout, res.stderr
    out = tmp_path / "out"
    res = fuzzynav("run", str(yaml_file), "--out", str(out))
    assert res.returncode == 1 and "FAILED" in res.stdout, res.stderr  # 8 s: none arrives
    from fuzzynav.replay import decode_replay
    from fuzzynav.runlog import load_run

    traj = load_run(out)
    assert traj.pedestrians.shape[1:] == (6, 2)
    page = tmp_path / "r.html"
    res = fuzzynav("replay", str(out), "-o", str(page))
    assert res.returncode == 0, res.stderr
    data = decode_replay(page.read_text())
    assert np.array_equal(data.pedestrians, np.rint(traj.pedestrians * 100) / 100, equal_nan=True)
    # a bad pedestrian: one line naming the file and the field, exit status 2
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("preferred_speed: ", "preferred_speed: -", 1))
    res = fuzzynav("check", str(bad))
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1
    assert str(bad) in lines[0] and "pedestrians[0].preferred_speed" in lines[0]
