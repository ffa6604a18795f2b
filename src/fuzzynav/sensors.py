"""The 16-sensor proximity model (SPEC §3).

Each robot carries 16 proximity sensors ``s0 .. s15``, 22.5° apart, numbered
alternately left and right from the front (odd = left, even = right, ``s0``
front, ``s15`` back). Sensor ``i`` measures the distance from the robot's
surface to the nearest surface of any other body -- disk (robot, static or
moving obstacle) or wall segment -- inside its beam, a cone of half-angle
``beta`` around its bearing with its apex at the robot's body centre. Nothing
within range ``rho`` reads exactly ``rho`` ("no echo").

The model is pure: positions and parameters go in, readings come out; the only
randomness (optional noise and dropout) comes from the generators passed in,
one per robot.

Examples
--------
>>> import numpy as np
>>> from fuzzynav import fpmath as fm
from fuzzynav.config import SensorParams
>>> readings, hit = read_sensors(
...     origins=np.array([[0.0, 0.0]]), headings=np.array([0.0]), body_radii=np.array([4.0]),
...     disk_centers=np.array([[0.0, 0.0], [20.0, 0.0]]), disk_radii=np.array([4.0, 3.0]),
...     self_index=np.array([0]), walls_a=np.zeros((0, 2)), walls_b=np.zeros((0, 2)),
...     params=SensorParams(),
... )
>>> float(readings[0, 0]), int(hit[0, 0]), float(readings[0, 15]), int(hit[0, 15])
(13.0, 1, 30.0, -1)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzynav import fpmath as fm
from fuzzynav.config import SensorParams
from fuzzynav.geometry import (
    _half_angle_cos_sin,
    cone_disk_distance,
    cone_segment_distance,
    point_segment_distance,
)
from fuzzynav.sensor_layout import N_SENSORS, SENSOR_BEARINGS_DEG, SENSOR_BEARINGS_RAD
from fuzzynav.spatial import nearest_along_beams, noiseless_readings

__all__ = [
    "N_SENSORS",
    "RANGE_MARGIN",
    "SENSOR_BEARINGS_DEG",
    "SENSOR_BEARINGS_RAD",
    "beam_cos_sin",
    "read_sensors",
    "sensor_directions",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


#: Upper bound on the number of (robot, body) pairs examined at once; larger
#: problems are processed in blocks of robots to bound memory.
_BLOCK_PAIRS = 1 << 16
#: Upper bound on the number of (robot, sensor, body) distances computed at once.
_BLOCK_ELEMENTS = 1 << 14
#: Relative margin on the range when choosing the bodies to examine, so that the
#: choice never drops a body whose reading rounds to just below rho.
RANGE_MARGIN = 1e-9


def beam_cos_sin(params: SensorParams) -> tuple[float, float]:
    """``(cos beta, sin beta)`` of the beams' half-angle ``params.beam_half_angle``
    [deg], as every sensing kernel takes them (the same bits wherever computed)."""
    return _half_angle_cos_sin(float(np.radians(params.beam_half_angle)))


def sensor_directions(headings: ArrayLike) -> FloatArray:
    """World-frame direction of every beam.

    Parameters
    ----------
    headings : array_like, shape (N,)
        Robot headings [rad, world frame, counter-clockwise from +x].

    Returns
    -------
    ndarray, shape (N, 16)
        ``headings[:, None] + SENSOR_BEARINGS_RAD`` [rad, world frame, not wrapped].
    """
    h = np.asarray(headings, dtype=np.float64).reshape(-1)
    return h[:, None] + SENSOR_BEARINGS_RAD[None, :]


def read_sensors(
    origins: ArrayLike,
    headings: ArrayLike,
    body_radii: ArrayLike,
    disk_centers: ArrayLike,
    disk_radii: ArrayLike,
    self_index: ArrayLike,
    walls_a: ArrayLike,
    walls_b: ArrayLike,
    params: SensorParams,
    rngs: Sequence[np.random.Generator] | None = None,
    engine: str = "fast",
) -> tuple[FloatArray, IntArray]:
    """Read the 16 proximity sensors of every robot.

    Parameters
    ----------
    origins : array_like, shape (N, 2)
        Robot body centres (beam apexes) [units, world frame].
    headings : array_like, shape (N,)
        Robot headings [rad, world frame].
    body_radii : array_like, shape (N,) or scalar
        Robot body radii [units]; readings are measured from the body surface.
    disk_centers : array_like, shape (B, 2)
        Centres of *all* disk bodies in the world (robots included, static and
        moving obstacles) [units, world frame].
    disk_radii : array_like, shape (B,)
        Their radii [units].
    self_index : array_like of int, shape (N,)
        Index into the disk arrays of each robot's own body, excluded from its own
        readings; -1 if the robot's body is not among the disks.
    walls_a, walls_b : array_like, shape (W, 2)
        Wall segment end points [units, world frame]; ``W`` may be 0.
    params : SensorParams
        Range ``rho`` [units], beam half-angle ``beta`` [deg], noise std [units],
        dropout probability.
    rngs : sequence of numpy.random.Generator, length N, optional
        One generator per robot; required when ``params.noise > 0`` or
        ``params.dropout > 0``. Per call, robot ``i`` draws from ``rngs[i]``
        exactly 16 uniforms for its noise (if noise > 0; made standard normal by
        :func:`fuzzynav.fpmath.box_muller`), then 16 uniforms (if dropout > 0),
        whatever the geometry, so its stream does not depend on the other robots or on
        what it sees.

    Returns
    -------
    readings : ndarray, shape (N, 16)
        Reading of sensor ``j`` of robot ``i`` [units], in ``[0, rho]``: the
        distance from the robot's surface (cone distance from the centre minus the
        body radius, clipped at 0) to the nearest body surface inside the beam.
        A reading that would be ``>= rho`` is "no echo" and is exactly ``rho``.
    hit : ndarray of int, shape (N, 16)
        Index of the body seen: ``0 .. B-1`` for disks, ``B .. B+W-1`` for walls,
        -1 for no echo. Ties go to the lower index. Always ``hit == -1`` exactly
        where ``readings == rho``.

    Raises
    ------
    ValueError
        On inconsistent shapes, a ``self_index`` out of range, or when noise or
        dropout is on and ``rngs`` is missing or does not hold ``N`` generators.

    Notes
    -----
    Noise: Gaussian noise of std ``params.noise`` is added to the readings that
    have an echo, then clipped to ``[0, rho]``; a noisy reading clipped to ``rho``
    becomes "no echo" (``hit = -1``). Dropout: each reading independently becomes
    "no echo" with probability ``params.dropout``.
    """
    o = _as_points(origins, "origins")
    n = o.shape[0]
    head = np.asarray(headings, dtype=np.float64).reshape(-1)
    r_body = np.broadcast_to(np.asarray(body_radii, dtype=np.float64), (n,))
    centers = _as_points(disk_centers, "disk_centers")
    radii = np.asarray(disk_radii, dtype=np.float64).reshape(-1)
    selfi = np.asarray(self_index).reshape(-1).astype(np.intp)
    wa = _as_points(walls_a, "walls_a")
    wb = _as_points(walls_b, "walls_b")
    n_disks, n_walls = centers.shape[0], wa.shape[0]
    if head.shape != (n,) or selfi.shape != (n,):
        raise ValueError(
            f"headings and self_index must have shape ({n},), got {head.shape}, {selfi.shape}"
        )
    if radii.shape != (n_disks,):
        raise ValueError(f"disk_radii must have shape ({n_disks},), got {radii.shape}")
    if wb.shape != wa.shape:
        raise ValueError(f"walls_a and walls_b differ in shape: {wa.shape} vs {wb.shape}")
    if np.any((selfi < -1) | (selfi >= n_disks)):
        raise ValueError(f"self_index must be in [-1, {n_disks}), got {selfi}")
    noisy = params.noise > 0.0
    dropping = params.dropout > 0.0
    if (noisy or dropping) and (rngs is None or len(rngs) != n):
        got = "none" if rngs is None else f"{len(rngs)}"
        raise ValueError(
            f"sensor noise/dropout needs one numpy Generator per robot: expected {n}, got {got}"
        )

    rho = float(params.range)
    beta = float(np.radians(params.beam_half_angle))
    directions = sensor_directions(head)

    if engine not in ("fast", "numpy"):
        raise ValueError(f"engine must be 'fast' or 'numpy', got {engine!r}")
    nearest = np.full((n, N_SENSORS), np.inf)
    hit = np.full((n, N_SENSORS), -1, dtype=np.intp)
    n_bodies = n_disks + n_walls
    if engine == "fast" and n_bodies > 0 and n > 0:
        cb, sb = _half_angle_cos_sin(beta)
        nearest, hit = nearest_along_beams(
            np.ascontiguousarray(o),
            np.ascontiguousarray(directions),
            np.ascontiguousarray(r_body),
            np.ascontiguousarray(selfi, dtype=np.int64),
            cb,
            sb,
            rho,
            RANGE_MARGIN,
            np.ascontiguousarray(centers),
            np.ascontiguousarray(radii),
            np.ascontiguousarray(wa),
            np.ascontiguousarray(wb),
            0.0,
        )
    elif n_bodies > 0 and n > 0:
        block = max(1, _BLOCK_PAIRS // n_bodies)
        for start in range(0, n, block):
            sl = slice(start, min(n, start + block))
            nearest[sl], hit[sl] = _nearest_bodies(
                o[sl], directions[sl], r_body[sl], selfi[sl], beta, rho, centers, radii, wa, wb
            )

    readings = np.maximum(nearest - r_body[:, None], 0.0)
    echo = readings < rho

    if noisy or dropping:
        assert rngs is not None
        z = np.zeros((n, N_SENSORS))
        u = np.ones((n, N_SENSORS))
        for i, rng in enumerate(rngs):  # one stream per robot (SPEC §3, STYLE 4)
            if noisy:
                z[i] = rng.random(N_SENSORS)  # uniforms; made normal below, all at once
            if dropping:
                u[i] = rng.random(N_SENSORS)
        if noisy:
            z = fm.box_muller(z)  # portable Gaussian variates (docs/reproducibility.md)
        if noisy:
            readings = np.where(echo, np.clip(readings + params.noise * z, 0.0, rho), readings)
            echo &= readings < rho
        if dropping:
            echo &= u >= params.dropout

    readings = np.where(echo, readings, rho)
    hit = np.where(echo, hit, -1)
    return readings, hit


def _as_points(x: ArrayLike, name: str) -> FloatArray:
    p = np.asarray(x, dtype=np.float64)
    if p.size == 0:
        return p.reshape(0, 2)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"{name} must have shape (K, 2), got {p.shape}")
    return p


def _nearest_bodies(
    origins: FloatArray,
    directions: FloatArray,
    body_radii: FloatArray,
    self_index: IntArray,
    beta: float,
    rho: float,
    centers: FloatArray,
    radii: FloatArray,
    walls_a: FloatArray,
    walls_b: FloatArray,
) -> tuple[FloatArray, IntArray]:
    """Nearest body along every beam of ``n`` robots, measured from the beam apex.

    Only bodies whose surface can be within range are examined (``|c| - R - r <
    rho`` for a disk, point-to-segment distance ``- r < rho`` for a wall: no point
    of a farther body can give a reading below ``rho``), so the work grows with
    the number of bodies near each robot, not with all bodies.

    Returns ``distance (n, 16) [units, inf if none]`` and ``index (n, 16)`` into
    disks then walls, -1 if none; ties go to the lower index.
    """
    n = origins.shape[0]
    n_disks = centers.shape[0]
    dist = np.full((n, N_SENSORS), np.inf)
    idx = np.full((n, N_SENSORS), -1, dtype=np.intp)
    reach = rho + RANGE_MARGIN * (1.0 + rho) + body_radii[:, None]  # (n, 1)
    if n_disks > 0:
        dx = centers[None, :, 0] - origins[:, None, 0]  # (n, B)
        dy = centers[None, :, 1] - origins[:, None, 1]
        near = dx * dx + dy * dy < (reach + radii[None, :]) ** 2  # |c| - R < reach
        own = np.flatnonzero(self_index >= 0)
        near[own, self_index[own]] = False
        dist, idx = _beam_minimum(
            cone_disk_distance, origins, directions, beta, near, centers, radii
        )
    if walls_a.shape[0] > 0:
        near = point_segment_distance(origins, walls_a, walls_b) < reach  # (n, W)
        dist_w, idx_w = _beam_minimum(
            cone_segment_distance, origins, directions, beta, near, walls_a, walls_b
        )
        closer = dist_w < dist
        dist = np.where(closer, dist_w, dist)
        idx = np.where(closer, idx_w + n_disks, idx)
    return dist, idx


def _candidates(mask: NDArray[np.bool_]) -> tuple[IntArray, NDArray[np.bool_]]:
    """Pack the true columns of each row of ``mask (n, B)`` to the left, in order.

    Returns ``cols (n, K)``, the body indices, ascending within a row, and ``valid
    (n, K)``, false on padding; ``K`` is the largest row count.
    """
    n, b = mask.shape
    if mask.all():
        return np.broadcast_to(np.arange(b), (n, b)), mask
    counts = mask.sum(axis=1)
    k = int(counts.max()) if n > 0 else 0
    rows, flat = np.nonzero(mask)  # row-major: columns ascend within each row
    pos = np.arange(rows.shape[0]) - (np.cumsum(counts) - counts)[rows]
    cols = np.zeros((n, k), dtype=np.intp)
    valid = np.zeros((n, k), dtype=bool)
    cols[rows, pos] = flat
    valid[rows, pos] = True
    return cols, valid


def _beam_minimum(
    distance: Callable[..., FloatArray],
    origins: FloatArray,
    directions: FloatArray,
    beta: float,
    near: NDArray[np.bool_],
    *bodies: FloatArray,
) -> tuple[FloatArray, IntArray]:
    """Nearest of the ``near (n, K)`` bodies along every beam, with its body index.

    ``distance`` is `cone_disk_distance` or `cone_segment_distance`, ``bodies``
    its body arrays. The work is split into blocks of robots of at most
    ``_BLOCK_ELEMENTS`` (robot, sensor, body) triples, to stay in cache.
    """
    n = origins.shape[0]
    dist = np.full((n, N_SENSORS), np.inf)
    idx = np.full((n, N_SENSORS), -1, dtype=np.intp)
    cols, valid = _candidates(near)
    k = cols.shape[1]
    if k == 0:
        return dist, idx
    shared = k == bodies[0].shape[0] and bool(np.all(cols == np.arange(k)))
    block = max(1, _BLOCK_ELEMENTS // (N_SENSORS * k))
    for start in range(0, n, block):
        sl = slice(start, min(n, start + block))
        parts = bodies if shared else tuple(x[cols[sl]] for x in bodies)
        d = distance(origins[sl], directions[sl], beta, *parts)
        dist[sl], idx[sl] = _nearest(d, cols[sl], valid[sl])
    return dist, idx


def _nearest(
    d: FloatArray, cols: IntArray, valid: NDArray[np.bool_]
) -> tuple[FloatArray, IntArray]:
    """Minimum of ``d (n, 16, K)`` over valid candidates, and the body index attaining it."""
    d = np.where(valid[:, None, :], d, np.inf)
    k = np.argmin(d, axis=2)  # first minimum: the lowest body index
    dist = d.min(axis=2)
    idx = cols[np.arange(cols.shape[0])[:, None], k]
    return dist, np.where(dist < np.inf, idx, -1)


#: ``reader(centers, headings, disk_centers, disk_radii) -> readings (N, 16)``.
Reader = Callable[[FloatArray, FloatArray, FloatArray, FloatArray], FloatArray]


def bind_reader(
    body_radii: FloatArray,
    walls_a: FloatArray,
    walls_b: FloatArray,
    params: SensorParams,
    rngs: Sequence[np.random.Generator] | None = None,
) -> Reader:
    """The sensors of one run, with what is fixed for the run bound once.

    Robot ``i``'s own body is disk ``i`` of the disks given per call (the simulator
    puts the robots first). The returned ``reader(centers (N, 2), headings (N,) [rad,
    world frame], disk_centers (B, 2), disk_radii (B,))`` gives the readings (N, 16) of
    :func:`read_sensors` bit for bit (noise and dropout included, drawing from
    ``rngs``), without validating its arguments on every call: without noise and
    dropout it calls the compiled kernel directly.

    Parameters
    ----------
    body_radii : (N,) robot body radii [units]
    walls_a, walls_b : (W, 2) wall end points [units, world frame]
    params : the sensors' range, beam half-angle, noise and dropout
    rngs : N generators, needed when ``params.noise > 0`` or ``params.dropout > 0``
    """
    n = body_radii.shape[0]
    self_index = np.arange(n)
    if params.noise > 0 or params.dropout > 0:  # noise and dropout: the general path
        if rngs is None or len(rngs) != n:
            raise ValueError(f"sensor noise/dropout needs {n} generators")
        generators = rngs
        return lambda c, h, dc, dr: read_sensors(
            c, h, body_radii, dc, dr, self_index, walls_a, walls_b, params, rngs=generators
        )[0]
    rho = float(params.range)
    cb, sb = beam_cos_sin(params)
    r_body = np.ascontiguousarray(body_radii)
    self_index64 = self_index.astype(np.int64)
    wa = np.ascontiguousarray(walls_a)
    wb = np.ascontiguousarray(walls_b)

    def reader(c: FloatArray, h: FloatArray, dc: FloatArray, dr: FloatArray) -> FloatArray:
        return noiseless_readings(
            c,
            h,
            SENSOR_BEARINGS_RAD,
            r_body,
            self_index64,
            cb,
            sb,
            rho,
            RANGE_MARGIN,
            dc,
            dr,
            wa,
            wb,
        )

    return reader
