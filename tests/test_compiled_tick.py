"""The compiled drive step equals the numpy steps it replaces, bit for bit."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from test_spatial import _layout

from fuzzynav import fpmath as fm
from fuzzynav.kinematics import advance, arc_step, body_velocity, limit_wheels


def _reference(pose, odom, wheels, command, active, err, v_max, accel, base, noise, dt):
    command = np.where(active[:, None], command, 0.0)
    w = limit_wheels(wheels, command * v_max, v_max, accel, dt)
    w[~active] = 0.0
    v, om = body_velocity(w, base)
    new_pose = arc_step(pose, v, om, dt)
    measured = w * (1.0 + noise * err) if err.shape[0] else w
    vm, omm = body_velocity(measured, base)
    return new_pose, arc_step(odom, vm, omm, dt), w, command


@settings(max_examples=300, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(1, 20),
    st.sampled_from([4.0, 1.0, np.inf]),
    st.booleans(),
    st.sampled_from([0.1, 0.05, 1.0]),
)
def test_advance_is_bit_identical_to_the_numpy_steps(seed, n, accel, noisy, dt):
    rng = np.random.default_rng(seed)
    pose = np.column_stack([rng.uniform(-100, 100, (n, 2)), rng.uniform(-4, 4, n)])
    pose[0, 2] = np.pi  # an angle that wrap_rad must move
    odom = pose + rng.normal(0, 1, (n, 3))
    wheels = rng.uniform(-5, 5, (n, 2))
    command = rng.uniform(-1.3, 1.3, (n, 2))
    if n > 1:
        command[1] = command[1, ::-1]  # equal and opposite: a turn on the spot
        command[-1] = [0.5, 0.5]  # straight: omega == 0 (np.sinc at 0)
        wheels[-1] = [2.0, 2.0]
    active = rng.random(n) < 0.8
    err = rng.standard_normal((n, 2)) if noisy else np.zeros((0, 2))
    args = (pose, odom, wheels, command, active, err, 4.0, accel, 8.0, 0.02 if noisy else 0.0, dt)
    for got, want in zip(advance(*args), _reference(*args), strict=True):
        np.testing.assert_array_equal(got, want)


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 6), st.floats(0.01, 0.5))
def test_positions_at_equals_positions(seed, m, dt):
    from fuzzynav.motion import PolylineMotion
    from fuzzynav.scenario import MovingObstacleSpec

    rng = np.random.default_rng(seed)
    specs = [
        MovingObstacleSpec(
            name=f"M{i}",
            radius=2.0,
            vertices=[tuple(v) for v in rng.uniform(0, 100, (int(rng.integers(2, 5)), 2))],
            speeds=[float(rng.uniform(0.1, 1.0))],
        )
        for i in range(m)
    ]
    motion = PolylineMotion.from_specs(specs, 4.0)
    times = [round(k * dt, 9) for k in range(400)]
    want = np.stack([motion.positions(t) for t in times]) if times else None
    np.testing.assert_array_equal(motion.positions_at(np.array(times)), want)


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 10), st.sampled_from([0.0, 1.5]))
def test_check_bodies_equals_the_numpy_functions(seed, n, offset):
    from fuzzynav.kinematics import body_center
    from fuzzynav.spatial import check_bodies
    from fuzzynav.world import clearances

    rng = np.random.default_rng(seed)
    pose = np.column_stack([rng.uniform(0, 60, (n, 2)), rng.uniform(-4, 4, n)])
    r = rng.uniform(1, 5, n)
    sc, sr = rng.uniform(0, 60, (3, 2)), rng.uniform(1, 5, 3)
    mc, mr = rng.uniform(0, 60, (2, 2)), rng.uniform(1, 5, 2)
    wa = rng.uniform(0, 60, (2, 2))
    wb = rng.uniform(0, 60, (2, 2))
    target = rng.uniform(0, 60, (n, 2))
    collided = rng.random(n) < 0.3
    active = ~collided & (rng.random(n) < 0.8)
    tol = float(rng.uniform(0, 30))
    *got, pending = check_bodies(
        pose, offset, r, sc, sr, mc, mr, wa, wb, target, collided, active, tol
    )
    centers = body_center(pose, offset)
    disk_c = np.concatenate([centers, sc, mc])
    disk_r = np.concatenate([r, sr, mr])
    gap, nearest = clearances(centers, _layout(r, wa, wb), disk_c, disk_r, engine="numpy")
    dist = fm.np_hypot(*(target - centers).T)
    for a, b in zip(got, (centers, disk_c, disk_r, gap, nearest, dist), strict=True):
        np.testing.assert_array_equal(a, b)
    assert pending == bool(np.any((gap < 0) & ~collided) or np.any((dist <= tol) & active))
