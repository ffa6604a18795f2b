"""Tests of the 16-sensor proximity model (fuzzynav.sensors)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import fuzzynav.sensors as sensors_module
from fuzzynav.config import SensorParams
from fuzzynav.geometry import cone_disk_distance, cone_segment_distance
from fuzzynav.sensors import (
    N_SENSORS,
    SENSOR_BEARINGS_DEG,
    SENSOR_BEARINGS_RAD,
    read_sensors,
    sensor_directions,
)

NO_WALLS = np.zeros((0, 2))
R_BODY = 4.0
BETA_DEG = 11.25


def _read(
    origins, headings, disks, radii, self_index, walls=None, params=None, rngs=None, r=R_BODY
):
    walls_a, walls_b = (NO_WALLS, NO_WALLS) if walls is None else walls
    origins = np.asarray(origins, float).reshape(-1, 2)
    return read_sensors(
        origins,
        np.asarray(headings, float).reshape(-1),
        np.full(len(origins), r),
        np.asarray(disks, float).reshape(-1, 2),
        np.asarray(radii, float).reshape(-1),
        np.asarray(self_index).reshape(-1),
        walls_a,
        walls_b,
        params or SensorParams(),
        rngs=rngs,
    )


def _angular_gap_deg(a_deg, b_deg):
    """|a - b| wrapped to [0, 180], computed independently of fuzzynav.geometry."""
    return np.degrees(np.abs(np.angle(np.exp(1j * np.radians(a_deg - b_deg)))))


# ----------------------------------------------------------------------------- layout


def test_bearings_table():
    expected = [0, 22.5, -22.5, 45, -45, 67.5, -67.5, 90, -90, 112.5, -112.5, 135, -135]
    expected += [157.5, -157.5, -180]
    np.testing.assert_array_equal(SENSOR_BEARINGS_DEG, expected)
    assert N_SENSORS == 16 == SENSOR_BEARINGS_DEG.shape[0]
    np.testing.assert_allclose(SENSOR_BEARINGS_RAD, np.radians(expected))
    # odd = left (positive), even = right (negative), s0 front, s15 back
    assert np.all(SENSOR_BEARINGS_DEG[1::2][:-1] > 0) and np.all(SENSOR_BEARINGS_DEG[2::2] < 0)
    # the 16 beams are 22.5 deg apart around the circle
    np.testing.assert_array_equal(np.sort(np.mod(SENSOR_BEARINGS_DEG, 360)), 22.5 * np.arange(16))
    for arr in (SENSOR_BEARINGS_DEG, SENSOR_BEARINGS_RAD):
        with pytest.raises(ValueError):
            arr[0] = 1.0


def test_sensor_directions():
    d = sensor_directions([0.0, 1.0])
    assert d.shape == (2, 16)
    np.testing.assert_allclose(d[1] - 1.0, SENSOR_BEARINGS_RAD)


# ----------------------------------------------------------------------------- geometry of echoes


def _check_disk_on_bearing(k, dist, rd, heading, origin, beta_deg):
    """A disk of radius rd at centre distance dist on sensor k's bearing."""
    params = SensorParams(beam_half_angle=beta_deg)
    rho = params.range
    bearing = SENSOR_BEARINGS_DEG[k]
    world = heading + math.radians(bearing)
    c = (origin[0] + dist * math.cos(world), origin[1] + dist * math.sin(world))
    readings, hit = _read([origin], [heading], [origin, c], [R_BODY, rd], [0], params=params)
    surface = dist - R_BODY - rd  # closed form: centre distance minus both radii
    half_width = math.degrees(math.asin(rd / dist))
    gap = _angular_gap_deg(SENSOR_BEARINGS_DEG, bearing)
    touched = gap <= beta_deg + half_width
    for j in range(N_SENSORS):
        if j == k:
            if surface < rho:
                assert readings[0, j] == pytest.approx(surface, abs=1e-9)
                assert hit[0, j] == 1
            else:
                assert readings[0, j] == rho and hit[0, j] == -1
        elif not touched[j]:
            assert readings[0, j] == rho and hit[0, j] == -1, (j, readings[0])
        else:
            assert hit[0, j] in (1, -1)
            assert readings[0, j] >= min(surface, rho) - 1e-9
    return touched


