"""Pure, vectorised plane geometry: angle wrapping and beam (cone) distances.

Everything here is a function of explicit numpy arrays: no state, no I/O, no
plotting, no Python loops over robots, beams or bodies.

Frames and units (SPEC §1): world frame, x to the right, y up, lengths in
*units*; angles in radians unless a name ends in ``_deg``.

A *cone* (a sensor beam) is given by an apex ``o`` (the sensor origin), a beam
direction ``theta`` and a half-angle ``beta`` in ``[0, pi/2]``: it is the closed
set of points ``p`` with ``p == o`` or whose direction from ``o`` lies within
``beta`` of ``theta``. ``beta == 0`` is a thin ray; ``beta == pi/2`` is the
closed half-plane in front of ``o``. Such a cone is convex, which is what makes
the closed forms below exact.

Examples
--------
>>> import numpy as np
>>> wrap_deg(190.0)
np.float64(-170.0)
>>> o = np.zeros((1, 2))
>>> d = cone_disk_distance(o, np.zeros((1, 1)), 0.0, np.array([[10.0, 0.0]]), np.array([2.0]))
>>> d.shape, float(d[0, 0, 0])
((1, 1, 1), 8.0)
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzynav import fpmath as fm

__all__ = [
    "cone_disk_distance",
    "cone_segment_distance",
    "point_segment_distance",
    "wrap_deg",
    "wrap_rad",
]

FloatArray = NDArray[np.float64]

#: Relative angular slack [rad] of the point-in-cone test, so that points on a
#: beam edge (up to rounding) count as inside.
_ANGLE_TOL = 1e-12


def wrap_deg(a: ArrayLike) -> FloatArray:
    """Wrap angles to ``[-180, 180)`` degrees.

    Parameters
    ----------
    a : array_like, any shape
        Angles [deg].

    Returns
    -------
    ndarray, same shape as ``a`` (a numpy scalar for scalar input)
        ``a`` wrapped to ``[-180, 180)`` [deg]; NaN stays NaN.

    Examples
    --------
    >>> wrap_deg([180.0, -180.0, 540.0, 359.0])
    array([-180., -180., -180.,   -1.])
    """
    x = np.asarray(a, dtype=np.float64)
    w = np.mod(x + 180.0, 360.0) - 180.0
    # np.mod of a tiny negative number can round up to exactly 360.
    w = np.where(w >= 180.0, w - 360.0, w)
    # Exact identity on angles already in range (the formula above may round them).
    w = np.where((x >= -180.0) & (x < 180.0), x, w)
    return w[()]


def wrap_rad(a: ArrayLike) -> FloatArray:
    """Wrap angles to ``[-pi, pi)`` radians.

    Parameters
    ----------
    a : array_like, any shape
        Angles [rad].

    Returns
    -------
    ndarray, same shape as ``a`` (a numpy scalar for scalar input)
        ``a`` wrapped to ``[-pi, pi)`` [rad]; NaN stays NaN.

    Examples
    --------
    >>> float(wrap_rad(np.pi)) == -np.pi
    True
    """
    x = np.asarray(a, dtype=np.float64)
    w = np.mod(x + np.pi, 2.0 * np.pi) - np.pi
    w = np.where(w >= np.pi, w - 2.0 * np.pi, w)
    w = np.where((x >= -np.pi) & (x < np.pi), x, w)
    return w[()]


def point_segment_distance(points: ArrayLike, a: ArrayLike, b: ArrayLike) -> FloatArray:
    """Euclidean distance from each point to each closed segment.

    Parameters
    ----------
    points : array_like, shape (N, 2)
        Points [units, world frame].
    a, b : array_like, shape (W, 2)
        Segment end points [units, world frame]; ``a == b`` is a point.

    Returns
    -------
    ndarray, shape (N, W)
        Distance [units] from ``points[i]`` to segment ``a[j]``--``b[j]``.

    Examples
    --------
    >>> point_segment_distance([[0.0, 1.0], [3.0, 0.0]], [[-1.0, 0.0]], [[1.0, 0.0]])
    array([[1.],
           [2.]])
    """
    p = _points(points, "points")
    a_ = _points(a, "a")
    b_ = _points(b, "b")
    if a_.shape != b_.shape:
        raise ValueError(f"a and b must have the same shape, got {a_.shape} and {b_.shape}")
    dx = (b_[:, 0] - a_[:, 0])[None, :]
    dy = (b_[:, 1] - a_[:, 1])[None, :]
    ax = a_[None, :, 0] - p[:, None, 0]
    ay = a_[None, :, 1] - p[:, None, 1]
    dd = dx * dx + dy * dy
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        s = np.where(dd > 0.0, -(ax * dx + ay * dy) / dd, 0.0)
    s = np.clip(s, 0.0, 1.0)
    return fm.np_hypot(ax + s * dx, ay + s * dy)


def cone_disk_distance(
    origins: ArrayLike,
    directions: ArrayLike,
    half_angle: float,
    centers: ArrayLike,
    radii: ArrayLike,
) -> FloatArray:
    """Distance from each cone apex to the nearest point of each disk inside the cone.

    Parameters
    ----------
    origins : array_like, shape (N, 2)
        Cone apexes (sensor origins) [units, world frame].
    directions : array_like, shape (N, S)
        Beam directions [rad, world frame]; ``S`` beams per origin.
    half_angle : float
        Half-angle ``beta`` of every cone [rad], ``0 <= beta <= pi/2``; 0 is a thin ray.
    centers : array_like, shape (M, 2) or (N, M, 2)
        Disk centres [units, world frame]: shared by all origins, or a separate set
        of ``M`` disks per origin.
    radii : array_like, shape (M,) or (N, M)
        Disk radii [units], ``>= 0``, matching ``centers``.

    Returns
    -------
    ndarray, shape (N, S, M)
        ``min |p - o|`` over the points ``p`` of disk ``m`` inside cone ``(n, s)``
        [units]; ``+inf`` if the disk does not meet the cone, ``0`` if the apex is
        inside (or on) the disk.

    Notes
    -----
    Closed form (SPEC §3), with ``c`` the centre relative to the apex, ``R`` the
    radius and ``|c| > R``:

    1. If the direction of ``c`` lies in the cone, the answer is ``|c| - R``.
    2. Otherwise it is the nearest ``t >= 0`` at which one of the two edge rays
       ``t * u(theta +- beta)`` enters the disk (``+inf`` if neither meets it).

    Proof sketch. We minimise the strictly convex ``f(p) = |p|`` over the convex
    set ``K ∩ D`` (cone ``K``, disk ``D``; ``K`` is convex as ``beta <= pi/2``).
    The unconstrained minimiser of ``f`` over ``D`` is ``p0 = c (1 - R/|c|)``,
    which lies on the ray towards ``c``. In case 1, ``p0`` is in ``K``, so it is
    also the minimiser over ``K ∩ D`` and ``f(p0) = |c| - R``. In case 2, ``p0``
    is not in ``K``. If the constrained minimiser ``p*`` were in the interior of
    ``K``, it would be a local, hence (convexity) global, minimiser of ``f`` over
    ``D``, i.e. ``p* = p0`` -- a contradiction. So ``p*`` lies on the boundary of
    ``K``: the apex (excluded, as ``|c| > R``) or one of the two edge rays; and on
    an edge ray the points of ``D`` form an interval ``[t1, t2]`` of the ray
    parameter, whose nearest point is ``t1``, the first root of
    ``|t e - c|^2 = R^2``. A thin ray (``beta = 0``) has both edges equal to the
    ray, and case 1 reduces to the same intersection.

    Only the edge on the same side as ``c`` needs computing: if the edge makes the
    angle ``g`` with the direction of ``c``, ``t1(g) = |c| cos g - sqrt(R^2 -
    |c|^2 sin^2 g)`` has derivative ``|c| sin g (|c| cos g / sqrt(...) - 1) >= 0``
    (as ``|c| >= R``), so the nearer edge in angle gives the nearer point. In
    terms of ``u = e·c`` and ``w = e × c`` (``e`` the beam axis) that edge has
    ``e'·c = u cos(beta) + |w| sin(beta)`` and ``|e' × c| = |q|`` with ``q = |w|
    cos(beta) - u sin(beta)``; the direction of ``c`` is in the cone iff ``q <= 0``
    and ``u >= 0``. The root is computed in the cancellation-free form
    ``t1 = (|c|^2 - R^2) / (e'·c + sqrt(R^2 - q^2))``.

    Examples
    --------
    A disk of radius 1 at (5, 2), seen along +x with a 30° half-angle: the
    centre direction (21.8°) is inside, so the distance is ``|c| - R``.

    >>> d = cone_disk_distance([[0.0, 0.0]], [[0.0]], np.radians(30), [[5.0, 2.0]], [1.0])
    >>> bool(np.isclose(d[0, 0, 0], np.hypot(5, 2) - 1))
    True
    """
    o = _points(origins, "origins")
    n = o.shape[0]
    th = _directions(directions, n)
    c = _bodies(centers, n, "centers")  # (1 or N, M, 2)
    m = c.shape[1]
    r = np.asarray(radii, dtype=np.float64)
    if r.shape not in ((m,), (c.shape[0], m)):
        raise ValueError(f"radii must have shape ({m},) or ({n}, {m}), got {r.shape}")
    cb, sb = _half_angle_cos_sin(half_angle)
    r = np.broadcast_to(r, c.shape[:2])[:, None, :]  # (1 or N, 1, M)
    cx = (c[:, :, 0] - o[:, None, 0])[:, None, :]  # (N, 1, M)
    cy = (c[:, :, 1] - o[:, None, 1])[:, None, :]
    ex = fm.np_cos(th)[:, :, None]  # (N, S, 1)
    ey = fm.np_sin(th)[:, :, None]
    return _cone_disk(cx, cy, r, ex, ey, cb, sb)


def _cone_disk(
    cx: FloatArray,
    cy: FloatArray,
    r: FloatArray,
    ex: FloatArray,
    ey: FloatArray,
    cb: float,
    sb: float,
) -> FloatArray:
    """Core of `cone_disk_distance`: apex-relative centres ``(N, 1, M)``, axes ``(N, S, 1)``."""
    cc = cx * cx + cy * cy  # (N, 1, M)
    rr = r * r
    norm_c = np.sqrt(cc)
    slack = _ANGLE_TOL * norm_c
    u = ex * cx + ey * cy  # (N, S, M): e·c
    aw = np.abs(ex * cy - ey * cx)  # |e × c|
    q = cb * aw - sb * u  # ±(e' × c) for the nearer edge e'
    inside = (q <= slack) & (u >= -slack)  # case 1: direction of c in the cone
    ue = cb * u + sb * aw  # e'·c
    disc = rr - q * q
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        t = (cc - rr) / (ue + np.sqrt(np.maximum(disc, 0.0)))  # case 2
    d = np.where(inside, norm_c - r, np.where((disc >= 0.0) & (ue > 0.0), t, np.inf))
    return np.where(cc <= rr, 0.0, d)


def cone_segment_distance(
    origins: ArrayLike,
    directions: ArrayLike,
    half_angle: float,
    a: ArrayLike,
    b: ArrayLike,
) -> FloatArray:
    """Distance from each cone apex to the nearest point of each segment inside the cone.

    Parameters
    ----------
    origins : array_like, shape (N, 2)
        Cone apexes (sensor origins) [units, world frame].
    directions : array_like, shape (N, S)
        Beam directions [rad, world frame].
    half_angle : float
        Half-angle ``beta`` of every cone [rad], ``0 <= beta <= pi/2``; 0 is a thin ray.
    a, b : array_like, shape (W, 2) or (N, W, 2)
        Segment end points [units, world frame], shared by all origins or one set
        per origin; ``a == b`` is a single point.

    Returns
    -------
    ndarray, shape (N, S, W)
        ``min |p - o|`` over the points ``p`` of segment ``w`` inside cone ``(n, s)``
        [units]; ``+inf`` if the segment does not meet the cone; ``0`` if it passes
        through the apex.

    Notes
    -----
    Exact closed form. Parametrise the segment as ``p(s) = A + s (B - A)``,
    ``s in [0, 1]``, relative to the apex. ``|p(s)|`` is convex in ``s``, and the
    cone is convex, so it cuts the segment in one closed interval ``[s_lo, s_hi]``
    (possibly empty). The minimum of a convex function over an interval is at its
    unconstrained minimiser ``s*`` (the segment's nearest point to the apex) if
    ``s*`` is in the interval, else at the nearer end of the interval, i.e. at
    ``clip(s*, s_lo, s_hi)``. An end of the interval is a segment end point inside
    the cone or the intersection of an edge ray with the segment.

    The interval is found by clipping the segment against the half-planes whose
    intersection is the cone (Cyrus--Beck): ``e_r × p >= 0`` and ``p × e_l >= 0``
    for the right and left edge directions ``e_r, e_l``, plus ``e · p >= 0``
    (redundant unless ``beta = 0``). Each is linear in ``s``, so each bounds ``s``
    from one side. This stays well conditioned in the degenerate cases: a segment
    through the apex (the apex satisfies every constraint, ``s*`` is the apex, the
    distance 0); an edge ray parallel to or collinear with the segment (the
    constraint is then constant along the segment: it keeps all or none of it);
    a zero-length segment (every constraint constant: the point is in or out).
    Each constraint has a slack of ``1e-12 (|A| + |B - A|)``, so points on an edge
    up to rounding count as inside -- in particular a segment lying on a thin ray.

    Examples
    --------
    A wall from (10, -5) to (10, 5) seen along +x is at distance 10; seen along
    +y with a 30° half-angle it is not seen.

    >>> d = cone_segment_distance(
    ...     [[0.0, 0.0]], [[0.0, np.pi / 2]], np.radians(30), [[10.0, -5.0]], [[10.0, 5.0]]
    ... )
    >>> d
    array([[[10.],
            [inf]]])
    """
    o = _points(origins, "origins")
    n = o.shape[0]
    th = _directions(directions, n)
    a_ = _bodies(a, n, "a")  # (1 or N, W, 2)
    b_ = _bodies(b, n, "b")
    if a_.shape != b_.shape:
        raise ValueError(f"a and b must have the same shape, got {a_.shape} and {b_.shape}")
    cb, sb = _half_angle_cos_sin(half_angle)
    ax = (a_[:, :, 0] - o[:, None, 0])[:, None, :]  # (N, 1, W)
    ay = (a_[:, :, 1] - o[:, None, 1])[:, None, :]
    dx = (b_[:, :, 0] - a_[:, :, 0])[:, None, :]  # (1 or N, 1, W)
    dy = (b_[:, :, 1] - a_[:, :, 1])[:, None, :]
    ex = fm.np_cos(th)[:, :, None]  # (N, S, 1)
    ey = fm.np_sin(th)[:, :, None]
    return _cone_segment(ax, ay, dx, dy, ex, ey, cb, sb)


def _cone_segment(
    ax: FloatArray,
    ay: FloatArray,
    dx: FloatArray,
    dy: FloatArray,
    ex: FloatArray,
    ey: FloatArray,
    cb: float,
    sb: float,
) -> FloatArray:
    """Core of `cone_segment_distance`: apex-relative ``A (N, 1, W)``, ``D = B - A``."""
    dd = dx * dx + dy * dy
    # Slack of each half-plane test; the tiny constant keeps it > 0 for A = D = 0.
    neg_slack = -(_ANGLE_TOL * (fm.np_hypot(ax, ay) + np.sqrt(dd)) + 1e-300)  # (N, 1, W)
    # The cone is {p : n_k · p >= 0, k = 0, 1, 2} with the inward normals of the
    # right edge e_r = u(theta - beta), of the left edge e_l = u(theta + beta), and
    # the axis e itself: n_0 · p = e_r × p, n_1 · p = p × e_l, n_2 · p = e · p.
    nx = np.stack((sb * ex - cb * ey, cb * ey + sb * ex, ex))  # (3, N, S, 1)
    ny = np.stack((cb * ex + sb * ey, sb * ey - cb * ex, ey))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        # Clip s in [0, 1] to the cone: g0 + s g1 >= -slack for each half-plane.
        g0 = nx * ax + ny * ay  # (3, N, S, W): n_k · A
        g1 = nx * dx + ny * dy + 0.0  # n_k · D; "+ 0.0" turns -0.0 into +0.0
        bound = (neg_slack - g0) / g1
        # g1 > 0: s >= bound; g1 < 0: s <= bound; g1 == 0: bound = -inf (always
        # satisfied) or +inf (never), both handled as a lower bound.
        lower = g1 >= 0.0
        s_lo = np.maximum(np.where(lower, bound, -np.inf).max(axis=0), 0.0)  # (N, S, W)
        s_hi = np.minimum(np.where(lower, np.inf, bound).min(axis=0), 1.0)
        meets = s_lo <= s_hi  # then 0 <= s_lo <= s_hi <= 1 (false if NaN)
        # Unconstrained nearest point of the segment to the apex, then clipped.
        s_star = np.where(dd > 0.0, -(ax * dx + ay * dy) / dd, 0.0)  # (N, 1, W)
    s = np.where(meets, np.clip(s_star, s_lo, s_hi), 0.0)
    return np.where(meets, fm.np_hypot(ax + s * dx, ay + s * dy), np.inf)


# ----------------------------------------------------------------------------- helpers


def _half_angle_cos_sin(half_angle: float) -> tuple[float, float]:
    beta = float(half_angle)
    if not 0.0 <= beta <= math.pi / 2 + 1e-12:
        raise ValueError(f"half_angle must be in [0, pi/2] rad, got {half_angle!r}")
    beta = min(beta, math.pi / 2)
    return fm.cos(beta), fm.sin(beta)


def _points(x: ArrayLike, name: str) -> FloatArray:
    p = np.asarray(x, dtype=np.float64)
    if p.ndim == 1 and p.size == 0:
        p = p.reshape(0, 2)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"{name} must have shape (K, 2), got {p.shape}")
    return p


def _bodies(x: ArrayLike, n: int, name: str) -> FloatArray:
    """Points shared by all origins ``(K, 2)`` or per origin ``(n, K, 2)``, as ``(1|n, K, 2)``."""
    p = np.asarray(x, dtype=np.float64)
    if p.ndim == 1 and p.size == 0:
        p = p.reshape(0, 2)
    if p.ndim == 2 and p.shape[1] == 2:
        return p[None]
    if p.ndim == 3 and p.shape[0] == n and p.shape[2] == 2:
        return p
    raise ValueError(f"{name} must have shape (K, 2) or ({n}, K, 2), got {p.shape}")


def _directions(x: ArrayLike, n: int) -> FloatArray:
    th = np.asarray(x, dtype=np.float64)
    if th.ndim != 2 or th.shape[0] != n:
        raise ValueError(f"directions must have shape ({n}, S), got {th.shape}")
    return th
