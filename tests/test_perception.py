"""Segmentation and tracking (fuzzynav.perception) against hand-computed cases, the real
simulator's ground truth, and independent numpy / networkx references."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzynav.bench.tracking import ConstantWheels, encounter, evaluate
from fuzzynav.config import Config, SensorParams
from fuzzynav.perception import ANGULAR_ORDER, Tracker, TrackerParams, segment
from fuzzynav.scenario import Scenario
from fuzzynav.sensor_layout import SENSOR_BEARINGS_DEG, SENSOR_BEARINGS_RAD
from fuzzynav.sensors import read_sensors
from fuzzynav.simulate import run

RHO = 30.0
R0 = 4.0  # the robot's radius


def _one(c=(0.0, 0.0), h=0.0):
    return np.array([c], dtype=float), np.array([h]), np.array([R0])


def _edge_reading(D, R, gamma_deg):
    """Reading of a beam whose near cone edge is gamma from the direction of a disk's
    centre at distance D (ray-circle intersection), from the robot's surface."""
    g = math.radians(gamma_deg)
    disc = R * R - (D * math.sin(g)) ** 2
    return D * math.cos(g) - math.sqrt(disc) - R0 if disc >= 0 else RHO


# -- segmentation: hand-computed cases ------------------------------------------------------


def test_angular_order_is_increasing_bearing():
    assert np.all(np.diff(SENSOR_BEARINGS_DEG[ANGULAR_ORDER]) == 22.5)
    assert ANGULAR_ORDER[0] == 15 and ANGULAR_ORDER[-1] == 13


def test_a_disk_straight_ahead():
    # disk of radius 4 centred 20 ahead: s0 reads 20 - 4 - 4 = 12; s1 and s2 see it on
    # their cone edges at +-11.25 deg; s3, s4 (edges at 33.75 deg) miss it
    rd = np.full((1, 16), RHO)
    rd[0, 0] = 12.0
    rd[0, 1] = rd[0, 2] = _edge_reading(20.0, 4.0, 11.25)
    assert 14.7 < rd[0, 1] < 14.8  # 20 cos(11.25) - sqrt(16 - 400 sin^2(11.25)) - 4
    # the simulator's sensor model agrees
    sim, _ = read_sensors(
        np.zeros((1, 2)), np.zeros(1), R0, [[20.0, 0.0]], [4.0], [-1],
        np.zeros((0, 2)), np.zeros((0, 2)), SensorParams(),
    )  # fmt: skip
    np.testing.assert_allclose(sim, rd, atol=1e-9)
    s = segment(*_one(), rd, RHO)
    assert s.count[0] == 1 and s.beams[0, 0] == 3 and not s.structure[0, 0]
    np.testing.assert_allclose(s.centre[0, 0], [20.0, 0.0], atol=1e-4)
    assert s.radius[0, 0] == pytest.approx(4.0, abs=1e-4)
    assert set(np.flatnonzero(s.beam_segment[0] == 0)) == {0, 1, 2}
    # turned and moved, the same geometry gives the same body in the odometry frame
    h = math.radians(130.0)
    s = segment(*_one((5.0, -3.0), h), rd, RHO)
    expect = [5.0 + 20.0 * math.cos(h), -3.0 + 20.0 * math.sin(h)]
    np.testing.assert_allclose(s.centre[0, 0], expect, atol=1e-4)


def test_a_disk_seen_by_one_beam_sits_behind_the_echo_by_the_default_radius():
    rd = np.full((1, 16), RHO)
    rd[0, 8] = 10.0  # s8 at -90 deg
    for radius in (4.0, 2.5):
        p = TrackerParams(default_radius=radius)
        s = segment(*_one(), rd, RHO, p)
        np.testing.assert_allclose(s.centre[0, 0], [0.0, -(R0 + 10.0 + radius)], atol=1e-9)
        # lateral (x) variance from the cone, along-beam (y) variance from the radius
        cov = s.cov[0, 0]
        sigma = math.radians(p.bearing_sigma_one)
        assert cov[0, 0] == pytest.approx((R0 + 10 + radius) ** 2 * sigma**2)
        assert cov[1, 1] == pytest.approx(p.radius_sigma**2)
        assert abs(cov[0, 1]) < 1e-12