@pytest.mark.parametrize("k", range(N_SENSORS))
@pytest.mark.parametrize("dist", [7.0, 12.0, 20.0, 33.0, 36.5])
def test_disk_on_each_bearing_is_seen_at_exact_distance(k, dist):
    touched = _check_disk_on_bearing(k, dist, 2.0, 0.3, (5.0, -3.0), BETA_DEG)
    # the layout exercises both: neighbours seen (close disk) and not seen (far one)
    assert touched.sum() == (3 if dist == 7.0 else 1)


@settings(deadline=None, max_examples=200)
@given(
    k=st.integers(0, 15),
    dist=st.floats(6.5, 40.0),
    rd=st.floats(0.5, 2.4),
    heading=st.floats(-10.0, 10.0),
    origin=st.tuples(st.floats(-50, 50), st.floats(-50, 50)),
    beta_deg=st.sampled_from([0.0, 5.0, BETA_DEG, 20.0]),
)
def test_disk_on_bearing_property(k, dist, rd, heading, origin, beta_deg):
    # stay away from exact tangency with a neighbouring beam edge and from the range edge
    half_width = math.degrees(math.asin(rd / dist))
    gaps = _angular_gap_deg(SENSOR_BEARINGS_DEG, SENSOR_BEARINGS_DEG[k])
    assume(np.all(np.abs(gaps - beta_deg - half_width) > 1e-6))
    assume(abs(dist - R_BODY - rd - 30.0) > 1e-6)
    _check_disk_on_bearing(k, dist, rd, heading, origin, beta_deg)


def test_thin_rays_see_only_on_the_ray():
    params = SensorParams(beam_half_angle=0.0)
    # disk centred between s0 (0 deg) and s1 (22.5 deg), too small to reach either ray
    c = 10 * np.array([math.cos(math.radians(11.25)), math.sin(math.radians(11.25))])
    readings, hit = _read([(0, 0)], [0.0], [c], [1.0], [-1], params=params)
    assert np.all(hit == -1) and np.all(readings == 30.0)
    # with the default beams it is seen by both
    readings, hit = _read([(0, 0)], [0.0], [c], [1.0], [-1])
    assert set(np.flatnonzero(hit == 0)) == {0, 1}
    np.testing.assert_allclose(readings[0, [0, 1]], 10 - 1 - R_BODY)


def test_no_echo_reads_rho_exactly():
    params = SensorParams(range=25.0)
    # an empty world
    readings, hit = _read(
        [(0, 0), (3, 3)], [0.0, 1.0], np.zeros((0, 2)), [], [-1, -1], params=params
    )
    assert readings.shape == hit.shape == (2, 16)
    assert np.all(readings == 25.0) and np.all(hit == -1)
    # a disk whose surface is exactly at the range: "within range" means < rho
    readings, hit = _read([(0, 0)], [0.0], [(35.0, 0.0)], [6.0], [-1], params=params)
    assert readings[0, 0] == 25.0 and hit[0, 0] == -1
    readings, hit = _read([(0, 0)], [0.0], [(34.9, 0.0)], [6.0], [-1], params=params)
    assert readings[0, 0] == pytest.approx(24.9) and hit[0, 0] == 0


def test_self_body_is_excluded():
    disks = [(0.0, 0.0), (0.0, 20.0)]
    readings, hit = _read([(0, 0)], [0.0], disks, [R_BODY, 2.0], [0])
    assert not np.any(hit == 0)
    assert hit[0, 7] == 1 and readings[0, 7] == pytest.approx(20 - R_BODY - 2)
    # without exclusion the robot's own body, which contains the sensor origin, reads 0
    readings, hit = _read([(0, 0)], [0.0], disks, [R_BODY, 2.0], [-1])
    assert np.all(readings == 0.0) and np.all(hit == 0)


