"""The occupancy grid and grid planner (fuzzynav.mapping) against independent oracles.

Oracles: scipy's Dijkstra on the same 8-connected, no-corner-cutting graph (A*'s path
costs), shapely's exact segment/square intersection (line of sight), brute-force
inflation with numpy, the real simulator's readings of known walls and disks (the map),
a never-scrolling large map (scrolling), and a U-shaped pocket run in the simulator
with a small controller that drives to the planner's sub-goals.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from fuzzynav.config import Config
from fuzzynav.controllers.base import Decision, Observation
from fuzzynav.controllers.baselines import (
    body_pose,
    drive_toward,
    goal_inputs,
    goal_speed,
    make_decision,
    unicycle_to_command,
)
from fuzzynav.io import load_config
from fuzzynav.mapping import (
    PLAN_BUDGET,
    PLAN_OK,
    PLAN_UNREACHABLE,
    MapParams,
    OccupancyMap,
    astar,
    inflate,
    line_of_sight,
)
from fuzzynav.scenario import Scenario
from fuzzynav.simulate import run

SQRT2 = np.sqrt(2.0)
RHO = Config().sensors.range


# -- oracles ---------------------------------------------------------------------------------


def grid_graph(blocked: np.ndarray):
    """The planner's graph: 8-connected free cells, diagonals only past two free cells."""
    h, w = blocked.shape
    rows, cols, vals = [], [], []
    for y in range(h):
        for x in range(w):
            if blocked[y, x]:
                continue
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    nx, ny = x + dx, y + dy
                    if (dx, dy) == (0, 0) or not (0 <= nx < w and 0 <= ny < h):
                        continue
                    if blocked[ny, nx]:
                        continue
                    if dx and dy and (blocked[y, nx] or blocked[ny, x]):
                        continue
                    rows.append(y * w + x)
                    cols.append(ny * w + nx)
                    vals.append(SQRT2 if dx and dy else 1.0)
    return csr_matrix((vals, (rows, cols)), shape=(h * w, h * w))


def shortest(blocked: np.ndarray, start) -> np.ndarray:
    """Dijkstra distances [cells] from cell ``start = (ix, iy)`` to every cell, (H*W,)."""
    w = blocked.shape[1]
    return dijkstra(grid_graph(blocked), indices=start[1] * w + start[0])


def octile(a, b) -> float:
    dx, dy = abs(a[0] - b[0]), abs(a[1] - b[1])
    return max(dx, dy) - min(dx, dy) + SQRT2 * min(dx, dy)


def brute_inflate(logodds: np.ndarray, threshold: int, radius_cells: float) -> np.ndarray:
    occ = np.argwhere(logodds >= threshold)  # (iy, ix)
    h, w = logodds.shape
    yy, xx = np.mgrid[0:h, 0:w]
    out = logodds >= threshold
    for oy, ox in occ:
        out |= ((xx - ox) ** 2 + (yy - oy) ** 2).astype(float) < radius_cells * radius_cells
    return out


def touched_cells(a, b, shape, grow=0.0) -> set[tuple[int, int]]:
    """(ix, iy) of the cells whose closed square, grown by ``grow``, meets the segment a-b."""
    h, w = shape
    geom = shapely.Point(a) if tuple(a) == tuple(b) else shapely.LineString([a, b])
    return {
        (ix, iy)
        for iy in range(h)
        for ix in range(w)
        if shapely.box(ix - grow, iy - grow, ix + 1 + grow, iy + 1 + grow).intersects(geom)
    }


def check_path(blocked, path, start, cost):
    """A valid path: from start, 8-adjacent free steps, no corner cut, of length cost."""
    assert tuple(path[0]) == tuple(start)
    length = 0.0
    for (x0, y0), (x1, y1) in itertools.pairwise(path):
        dx, dy = x1 - x0, y1 - y0
        assert max(abs(dx), abs(dy)) == 1
        assert not blocked[y1, x1]
        if dx and dy:
            assert not blocked[y0, x1] and not blocked[y1, x0]
        length += SQRT2 if dx and dy else 1.0
    assert length == pytest.approx(cost, abs=1e-9)