def test_two_disks_and_a_wall_from_the_sensor_model():
    disks = np.array([[20.0, 8.0], [-12.0, 14.0]])
    radii = np.array([4.0, 4.0])  # seen by 3 and by 2 beams: exact (default radius 4)
    wall_a, wall_b = np.array([[-50.0, -10.0]]), np.array([[50.0, -10.0]])  # y = -10
    rd, hit = read_sensors(
        np.zeros((1, 2)), np.zeros(1), R0, disks, radii, [-1], wall_a, wall_b, SensorParams()
    )
    s = segment(*_one(), rd, RHO)
    seg = s.beam_segment[0]
    # every echo in a segment, one segment per body (hit: 0, 1 disks, 2 the wall)
    assert np.array_equal(seg >= 0, hit[0] >= 0)
    for body in range(3):
        ids = set(seg[hit[0] == body])
        assert len(ids) == 1, (body, ids)
    ids = [seg[hit[0] == b][0] for b in range(3)]
    assert len(set(ids)) == 3
    for b in range(2):
        assert not s.structure[0, ids[b]]
        np.testing.assert_allclose(s.centre[0, ids[b]], disks[b], atol=0.05)
        assert s.radius[0, ids[b]] == pytest.approx(radii[b], abs=0.05)
    assert s.structure[0, ids[2]]
    assert s.extent[0, ids[2]] > 20.0


#: The flatness test on, and wall lines of tighter tolerance (TrackerParams).
_FLAT = TrackerParams(flat_margin=4.0, line_ratio=0.05, line_noise=6.0)


@pytest.mark.parametrize(
    ("h", "params"),
    [(h, TrackerParams()) for h in (6.0, 10.0, 15.0, 20.0)]
    + [(h, _FLAT) for h in (5.0, 6.0, 10.0, 15.0, 20.0, 25.0)],
)
@pytest.mark.parametrize("normal", [0.0, 0.2, 0.4, 2.0])
def test_a_wall_is_one_structure_segment_grazing_tails_included(h, params, normal):
    # (without the flatness test, a wall 25 away seen by 3 beams has an extent bound of
    # 9.9 < 12: not structure)
    n = np.array([math.cos(normal), math.sin(normal)])
    t = np.array([-n[1], n[0]])
    a, b = h * n - 100 * t, h * n + 100 * t
    rd, _ = read_sensors(
        np.zeros((1, 2)), np.zeros(1), R0, np.zeros((0, 2)), np.zeros(0), [-1],
        a[None], b[None], SensorParams(),
    )  # fmt: skip
    s = segment(*_one(), rd, RHO, params)
    echo = rd[0] < RHO
    assert echo.sum() >= 3
    assert s.count[0] == 1 and s.structure[0, 0] and s.beams[0, 0] == echo.sum()


def test_a_disk_beside_a_wall_is_cut_off_it():
    # the disk's echoes lie within 3 units of the wall's on the beam axes, so the two are
    # linked; the disk reads 2.9 nearer than the wall's line predicts: cut there (with
    # the default tolerance, 1 + 0.1 * 21.6 = 3.2, it is not)
    rd, hit = read_sensors(
        np.zeros((1, 2)), np.zeros(1), R0, [[20.0, 0.0]], [4.0], [-1],
        np.array([[-50.0, -12.0]]), np.array([[50.0, -12.0]]), SensorParams(),
    )  # fmt: skip
    p = _FLAT
    merged = segment(*_one(), rd, RHO)
    assert merged.beam_segment[0, 2] == merged.beam_segment[0, 4]  # s2 sees the disk
    pts = (R0 + rd[0])[:, None] * np.stack(
        [np.cos(SENSOR_BEARINGS_RAD), np.sin(SENSOR_BEARINGS_RAD)], axis=1
    )
    assert np.linalg.norm(pts[2] - pts[0]) < p.gap + p.gap_ratio * (R0 + rd[0, 2])
    s = segment(*_one(), rd, RHO, p)
    seg = s.beam_segment[0]
    disk, wall = set(seg[hit[0] == 0]), set(seg[hit[0] == 1])
    assert len(disk) == 1 and len(wall) == 1 and disk != wall
    (d,), (w,) = disk, wall
    assert s.structure[0, w] and not s.structure[0, d]
    assert s.beams[0, w] == (hit[0] == 1).sum()