def test_nearest_body_occludes_farther_ones():
    # robot A at the origin; obstacle at 12 ahead; robot B at 24 ahead, behind it
    disks = [(0.0, 0.0), (24.0, 0.0), (12.0, 0.0)]
    readings, hit = _read([(0, 0), (24, 0)], [0.0, math.pi], disks, [R_BODY, R_BODY, 2.0], [0, 1])
    assert hit[0, 0] == 2 and readings[0, 0] == pytest.approx(12 - R_BODY - 2)
    assert hit[1, 0] == 2 and readings[1, 0] == pytest.approx(12 - R_BODY - 2)
    # without the obstacle the robots see each other
    readings, hit = _read([(0, 0), (24, 0)], [0.0, math.pi], disks[:2], [R_BODY, R_BODY], [0, 1])
    assert hit[0, 0] == 1 and hit[1, 0] == 0
    np.testing.assert_allclose(readings[:, 0], 24 - 2 * R_BODY)


def test_ties_go_to_the_lower_index():
    # bodies 1 and 3 coincide; body 2 is out of range, so candidates are packed
    disks = [(0.0, 0.0), (12.0, 0.0), (500.0, 0.0), (12.0, 0.0)]
    readings, hit = _read([(0, 0)], [0.0], disks, [R_BODY, 2.0, 2.0, 2.0], [0])
    assert hit[0, 0] == 1 and readings[0, 0] == pytest.approx(6.0)
    # a wall exactly as near as a disk: the disk (lower index) wins
    walls = (np.array([[6.0 + R_BODY, -1.0]]), np.array([[6.0 + R_BODY, 1.0]]))
    readings, hit = _read([(0, 0)], [0.0], disks, [R_BODY, 2.0, 2.0, 2.0], [0], walls=walls)
    assert hit[0, 0] == 1


def test_walls_are_seen_and_indexed_after_disks():
    walls_a = np.array([[20.0, -50.0], [-50.0, 15.0]])
    walls_b = np.array([[20.0, 50.0], [50.0, 15.0]])
    disks = [(0.0, 0.0), (0.0, -10.0)]
    readings, hit = _read([(0, 0)], [0.0], disks, [R_BODY, 1.0], [0], walls=(walls_a, walls_b))
    b = len(disks)
    assert hit[0, 0] == b and readings[0, 0] == pytest.approx(20 - R_BODY)  # s0: wall x=20
    assert hit[0, 7] == b + 1 and readings[0, 7] == pytest.approx(15 - R_BODY)  # s7: wall y=15
    assert hit[0, 8] == 1 and readings[0, 8] == pytest.approx(10 - R_BODY - 1)  # s8: disk
    # s1 (22.5 deg): nearest point of the wall x=20 inside the beam is on its lower edge,
    # at 11.25 deg, distance 20/cos(11.25 deg)
    assert hit[0, 1] == b and readings[0, 1] == pytest.approx(
        20 / math.cos(math.radians(11.25)) - 4
    )
    # a disk in front of a wall occludes it
    disks.append((10.0, 0.0))
    readings, hit = _read([(0, 0)], [0.0], disks, [R_BODY, 1.0, 1.0], [0], walls=(walls_a, walls_b))
    assert hit[0, 0] == 2 and hit[0, 7] == 4  # wall indices shift with the number of disks


def test_touching_reads_zero_and_readings_are_in_range():
    readings, hit = _read([(0, 0)], [0.0], [(5.0, 0.0)], [2.0], [-1])  # overlapping bodies
    assert readings[0, 0] == 0.0 and hit[0, 0] == 0
    assert np.all((readings >= 0) & (readings <= 30))


def _random_world(seed, n_robots=3, n_obstacles=7):
    rng = np.random.default_rng(seed)
    robots = rng.uniform(0, 60, (n_robots, 2))
    obstacles = rng.uniform(0, 60, (n_obstacles, 2))
    centers = np.vstack([obstacles[:3], robots, obstacles[3:]])
    radii = np.concatenate([rng.uniform(1, 5, 3), np.full(n_robots, R_BODY), rng.uniform(1, 5, 4)])
    self_index = np.arange(3, 3 + n_robots)
    walls_a = np.array([[0.0, 0.0], [0.0, 0.0], [60.0, 60.0]])
    walls_b = np.array([[60.0, 0.0], [0.0, 60.0], [20.0, 55.0]])
    headings = rng.uniform(-math.pi, math.pi, n_robots)
    return robots, headings, centers, radii, self_index, walls_a, walls_b


