"""The compiled world queries (fuzzynav.spatial) against all-pairs numpy code.

Sensing and clearances run their own loops over the grid (the same cell boxes); each is
compared bit for bit with the all-pairs reference on layouts made to be hard for a grid:
clusters, coincident centres, one body larger than a cell, wide extents, robots outside
the indexed area.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzynav.config import SensorParams
from fuzzynav.sensors import read_sensors
from fuzzynav.spatial import _build, _grid_params
from fuzzynav.world import Layout, clearances

coords = st.floats(-300, 300, allow_nan=False, width=64)


@st.composite
def layouts(draw, max_bodies: int = 40):
    """Random disks, some clustered, some coincident, spread over a random extent."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    b = draw(st.integers(0, max_bodies))
    scale = draw(st.sampled_from([1.0, 10.0, 100.0, 1000.0]))
    centers = rng.uniform(-scale, scale, (b, 2))
    if b > 3 and draw(st.booleans()):
        centers[1] = centers[0]  # coincident centres
        centers[2] = centers[0] + [1e-9, 0.0]
    if b > 5 and draw(st.booleans()):
        centers[b // 2 :] = rng.normal(0.0, 2.0, (b - b // 2, 2))  # a tight cluster
    radii = rng.uniform(0.0, 10.0, b)
    if b > 1 and draw(st.booleans()):
        radii[-1] = scale  # one body far larger than the rest (and than a grid cell)
    return centers, radii, rng


def _walls(rng, k, scale):
    a = rng.uniform(-scale, scale, (k, 2))
    b = a + rng.uniform(-scale / 2, scale / 2, (k, 2))
    if k > 1:
        b[0] = a[0]  # a zero-length wall
    return a, b


@settings(max_examples=150, deadline=None)
@given(
    layouts(),
    st.integers(1, 12),
    st.integers(0, 6),
    st.sampled_from([0.0, 11.25, 45.0, 90.0]),
    st.floats(1.0, 60.0),
)
def test_fast_sensing_is_bit_identical_to_numpy(layout, n_robots, n_walls, beta, rho):
    centers, radii, rng = layout
    scale = max(1.0, float(np.abs(centers).max(initial=1.0)))
    robots = rng.uniform(-scale, scale, (n_robots, 2))
    if centers.shape[0] and n_robots > 1:
        robots[0] = centers[0] + [radii[0] + 4.0, 0.0]  # touching a disk
    r_body = rng.uniform(0.5, 5.0, n_robots)
    disk_c = np.vstack([robots, centers])
    disk_r = np.concatenate([r_body, radii])
    self_index = np.arange(n_robots)
    if n_robots > 2:
        self_index[-1] = -1  # a robot whose body is not among the disks
    wa, wb = _walls(rng, n_walls, scale)
    heading = rng.uniform(-np.pi, np.pi, n_robots)
    params = SensorParams(range=rho, beam_half_angle=beta)
    args = (robots, heading, r_body, disk_c, disk_r, self_index, wa, wb, params)
    fast = read_sensors(*args, engine="fast")
    ref = read_sensors(*args, engine="numpy")
    np.testing.assert_array_equal(fast[0], ref[0])
    np.testing.assert_array_equal(fast[1], ref[1])


def _layout(robot_radius, walls_a, walls_b) -> Layout:
    n = robot_radius.shape[0]
    return Layout(
        robot_radius=robot_radius,
        target=np.zeros((n, 2)),
        static_centers=np.zeros((0, 2)),
        static_radii=np.zeros(0),
        moving_radii=np.zeros(0),
        walls_a=walls_a,
        walls_b=walls_b,
        body_names=(),
        body_kinds=(),
        wall_names=(),
        wall_kinds=(),
        motion=None,  # type: ignore[arg-type]
    )


@settings(max_examples=200, deadline=None)
@given(layouts(), st.integers(1, 15), st.integers(0, 4))
def test_fast_clearances_are_bit_identical_to_numpy(layout, n_robots, n_walls):
    centers, radii, rng = layout
    scale = max(1.0, float(np.abs(centers).max(initial=1.0)))
    robots = rng.uniform(-3 * scale, 3 * scale, (n_robots, 2))  # some outside the grid
    r_body = rng.uniform(0.5, 5.0, n_robots)
    if n_robots > 2:
        robots[1] = robots[0]  # two robots at one place: a tie and an overlap
        r_body[1] = r_body[0]
    wa, wb = _walls(rng, n_walls, scale)
    lay = _layout(r_body, wa, wb)
    disk_c = np.vstack([robots, centers])
    disk_r = np.concatenate([r_body, radii])
    gap_f, near_f = clearances(robots, lay, disk_c, disk_r, engine="fast")
    gap_n, near_n = clearances(robots, lay, disk_c, disk_r, engine="numpy")
    np.testing.assert_array_equal(gap_f, gap_n)
    np.testing.assert_array_equal(near_f, near_n)


def test_grid_is_bounded_for_sparse_worlds():
    """Two far-apart bodies do not make a huge grid (cells grow instead)."""
    centers = np.array([[0.0, 0.0], [1e7, 1e7]])
    x0, y0, h, nx, ny = _grid_params(centers, 1.0)
    assert nx * ny <= 4 * 2 + 16
    start, order = _build(centers, x0, y0, h, nx, ny)
    assert order.tolist() == [0, 1] and start[-1] == 2