grids = st.integers(1, 9).flatmap(
    lambda h: st.integers(1, 9).flatmap(
        lambda w: st.tuples(
            st.lists(st.booleans(), min_size=h * w, max_size=h * w).map(
                lambda v: np.array(v, dtype=bool).reshape(h, w)
            ),
            st.integers(0, w - 1),
            st.integers(0, h - 1),
            st.integers(0, w - 1),
            st.integers(0, h - 1),
        )
    )
)


# -- A* ----------------------------------------------------------------------------------------


@given(grids)
def test_astar_cost_equals_dijkstra_and_unreachable_goals_are_reported(case):
    blocked, sx, sy, gx, gy = case
    blocked = blocked.copy()
    blocked[sy, sx] = blocked[gy, gx] = False
    w = blocked.shape[1]
    dist = shortest(blocked, (sx, sy))
    status, cost, path, _ = astar(blocked, (sx, sy), (gx, gy))
    check_path(blocked, path, (sx, sy), cost)
    if np.isfinite(dist[gy * w + gx]):
        assert status == PLAN_OK
        assert tuple(path[-1]) == (gx, gy)
        assert cost == pytest.approx(dist[gy * w + gx], abs=1e-9)
    else:
        assert status == PLAN_UNREACHABLE
        # the path ends at the reachable cell nearest the goal (octile), then cheapest
        reach = [(c % w, c // w) for c in np.flatnonzero(np.isfinite(dist))]
        h_min = min(octile(c, (gx, gy)) for c in reach)
        end = tuple(path[-1])
        assert octile(end, (gx, gy)) == pytest.approx(h_min, abs=1e-9)
        near = [c for c in reach if abs(octile(c, (gx, gy)) - h_min) < 1e-9]
        assert cost == pytest.approx(min(dist[c[1] * w + c[0]] for c in near), abs=1e-9)


@given(grids, st.integers(1, 6))
def test_astar_on_a_budget_stops_there_on_a_shortest_path(case, budget):
    blocked, sx, sy, gx, gy = case
    blocked = blocked.copy()
    blocked[sy, sx] = blocked[gy, gx] = False
    w = blocked.shape[1]
    dist = shortest(blocked, (sx, sy))
    status, cost, path, expansions = astar(blocked, (sx, sy), (gx, gy), max_expansions=budget)
    assert expansions <= budget
    check_path(blocked, path, (sx, sy), cost)
    end = tuple(path[-1])
    assert cost == pytest.approx(dist[end[1] * w + end[0]], abs=1e-9)  # closed: optimal
    if status == PLAN_BUDGET:
        assert expansions == budget
    else:
        full = astar(blocked, (sx, sy), (gx, gy))
        assert status == full[0] and cost == pytest.approx(full[1], abs=1e-9)


def test_astar_budget_is_reported_on_a_long_search():
    blocked = np.zeros((40, 40), dtype=bool)
    blocked[5:35, 20] = True  # a wall between start and goal
    status, _, path, expansions = astar(blocked, (2, 20), (38, 20), max_expansions=50)
    assert status == PLAN_BUDGET and expansions == 50
    assert octile(tuple(path[-1]), (38, 20)) < octile((2, 20), (38, 20))  # got closer


# -- line of sight, inflation, path_free -----------------------------------------------------

coords = st.one_of(
    st.floats(-2.0, 9.0, allow_nan=False),
    st.integers(-2, 9).map(float),
    st.integers(-4, 18).map(lambda k: k / 2.0),
)


@given(
    st.integers(1, 7),
    st.integers(1, 7),
    st.tuples(coords, coords),
    st.tuples(coords, coords),
)
def test_line_of_sight_blocks_exactly_the_cells_the_segment_touches(h, w, a, b):
    strict = touched_cells(a, b, (h, w))
    grown = touched_cells(a, b, (h, w), grow=1e-6)
    for iy in range(h):
        for ix in range(w):
            g = np.zeros((h, w), dtype=bool)
            g[iy, ix] = True
            seen = line_of_sight(g, a, b)
            if (ix, iy) in strict:
                assert not seen, (ix, iy)
            if (ix, iy) not in grown:
                assert seen, (ix, iy)
    assert line_of_sight(np.zeros((h, w), dtype=bool), a, b)


def test_line_of_sight_between_diagonal_neighbours_needs_both_side_cells_free():
    g = np.zeros((3, 3), dtype=bool)
    assert line_of_sight(g, (0.5, 0.5), (1.5, 1.5))
    g[0, 1] = True  # the cell the diagonal passes at its corner
    assert not line_of_sight(g, (0.5, 0.5), (1.5, 1.5))


@given(
    st.integers(1, 12),
    st.integers(1, 12),
    st.integers(0, 2**32 - 1),
    st.floats(0.0, 4.5),
)
def test_inflation_matches_brute_force(h, w, seed, radius_cells):
    rng = np.random.default_rng(seed)
    lo = rng.integers(-8, 9, size=(h, w)).astype(np.int8)
    np.testing.assert_array_equal(inflate(lo, 4, radius_cells), brute_inflate(lo, 4, radius_cells))


@given(
    st.integers(0, 2**32 - 1),
    st.tuples(coords, coords),
    st.tuples(coords, coords),
    st.floats(0.2, 3.0),
)
def test_path_free_is_line_of_sight_on_the_brute_force_inflated_map(seed, a, b, radius):
    p = MapParams(cells=8, scroll_margin=0, cell_size=0.5, margin=0.25)
    m = OccupancyMap(1, p)
    m.reset([[0.0, 0.0]], [radius])  # window origin at cell -4: world = (cell - 4) * 0.5
    rng = np.random.default_rng(seed)
    m.logodds[0] = np.where(rng.random((8, 8)) < 0.08, 6, rng.integers(-8, 4, (8, 8)))
    m.recount()
    blocked = brute_inflate(m.logodds[0], p.occ_threshold, (radius + p.margin) / p.cell_size)
    to_world = lambda c: [(c[0] - 4) * 0.5, (c[1] - 4) * 0.5]  # noqa: E731
    free = m.path_free([0], [to_world(a)], [to_world(b)])[0]
    strict = touched_cells(a, b, (8, 8))
    grown = touched_cells(a, b, (8, 8), grow=1e-6)
    if any(blocked[iy, ix] for ix, iy in strict):
        assert not free
    if not any(blocked[iy, ix] for ix, iy in grown):
        assert free


# -- the planner on a map --------------------------------------------------------------------


@given(st.integers(0, 2**32 - 1), st.floats(0.5, 2.5))
def test_plan_cost_equals_dijkstra_on_the_inflated_map(seed, radius):
    p = MapParams(cells=16, scroll_margin=0, lookahead=6.0)
    m = OccupancyMap(2, p)
    m.reset([[0.0, 0.0], [0.0, 0.0]], [radius, radius])  # origin at cell -8
    rng = np.random.default_rng(seed)
    m.logodds[:] = np.where(rng.random((2, 16, 16)) < 0.12, 5, 0)
    m.recount()
    blocked = [brute_inflate(m.logodds[i], p.occ_threshold, radius) for i in range(2)]
    free = [np.argwhere(~b) for b in blocked]  # (iy, ix)
    if min(len(f) for f in free) < 2:
        return
    picks = [f[rng.choice(len(f), 2, replace=False)] for f in free]
    start = np.array([[pk[0][1] - 8 + 0.5, pk[0][0] - 8 + 0.5] for pk in picks])
    goal = np.array([[pk[1][1] - 8 + 0.3, pk[1][0] - 8 + 0.7] for pk in picks])
    res = m.plan([0, 1], start, goal)
    for i in range(2):
        s = (picks[i][0][1], picks[i][0][0])
        d = shortest(blocked[i], s)[picks[i][1][0] * 16 + picks[i][1][1]]
        if np.isfinite(d):
            assert res.status[i] == PLAN_OK and res.ok[i]
            assert res.cost[i] == pytest.approx(d, abs=1e-9)
            # the sub-goal is in sight of the start on the inflated map, within lookahead
            a = start[i] + 8
            assert line_of_sight(blocked[i], a, res.subgoal[i] + 8)
            assert np.hypot(*(res.subgoal[i] - start[i])) <= p.lookahead + 1.0
        else:
            assert res.status[i] == PLAN_UNREACHABLE and not res.ok[i]


def test_plan_to_a_goal_outside_the_window_or_blocked_uses_the_nearest_cell():
    p = MapParams(cells=20, scroll_margin=0, lookahead=100.0)
    m = OccupancyMap(1, p)
    m.reset([[0.0, 0.0]], [1.0])  # cells -10 .. 9
    # outside: the window's nearest cell is (19, 12) (world cell (9, 2)), seen from start
    res = m.plan([0], [[0.5, 0.5]], [[500.0, 2.5]])
    assert res.ok[0]
    np.testing.assert_allclose(res.subgoal[0], [9.5, 2.5])
    assert res.cost[0] == pytest.approx(octile((10, 10), (19, 12)))
    # a goal inside an occupied block: the nearest free cell of the inflated map
    m.logodds[0, 14:17, 14:17] = 10  # world cells 4..6
    m.recount()
    res = m.plan([0], [[0.5, 0.5]], [[5.5, 5.5]])
    blocked = brute_inflate(m.logodds[0], p.occ_threshold, 1.0)
    free = np.argwhere(~blocked)
    d2 = ((free - [15, 15]) ** 2).sum(axis=1)
    nearest = free[d2 == d2.min()][0]  # lowest row first, then column
    assert res.ok[0]
    np.testing.assert_allclose(res.subgoal[0], [nearest[1] - 10 + 0.5, nearest[0] - 10 + 0.5])
    # a blocked start: planning starts from the nearest free cell
    res = m.plan([0], [[5.5, 5.5]], [[-5.5, -5.5]])
    assert res.ok[0]
    assert res.cost[0] == pytest.approx(
        shortest(blocked, (nearest[1], nearest[0]))[4 * 20 + 4], abs=1e-9
    )


# -- the map, from the real simulator --------------------------------------------------------


class MapDriver:
    """A test controller: maps with an OccupancyMap and drives to the planner's sub-goals.

    ``mode``: "still" (records only), "straight" (full speed ahead), or "plan" (the
    straight line to the target when it is free on the inflated map, else the sub-goal).
    """

    def __init__(self, config: Config, params: MapParams, mode: str = "plan") -> None:
        self.config, self.params, self.mode = config, params, mode
        self.maps: list[OccupancyMap] = []
        self.origins: list[np.ndarray] = []
        self.plans = 0

    def reset(self, n_robots: int) -> None:
        self.map = OccupancyMap(n_robots, self.params, self.config.sensors.beam_half_angle)
        self.started = False

    def step(self, obs: Observation) -> Decision:
        rob = self.config.robot
        centre, heading = body_pose(obs.odom, rob.axle_offset)
        if not self.started:
            self.map.reset(centre, obs.radius)
            self.started = True
        self.map.update(centre, heading, obs.radius, obs.readings, self.config.sensors.range)
        self.origins.append(self.map.origin.copy())
        n = centre.shape[0]
        target = obs.target.copy()
        if self.mode == "plan":
            idx = np.arange(n)
            blocked = ~self.map.path_free(idx, centre, obs.target)
            if blocked.any():
                res = self.map.plan(idx[blocked], centre[blocked], obs.target[blocked])
                target[blocked] = res.subgoal
                self.plans += 1
        dist, bearing, D, Psi = goal_inputs(centre, heading, target, obs.radius)
        if self.mode == "still":
            command = np.zeros((n, 2))
        elif self.mode == "straight":
            command = np.ones((n, 2))
        else:
            v, omega = drive_toward(heading, bearing, goal_speed(dist, rob.v_max, 1.5), 2.0)
            command = unicycle_to_command(v, omega, rob.v_max, rob.wheel_base)
        return make_decision(command, obs.active, np.zeros(n, dtype=bool), D, Psi)


def world_cells(m: OccupancyMap, i: int, mask: np.ndarray) -> np.ndarray:
    """(K, 2) world cell indices (ix, iy) of the cells where mask[iy, ix]."""
    iy, ix = np.nonzero(mask)
    return np.stack([ix + m.origin[i, 0], iy + m.origin[i, 1]], axis=1)


def still_run(scenario_kw: dict, seconds: float = 1.0) -> OccupancyMap:
    sc = Scenario(name="map", time_limit=seconds, **scenario_kw)
    cfg = Config()
    ctrl = MapDriver(cfg, MapParams(), mode="still")
    run(sc, cfg, controller=ctrl)
    return ctrl.map


@pytest.mark.parametrize("heading", [0.0, 20.0])
@pytest.mark.parametrize("wall_x", [60.5, 60.95])
def test_a_wall_ahead_is_mapped_on_the_wall_free_before_it_and_unknown_behind(heading, wall_x):
    m = still_run(
        {
            "robots": [{"name": "R", "start": [50, 50], "target": [40, 50], "heading": heading}],
            "walls": [{"a": [wall_x, 20], "b": [wall_x, 80]}],
        }
    )
    occ = world_cells(m, 0, m.logodds[0] >= m.params.occ_threshold)
    free = world_cells(m, 0, m.logodds[0] < 0)
    assert len(occ) >= 5
    assert set(occ[:, 0].tolist()) == {60}  # the column [60, 61) holds the wall
    assert free[:, 0].max() <= 59  # nothing at or behind the wall is free
    # straight ahead (beam s0 along the heading), from the surface to the wall: every
    # point of the axis is near a free cell (a Bresenham line's cells are within half a
    # cell of it across its main direction
    th = np.radians(heading)
    t = np.arange(4.5, (wall_x - 50) / np.cos(th) - 2.5, 0.25)
    axis = np.stack([50 + t * np.cos(th), 50 + t * np.sin(th)], axis=1)
    gap = np.hypot(*(axis[:, None, :] - (free[None, :, :] + 0.5)).transpose(2, 0, 1)).min(axis=1)
    # (and the line joins the two end cells' centres: one more cell across, at most)
    assert len(t) > 10 and gap.max() <= np.hypot(0.5, 1.0) + 1e-9


def test_a_disk_ahead_is_mapped_on_its_surface_and_nothing_inside_is_free():
    centre, radius = np.array([63.0, 54.0]), 6.0
    m = still_run(
        {
            "robots": [{"name": "R", "start": [50, 50], "target": [40, 50], "heading": 10.0}],
            "static_obstacles": [{"name": "O", "center": centre.tolist(), "radius": radius}],
        }
    )
    occ = world_cells(m, 0, m.logodds[0] >= m.params.occ_threshold) + 0.5
    free = world_cells(m, 0, m.logodds[0] < 0)
    assert len(occ) >= 3
    dist = np.hypot(*(occ - centre).T)
    assert np.all(np.abs(dist - radius) <= np.sqrt(0.5) + 1e-9)  # the cells of surface points
    # no free cell reaches into the disk: the nearest point of its square is outside
    nearest = np.clip(centre, free, free + 1)
    assert np.all(np.hypot(*(nearest - centre).T) >= radius - 1e-9)


def test_scrolling_keeps_mapped_cells_at_their_world_coordinates():
    # the robot drives straight along a corridor; the small window scrolls, the large
    # one never does; rays never leave either window, so the small map must be the large
    # one seen through the small window, cell for cell
    small = MapParams(cells=96, scroll_margin=38)
    large = MapParams(cells=420, scroll_margin=0)
    sc = Scenario(
        name="corridor",
        time_limit=30.0,
        robots=[{"name": "R", "start": [10, 50], "target": [400, 50], "heading": 0.0}],
        walls=[{"a": [0, 41.5], "b": [400, 41.5]}, {"a": [0, 58.5], "b": [400, 58.5]}],
    )
    cfg = Config()
    drivers = [MapDriver(cfg, p, mode="straight") for p in (small, large)]

    class Both:
        def reset(self, n):
            for d in drivers:
                d.reset(n)

        def step(self, obs):
            decisions = [d.step(obs) for d in drivers]
            return decisions[0]

    traj = run(sc, cfg, controller=Both())
    assert traj.pose[-1, 0, 0] > 120  # it went 110 units
    ms, ml = drivers[0].map, drivers[1].map
    scrolls = {tuple(o[0]) for o in drivers[0].origins}
    assert len(scrolls) >= 2  # the small window did scroll
    assert len({tuple(o[0]) for o in drivers[1].origins}) == 1
    shift = ms.origin[0] - ml.origin[0]
    assert shift[0] > 0
    seen = ml.logodds[0, shift[1] : shift[1] + 96, shift[0] : shift[0] + 96]
    np.testing.assert_array_equal(ms.logodds[0], seen)
    assert (ms.logodds[0] >= 4).sum() >= 20  # and there is something in it
    # the corridor's walls are where they are in the world: rows [41, 42) and [58, 59)
    occ = world_cells(ms, 0, ms.logodds[0] >= 4)
    assert set(occ[:, 1].tolist()) == {41, 58}
    assert occ[:, 0].max() - occ[:, 0].min() >= 60


def test_memory_does_not_grow_with_the_run():
    rng = np.random.default_rng(3)

    def after(ticks: int) -> tuple[int, dict]:
        m = OccupancyMap(3)
        m.reset(np.zeros((3, 2)), np.full(3, 4.0))
        for t in range(ticks):
            centre = np.array([[0.4 * t, 0.0], [0.0, -0.3 * t], [5 * np.sin(t / 9), 0.0]])
            readings = rng.uniform(0.0, 40.0, (3, 16))
            m.update(centre, np.full(3, 0.1 * t), np.full(3, 4.0), readings, 30.0)
            if t % 50 == 0:
                m.plan([0, 1, 2], centre, centre + 60.0)
        arrays = {k: (v.shape, v.dtype) for k, v in vars(m).items() if isinstance(v, np.ndarray)}
        return m.nbytes, arrays

    short, long = after(20), after(3000)
    assert short == long
    assert short[0] == sum(np.prod(s) * d.itemsize for s, d in short[1].values())
    # the bound stated in the module's docstring: per robot and shared
    c = MapParams().cells
    per_robot, shared = 3 * c * c + 32 + 8 * (2 * 4 + 1), 73 * c * c + 8 * (6 * c + 17)
    assert short[0] == 3 * per_robot + shared
    assert (per_robot, shared) == (49_256, 1_202_312)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_inflation_kept_by_update_equals_a_recount_after_scrolls(seed):
    # random readings (NaN and skipped echoes too) from robots that move fast enough to
    # scroll often; radii differ per robot, so the disks do
    rng = np.random.default_rng(seed)
    p = MapParams(cells=48, scroll_margin=20, margin=0.7, l_occ=5, l_free=-2)
    m = OccupancyMap(3, p)
    radius = np.array([4.0, 2.5, 1.0])
    m.reset(np.zeros((3, 2)), radius)
    centre = np.zeros((3, 2))
    origins = set()
    for t in range(400):
        centre += rng.normal(0.0, 1.5, (3, 2)) + np.array([0.6, -0.3])
        readings = (
            rng.uniform(0.0, 30.0, (3, 16)) * (rng.random((3, 16)) < 0.7)
            + (rng.random((3, 16)) < 0.3) * 30.0
        )
        readings[rng.random((3, 16)) < 0.05] = np.nan
        skip = rng.random((3, 16)) < 0.1
        m.update(centre, rng.uniform(-4, 4, 3), radius, readings, 20.0, skip=skip)
        origins.add(tuple(m.origin[0]))
        if t % 25 == 24:
            for i in range(3):
                r = (radius[i] + p.margin) / p.cell_size
                want = brute_inflate(m.logodds[i], p.occ_threshold, r)
                np.testing.assert_array_equal(m.blocked(i), want)
                assert m.near[i].min() >= 0
    assert len(origins) > 5
    assert (m.logodds >= p.occ_threshold).sum() > 20


def test_all_robots_at_once_equals_one_at_a_time():
    # shared scratch and search stamps must not leak from one robot (or call) to the next
    rng = np.random.default_rng(5)
    n = 4
    radius = np.array([4.0, 3.0, 4.0, 2.0])
    together, alone = OccupancyMap(n), OccupancyMap(n)
    start = rng.uniform(0, 50, (n, 2))
    together.reset(start, radius)
    alone.reset(start, radius)
    centre = start.copy()
    for t in range(120):
        centre += rng.normal(0.0, 0.8, (n, 2))
        heading = rng.uniform(-3, 3, n)
        readings = np.where(rng.random((n, 16)) < 0.5, rng.uniform(0, 30, (n, 16)), 30.0)
        together.update(centre, heading, radius, readings, 30.0)
        for i in range(n):
            alone.update(centre, heading, radius, readings, 30.0, active=np.arange(n) == i)
        if t % 20 == 19:
            goal = centre + rng.uniform(-60, 60, (n, 2))
            both = together.plan(np.arange(n), centre, goal)
            for i in (2, 0, 3, 1):
                one = alone.plan([i], centre[i : i + 1], goal[i : i + 1])
                np.testing.assert_array_equal(one.subgoal[0], both.subgoal[i])
                assert one.status[0] == both.status[i] and one.cost[0] == both.cost[i]
            np.testing.assert_array_equal(
                together.path_free(np.arange(n), centre, goal),
                [alone.path_free([i], centre[i : i + 1], goal[i : i + 1])[0] for i in range(n)],
            )
    np.testing.assert_array_equal(together.logodds, alone.logodds)
    np.testing.assert_array_equal(together.near, alone.near)
    np.testing.assert_array_equal(together.origin, alone.origin)


def test_bad_inputs_are_refused():
    m = OccupancyMap(2)
    m.reset(np.zeros((2, 2)), [4.0, 4.0])
    with pytest.raises(IndexError):
        m.plan([2], [[0.0, 0.0]], [[1.0, 1.0]])
    with pytest.raises(IndexError):
        m.path_free([-1], [[0.0, 0.0]], [[1.0, 1.0]])
    with pytest.raises(ValueError, match="finite"):
        m.plan([0], [[np.nan, 0.0]], [[1.0, 1.0]])
    with pytest.raises(ValueError, match="finite"):
        m.path_free(np.array([True, False]), [[0.0, 0.0]], [[np.inf, 1.0]])
    with pytest.raises(ValueError, match="shape"):
        m.update(np.zeros((2, 2)), np.zeros(2), [4.0, 4.0], np.zeros((2, 15)), 30.0)
    with pytest.raises(ValueError, match="scroll_margin"):
        MapParams(cells=40, scroll_margin=20)
    # a robot whose centre is not finite is left alone; NaN readings mark nothing
    before = m.logodds.copy()
    m.update([[np.nan, 0.0], [0.0, 0.0]], [0.0, 0.0], 4.0, np.full((2, 16), np.nan), 30.0)
    np.testing.assert_array_equal(m.logodds, before)


# -- integration: out of a pocket -----------------------------------------------------------

POCKET = {
    "robots": [{"name": "R", "start": [50, 50], "target": [85, 50]}],
    "walls": [
        {"a": [62, 34], "b": [62, 66]},  # the back of the U, between robot and target
        {"a": [34, 66], "b": [62, 66]},
        {"a": [34, 34], "b": [62, 34]},
    ],
}


def test_the_pocket_traps_a_goal_seeker():
    traj = run(Scenario(name="pocket", time_limit=60.0, **POCKET), Config(), controller="goal")
    assert traj.outcome() != "1 arrived"


def test_planning_on_the_map_leads_out_of_the_pocket():
    cfg = Config()
    ctrl = MapDriver(cfg, MapParams(margin=1.5), mode="plan")
    traj = run(Scenario(name="pocket", time_limit=150.0, **POCKET), cfg, controller=ctrl)
    assert traj.outcome() == "1 arrived", traj.events
    assert ctrl.plans > 0
    assert np.nanmin(traj.clearance) > 0


def test_out_of_the_pocket_with_noisy_sensors_and_encoders():
    # sensor noise 0.5 units, encoder noise 2 %: the map still leads out, around the U, to
    # the target of the odometry; the truth ends within the drift of it (here 1.8 units,
    # more than the goal tolerance: that is the localisation's business, not the map's)
    cfg = load_config("noisy")
    ctrl = MapDriver(cfg, MapParams(margin=1.5), mode="plan")
    traj = run(Scenario(name="pocket", time_limit=80.0, **POCKET), cfg, controller=ctrl, seed=1)
    assert not [e for e in traj.events if e.kind == "collision"]
    assert np.nanmin(traj.clearance) > 0
    final = traj.pose[-1, 0, :2]
    assert np.hypot(*(final - POCKET["robots"][0]["target"])) < 3.0
    assert np.hypot(*(traj.odom[-1, 0, :2] - POCKET["robots"][0]["target"])) < 1.5