@pytest.mark.parametrize("seed", range(4))
def test_vectorised_equals_one_robot_at_a_time(seed):
    robots, headings, centers, radii, self_index, wa, wb = _random_world(seed)
    params = SensorParams()
    args = (centers, radii)
    readings, hit = read_sensors(robots, headings, R_BODY, *args, self_index, wa, wb, params)
    for i in range(len(robots)):
        r1, h1 = read_sensors(
            robots[i : i + 1],
            headings[i : i + 1],
            [R_BODY],
            *args,
            self_index[i : i + 1],
            wa,
            wb,
            params,
        )
        np.testing.assert_array_equal(r1[0], readings[i])
        np.testing.assert_array_equal(h1[0], hit[i])


def _brute_force_readings(robots, headings, centers, radii, self_index, wa, wb, params):
    """Every body against every beam, one robot at a time, with no range pre-selection."""
    beta = math.radians(params.beam_half_angle)
    out = np.full((len(robots), N_SENSORS), params.range)
    hits = np.full((len(robots), N_SENSORS), -1)
    for i in range(len(robots)):
        dirs = (headings[i] + SENSOR_BEARINGS_RAD)[None, :]
        d = cone_disk_distance(robots[i : i + 1], dirs, beta, centers, radii)[0]
        d[:, self_index[i]] = np.inf
        if len(wa):
            d = np.concatenate(
                [d, cone_segment_distance(robots[i : i + 1], dirs, beta, wa, wb)[0]], 1
            )
        for j in range(N_SENSORS):
            k = int(np.argmin(d[j]))
            reading = max(d[j, k] - R_BODY, 0.0)
            if reading < params.range:
                out[i, j], hits[i, j] = reading, k
    return out, hits


@pytest.mark.parametrize("blocks", [None, (7, 1 << 14), (1 << 16, 50), (1000, 100)])
def test_large_sparse_world_matches_brute_force(monkeypatch, blocks):
    """Range pre-selection and blocking over robots change nothing."""
    if blocks is not None:
        monkeypatch.setattr(sensors_module, "_BLOCK_PAIRS", blocks[0])
        monkeypatch.setattr(sensors_module, "_BLOCK_ELEMENTS", blocks[1])
    rng = np.random.default_rng(42)
    n, m, side = 60, 80, 300.0
    robots = rng.uniform(0, side, (n, 2))
    centers = np.vstack([robots, rng.uniform(0, side, (m, 2))])
    radii = np.concatenate([np.full(n, R_BODY), rng.uniform(1, 6, m)])
    corners = np.array([[0, 0], [side, 0], [side, side], [0, side]], float)
    wa, wb = corners, np.roll(corners, -1, axis=0)
    headings = rng.uniform(-math.pi, math.pi, n)
    params = SensorParams()
    got = read_sensors(robots, headings, R_BODY, centers, radii, np.arange(n), wa, wb, params)
    expected = _brute_force_readings(robots, headings, centers, radii, np.arange(n), wa, wb, params)
    np.testing.assert_array_equal(got[0], expected[0])
    np.testing.assert_array_equal(got[1], expected[1])
    assert np.sum(got[1] >= 0) > 50  # plenty of echoes
    gap = np.hypot(*(robots[:, None, :] - centers[None, :, :]).transpose(2, 0, 1)) - radii - R_BODY
    assert np.mean(gap < params.range) < 0.2  # most bodies out of range: pre-selection matters
    assert np.any(got[1] >= n + m)  # walls seen


def _shapely_reading_bounds(origin, direction, beta, centers, radii, skip, walls_a, walls_b):
    """Per body (lower, upper) bounds on the centre-to-body distance inside the beam."""
    reach = 200.0
    n = 64
    step = 2 * beta / n
    big = reach / math.cos(step / 2)
    arc = direction - beta + step * np.arange(n + 1)
    cone = shapely.Polygon(
        [tuple(origin)]
        + [(origin[0] + big * math.cos(a), origin[1] + big * math.sin(a)) for a in arc]
    )
    p = shapely.Point(origin)

    def dist(g):
        inter = cone.intersection(g)
        return math.inf if inter.is_empty else p.distance(inter)

    bounds = []
    for m, (c, r) in enumerate(zip(centers, radii, strict=True)):
        if m == skip:
            bounds.append((math.inf, math.inf))
            continue
        inner = shapely.Point(c).buffer(r, quad_segs=256)
        outer = shapely.Point(c).buffer(r / math.cos(math.pi / 1024), quad_segs=256)
        bounds.append((dist(outer), dist(inner)))
    for a, b in zip(walls_a, walls_b, strict=True):
        d = dist(shapely.LineString([tuple(a), tuple(b)]))
        bounds.append((d, d))
    return np.array(bounds)


