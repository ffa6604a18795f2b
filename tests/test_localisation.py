"""The position fix sensor and the pose filter (fuzzynav.localisation).

Oracles: closed forms (a robot standing still under fixes; a straight line without
fixes), a matrix-form EKF written here with finite-difference Jacobians, Monte Carlo
runs of :func:`fuzzynav.kinematics.advance` itself, and chi-square bands on the
normalised estimation error squared (NEES) of runs of the real simulator.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats

from fuzzynav.config import Config, PositionFixParams
from fuzzynav.controllers.base import Observation, make_controller
from fuzzynav.errors import InputError
from fuzzynav.io import config_from_dict, load_config, load_scenario
from fuzzynav.kinematics import advance
from fuzzynav.localisation import PoseFilter
from fuzzynav.reproducibility import log_digest
from fuzzynav.simulate import _fix_streams, _streams, position_fix, run

SIGMA = 0.02  # the encoder noise of `noisy`
L = 8.0  # the default wheel base [units]


class Recorder:
    """The paper's controller, with a PoseFilter run beside it on what it observes.

    Records, per tick, the fix passed, the filter's estimate and covariance. The paper's
    controller drives (it ignores the fix), so the run is that of ``fuzzy``.
    """

    def __init__(self, config: Config) -> None:
        self.config = config
        self.inner = make_controller("fuzzy", config)

    def reset(self, n_robots: int) -> None:
        self.inner.reset(n_robots)
        self.filter = PoseFilter.from_config(n_robots, self.config)
        self.started = False
        self.fix: list[Any] = []
        self.est: list[np.ndarray] = []
        self.cov: list[np.ndarray] = []

    def step(self, obs: Observation) -> Any:
        if not self.started:
            self.filter.reset(obs.odom)
            self.started = True
        self.fix.append(None if obs.fix is None else obs.fix.copy())
        self.est.append(self.filter.update(obs.odom, obs.fix))
        self.cov.append(self.filter.covariance)
        return self.inner.step(obs)


def recorded_run(scenario: str, config: Config, seed: int) -> tuple[Any, Recorder]:
    rec = Recorder(config)
    traj = run(load_scenario(scenario), config, seed=seed, controller=rec)
    return traj, rec


def nees(truth: np.ndarray, est: np.ndarray, cov: np.ndarray) -> np.ndarray:
    """e^T P^-1 e over the leading axes; heading errors wrapped to [-pi, pi)."""
    e = truth - est
    e[..., 2] = (e[..., 2] + np.pi) % (2 * np.pi) - np.pi
    return np.einsum("...i,...i->...", e, np.linalg.solve(cov, e[..., None])[..., 0])


# -- closed forms ---------------------------------------------------------------------------


@given(
    p0=st.floats(1e-3, 1e3),
    r=st.floats(1e-3, 1e3),
    k=st.integers(1, 60),
    seed=st.integers(0, 2**32 - 1),
)
def test_standing_still_the_posterior_is_the_precision_weighted_mean(p0, r, k, seed):
    rng = np.random.default_rng(seed)
    n = 4
    start = np.column_stack([rng.uniform(-50, 50, (n, 2)), rng.uniform(-3, 3, n)])
    p_theta = 0.1
    f = PoseFilter(n, encoder_noise=SIGMA, fix_noise=np.sqrt(r), wheel_base=L)
    f.reset(start, np.diag([p0, p0, p_theta]))
    fixes = start[:, :2] + rng.normal(0.0, 3.0, (k, n, 2))
    for z in fixes:
        f.update(start, z)  # standing still: the odometry does not change
    precision = 1 / p0 + k / r
    want = (start[:, :2] / p0 + fixes.sum(axis=0) / r) / precision
    cov = f.covariance
    np.testing.assert_allclose(cov[:, 0, 0], 1 / precision, rtol=1e-10)
    np.testing.assert_allclose(cov[:, 1, 1], 1 / precision, rtol=1e-10)
    np.testing.assert_allclose(cov[:, 2, 2], p_theta, rtol=1e-12)  # nothing learnt on heading
    np.testing.assert_allclose(cov[:, [0, 0, 1], [1, 2, 2]], 0.0, atol=1e-14)
    scale = np.abs(fixes).max() + np.abs(start).max()
    np.testing.assert_allclose(f.pose[:, :2], want, rtol=0, atol=1e-12 * scale)
    np.testing.assert_array_equal(f.pose[:, 2], start[:, 2])


@pytest.mark.parametrize("heading", [0.0, 0.3, -2.5])
@pytest.mark.parametrize("step", [0.4, 0.13])
def test_straight_line_covariance_has_its_closed_form(heading, step):
    """Constant speed on a straight line, no fixes, from an exact start.

    Per tick each wheel travels s; its error has variance (sigma s)^2, so the turn has
    variance q = 2 sigma^2 s^2 / L^2 and the forward step sigma^2 s^2 / 2. After k ticks,
    in the robot's (along, across) axes:
    var(along) = k sigma^2 s^2 / 2, var(theta) = k q,
    var(across) = s^2 q sum_{m<k} (m + 1/2)^2 = s^2 q (k^3/3 - k/12),
    cov(across, theta) = s q sum_{m<k} (m + 1/2) = s q k^2 / 2, the others zero.
    """
    n_ticks = 200
    q = 2 * SIGMA**2 * step**2 / L**2
    f = PoseFilter(1, encoder_noise=SIGMA, fix_noise=0.5, wheel_base=L)
    f.reset([[1.0, 2.0, heading]])
    c, s = np.cos(heading), np.sin(heading)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    for k in range(1, n_ticks + 1):
        f.update([[1.0 + k * step * c, 2.0 + k * step * s, heading]])
        if k in (1, 7, 50, n_ticks):
            local = np.zeros((3, 3))
            local[0, 0] = k * SIGMA**2 * step**2 / 2
            local[1, 1] = step**2 * q * (k**3 / 3 - k / 12)
            local[1, 2] = local[2, 1] = step * q * k**2 / 2
            local[2, 2] = k * q
            want = rot @ local @ rot.T
            np.testing.assert_allclose(f.covariance[0], want, rtol=1e-8, atol=1e-12 * want.max())


def test_update_before_reset_and_a_fix_of_the_wrong_shape_are_refused():
    f = PoseFilter(2, encoder_noise=SIGMA, fix_noise=0.5, wheel_base=L)
    with pytest.raises(RuntimeError, match="reset"):
        f.update(np.zeros((2, 3)))
    f.reset(np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"fix must have shape \(2, 2\)"):
        f.update(np.zeros((2, 3)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="wheel_base > 0"):
        PoseFilter(2, encoder_noise=SIGMA, fix_noise=0.5, wheel_base=0.0)


# -- an independent matrix-form EKF ----------------------------------------------------------


def _arc(pose: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The motion model: arc of length u[0] turning by u[1], from ``pose``."""
    ds, dth = u
    chord = ds * np.sinc(dth / (2 * np.pi))
    m = pose[2] + dth / 2
    return pose + np.array([chord * np.cos(m), chord * np.sin(m), dth])