def test_no_echo_gives_no_segment_and_inactive_robots_none():
    rd = np.full((2, 16), RHO)
    rd[1, 3] = 5.0
    s = segment(np.zeros((2, 2)), np.zeros(2), np.full(2, R0), rd, RHO)
    assert s.count.tolist() == [0, 1] and np.all(s.beam_segment[0] == -1)
    s = segment(np.zeros((2, 2)), np.zeros(2), np.full(2, R0), rd, RHO, active=[True, False])
    assert s.count.tolist() == [0, 0]


def test_segments_wrap_around_the_back():
    # s13 (+157.5) and s15 (-180) and s14 (-157.5) are neighbours around the back
    rd = np.full((1, 16), RHO)
    rd[0, [13, 15, 14]] = [14.735, 12.0, 14.735]
    s = segment(*_one(), rd, RHO)
    assert s.count[0] == 1 and s.beams[0, 0] == 3
    np.testing.assert_allclose(s.centre[0, 0], [-20.0, 0.0], atol=1e-2)


# -- segmentation: an independent reference on random readings ---------------------------


def _reference_partition(readings, params):
    """Segments by the module's definition, written again with numpy and networkx.

    Echo points on the axes; angularly adjacent beams are linked when their points are
    closer than ``gap + gap_ratio * min(reach)``; a run of linked beams is a segment.
    Structure: extent (echoes placed in their cones where two come closest) above the
    threshold, or flatter than the largest disk. Structure segments follow their line:
    from the foot outwards the first beam nearer than the line of the previous two is
    cut off; a neighbour beyond an end on the line joins. Repeated until nothing changes.
    Returns the components (sets of sensor indices) and their structure flags.
    """
    n = 16
    reach = R0 + readings
    order = [int(j) for j in np.argsort(SENSOR_BEARINGS_RAD)]  # position -> sensor
    ang = SENSOR_BEARINGS_RAD[order]
    t = reach[order]
    echo = readings[order] < RHO
    pts = np.stack([t * np.cos(ang), t * np.sin(ang)], axis=1)
    beta = math.radians(params.beam_half_angle)
    spacing = 2 * math.pi / n
    edge = spacing - beta
    r_hi = params.structure_extent / 2

    def thr(k, k1):
        return params.gap + params.gap_ratio * min(t[k], t[k1])

    link = [
        bool(echo[k] and echo[(k + 1) % n])
        and np.linalg.norm(pts[k] - pts[(k + 1) % n]) < thr(k, (k + 1) % n)
        for k in range(n)
    ]

    def closest(a, b, steps):
        sep = steps * spacing
        phi = max(0.0, min(sep, 2 * math.pi - sep) - 2 * beta)
        return math.sqrt(max(t[a] ** 2 + t[b] ** 2 - 2 * t[a] * t[b] * math.cos(phi), 0.0))

    def edge_angle(rho_m, tt, R):  # law of cosines
        D = rho_m + R
        return math.acos(np.clip((D * D + tt * tt - R * R) / (2 * D * tt), -1, 1))

    def runs():
        """Segments as lists of positions in walk order (the kernel's order)."""
        g = nx.Graph()
        g.add_nodes_from(k for k in range(n) if echo[k])
        g.add_edges_from((k, (k + 1) % n) for k in range(n) if link[k])
        starts = [k for k in range(n) if echo[k] and not link[(k - 1) % n]]
        out = []
        for comp in nx.connected_components(g):
            first = min(
                (k for k in comp if k in starts),
                default=0 if len(comp) == n else None,
            )
            out.append([(first + q) % n for q in range(len(comp))])
        first_start = starts[0] if starts else 0
        return sorted(out, key=lambda r: (r[0] - first_start) % n)

    def structure(run):
        m = len(run)
        ext = max(
            (closest(run[a], run[b], b - a) for a in range(m) for b in range(a + 1, m)),
            default=0.0,
        )
        if ext > params.structure_extent:
            return True
        if m < 3:
            return False
        q_f = int(np.argmin(t[run]))
        if m < n and q_f in (0, m - 1):
            return False
        rho_m = t[run[q_f]]
        g = edge_angle(rho_m, t[run[q_f - 1]], r_hi) + edge_angle(
            rho_m, t[run[(q_f + 1) % m]], r_hi
        )
        return g + math.radians(params.flat_margin) < 2 * edge

    def line_reach(a, b, c, off):
        A = t[a] * np.array([math.cos(ang[a] + off), math.sin(ang[a] + off)])
        B = t[b] * np.array([math.cos(ang[b] + off), math.sin(ang[b] + off)])
        u = np.array([math.cos(ang[c] + off), math.sin(ang[c] + off)])
        M = np.column_stack([B - A, -u])  # A + s (B - A) = tau u
        if abs(np.linalg.det(M)) < 1e-12:
            return math.inf
        _, tau = np.linalg.solve(M, -A)
        return tau if tau > 0 else math.inf

    def tol(t_hat):
        return (
            params.line_tolerance
            + params.line_ratio * t_hat
            + params.line_noise * params.range_sigma
        )

    for _ in range(n):
        changed = False
        for seg in runs():
            m = len(seg)
            if m == n or not structure(seg):
                continue
            q_f = int(np.argmin(t[seg]))
            for sgn in (1, -1):  # the low-angle end, then the high-angle end
                cut = False
                q = q_f - 2 * sgn
                while 0 <= q < m:
                    c, b1, a2 = seg[q], seg[q + sgn], seg[q + 2 * sgn]
                    t_hat = line_reach(a2, b1, c, sgn * beta)
                    if t[c] < t_hat - tol(t_hat):
                        link[c if sgn == 1 else b1] = False
                        changed = cut = True
                        break
                    q -= sgn
                q0 = 0 if sgn == 1 else m - 1
                if cut or m < 2 or q0 == q_f:
                    continue
                e, e1 = seg[q0], seg[q0 + sgn]
                c = (e - sgn) % n
                lk = c if sgn == 1 else e
                if echo[c] and not link[lk]:
                    t_hat = line_reach(e1, e, c, sgn * beta)
                    if abs(t[c] - t_hat) < tol(t_hat):
                        link[lk] = True
                        changed = True
        if not changed:
            break
    final = runs()
    return [{order[k] for k in r} for r in final], [structure(r) for r in final]