@pytest.mark.parametrize("seed", range(3))
def test_random_world_matches_shapely(seed):
    robots, headings, centers, radii, self_index, wa, wb = _random_world(seed)
    params = SensorParams()
    rho = params.range
    readings, hit = read_sensors(
        robots, headings, R_BODY, centers, radii, self_index, wa, wb, params
    )
    beta = math.radians(params.beam_half_angle)
    echoes = 0
    for i in range(len(robots)):
        for j in range(N_SENSORS):
            bounds = _shapely_reading_bounds(
                robots[i],
                headings[i] + SENSOR_BEARINGS_RAD[j],
                beta,
                centers,
                radii,
                self_index[i],
                wa,
                wb,
            )
            lower = max(bounds[:, 0].min() - R_BODY, 0.0)
            upper = max(bounds[:, 1].min() - R_BODY, 0.0)
            if hit[i, j] == -1:
                assert readings[i, j] == rho
                assert upper >= rho - 1e-9
            else:
                echoes += 1
                assert lower - 1e-7 <= readings[i, j] <= upper + 1e-7
                lo_b, hi_b = np.maximum(bounds[hit[i, j]] - R_BODY, 0.0)
                assert lo_b - 1e-7 <= readings[i, j] <= hi_b + 1e-7
    assert echoes > 10


# ----------------------------------------------------------------------------- noise and dropout


def _noise_world():
    # sensor 0 sees a disk at reading 15; sensor 15 (behind) sees nothing
    return dict(origins=[(0, 0)], headings=[0.0], disks=[(21.0, 0.0)], radii=[2.0], self_index=[-1])


def _gens(*seeds):
    return [np.random.default_rng(s) for s in seeds]


def test_noise_and_dropout_require_generators():
    w = _noise_world()
    for params in (SensorParams(noise=0.1), SensorParams(dropout=0.1)):
        with pytest.raises(ValueError, match="Generator"):
            _read(**w, params=params)
        with pytest.raises(ValueError, match="expected 1, got 2"):
            _read(**w, params=params, rngs=_gens(1, 2))


def test_noiseless_ignores_generators():
    w = _noise_world()
    g = np.random.default_rng(0)
    r1, h1 = _read(**w, rngs=[g])
    r2, h2 = _read(**w)
    np.testing.assert_array_equal(r1, r2)
    np.testing.assert_array_equal(h1, h2)
    assert g.random() == np.random.default_rng(0).random()  # nothing drawn


def test_noise_is_deterministic_and_seed_dependent():
    w = _noise_world()
    params = SensorParams(noise=0.5, dropout=0.2)
    a = _read(**w, params=params, rngs=_gens(7))
    b = _read(**w, params=params, rngs=_gens(7))
    c = _read(**w, params=params, rngs=_gens(8))
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert not np.array_equal(a[0], c[0])


def test_draws_are_fixed_per_call():
    """Each call draws exactly 16 normals then 16 uniforms per robot, whatever is seen."""
    params = SensorParams(noise=0.5, dropout=0.2)
    for disks in ([(21.0, 0.0)], [(500.0, 0.0)]):
        g = np.random.default_rng(3)
        _read([(0, 0)], [0.0], disks, [2.0], [-1], params=params, rngs=[g])
        ref = np.random.default_rng(3)
        ref.standard_normal(16)
        ref.random(16)
        assert g.random() == ref.random()


def test_adding_a_robot_does_not_shift_other_streams():
    params = SensorParams(noise=0.5, dropout=0.3)
    disks = [(0.0, 0.0), (15.0, 0.0)]
    one = _read([(0, 0)], [0.0], disks, [R_BODY, 2.0], [0], params=params, rngs=_gens(11))
    disks.append((-500.0, -500.0))  # a far-away second robot
    two = _read(
        [(0, 0), (-500, -500)],
        [0.0, 1.0],
        disks,
        [R_BODY, 2.0, R_BODY],
        [0, 2],
        params=params,
        rngs=_gens(11, 12),
    )
    np.testing.assert_array_equal(one[0][0], two[0][0])
    np.testing.assert_array_equal(one[1][0], two[1][0])


