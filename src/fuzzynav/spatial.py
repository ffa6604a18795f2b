"""A uniform-grid spatial index over disks, and the per-tick world queries built on it.

Sensing and clearance checks ask, for every robot, "which bodies are near me?". A
brute-force pass over all pairs is O(N·B); with a uniform grid rebuilt every tick
(a counting sort of the disk centres into square cells, O(B)) each query only
visits the cells around the robot, so a tick costs O(N·k) for k bodies nearby.

Why a hand-written grid and not ``scipy.spatial.cKDTree``: the tree answers the
neighbour query well, but the work that follows (16 cone distances per candidate,
the nearest surface with its index) would then run in numpy over ragged candidate
lists, which costs more than the query. A grid built and queried inside the same
numba kernel as the geometry keeps the whole tick in compiled code with no Python
per robot; its correctness is checked against brute force (tests/test_spatial.py).

All kernels use only ``+ - * /``, ``sqrt`` and the portable ``hypot``, ``sin`` and ``cos``
of :mod:`fuzzynav.fpmath`, in the same order as the numpy reference implementations
(:mod:`fuzzynav.geometry`, :func:`fuzzynav.sensors.read_sensors` with ``engine="numpy"``
and :func:`fuzzynav.world.clearances`), so their results are bit-identical to them
(tests/test_spatial.py, tests/test_digest.py). Frames: world frame, lengths in units,
angles in radians.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fuzzynav import fpmath as fm

__all__ = [
    "check_bodies",
    "nearest_along_beams",
    "nearest_surfaces",
    "noiseless_readings",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_ANGLE_TOL = 1e-12  # == fuzzynav.geometry._ANGLE_TOL
_MAX_CELLS_PER_BODY = 4


@njit(cache=True, inline="always")
def _cell(x: float, x0: float, h: float, n: int) -> int:
    """Index of the cell holding coordinate ``x``, clamped to ``[0, n - 1]``."""
    f = np.floor((x - x0) / h)
    return int(min(max(f, 0.0), n - 1.0))


@njit(cache=True, inline="always")
def _cell_box(
    px: float, py: float, q: float, x0: float, y0: float, h: float, nx: int, ny: int
) -> tuple[int, int, int, int]:
    """Cells ``ix0..ix1, iy0..iy1`` covering the square of half-side ``q`` around ``p``:
    every disk centre within ``q`` of ``p`` lies in one of them (used by every query)."""
    return (
        _cell(px - q, x0, h, nx),
        _cell(px + q, x0, h, nx),
        _cell(py - q, y0, h, ny),
        _cell(py + q, y0, h, ny),
    )


@njit(cache=True)
def _grid_params(centers: FloatArray, cell: float) -> tuple[float, float, float, int, int]:
    b = centers.shape[0]
    x0 = y0 = math.inf
    x1 = y1 = -math.inf
    for i in range(b):
        x0 = min(x0, centers[i, 0])
        x1 = max(x1, centers[i, 0])
        y0 = min(y0, centers[i, 1])
        y1 = max(y1, centers[i, 1])
    if b == 0:
        x0 = y0 = x1 = y1 = 0.0
    # never more than a few cells per body: a sparse world gets bigger cells
    h = max(cell, 1e-9)
    while True:
        nx = int((x1 - x0) / h) + 1
        ny = int((y1 - y0) / h) + 1
        if nx * ny <= _MAX_CELLS_PER_BODY * b + 16:
            break
        h *= 2.0
    return x0, y0, h, nx, ny


@njit(cache=True)
def _build(centers: FloatArray, x0: float, y0: float, h: float, nx: int, ny: int):
    b = centers.shape[0]
    cell_of = np.empty(b, dtype=np.int64)
    count = np.zeros(nx * ny + 1, dtype=np.int64)
    for i in range(b):
        ix = min(nx - 1, max(0, int((centers[i, 0] - x0) / h)))
        iy = min(ny - 1, max(0, int((centers[i, 1] - y0) / h)))
        c = ix + nx * iy
        cell_of[i] = c
        count[c + 1] += 1
    for c in range(nx * ny):
        count[c + 1] += count[c]
    fill = count[:-1].copy()
    order = np.empty(b, dtype=np.int64)
    for i in range(b):  # ascending i: indices ascend within a cell
        c = cell_of[i]
        order[fill[c]] = i
        fill[c] += 1
    return count, order


# -- sensing ------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def _cone_disk(cx, cy, r, ex, ey, cb, sb):
    """Scalar `fuzzynav.geometry._cone_disk` (same operations, same order)."""
    cc = cx * cx + cy * cy
    rr = r * r
    if cc <= rr:
        return 0.0
    norm_c = math.sqrt(cc)
    slack = _ANGLE_TOL * norm_c
    u = ex * cx + ey * cy
    aw = abs(ex * cy - ey * cx)
    q = cb * aw - sb * u
    if (q <= slack) and (u >= -slack):
        return norm_c - r
    ue = cb * u + sb * aw
    disc = rr - q * q
    if (disc >= 0.0) and (ue > 0.0):
        return (cc - rr) / (ue + math.sqrt(max(disc, 0.0)))
    return math.inf


@njit(cache=True, inline="always")
def _nanmax(a, b):
    # np.maximum: NaN propagates
    if a != a or b != b:
        return math.nan
    return a if a >= b else b


@njit(cache=True, inline="always")
def _nanmin(a, b):
    if a != a or b != b:
        return math.nan
    return a if a <= b else b


@njit(cache=True, inline="always")
def _cone_segment(ax, ay, dx, dy, ex, ey, cb, sb):
    """Scalar `fuzzynav.geometry._cone_segment` (same operations, same order)."""
    dd = dx * dx + dy * dy
    neg_slack = -(_ANGLE_TOL * (fm.hypot(ax, ay) + math.sqrt(dd)) + 1e-300)
    s_lo = -math.inf
    s_hi = math.inf
    for k in range(3):
        if k == 0:
            nx = sb * ex - cb * ey
            ny = cb * ex + sb * ey
        elif k == 1:
            nx = cb * ey + sb * ex
            ny = sb * ey - cb * ex
        else:
            nx = ex
            ny = ey
        g0 = nx * ax + ny * ay
        g1 = nx * dx + ny * dy + 0.0  # +0.0: as in numpy, -0.0 becomes +0.0
        num = neg_slack - g0
        if g1 != 0.0:
            bound = num / g1
        elif num > 0.0:
            bound = math.inf
        elif num < 0.0:
            bound = -math.inf
        else:
            bound = math.nan
        if g1 >= 0.0:
            s_lo = _nanmax(s_lo, bound)
        else:
            s_hi = _nanmin(s_hi, bound)
    s_lo = _nanmax(s_lo, 0.0)
    s_hi = _nanmin(s_hi, 1.0)
    if not (s_lo <= s_hi):
        return math.inf
    s_star = -(ax * dx + ay * dy) / dd if dd > 0.0 else 0.0
    # np.clip(s_star, s_lo, s_hi) = min(max(s_star, s_lo), s_hi)
    s = _nanmin(_nanmax(s_star, s_lo), s_hi)
    return fm.hypot(ax + s * dx, ay + s * dy)


@njit(cache=True)
def _point_segment(px, py, ax_, ay_, bx, by):
    """Scalar `fuzzynav.geometry.point_segment_distance`."""
    dx = bx - ax_
    dy = by - ay_
    ax = ax_ - px
    ay = ay_ - py
    dd = dx * dx + dy * dy
    s = -(ax * dx + ay * dy) / dd if dd > 0.0 else 0.0
    s = min(max(s, 0.0), 1.0) if s == s else s
    return fm.hypot(ax + s * dx, ay + s * dy)


@njit(cache=True)
def nearest_along_beams(
    origins: FloatArray,
    directions: FloatArray,
    body_radii: FloatArray,
    self_index: IntArray,
    beta_cos: float,
    beta_sin: float,
    rho: float,
    margin: float,
    centers: FloatArray,
    radii: FloatArray,
    walls_a: FloatArray,
    walls_b: FloatArray,
    cell: float,
):
    """Nearest body along every beam; bit-identical to ``sensors._nearest_bodies``.

    Returns ``dist (N, S)`` from the beam apex [units, inf if none] and ``idx (N, S)``
    into disks then walls (-1 if none), ties to the lower index.
    """
    n, n_beams = directions.shape
    b = centers.shape[0]
    w = walls_a.shape[0]
    dist = np.full((n, n_beams), math.inf)
    idx = np.full((n, n_beams), -1, dtype=np.int64)
    if n == 0:
        return dist, idx
    r_max = 0.0
    for j in range(b):
        r_max = max(r_max, radii[j])
    reach_max = 0.0
    for i in range(n):
        reach_max = max(reach_max, rho + margin * (1.0 + rho) + body_radii[i])
    x0, y0, h, gx, gy = _grid_params(centers, max(cell, reach_max + r_max))
    start, order = _build(centers, x0, y0, h, gx, gy)
    ex = np.empty(n_beams)
    ey = np.empty(n_beams)
    for i in range(n):
        ox = origins[i, 0]
        oy = origins[i, 1]
        reach = rho + margin * (1.0 + rho) + body_radii[i]
        for s in range(n_beams):
            ey[s], ex[s] = fm.sincos(directions[i, s])
        q = reach + r_max
        ix0, ix1, iy0, iy1 = _cell_box(ox, oy, q, x0, y0, h, gx, gy)
        for iy in range(iy0, iy1 + 1):
            for ix in range(ix0, ix1 + 1):
                c = ix + gx * iy
                for t in range(start[c], start[c + 1]):
                    j = order[t]
                    if j == self_index[i]:
                        continue
                    cx = centers[j, 0] - ox
                    cy = centers[j, 1] - oy
                    lim = reach + radii[j]
                    if not (cx * cx + cy * cy < lim * lim):
                        continue
                    for s in range(n_beams):
                        d = _cone_disk(cx, cy, radii[j], ex[s], ey[s], beta_cos, beta_sin)
                        if d < dist[i, s] or (d == dist[i, s] and d < math.inf and j < idx[i, s]):
                            dist[i, s] = d
                            idx[i, s] = j
        for k in range(w):
            if not (
                _point_segment(ox, oy, walls_a[k, 0], walls_a[k, 1], walls_b[k, 0], walls_b[k, 1])
                < reach
            ):
                continue
            ax = walls_a[k, 0] - ox
            ay = walls_a[k, 1] - oy
            dx = walls_b[k, 0] - walls_a[k, 0]
            dy = walls_b[k, 1] - walls_a[k, 1]
            for s in range(n_beams):
                d = _cone_segment(ax, ay, dx, dy, ex[s], ey[s], beta_cos, beta_sin)
                if d < dist[i, s]:  # walls win only when strictly closer (after all disks)
                    dist[i, s] = d
                    idx[i, s] = b + k
    return dist, idx


# -- clearances ---------------------------------------------------------------------------


@njit(cache=True)
def nearest_surfaces(
    centers: FloatArray,
    robot_radius: FloatArray,
    disk_centers: FloatArray,
    disk_radii: FloatArray,
    walls_a: FloatArray,
    walls_b: FloatArray,
):
    """Surface gap to the nearest other body per robot; bit-identical to ``world.clearances``.

    Robot ``i`` is disk ``i``. Searches the grid ring by ring around each robot and
    stops once no unvisited cell can hold a nearer surface, so the answer is the exact
    minimum over all bodies (ties to the lower index: disks, then walls).

    Returns ``gap (N,)`` [units, +inf if there is no other body] and ``nearest (N,)``
    (disk index, or ``B + k`` for wall ``k``; 0 if there is no other body, as numpy's
    argmin over an all-inf row).
    """
    n = centers.shape[0]
    b = disk_centers.shape[0]
    w = walls_a.shape[0]
    gap = np.full(n, math.inf)
    nearest = np.zeros(n, dtype=np.int64)
    r_max = 0.0
    for j in range(b):
        r_max = max(r_max, disk_radii[j])
    x0, y0, h, gx, gy = _grid_params(disk_centers, 4.0 * r_max + 1.0)
    start, order = _build(disk_centers, x0, y0, h, gx, gy)
    for i in range(n):
        px = centers[i, 0]
        py = centers[i, 1]
        ri = robot_radius[i]
        best = math.inf
        best_j = -1
        cx = _cell(px, x0, h, gx)
        cy = _cell(py, y0, h, gy)
        ring = 0
        while True:
            # Every body not yet visited is in a cell `ring` or more cells away (in
            # the max norm) from the point's (clamped) cell, so its centre is at least
            # (ring - 1) h away and its surface gap at least this bound.
            bound = (ring - 1) * h - r_max - ri
            if best_j >= 0 and bound > best:
                break
            if ring > gx and ring > gy:
                break
            for iy in range(cy - ring, cy + ring + 1):
                if iy < 0 or iy >= gy:
                    continue
                edge_row = iy == cy - ring or iy == cy + ring
                step = 1 if edge_row else 2 * ring
                ix = cx - ring
                while ix <= cx + ring:
                    if 0 <= ix < gx:
                        c = ix + gx * iy
                        for t in range(start[c], start[c + 1]):
                            j = order[t]
                            if j == i:
                                continue
                            dx = px - disk_centers[j, 0]
                            dy = py - disk_centers[j, 1]
                            g = math.sqrt(dx * dx + dy * dy) - disk_radii[j] - ri
                            if g < best or (g == best and j < best_j):
                                best = g
                                best_j = j
                    ix += step
            ring += 1
        for k in range(w):
            g = (
                _point_segment(px, py, walls_a[k, 0], walls_a[k, 1], walls_b[k, 0], walls_b[k, 1])
                - ri
            )
            if g < best:
                best = g
                best_j = b + k
        gap[i] = best
        nearest[i] = max(best_j, 0)
    return gap, nearest


@njit(cache=True)
def check_bodies(
    pose: FloatArray,
    axle_offset: float,
    robot_radius: FloatArray,
    static_centers: FloatArray,
    static_radii: FloatArray,
    moving_centers: FloatArray,
    moving_radii: FloatArray,
    walls_a: FloatArray,
    walls_b: FloatArray,
    target: FloatArray,
    collided: NDArray[np.bool_],
    active: NDArray[np.bool_],
    goal_tolerance: float,
):
    """The per-tick body state, compiled (what ``simulate._check`` needs).

    Returns the robots' body centres ``(N, 2)`` (:func:`fuzzynav.kinematics.body_center`),
    all disks in body order (centres ``(B, 2)``, radii ``(B,)``: robots, static, moving),
    the clearances and nearest bodies (:func:`nearest_surfaces`) and each robot's true
    distance to its target ``(N,)`` [units, world frame]; bit-identical to the numpy
    functions named. The last value, ``pending``, is true when some robot not yet
    collided overlaps a body or some active robot is within ``goal_tolerance`` of its
    target (then the caller records the events).
    """
    n = pose.shape[0]
    s = static_centers.shape[0]
    m = moving_centers.shape[0]
    centers = np.empty((n, 2))
    disk_c = np.empty((n + s + m, 2))
    disk_r = np.empty(n + s + m)
    dist = np.empty(n)
    for i in range(n):
        if axle_offset == 0.0:
            centers[i, 0] = pose[i, 0]
            centers[i, 1] = pose[i, 1]
        else:
            sin_h, cos_h = fm.sincos(pose[i, 2])
            centers[i, 0] = pose[i, 0] + axle_offset * cos_h
            centers[i, 1] = pose[i, 1] + axle_offset * sin_h
        disk_c[i] = centers[i]
        disk_r[i] = robot_radius[i]
        dist[i] = fm.hypot(target[i, 0] - centers[i, 0], target[i, 1] - centers[i, 1])
    for j in range(s):
        disk_c[n + j] = static_centers[j]
        disk_r[n + j] = static_radii[j]
    for j in range(m):
        disk_c[n + s + j] = moving_centers[j]
        disk_r[n + s + j] = moving_radii[j]
    gap, nearest = nearest_surfaces(centers, robot_radius, disk_c, disk_r, walls_a, walls_b)
    pending = False
    for i in range(n):
        if (gap[i] < 0 and not collided[i]) or (dist[i] <= goal_tolerance and active[i]):
            pending = True
    return centers, disk_c, disk_r, gap, nearest, dist, pending


@njit(cache=True)
def noiseless_readings(
    origins: FloatArray,
    headings: FloatArray,
    bearings: FloatArray,
    body_radii: FloatArray,
    self_index: IntArray,
    beta_cos: float,
    beta_sin: float,
    rho: float,
    margin: float,
    centers: FloatArray,
    radii: FloatArray,
    walls_a: FloatArray,
    walls_b: FloatArray,
) -> FloatArray:
    """Noise-free readings ``(N, S)`` [units, from the surface; ``rho`` = no echo].

    The compiled equivalent of :func:`fuzzynav.sensors.read_sensors` without noise or
    dropout: beam directions ``headings[:, None] + bearings`` [rad, world frame], the
    nearest body along each (:func:`nearest_along_beams`), minus the body radius,
    clipped at 0, and ``rho`` where that is not below ``rho``.
    """
    n = origins.shape[0]
    s = bearings.shape[0]
    directions = np.empty((n, s))
    for i in range(n):
        for j in range(s):
            directions[i, j] = headings[i] + bearings[j]
    dist, _ = nearest_along_beams(
        origins,
        directions,
        body_radii,
        self_index,
        beta_cos,
        beta_sin,
        rho,
        margin,
        centers,
        radii,
        walls_a,
        walls_b,
        0.0,
    )
    out = np.empty((n, s))
    for i in range(n):
        for j in range(s):
            r = max(dist[i, j] - body_radii[i], 0.0)
            out[i, j] = r if r < rho else rho
    return out