@settings(max_examples=400)
@given(
    st.lists(st.floats(0.0, 40.0), min_size=16, max_size=16),
    st.sampled_from(
        [
            TrackerParams(),
            TrackerParams(gap=2.0, gap_ratio=0.0, structure_extent=6),
            TrackerParams(range_sigma=0.3, line_ratio=0.05, line_noise=6.0, flat_margin=0.0),
        ]
    ),
)
def test_segmentation_matches_a_networkx_reference(values, params):
    rd = np.minimum(np.array(values), RHO)[None, :]
    s = segment(*_one(), rd, RHO, params)
    comps, structure = _reference_partition(rd[0], params)
    got = {}
    for j in range(16):
        if s.beam_segment[0, j] >= 0:
            got.setdefault(int(s.beam_segment[0, j]), set()).add(j)
    assert sorted(map(sorted, got.values())) == sorted(map(sorted, comps))
    for comp, flag in zip(comps, structure, strict=True):
        sid = int(s.beam_segment[0, next(iter(comp))])
        assert bool(s.structure[0, sid]) == flag
        assert s.beams[0, sid] == len(comp)


@given(st.floats(2.0, 6.0), st.floats(0.6, 25.0), st.floats(-math.pi, math.pi))
def test_a_disk_anywhere_is_located_from_the_sensor_model(R, gap, bearing):
    D = R0 + R + gap
    c = [D * math.cos(bearing), D * math.sin(bearing)]
    rd, _ = read_sensors(
        np.zeros((1, 2)), np.zeros(1), R0, [c], [R], [-1], np.zeros((0, 2)), np.zeros((0, 2)),
        SensorParams(),
    )  # fmt: skip
    s = segment(*_one(), rd, RHO)
    assert s.count[0] == 1 and not s.structure[0, 0]
    n_beams = int(s.beams[0, 0])
    err = float(np.hypot(*(s.centre[0, 0] - c)))
    if n_beams >= 3:  # both neighbours of the nearest beam see it: centre and radius exact
        assert err < 1e-3
        assert s.radius[0, 0] == pytest.approx(R, abs=1e-3)
    else:  # the default radius (4) is assumed: the error is the radius error and the cone
        lateral = (D) * math.radians(11.25)
        assert err <= abs(R - 4.0) + lateral + 1e-6