def _jacobian(fun, x: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    cols = [(fun(x + eps * e) - fun(x - eps * e)) / (2 * eps) for e in np.eye(len(x))]
    return np.column_stack(cols)


def _oracle_step(x, p, u, z, sigma, r, wheel_base):
    """One EKF step in matrix form: finite-difference Jacobians, explicit inverse."""
    f = _jacobian(lambda y: _arc(y, u), x)
    g = _jacobian(lambda v: _arc(x, v), u)
    wheels = np.array([[1, -wheel_base / 2], [1, wheel_base / 2]])  # (s_L, s_R) = W u
    travel = wheels @ u
    to_u = np.linalg.inv(wheels)
    m = to_u @ np.diag((sigma * travel) ** 2) @ to_u.T
    x = _arc(x, u)
    p = f @ p @ f.T + g @ m @ g.T
    if z is not None:
        h = np.eye(3)[:2]
        k = p @ h.T @ np.linalg.inv(h @ p @ h.T + r * np.eye(2))
        x = x + k @ (z - x[:2])
        p = (np.eye(3) - k @ h) @ p
    x[2] = (x[2] + np.pi) % (2 * np.pi) - np.pi
    return x, p


def test_filter_matches_a_matrix_form_ekf_with_numerical_jacobians():
    rng = np.random.default_rng(11)
    n, ticks, r = 5, 300, 0.3**2
    odom = np.column_stack([rng.uniform(-20, 20, (n, 2)), rng.uniform(-3, 3, n)])
    f = PoseFilter(n, encoder_noise=SIGMA, fix_noise=np.sqrt(r), wheel_base=L)
    p0 = np.diag([0.2, 0.3, 0.01])
    f.reset(odom, p0)
    xs = [odom[i].copy() for i in range(n)]
    ps = [p0.copy() for _ in range(n)]
    # wheel travels per tick, backwards and spinning in place included
    for tick in range(ticks):
        wheels = rng.uniform(-0.4, 0.4, (n, 2))
        if tick % 50 < 5:
            wheels[:, 1] = -wheels[:, 0]  # spin
        u = np.column_stack([wheels.mean(axis=1), (wheels[:, 1] - wheels[:, 0]) / L])
        new = np.array([_arc(odom[i], u[i]) for i in range(n)])
        new[:, 2] = (new[:, 2] + np.pi) % (2 * np.pi) - np.pi
        fix = np.full((n, 2), np.nan)
        if tick % 7 == 0:
            fix[:3] = new[:3, :2] + rng.normal(0, 1.0, (3, 2))
        got = f.update(new, fix)
        for i in range(n):
            z = None if np.isnan(fix[i, 0]) else fix[i]
            xs[i], ps[i] = _oracle_step(xs[i], ps[i], u[i], z, SIGMA, r, L)
        odom = new
        np.testing.assert_allclose(got, np.array(xs), rtol=0, atol=1e-7)
        np.testing.assert_allclose(f.covariance, np.array(ps), rtol=1e-5, atol=1e-9)


# -- the process noise against kinematics.advance itself ------------------------------------


def test_predicted_covariance_matches_monte_carlo_of_advance():
    """Many robots, one true path (same commands), noisy odometry: errors vs covariance."""
    n, ticks = 4000, 120
    rng = np.random.default_rng(5)
    pose = np.tile([10.0, -5.0, 0.7], (n, 1))
    odom, wheels = pose.copy(), np.zeros((n, 2))
    f = PoseFilter(n, encoder_noise=SIGMA, fix_noise=0.5, wheel_base=L)
    f.reset(odom)
    active = np.ones(n, dtype=bool)
    for tick in range(ticks):
        turn = 0.6 * np.sin(tick / 15.0)
        command = np.tile([0.7 - turn, 0.7 + turn], (n, 1))
        err = rng.standard_normal((n, 2))
        pose, odom, wheels, _ = advance(
            pose, odom, wheels, command, active, err, 4.0, 8.0, L, SIGMA, 0.1
        )
        est = f.update(odom)
    np.testing.assert_allclose(est, odom, rtol=0, atol=1e-9)  # no fix: the odometry
    np.testing.assert_array_equal(pose, pose[:1].repeat(n, 0))
    e = pose - est
    cov = f.covariance
    # consistency: NEES of independent robots, mean of n chi2(3) draws
    d2 = nees(pose, est, cov)
    lo, hi = stats.chi2.ppf([0.0005, 0.9995], 3 * n) / n
    assert lo < d2.mean() < hi, (d2.mean(), lo, hi)
    # and the empirical covariance against the predicted one, element by element
    emp = np.cov(e.T)
    pred = cov.mean(axis=0)
    scale = np.sqrt(np.outer(np.diag(pred), np.diag(pred)))
    assert np.all(np.abs(emp - pred) < 0.1 * scale), (emp, pred)


# -- the fix sensor -----------------------------------------------------------------------


def test_fix_draws_have_the_stated_std_and_are_independent_gaussians():
    rngs = _fix_streams(3, 4)
    pose = np.array([[1.0, 2.0, 0.0], [-5.0, 3.0, 1.0], [0.0, 0.0, -2.0], [7.0, 7.0, 3.0]])
    noise = 0.7
    draws = np.array([position_fix(pose, rngs, noise) for _ in range(5000)]) - pose[:, :2]
    err = draws.reshape(-1, 2)  # 20000 pairs
    m = err.shape[0]
    # std of each axis: the sample std of m normals is within 5/sqrt(2m) (relative)
    for axis in range(2):
        assert abs(err[:, axis].std() / noise - 1) < 5 / np.sqrt(2 * m)
        assert abs(err[:, axis].mean()) < 5 * noise / np.sqrt(m)
        assert stats.kstest(err[:, axis] / noise, "norm").pvalue > 1e-3
    assert abs(np.corrcoef(err.T)[0, 1]) < 5 / np.sqrt(m)
    # robots' streams are independent of each other
    per_robot = draws[..., 0].T
    corr = np.corrcoef(per_robot)
    assert np.all(np.abs(corr[np.triu_indices(4, 1)]) < 5 / np.sqrt(5000))


def test_fix_streams_differ_from_the_sensor_and_encoder_streams():
    sensors, encoders = _streams(9, 3)
    fixes = _fix_streams(9, 3)
    draws = {
        kind: [g.random(4).tobytes() for g in gens]
        for kind, gens in (("s", sensors), ("e", encoders), ("f", fixes))
    }
    assert len({b for v in draws.values() for b in v}) == 9
    # robot i's fix stream does not depend on how many robots there are
    assert _fix_streams(9, 5)[2].random(4).tobytes() == draws["f"][2]


def _fix_config(period: float = 1.0, noise: float = 0.5, dt: float = 0.1) -> Config:
    return config_from_dict(
        {
            "dt": dt,
            "robot": {"encoder_noise": SIGMA},
            "sensors": {
                "noise": 0.5,
                "position_fix": {"enabled": True, "period": period, "noise": noise},
            },
        }
    )


@pytest.mark.parametrize(("period", "dt", "every"), [(1.0, 0.1, 10), (0.3, 0.1, 3), (0.05, 0.1, 1)])
def test_fixes_arrive_at_the_stated_period_from_tick_zero(period, dt, every):
    cfg = _fix_config(period, dt=dt)
    assert cfg.sensors.position_fix.every(dt) == every
    _, rec = recorded_run("paper-no-obstacles", cfg, seed=1)
    have = np.array([~np.isnan(f).any(axis=1) for f in rec.fix])  # (ticks, N)
    assert np.array_equal(np.isnan(np.array(rec.fix)).any(axis=2), ~have)  # whole rows
    ticks = np.arange(len(rec.fix))
    assert np.array_equal(have, np.repeat((ticks % every == 0)[:, None], have.shape[1], 1))
    assert len(rec.fix) > 100


def test_a_run_passes_fixes_of_the_true_axle_centre_with_the_stated_noise():
    noise = 0.8
    cfg = _fix_config(period=0.1, noise=noise)  # every tick
    errors = []
    for seed in range(3):
        traj, rec = recorded_run("paper-static", cfg, seed=seed)
        fix = np.array(rec.fix)
        errors.append(fix - traj.pose[: len(fix), :, :2])  # row k of the log = tick k
    err = np.concatenate(errors).reshape(-1, 2)
    m = err.shape[0]
    assert m > 5000
    for axis in range(2):
        assert abs(err[:, axis].std() / noise - 1) < 5 / np.sqrt(2 * m)
        assert abs(err[:, axis].mean()) < 5 * noise / np.sqrt(m)


def test_the_same_seed_gives_the_same_fixes_and_another_seed_others():
    cfg = load_config("noisy-fix")
    _, a = recorded_run("paper-no-obstacles", cfg, seed=4)
    _, b = recorded_run("paper-no-obstacles", cfg, seed=4)
    _, c = recorded_run("paper-no-obstacles", cfg, seed=5)
    fa, fb, fc = (np.array(r.fix) for r in (a, b, c))
    assert fa.tobytes() == fb.tobytes()
    n = min(len(fa), len(fc))
    assert not np.array_equal(fa[:n:10], fc[:n:10])


@pytest.mark.parametrize("scenario", ["paper-static", "paper-dynamic"])
def test_enabling_the_fix_changes_no_log(scenario):
    noisy, with_fix = load_config("noisy"), load_config("noisy-fix")
    off = run(load_scenario(scenario), noisy, seed=2)
    on, rec = recorded_run(scenario, with_fix, seed=2)
    for field in ("pose", "odom", "readings", "wheels", "command"):
        assert getattr(on, field).tobytes() == getattr(off, field).tobytes(), field
    assert on.events == off.events
    assert log_digest(on) == log_digest(off)
    assert all(f is not None for f in rec.fix)


def replace_fix(cfg: Config, **fields: Any) -> Config:
    fix = cfg.sensors.position_fix.model_copy(update=fields)
    return cfg.model_copy(update={"sensors": cfg.sensors.model_copy(update={"position_fix": fix})})


def test_the_fix_is_off_by_default_and_then_none():
    assert not Config().sensors.position_fix.enabled
    assert not load_config("noisy").sensors.position_fix.enabled
    _, rec = recorded_run("paper-no-obstacles", load_config("noisy"), seed=0)
    assert rec.fix and all(f is None for f in rec.fix)


def test_noisy_fix_is_noisy_with_the_fix():
    noisy, with_fix = load_config("noisy"), load_config("noisy-fix")
    assert with_fix.sensors.position_fix == PositionFixParams(enabled=True, period=1.0, noise=0.5)
    assert replace_fix(with_fix, enabled=False).model_dump(exclude={"name", "description"}) == (
        noisy.model_dump(exclude={"name", "description"})
    )


@pytest.mark.parametrize(
    ("fix", "message"),
    [
        ({"period": 0}, r"^sensors.position_fix.period: must be greater than 0, got 0$"),
        ({"noise": -1}, r"^sensors.position_fix.noise: must be at least 0, got -1$"),
        ({"period": ".nan"}, r"^sensors.position_fix.period: "),
        (
            {"enabeld": True},
            r"^sensors.position_fix.enabeld: unknown key; did you mean 'enabled'\?$",
        ),
        ({"period": True}, r"^sensors.position_fix.period: expected a number, got true$"),
    ],
)
def test_bad_fix_parameters_are_refused(fix, message):
    if fix.get("period") == ".nan":
        fix = {"period": float("nan")}
    with pytest.raises(InputError, match=message):
        config_from_dict({"sensors": {"position_fix": fix}})


# -- the filter on the real simulator ------------------------------------------------------


def test_without_noise_and_fixes_the_filter_is_the_odometry():
    cfg = load_config("noisy")  # encoder noise, no fix: the prediction alone
    traj, rec = recorded_run("paper-dynamic", cfg, seed=1)
    est = np.array(rec.est)
    odom = traj.odom[: len(est)]
    np.testing.assert_allclose(est[..., :2], odom[..., :2], rtol=0, atol=1e-9)
    dth = (est[..., 2] - odom[..., 2] + np.pi) % (2 * np.pi) - np.pi
    assert np.abs(dth).max() < 1e-12
    _, rec0 = recorded_run("paper-dynamic", Config(), seed=1)
    assert np.abs(np.array(rec0.cov)).max() == 0.0  # exact odometry: no uncertainty


SEEDS = range(8)
SCENARIOS = ("paper-static", "paper-dynamic", "paper-no-obstacles")


@pytest.fixture(scope="module")
def noisy_fix_runs() -> list[tuple[Any, Recorder]]:
    cfg = load_config("noisy-fix")
    return [recorded_run(s, cfg, seed) for s in SCENARIOS for seed in SEEDS]


def test_the_filter_ends_closer_to_the_truth_than_odometry(noisy_fix_runs):
    odo, fil = [], []
    for traj, rec in noisy_fix_runs:
        est = np.array(rec.est)
        t = len(est) - 1  # the last tick the filter saw
        truth = traj.pose[t, :, :2]
        odo.append(np.hypot(*(truth - traj.odom[t, :, :2]).T))
        fil.append(np.hypot(*(truth - est[t, :, :2]).T))
    odo, fil = np.concatenate(odo), np.concatenate(fil)
    print(
        f"final position error: odometry mean {odo.mean():.3f} max {odo.max():.3f}; "
        f"filter mean {fil.mean():.3f} max {fil.max():.3f} (units, {len(odo)} robots)"
    )
    assert fil.mean() < 0.5 * odo.mean()
    assert np.mean(fil < odo) > 0.8
    assert fil.max() < 1.0  # the goal tolerance


def test_the_filter_is_consistent_on_real_runs(noisy_fix_runs):
    """NEES ~ chi2(3) (with 3 state dimensions), in two ways.

    1. One sample per robot, at t = 20 s: independent draws (independent noise streams);
       their mean is chi2(3 m) / m, tested with the two-sided 99.9 % band.
    2. Every tick from 1 s on while the robot moves: within one robot the ticks are
       correlated, so each robot's time average is one sample; their mean must be within
       3.3 standard errors of 3.
    """
    at_20s = np.concatenate(
        [
            nees(traj.pose[200], rec.est[200], rec.cov[200])
            for traj, rec in noisy_fix_runs
            if len(rec.est) > 200
        ]
    )
    m = at_20s.size
    lo, hi = stats.chi2.ppf([0.0005, 0.9995], 3 * m) / m
    print(f"NEES at 20 s: mean {at_20s.mean():.3f} over {m} robots; band [{lo:.3f}, {hi:.3f}]")
    assert m >= 40 and lo < at_20s.mean() < hi
    per_robot = []
    for traj, rec in noisy_fix_runs:
        t = len(rec.est)
        d2 = nees(traj.pose[10:t], np.array(rec.est)[10:], np.array(rec.cov)[10:])
        moving = np.abs(traj.wheels[10:t]).sum(axis=-1) > 0  # (a robot that has stopped
        # keeps its heading error for good: one draw, however many ticks)
        per_robot += [d2[moving[:, i], i].mean() for i in range(d2.shape[1]) if moving[:, i].any()]
    per_robot = np.array(per_robot)
    se = per_robot.std(ddof=1) / np.sqrt(per_robot.size)
    print(f"NEES over all ticks: mean of robots' means {per_robot.mean():.3f}, s.e. {se:.3f}")
    assert abs(per_robot.mean() - 3.0) < 3.3 * se
    assert se < 0.2  # the test has power: a covariance 30 % too large or small fails


# -- the edges: the CLI and the bench take noisy-fix ------------------------------------------


def test_cli_runs_noisy_fix_and_writes_the_fix_into_the_run_config(tmp_path):
    from fuzzynav.cli import main
    from fuzzynav.runlog import load_run

    out = tmp_path / "run"
    status = main(
        ["run", "paper-no-obstacles", "--config", "noisy-fix", "-o", str(out), "--no-figures"]
    )
    assert status in (0, 1)  # 1: a robot missed its target (the odometry drifts)
    saved = load_config(out / "config.yaml")
    assert saved.sensors.position_fix == PositionFixParams(enabled=True, period=1.0, noise=0.5)
    logged = load_run(out)
    direct = run(load_scenario("paper-no-obstacles"), load_config("noisy-fix"))
    assert logged.pose.tobytes() == direct.pose.tobytes()


def test_bench_runs_a_suite_on_noisy_fix():
    from fuzzynav.bench.runner import run_task
    from fuzzynav.bench.suite import expand, suite_from_dict

    s = suite_from_dict(
        {
            "name": "fix",
            "config": "noisy-fix",
            "seeds": [1],
            "planners": ["fuzzy"],
            "families": [{"family": "circle", "grid": {"n": [3]}}],
        }
    )
    (task,) = expand(s)
    assert task.config.sensors.position_fix.enabled
    res = run_task(task)
    assert res.status == "ok" and res.run["error"] is None and res.run["config"] == "noisy-fix"