def test_each_robot_uses_its_own_stream():
    robots, headings, centers, radii, self_index, wa, wb = _random_world(5)
    params = SensorParams(noise=0.3, dropout=0.1)
    seeds = [21, 22, 23]
    together = read_sensors(
        robots, headings, R_BODY, centers, radii, self_index, wa, wb, params, rngs=_gens(*seeds)
    )
    clean, _ = read_sensors(
        robots, headings, R_BODY, centers, radii, self_index, wa, wb, SensorParams()
    )
    for i, seed in enumerate(seeds):
        alone = read_sensors(
            robots[i : i + 1],
            headings[i : i + 1],
            R_BODY,
            centers,
            radii,
            self_index[i : i + 1],
            wa,
            wb,
            params,
            rngs=_gens(seed),
        )
        np.testing.assert_array_equal(alone[0][0], together[0][i])
        np.testing.assert_array_equal(alone[1][0], together[1][i])
        assert not np.array_equal(together[0][i], clean[i])  # every robot's readings are noisy


def test_dropout_rate_matches_probability():
    p = 0.3
    params = SensorParams(dropout=p)
    # a ring of 16 disks, one on each bearing: every sensor has an echo
    ang = SENSOR_BEARINGS_RAD
    disks = np.column_stack([15 * np.cos(ang), 15 * np.sin(ang)])
    g = _gens(2024)
    n_calls = 400
    dropped = 0
    for _ in range(n_calls):
        readings, hit = _read([(0, 0)], [0.0], disks, np.full(16, 2.0), [-1], params=params, rngs=g)
        assert np.all((hit == -1) == (readings == 30.0))
        np.testing.assert_allclose(readings[hit >= 0], 15 - 2 - R_BODY)
        dropped += int(np.sum(hit == -1))
    n = n_calls * 16
    rate = dropped / n
    assert abs(rate - p) < 5 * math.sqrt(p * (1 - p) / n)


def test_noise_std_matches_sigma():
    sigma = 0.5
    params = SensorParams(noise=sigma)
    w = _noise_world()
    g = _gens(99)
    n = 4000
    samples = np.empty(n)
    for t in range(n):
        readings, hit = _read(**w, params=params, rngs=g)
        samples[t] = readings[0, 0]
        assert hit[0, 0] == 0
        # readings without an echo get no noise
        assert readings[0, 15] == 30.0 and hit[0, 15] == -1
    true = 21.0 - 2.0 - R_BODY
    assert abs(samples.mean() - true) < 5 * sigma / math.sqrt(n)
    assert abs(samples.std(ddof=1) / sigma - 1) < 5 / math.sqrt(2 * n)


def test_large_noise_is_clipped_and_keeps_echo_invariant():
    params = SensorParams(noise=20.0)
    w = _noise_world()
    g = _gens(5)
    saw_zero = saw_rho = False
    for _ in range(300):
        readings, hit = _read(**w, params=params, rngs=g)
        assert np.all((readings >= 0) & (readings <= 30))
        assert np.all((hit == -1) == (readings == 30.0))
        saw_zero |= readings[0, 0] == 0.0
        saw_rho |= readings[0, 0] == 30.0
    assert saw_zero and saw_rho


def test_input_validation():
    with pytest.raises(ValueError, match="self_index"):
        _read([(0, 0)], [0.0], [(10.0, 0.0)], [1.0], [1])
    with pytest.raises(ValueError, match="disk_radii"):
        _read([(0, 0)], [0.0], [(10.0, 0.0)], [1.0, 2.0], [-1])
    with pytest.raises(ValueError, match="headings"):
        _read([(0, 0)], [0.0, 1.0], [(10.0, 0.0)], [1.0], [-1])
    with pytest.raises(ValueError, match="origins"):
        read_sensors(
            np.zeros((2, 3)),
            [0.0, 0.0],
            4.0,
            [(10.0, 0.0)],
            [1.0],
            [-1, -1],
            NO_WALLS,
            NO_WALLS,
            SensorParams(),
        )