# -- the Kalman filter against a numpy reference ---------------------------------------------


def _reference_track(z_list, r_list, one_beam, dt, p):
    """Textbook constant-velocity Kalman filter (numpy, Joseph form). A one-beam
    measurement updates by its range from the origin only (an EKF), then, if the
    bearing left the beam's band, by the bearing of the band's edge (an EKF)."""
    F = np.eye(4)
    F[0, 2] = F[1, 3] = dt
    q = p.accel_noise
    Q = np.zeros((4, 4))
    for a in range(2):
        Q[a, a] = q * dt**3 / 3
        Q[a, a + 2] = Q[a + 2, a] = q * dt**2 / 2
        Q[a + 2, a + 2] = q * dt
    H = np.zeros((2, 4))
    H[0, 0] = H[1, 1] = 1.0
    x = np.array([*z_list[0], 0.0, 0.0])
    P = np.zeros((4, 4))
    P[:2, :2] = r_list[0]
    P[2, 2] = P[3, 3] = p.initial_speed_sigma**2
    out = [(x.copy(), P.copy())]
    for z, Rm, one in zip(z_list[1:], r_list[1:], one_beam[1:], strict=True):
        x = F @ x
        P = F @ P @ F.T + Q
        if one:  # z = (range, variance, bearing, half-width of the band)
            rng_, var, axis, half = z
            d = np.hypot(x[0], x[1])
            Hr = np.array([[x[0] / d, x[1] / d, 0.0, 0.0]])
            S = Hr @ P @ Hr.T + var
            K = P @ Hr.T / S
            x = x + (K * (rng_ - d)).ravel()
            A = np.eye(4) - K @ Hr
            P = A @ P @ A.T + var * K @ K.T
            b = np.arctan2(x[1], x[0])
            off = (b - axis + np.pi) % (2 * np.pi) - np.pi
            if abs(off) > half:  # the bearing of the band's edge, as a measurement
                d2 = x[0] ** 2 + x[1] ** 2
                Hb = np.array([[-x[1] / d2, x[0] / d2, 0.0, 0.0]])
                vb = math.radians(p.bearing_sigma_many) ** 2
                S = Hb @ P @ Hb.T + vb
                K = P @ Hb.T / S
                x = x + (K * (np.sign(off) * half - off)).ravel()
                A = np.eye(4) - K @ Hb
                P = A @ P @ A.T + vb * K @ K.T
        else:
            S = H @ P @ H.T + Rm
            K = P @ H.T @ np.linalg.inv(S)
            x = x + K @ (z - H @ x)
            A = np.eye(4) - K @ H
            P = A @ P @ A.T + K @ Rm @ K.T
        out.append((x.copy(), P.copy()))
    return out


