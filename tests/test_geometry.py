"""Tests of fuzzynav.geometry against independent oracles.

Oracles: dense sampling (with rigorous two-sided bounds), shapely (GEOS)
polygon intersections, and hand-worked analytic cases.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzynav.geometry import (
    cone_disk_distance,
    cone_segment_distance,
    point_segment_distance,
    wrap_deg,
    wrap_rad,
)

coord = st.floats(-30.0, 30.0, allow_nan=False)
angle = st.floats(-math.pi, math.pi, allow_nan=False)
# Half-angles: thin rays, the half-plane, and everything between.
half_angle = st.one_of(
    st.just(0.0), st.just(math.pi / 2), st.floats(0.0, math.pi / 2, allow_nan=False)
)


# ----------------------------------------------------------------------------- oracles


def _angle_off(px, py, theta):
    """|angle between vector p and direction theta| in [0, pi], via complex numbers."""
    return np.abs(np.angle((px + 1j * py) * np.exp(-1j * theta)))


def _in_cone(px, py, theta, beta):
    return (_angle_off(px, py, theta) <= beta) | ((px == 0) & (py == 0))


def _dist_to_cone(px, py, theta, beta):
    """Euclidean distance from p to the cone {apex 0, axis theta, half-angle beta}."""
    gap = _angle_off(px, py, theta) - beta
    r = np.hypot(px, py)
    return np.where(gap <= 0, 0.0, np.where(gap >= np.pi / 2, r, r * np.sin(gap)))


def _polar_grid(cx, cy, radius, n_rad, n_ang):
    rad = radius * np.arange(n_rad + 1) / n_rad
    ang = 2 * np.pi * np.arange(n_ang) / n_ang
    px = cx + rad[:, None] * np.cos(ang)[None, :]
    py = cy + rad[:, None] * np.sin(ang)[None, :]
    return px.ravel(), py.ravel()


def _sampled_disk_bounds(c, radius, theta, beta, n_rad=100, n_ang=2048, n_ray=20001):
    """(lower, upper) bounds on the cone-disk distance from the origin, by sampling.

    upper: min |p| over sampled points of the disk that lie in the cone (points of the
    disk on a polar grid, and points of the two edge rays that lie in the disk).
    lower: every point of the disk of radius R' = R + delta is within delta of a grid
    point (delta = R' (1/(2 n_rad) + pi/n_ang)), so the true minimiser p* has a grid
    sample s with |s - p*| <= delta, which is within delta of the cone; hence
    true >= min{|s| : s in grid(R'), dist(s, cone) <= delta} - delta.
    """
    g = 1 / (2 * n_rad) + np.pi / n_ang
    px, py = _polar_grid(c[0], c[1], radius, n_rad, n_ang)
    inside = _in_cone(px, py, theta, beta)
    upper = np.min(np.hypot(px, py)[inside], initial=np.inf)
    reach = np.hypot(*c) + radius
    t = np.linspace(0.0, reach, n_ray)
    for edge in (theta - beta, theta + beta):
        qx, qy = t * np.cos(edge), t * np.sin(edge)
        in_disk = np.hypot(qx - c[0], qy - c[1]) <= radius
        upper = min(upper, np.min(t[in_disk], initial=np.inf))

    delta = radius * g / (1 - g)
    px, py = _polar_grid(c[0], c[1], radius + delta, n_rad, n_ang)
    near = _dist_to_cone(px, py, theta, beta) <= delta * (1 + 1e-9)
    lower = np.min(np.hypot(px, py)[near], initial=np.inf) - delta
    return lower, upper


def _cone_polygon(origin, theta, beta, reach):
    """shapely geometry of the cone truncated beyond `reach` (a line for a thin ray)."""
    if beta == 0.0:
        end = (origin[0] + 2 * reach * math.cos(theta), origin[1] + 2 * reach * math.sin(theta))
        return shapely.LineString([tuple(origin), end])
    n = 64
    step = 2 * beta / n
    big = 2 * reach / math.cos(step / 2)
    arc = theta - beta + step * np.arange(n + 1)
    pts = [tuple(origin)] + [
        (origin[0] + big * math.cos(a), origin[1] + big * math.sin(a)) for a in arc
    ]
    return shapely.Polygon(pts)


def _distance_to(origin, geom):
    if geom.is_empty:
        return math.inf
    return shapely.Point(origin).distance(geom)


def _shapely_disk_bounds(origin, theta, beta, c, radius, quad_segs=256):
    """Sandwich from an inscribed and a circumscribed polygon of the disk."""
    reach = math.dist(origin, c) + radius + 1.0
    cone = _cone_polygon(origin, theta, beta, reach)
    n_vert = 4 * quad_segs
    inner = shapely.Point(c).buffer(radius, quad_segs=quad_segs)
    outer = shapely.Point(c).buffer(radius / math.cos(math.pi / n_vert), quad_segs=quad_segs)
    return _distance_to(origin, cone.intersection(outer)), _distance_to(
        origin, cone.intersection(inner)
    )


def _shapely_segment_distance(origin, theta, beta, a, b, grow=0.0):
    reach = max(math.dist(origin, a), math.dist(origin, b)) + 1.0
    cone = _cone_polygon(origin, theta, beta, reach)
    if grow > 0:
        cone = cone.buffer(grow)
    # (GEOS mishandles segments of sub-1e-9 length: use a point)
    short = math.dist(a, b) < 1e-9
    seg = shapely.Point(a) if short else shapely.LineString([tuple(a), tuple(b)])
    return _distance_to(origin, cone.intersection(seg))


def _disk1(origin, theta, beta, c, radius):
    return float(
        cone_disk_distance(
            np.array([origin], float), np.array([[theta]]), beta, np.array([c], float), [radius]
        )[0, 0, 0]
    )


def _seg1(origin, theta, beta, a, b):
    return float(
        cone_segment_distance(
            np.array([origin], float),
            np.array([[theta]]),
            beta,
            np.array([a], float),
            np.array([b], float),
        )[0, 0, 0]
    )


# ----------------------------------------------------------------------------- wrap


@given(st.floats(-1e6, 1e6, allow_nan=False))
def test_wrap_deg_range_and_congruence(a):
    w = float(wrap_deg(a))
    assert -180.0 <= w < 180.0
    k = (a - w) / 360.0
    assert abs(k - round(k)) < 1e-9 * max(1.0, abs(a))


@given(st.floats(-1e6, 1e6, allow_nan=False))
def test_wrap_rad_range_and_congruence(a):
    w = float(wrap_rad(a))
    assert -math.pi <= w < math.pi
    k = (a - w) / (2 * math.pi)
    assert abs(k - round(k)) < 1e-9 * max(1.0, abs(a))


@given(st.floats(-180.0, 180.0, allow_nan=False, exclude_max=True))
def test_wrap_deg_identity_inside_range(a):
    assert wrap_deg(a) == a


@given(st.floats(-1e4, 1e4, allow_nan=False))
def test_wrap_idempotent(a):
    assert wrap_deg(wrap_deg(a)) == wrap_deg(a)
    assert wrap_rad(wrap_rad(a)) == wrap_rad(a)


def test_wrap_edges():
    np.testing.assert_array_equal(
        wrap_deg([180.0, -180.0, 540.0, -540.0, 190.0, 359.0]),
        [-180.0, -180.0, -180.0, -180.0, -170.0, -1.0],
    )
    assert wrap_rad(math.pi) == -math.pi
    assert wrap_rad(-math.pi) == -math.pi
    # Just below the lower edge: np.mod can round to the period itself.
    for x in np.nextafter(-180.0, -np.inf) + np.array([0.0, -1e-13, -3e-14]):
        assert -180.0 <= wrap_deg(x) < 180.0
    for x in np.nextafter(-math.pi, -np.inf) + np.array([0.0, -1e-15, -5e-16]):
        assert -math.pi <= wrap_rad(x) < math.pi


def test_wrap_shapes_and_nan():
    assert wrap_deg(np.zeros((3, 4))).shape == (3, 4)
    assert np.isnan(wrap_rad(np.nan))
    assert isinstance(wrap_deg(10.0), float)


# ----------------------------------------------------------------------------- point-segment


@given(
    st.tuples(coord, coord),
    st.tuples(coord, coord),
    st.tuples(coord, coord),
    st.booleans(),
)
def test_point_segment_distance_matches_shapely(p, a, b, degenerate):
    if degenerate:
        b = a
    geom = shapely.Point(a) if a == b else shapely.LineString([a, b])
    expected = shapely.Point(p).distance(geom)
    got = point_segment_distance([p], [a], [b])
    assert got.shape == (1, 1)
    assert got[0, 0] == pytest.approx(expected, abs=1e-9)


def test_point_segment_distance_shapes():
    rng = np.random.default_rng(0)
    p, a, b = rng.normal(size=(5, 2)), rng.normal(size=(3, 2)), rng.normal(size=(3, 2))
    d = point_segment_distance(p, a, b)
    assert d.shape == (5, 3)
    for i in range(5):
        for j in range(3):
            assert d[i, j] == point_segment_distance(p[i : i + 1], a[j : j + 1], b[j : j + 1])[0, 0]
    assert point_segment_distance(p, np.zeros((0, 2)), np.zeros((0, 2))).shape == (5, 0)


# ----------------------------------------------------------------------------- cone-disk


@settings(deadline=None, max_examples=150)
@given(
    origin=st.tuples(coord, coord),
    theta=angle,
    beta=half_angle,
    c=st.tuples(coord, coord),
    radius=st.floats(0.1, 10.0),
)
def test_cone_disk_matches_sampling(origin, theta, beta, c, radius):
    rel = (c[0] - origin[0], c[1] - origin[1])
    got = _disk1(origin, theta, beta, c, radius)
    if math.hypot(*rel) <= radius:
        assert got == 0.0
        return
    lower, upper = _sampled_disk_bounds(rel, radius, theta, beta)
    assert lower - 1e-9 <= got <= upper + 1e-9


@settings(deadline=None, max_examples=150)
@given(
    origin=st.tuples(coord, coord),
    theta=angle,
    beta=half_angle,
    c=st.tuples(coord, coord),
    radius=st.floats(0.1, 10.0),
)
def test_cone_disk_matches_shapely(origin, theta, beta, c, radius):
    got = _disk1(origin, theta, beta, c, radius)
    if math.dist(origin, c) <= radius:
        assert got == 0.0
        return
    lower, upper = _shapely_disk_bounds(origin, theta, beta, c, radius)
    assert lower - 1e-7 <= got <= upper + 1e-7


def test_cone_disk_analytic_cases():
    o = (0.0, 0.0)
    # centre direction inside the cone: |c| - R
    assert _disk1(o, 0.0, math.radians(30), (5.0, 2.0), 1.0) == pytest.approx(math.hypot(5, 2) - 1)
    # thin ray through the centre
    assert _disk1(o, 0.0, 0.0, (10.0, 0.0), 2.0) == 8.0
    # thin ray, off-centre chord: first intersection at x = 10 - sqrt(4 - 1)
    assert _disk1(o, 0.0, 0.0, (10.0, 1.0), 2.0) == pytest.approx(10 - math.sqrt(3))
    # thin ray, tangent
    assert _disk1(o, 0.0, 0.0, (10.0, 2.0), 2.0) == pytest.approx(10.0)
    # thin ray, miss, and disk behind
    assert _disk1(o, 0.0, 0.0, (10.0, 2.1), 2.0) == math.inf
    assert _disk1(o, 0.0, math.radians(11.25), (-10.0, 0.0), 2.0) == math.inf
    # centre outside the cone: the nearest point is on the edge ray at 30 deg
    beta = math.radians(30)
    c = 10 * np.array([math.cos(math.radians(40)), math.sin(math.radians(40))])
    R = 3.0
    e = np.array([math.cos(beta), math.sin(beta)])
    b, w = e @ c, e[0] * c[1] - e[1] * c[0]
    assert _disk1(o, 0.0, beta, tuple(c), R) == pytest.approx(b - math.sqrt(R * R - w * w))
    # half-plane: a disk at the side, centre just behind the side line
    assert _disk1(o, 0.0, math.pi / 2, (-0.5, 10.0), 1.0) == pytest.approx(10 - math.sqrt(0.75))
    assert _disk1(o, 0.0, math.pi / 2, (0.0, 10.0), 1.0) == pytest.approx(9.0)
    assert _disk1(o, 0.0, math.pi / 2, (-1.5, 10.0), 1.0) == math.inf
    # apex inside or on the disk
    assert _disk1(o, 1.0, 0.1, (0.5, 0.5), 1.0) == 0.0
    assert _disk1(o, 1.0, 0.1, (3.0, 4.0), 5.0) == 0.0
    # a point disk (R = 0) on the ray
    assert _disk1(o, 0.0, 0.0, (7.0, 0.0), 0.0) == 7.0


def test_cone_disk_batch_matches_elementwise_and_shapely():
    rng = np.random.default_rng(12)
    n, s, m = 4, 6, 5
    origins = rng.uniform(-20, 20, (n, 2))
    directions = rng.uniform(-4, 4, (n, s))
    centers = rng.uniform(-25, 25, (m, 2))
    radii = rng.uniform(0.5, 6, m)
    beta = math.radians(11.25)
    d = cone_disk_distance(origins, directions, beta, centers, radii)
    assert d.shape == (n, s, m)
    seen = 0
    for i in range(n):
        for j in range(s):
            for k in range(m):
                one = _disk1(origins[i], directions[i, j], beta, centers[k], radii[k])
                assert d[i, j, k] == one
                lo, hi = _shapely_disk_bounds(
                    origins[i], directions[i, j], beta, centers[k], radii[k]
                )
                assert lo - 1e-7 <= d[i, j, k] <= hi + 1e-7
                seen += np.isfinite(one)
    assert seen > 5  # the random layout exercises hits, not only misses


def test_per_origin_bodies_match_shared():
    rng = np.random.default_rng(8)
    n, s, m = 3, 5, 4
    origins = rng.uniform(-10, 10, (n, 2))
    directions = rng.uniform(-4, 4, (n, s))
    centers = rng.uniform(-20, 20, (n, m, 2))
    radii = rng.uniform(1, 8, (n, m))
    a, b = rng.uniform(-20, 20, (n, m, 2)), rng.uniform(-20, 20, (n, m, 2))
    beta = 0.4
    d = cone_disk_distance(origins, directions, beta, centers, radii)
    ds = cone_segment_distance(origins, directions, beta, a, b)
    assert d.shape == ds.shape == (n, s, m)
    for i in range(n):
        one = (origins[i : i + 1], directions[i : i + 1], beta)
        np.testing.assert_array_equal(d[i], cone_disk_distance(*one, centers[i], radii[i])[0])
        np.testing.assert_array_equal(ds[i], cone_segment_distance(*one, a[i], b[i])[0])
    assert np.isfinite(d).sum() > 5 and np.isfinite(ds).sum() > 5
    with pytest.raises(ValueError, match="centers"):
        cone_disk_distance(origins, directions, beta, centers[:2], radii[:2])


def test_cone_disk_empty_and_validation():
    assert cone_disk_distance(
        np.zeros((2, 2)), np.zeros((2, 3)), 0.1, np.zeros((0, 2)), []
    ).shape == (
        2,
        3,
        0,
    )
    assert cone_disk_distance(
        np.zeros((0, 2)), np.zeros((0, 16)), 0.1, [[1.0, 1.0]], [1.0]
    ).shape == (
        0,
        16,
        1,
    )
    with pytest.raises(ValueError, match="half_angle"):
        cone_disk_distance([[0.0, 0.0]], [[0.0]], 2.0, [[1.0, 1.0]], [1.0])
    with pytest.raises(ValueError, match="half_angle"):
        cone_disk_distance([[0.0, 0.0]], [[0.0]], -0.1, [[1.0, 1.0]], [1.0])
    with pytest.raises(ValueError, match="radii"):
        cone_disk_distance([[0.0, 0.0]], [[0.0]], 0.1, [[1.0, 1.0]], [1.0, 2.0])
    with pytest.raises(ValueError, match="directions"):
        cone_disk_distance([[0.0, 0.0]], [0.0], 0.1, [[1.0, 1.0]], [1.0])


# ----------------------------------------------------------------------------- cone-segment


def _sampled_segment_bounds(a, b, theta, beta, n=20001):
    """(lower, upper) bounds on the cone-segment distance from the origin, by sampling.

    Samples are spaced h = |b - a| / (n - 1) apart, so the true minimiser has a sample
    within delta = h/2, which is within delta of the cone.
    """
    s = np.linspace(0.0, 1.0, n)
    px = a[0] + s * (b[0] - a[0])
    py = a[1] + s * (b[1] - a[1])
    r = np.hypot(px, py)
    upper = np.min(r[_in_cone(px, py, theta, beta)], initial=np.inf)
    delta = math.dist(a, b) / (2 * (n - 1))
    near = _dist_to_cone(px, py, theta, beta) <= delta * (1 + 1e-9) + 1e-12
    lower = np.min(r[near], initial=np.inf) - delta
    return lower, upper


@settings(deadline=None, max_examples=200)
@given(
    origin=st.tuples(coord, coord),
    theta=angle,
    beta=half_angle,
    a=st.tuples(coord, coord),
    b=st.tuples(coord, coord),
)
def test_cone_segment_matches_sampling(origin, theta, beta, a, b):
    rel_a = (a[0] - origin[0], a[1] - origin[1])
    rel_b = (b[0] - origin[0], b[1] - origin[1])
    got = _seg1(origin, theta, beta, a, b)
    lower, upper = _sampled_segment_bounds(rel_a, rel_b, theta, beta)
    tol = 1e-9 * (1 + math.hypot(*rel_a) + math.hypot(*rel_b))
    assert lower - tol <= got <= upper + tol


@settings(deadline=None, max_examples=200)
@given(
    origin=st.tuples(coord, coord),
    theta=angle,
    beta=half_angle,
    a=st.tuples(coord, coord),
    b=st.tuples(coord, coord),
)
def test_cone_segment_matches_shapely(origin, theta, beta, a, b):
    """Sandwich: exact cone (upper bound) and the cone grown by eps (lower bound).

    The implementation counts points within a relative 1e-12 of the cone as inside,
    which matters only where the segment grazes the cone (e.g. a thin ray).
    """
    got = _seg1(origin, theta, beta, a, b)
    upper = _shapely_segment_distance(origin, theta, beta, a, b)
    eps = 1e-9 * (1 + math.dist(origin, a) + math.dist(origin, b))
    lower = _shapely_segment_distance(origin, theta, beta, a, b, grow=eps)
    assert lower - 1e-7 <= got <= upper + 1e-7
    if math.isfinite(upper) and upper - lower < 1e-9:
        assert got == pytest.approx(upper, abs=1e-7, rel=1e-9)


def test_cone_segment_degenerate_cases():
    o = (0.0, 0.0)
    b30 = math.radians(30)
    u30 = np.array([math.cos(b30), math.sin(b30)])
    # wall ahead, perpendicular
    assert _seg1(o, 0.0, 0.2, (10.0, -5.0), (10.0, 5.0)) == 10.0
    # nearest point outside the cone: the nearest point is on an edge ray
    # (the line p·u(60°) = 5 from 140° to -25°: in the cone from -25° to 30°)
    far = [
        5
        / math.cos(math.radians(f - 60))
        * np.array([math.cos(math.radians(f)), math.sin(math.radians(f))])
        for f in (140, -25)
    ]
    assert _seg1(o, 0.0, b30, tuple(far[0]), tuple(far[1])) == pytest.approx(5 / math.cos(b30))
    # ... or an end point inside the cone
    assert _seg1(o, 0.0, b30, (10.0, 2.0), (10.0, 50.0)) == pytest.approx(math.hypot(10, 2))
    # segment through the apex
    assert _seg1(o, 0.0, 0.1, (-5.0, -5.0), (5.0, 5.0)) == 0.0
    assert _seg1(o, 2.0, 0.0, (-5.0, 0.0), (5.0, 0.0)) == 0.0
    # collinear with an edge ray
    assert _seg1(o, 0.0, b30, tuple(5 * u30), tuple(10 * u30)) == pytest.approx(5.0)
    # collinear with a thin ray: ahead, behind, and spanning the apex
    assert _seg1(o, 0.0, 0.0, (5.0, 0.0), (10.0, 0.0)) == 5.0
    assert _seg1(o, 0.0, 0.0, (10.0, 0.0), (5.0, 0.0)) == 5.0
    assert _seg1(o, 0.0, 0.0, (-10.0, 0.0), (-5.0, 0.0)) == math.inf
    assert _seg1(o, 0.0, 0.0, (-5.0, 0.0), (5.0, 0.0)) == 0.0
    # parallel to a thin ray, offset: never met
    assert _seg1(o, 0.0, 0.0, (5.0, 1.0), (10.0, 1.0)) == math.inf
    # parallel to the axis, inside a wide cone
    assert _seg1(o, 0.0, b30, (5.0, 1.0), (10.0, 1.0)) == pytest.approx(math.hypot(5, 1))
    # zero-length segments
    assert _seg1(o, 0.0, b30, (4.0, 1.0), (4.0, 1.0)) == pytest.approx(math.hypot(4, 1))
    assert _seg1(o, 0.0, b30, (4.0, 4.0), (4.0, 4.0)) == math.inf
    assert _seg1(o, 0.0, 0.0, (4.0, 0.0), (4.0, 0.0)) == 4.0
    # half-plane: behind is unseen, across the side line is seen on it
    assert _seg1(o, 0.0, math.pi / 2, (-3.0, -5.0), (-3.0, 5.0)) == math.inf
    assert _seg1(o, 0.0, math.pi / 2, (-3.0, 4.0), (3.0, 4.0)) == pytest.approx(4.0)
    # thin ray crossing a segment
    assert _seg1(o, math.pi / 4, 0.0, (0.0, 10.0), (10.0, 0.0)) == pytest.approx(math.sqrt(50))


def test_cone_segment_batch_matches_elementwise_and_shapely():
    rng = np.random.default_rng(3)
    n, s, w = 3, 16, 4
    origins = rng.uniform(-10, 10, (n, 2))
    directions = rng.uniform(-4, 4, (n, s))
    a = rng.uniform(-30, 30, (w, 2))
    b = rng.uniform(-30, 30, (w, 2))
    beta = math.radians(11.25)
    d = cone_segment_distance(origins, directions, beta, a, b)
    assert d.shape == (n, s, w)
    seen = 0
    for i in range(n):
        for j in range(s):
            for k in range(w):
                assert d[i, j, k] == _seg1(origins[i], directions[i, j], beta, a[k], b[k])
                expected = _shapely_segment_distance(origins[i], directions[i, j], beta, a[k], b[k])
                assert d[i, j, k] == pytest.approx(expected, abs=1e-7)
                seen += np.isfinite(expected)
    assert seen > 10
    assert cone_segment_distance(origins, directions, beta, a[:0], b[:0]).shape == (n, s, 0)
    with pytest.raises(ValueError, match="same shape"):
        cone_segment_distance(origins, directions, beta, a, b[:2])