@given(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0), st.integers(0, 2**31 - 1))
def test_one_track_follows_the_reference_kalman_filter(vx, vy, seed):
    # a robot at rest, a single disk moving at (vx, vy) seen through the sensor model
    rng = np.random.default_rng(seed)
    p = TrackerParams()
    tr = Tracker(1, p)
    dt = 0.1
    start = np.array([rng.uniform(-8, 8), rng.uniform(17, 21)])  # 2.4 s: stays >= 9.8 away
    zs, rs, ones = [], [], []
    for k in range(25):
        c = start + k * dt * np.array([vx, vy])
        rd, _ = read_sensors(
            np.zeros((1, 2)), np.zeros(1), R0, [c], [4.0], [-1], np.zeros((0, 2)),
            np.zeros((0, 2)), SensorParams(),
        )  # fmt: skip
        tr.update(*_one(), rd, RHO, dt)
        assert tr.segments.count[0] == 1
        sg = tr.segments
        one = bool(sg.beams[0, 0] == 1) and k > 0
        ones.append(one)
        rs.append(sg.cov[0, 0].copy())
        if one:
            b, C = sg.bearing[0, 0], sg.cov[0, 0]
            u = np.array([np.cos(b), np.sin(b)])
            half = math.radians(p.beam_half_angle) + math.asin(sg.radius[0, 0] / sg.distance[0, 0])
            zs.append((sg.distance[0, 0], u @ C @ u, b, half))
        else:
            zs.append(sg.centre[0, 0].copy())
        assert tr.valid[0].sum() == 1
    ref = _reference_track(zs, rs, ones, dt, p)
    k = int(np.flatnonzero(tr.valid[0])[0])
    np.testing.assert_allclose(tr.x[0, k], ref[-1][0], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(tr.cov[0, k], ref[-1][1], rtol=1e-9, atol=1e-12)
    assert tr.hits[0, k] == 25 and tr.confirmed[0, k] and tr.age[0, k] == 25


def test_a_one_beam_track_updates_by_range_and_is_pulled_into_the_beam():
    # born on s0's axis (28 ahead); next tick only s1 (+22.5 deg) echoes, 24 + 4 away:
    # gated, the range update keeps its bearing near 0, outside s1's band
    # 22.5 +- (11.25 + asin(4 / 28)) deg, so the band's edge pulls it in
    p = TrackerParams()
    tr = Tracker(1, p)
    rd = np.full((1, 16), RHO)
    rd[0, 0] = 20.0
    tr.update(*_one(), rd, RHO, 0.1)
    born = tr.segments
    zs = [born.centre[0, 0].copy()]
    rs = [born.cov[0, 0].copy()]
    rd = np.full((1, 16), RHO)
    rd[0, 1] = 20.0
    tr.update(*_one(), rd, RHO, 0.1)
    sg = tr.segments
    assert tr.valid[0].sum() == 1 and tr.hits[0, 0] == 2  # the same track
    b, C = sg.bearing[0, 0], sg.cov[0, 0]
    u = np.array([np.cos(b), np.sin(b)])
    half = math.radians(p.beam_half_angle) + math.asin(4.0 / 28.0)
    zs.append((sg.distance[0, 0], u @ C @ u, b, half))
    rs.append(C)
    x_ref, P_ref = _reference_track(zs, rs, [False, True], 0.1, p)[-1]
    np.testing.assert_allclose(tr.x[0, 0], x_ref, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(tr.cov[0, 0], P_ref, rtol=1e-9, atol=1e-12)
    bearing = math.degrees(math.atan2(tr.x[0, 0, 1], tr.x[0, 0, 0]))
    # pulled towards the band's edge at 3.0 deg (the range update alone leaves it at 0)
    assert 1.0 < bearing < 3.05
    assert tr.vel[0, 0, 1] > 0.1  # and the velocity follows (0 without)


def test_birth_confirmation_and_deletion_counts():
    p = TrackerParams(confirm_hits=3, delete_misses=4, tentative_misses=2)
    tr = Tracker(1, p)
    seen = np.full((1, 16), RHO)
    seen[0, 0] = 12.0
    empty = np.full((1, 16), RHO)
    # a tentative track dies after 2 misses
    tr.update(*_one(), seen, RHO, 0.1)
    assert tr.valid[0].sum() == 1 and not tr.confirmed[0].any()
    tr.update(*_one(), empty, RHO, 0.1)
    assert tr.valid[0].sum() == 1
    tr.update(*_one(), empty, RHO, 0.1)
    assert tr.valid[0].sum() == 0
    # confirmed after 3 hits, deleted after 4 misses
    for _ in range(3):
        tr.update(*_one(), seen, RHO, 0.1)
    assert tr.confirmed[0].sum() == 1
    ident = tr.track_id[0, tr.valid[0]][0]
    for _ in range(4):
        assert tr.valid[0].sum() == 1
        tr.update(*_one(), empty, RHO, 0.1)
    assert tr.valid[0].sum() == 0
    tr.update(*_one(), seen, RHO, 0.1)
    assert tr.track_id[0, tr.valid[0]][0] == ident + 1  # a new track, a new id
    # inactive: nothing changes
    before = tr.x.copy(), tr.age.copy()
    tr.update(*_one(), empty, RHO, 0.1, active=np.array([False]))
    assert np.array_equal(tr.x, before[0]) and np.array_equal(tr.age, before[1])


@settings(max_examples=30)
@given(st.integers(0, 2**31 - 1))
def test_robots_are_independent_all_at_once_equals_one_by_one(seed):
    # N robots in one tracker == N trackers of one robot, bit for bit (random readings
    # with runs of echoes, random poses and activity)
    rng = np.random.default_rng(seed)
    n, T = 5, 12
    together = Tracker(n)
    alone = [Tracker(1) for _ in range(n)]
    for _ in range(T):
        c = rng.uniform(-50, 50, (n, 2))
        h = rng.uniform(-math.pi, math.pi, n)
        rd = np.where(rng.random((n, 16)) < 0.5, rng.uniform(0, 30, (n, 16)), RHO)
        act = rng.random(n) < 0.9
        together.update(c, h, np.full(n, R0), rd, RHO, 0.1, act)
        for i in range(n):
            alone[i].update(
                c[i : i + 1], h[i : i + 1], [R0], rd[i : i + 1], RHO, 0.1, act[i : i + 1]
            )
    for i in range(n):
        for name in ("x", "cov", "radius", "hits", "misses", "age", "track_id", "valid",
                     "confirmed", "structure", "beam_track"):  # fmt: skip
            assert np.array_equal(getattr(together, name)[i], getattr(alone[i], name)[0]), name
        assert np.array_equal(together.moving_beams()[i], alone[i].moving_beams()[0])


def test_at_most_k_tracks():
    tr = Tracker(1, TrackerParams(max_tracks=2))
    rd = np.full((1, 16), RHO)
    rd[0, [0, 5, 8, 11]] = [5.0, 8.0, 11.0, 14.0]  # four separate one-beam bodies
    tr.update(*_one(), rd, RHO, 0.1)
    assert tr.segments.count[0] == 4 and tr.valid[0].sum() == 2
    # the nearest two got the slots
    assert sorted(tr.beam_track[0, [0, 5]].tolist()) == [0, 1]
    assert tr.beam_track[0, 8] == -1 and tr.beam_track[0, 11] == -1


# -- tracking against the simulator's ground truth --------------------------------------------

#: Bounds on the median position error [units] and velocity error [units/s] of the track
#: of the body, by sensor noise [units]. (Measured, scripts/tracking_accuracy.py: at most
#: 0.01 and 0.01 without noise; 1.3 and 1.1 with noise 0.3.)
_BOUNDS = {0.0: (0.2, 0.2), 0.3: (2.0, 1.5)}
_KINDS = ["head-on", "crossing", "overtaking", "robot"]


@pytest.mark.parametrize("noise", sorted(_BOUNDS))
@pytest.mark.parametrize("kind", _KINDS)
def test_tracks_match_the_true_body_in_scripted_encounters(kind, noise):
    cfg = Config(sensors={"noise": noise})
    traj = run(encounter(kind), cfg, controller=ConstantWheels((0.5, 0.5)))
    assert not any(e.kind == "collision" for e in traj.events)
    e = evaluate(traj)
    assert e.matched.size > 40  # the body was in view for a while
    assert e.matched.mean() > 0.9
    pos_bound, vel_bound = _BOUNDS[noise]
    assert np.nanmedian(e.position) < pos_bound
    assert np.nanmedian(e.velocity) < vel_bound
    # far better than the SPEC §6 one-sensor, two-tick estimate on the same ticks
    assert np.nanmedian(e.velocity) < 0.5 * np.nanmedian(e.spec_velocity)
    assert np.nanmedian(e.direction) < 0.5 * np.nanmedian(e.spec_direction)


@pytest.mark.parametrize("encoder_noise", [0.0, 0.02])
def test_own_motion_is_compensated_for_a_static_body(encoder_noise):
    # a robot driving a left-hand arc (turning) past a static disk: its track stays put
    # (with encoder noise, put in the drifting odometry frame)
    sc = Scenario(
        name="arc",
        robots=[{"name": "R1", "start": (20.0, 20.0), "target": (90.0, 90.0), "heading": 0.0}],
        # inside the robot's circle (centre (20, 44), radius 24): 6 units from its path
        static_obstacles=[{"name": "O1", "center": (28.0, 38.0), "radius": 4.0}],
        time_limit=20.0,
    )
    cfg = Config(robot={"encoder_noise": encoder_noise})
    traj = run(sc, cfg, controller=ConstantWheels((0.5, 0.7)))
    assert not traj.events  # no collision
    if encoder_noise:  # the odometry drifts
        assert np.hypot(*(traj.odom[-1, 0, :2] - traj.pose[-1, 0, :2])) > 0.05
    assert np.ptp(traj.pose[:, 0, 2]) > 1.0  # it turned by more than 57 deg
    e = evaluate(traj, bodies="all")
    assert e.matched.size > 40 and e.matched.mean() > 0.9
    # e.velocity is the track's speed here (the body is static)
    assert np.all(e.true_speed == 0)
    assert np.nanmedian(e.velocity) < 0.2
    assert np.nanpercentile(e.velocity, 90) < 0.5
    # ... while the body moves by several units per second relative to the robot
    rel = np.diff(traj.pose[:, 0, :2], axis=0) / traj.dt
    assert np.median(np.hypot(*rel.T)) > 2.0


def test_moving_beams_mark_the_moving_body_only():
    sc = Scenario(
        name="two",
        robots=[{"name": "R1", "start": (10.0, 50.0), "target": (190.0, 50.0), "heading": 0.0}],
        static_obstacles=[{"name": "O1", "center": (40.0, 40.0), "radius": 4.0}],
        moving_obstacles=[{"name": "M1", "radius": 4.0, "vertices": [(60, 62), (-40, 62)],
                           "speeds": [0.5]}],
        arena={"width": 200.0, "height": 100.0},
        time_limit=12.0,
    )  # fmt: skip
    traj = run(sc, controller=ConstantWheels((0.3, 0.3)))
    from fuzzynav.sensors import read_sensors as rs

    tr = Tracker(1)
    moving_hits = static_hits = moving_marked = static_marked = 0
    for k in range(traj.t.size):
        odom = traj.odom[k]
        tr.update(odom[:, :2], odom[:, 2], np.array([R0]), traj.readings[k], RHO, traj.dt)
        mask = tr.moving_beams()
        _, hit = rs(
            traj.pose[k, :, :2], traj.pose[k, :, 2], R0,
            np.array([[40.0, 40.0], traj.obstacles[k, 0]]), [4.0, 4.0], [-1],
            np.zeros((0, 2)), np.zeros((0, 2)), SensorParams(),
        )  # fmt: skip
        if k >= 60:  # both seen for 1 s or more
            static_hits += int((hit[0] == 0).sum())
            static_marked += int(mask[0][hit[0] == 0].sum())
            moving_hits += int((hit[0] == 1).sum())
            moving_marked += int(mask[0][hit[0] == 1].sum())
    assert static_hits > 20 and moving_hits > 20
    assert static_marked == 0
    assert moving_marked > 0.6 * moving_hits


def test_input_checks():
    tr = Tracker(2)
    with pytest.raises(ValueError, match="robots"):
        tr.update(*_one(), np.full((1, 16), RHO), RHO, 0.1)
    with pytest.raises(ValueError, match="dt"):
        tr.update(np.zeros((2, 2)), np.zeros(2), np.full(2, R0), np.full((2, 16), RHO), RHO, 0.0)
    with pytest.raises(ValueError, match="shapes"):
        segment(np.zeros((2, 2)), np.zeros(2), np.full(2, R0), np.full((2, 15), RHO), RHO)
    with pytest.raises(ValueError, match="max_tracks"):
        TrackerParams(max_tracks=0)
